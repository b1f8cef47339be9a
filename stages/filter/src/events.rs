//! Events where a signal crosses a threshold: the on and off instants of
//! force-plate contact.
//!
//! Visual3D's force-based gait events and both studies (McLean et al. 2008,
//! Xu et al. 2024) put initial contact where the vertical ground reaction
//! first exceeds 10 N. That rule belongs on the **unfiltered** force: a
//! zero-lag low-pass spreads the impact backwards in time, so on the 20 Hz
//! force the threshold is crossed several milliseconds before the foot
//! lands — an offset that looks exactly like a plate synchronisation error.
//! `stance-import` therefore detects contacts on the raw force and writes
//! them into the trial's events; the filtered force is for the kinetics.
//!
//! A contact is a run of at least `min_samples` samples above the
//! threshold, so a lone noise spike does not count; it ends at the first of
//! `min_samples` consecutive samples at or below the threshold. A sample
//! that is not finite counts as not above.

/// One contact: the first sample of a run above the threshold, and the
/// first sample of the run below it that ends the contact (`None` when the
/// signal is still above at its end).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Crossing {
    pub on: usize,
    pub off: Option<usize>,
}

/// The contacts of `x` with `threshold` (see the module doc). A contact
/// that is already under way at sample 0 is reported with `on = 0`: the
/// caller decides whether an instant it did not see counts as an event.
pub fn threshold_crossings(x: &[f64], threshold: f64, min_samples: usize) -> Vec<Crossing> {
    let min = min_samples.max(1);
    let mut out = Vec::new();
    // The start of the current run on the other side of the threshold.
    let mut run: Option<usize> = None;
    let mut on: Option<usize> = None;
    for (i, v) in x.iter().enumerate() {
        let above = *v > threshold;
        let crossing = above == on.is_none();
        if !crossing {
            run = None;
            continue;
        }
        let start = *run.get_or_insert(i);
        if i + 1 - start < min {
            continue;
        }
        match on {
            None => on = Some(start),
            Some(o) => {
                out.push(Crossing { on: o, off: Some(start) });
                on = None;
            }
        }
        run = None;
    }
    if let Some(o) = on {
        out.push(Crossing { on: o, off: None });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn signal(parts: &[(f64, usize)]) -> Vec<f64> {
        parts.iter().flat_map(|(v, n)| std::iter::repeat_n(*v, *n)).collect()
    }

    #[test]
    fn a_contact_starts_and_ends_where_its_runs_start() {
        let x = signal(&[(0.0, 20), (500.0, 30), (2.0, 15)]);
        assert_eq!(threshold_crossings(&x, 10.0, 5), vec![Crossing { on: 20, off: Some(50) }]);
    }

    #[test]
    fn a_spike_shorter_than_the_minimum_is_not_a_contact() {
        // A 3-sample spike, then a 1-sample dip inside the contact.
        let x = signal(&[(0.0, 10), (50.0, 3), (0.0, 10), (400.0, 10), (5.0, 1), (400.0, 10)]);
        assert_eq!(threshold_crossings(&x, 10.0, 4), vec![Crossing { on: 23, off: None }]);
        // With a minimum of one sample, every crossing counts.
        assert_eq!(threshold_crossings(&x, 10.0, 1).len(), 3);
        assert_eq!(threshold_crossings(&x, 10.0, 0), threshold_crossings(&x, 10.0, 1));
    }

    #[test]
    fn the_threshold_itself_is_not_above_and_nan_is_not_above() {
        let x = signal(&[(10.0, 5), (f64::NAN, 5), (10.5, 5)]);
        assert_eq!(threshold_crossings(&x, 10.0, 2), vec![Crossing { on: 10, off: None }]);
    }

    #[test]
    fn repeated_contacts_and_one_under_way_at_the_start() {
        let x = signal(&[(300.0, 8), (0.0, 8), (300.0, 8), (0.0, 8), (300.0, 8)]);
        assert_eq!(
            threshold_crossings(&x, 10.0, 3),
            vec![Crossing { on: 0, off: Some(8) }, Crossing { on: 16, off: Some(24) }, Crossing { on: 32, off: None }]
        );
        assert!(threshold_crossings(&[], 10.0, 3).is_empty());
    }
}
