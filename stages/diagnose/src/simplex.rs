//! Bounded Nelder–Mead (Nelder & Mead 1965, the standard coefficients:
//! reflection 1, expansion 2, contraction ½, shrink ½) in the unit cube:
//! every trial point is clamped to [0, 1]ⁿ, where a candidate's parameters
//! are mapped ([`crate::candidates::Parameter::to_unit`]).
//!
//! Why our own: a candidate has one to three parameters and a budget of
//! tens of evaluations, each a whole simulation; what is needed is a
//! deterministic, derivative-free local search from the null that never
//! returns a point worse than its start. The crates that have Nelder–Mead
//! (argmin and its solver framework) are a large dependency for these
//! sixty lines and do not bound the simplex.

/// What a search found.
#[derive(Debug, Clone, PartialEq)]
pub struct Found {
    pub x: Vec<f64>,
    pub value: f64,
    /// The value at the start point.
    pub start_value: f64,
    pub evaluations: usize,
}

/// Minimise `f` over [0, 1]ⁿ from `start` (initial steps of `step`, towards
/// the cube's interior) within `budget` evaluations. Ties keep the earlier
/// point, so the result is the start whenever nothing beats it.
pub fn minimise(f: &mut dyn FnMut(&[f64]) -> f64, start: &[f64], step: f64, budget: usize) -> Found {
    let n = start.len();
    let clamp = |x: Vec<f64>| -> Vec<f64> { x.into_iter().map(|v| v.clamp(0.0, 1.0)).collect() };
    let mut evaluations = 0;
    let mut eval = |x: &[f64], evaluations: &mut usize| -> f64 {
        *evaluations += 1;
        let v = f(x);
        if v.is_nan() { f64::INFINITY } else { v }
    };
    let start = clamp(start.to_vec());
    let start_value = eval(&start, &mut evaluations);
    let mut simplex: Vec<(Vec<f64>, f64)> = vec![(start.clone(), start_value)];
    for i in 0..n {
        if evaluations >= budget {
            break;
        }
        let mut x = start.clone();
        // Towards the interior where the start sits on an upper bound.
        x[i] = if x[i] + step <= 1.0 { x[i] + step } else { x[i] - step };
        let v = eval(&x, &mut evaluations);
        simplex.push((x, v));
    }
    while simplex.len() == n + 1 && evaluations < budget {
        // Stable sort: on ties the earlier vertex stays ahead.
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let worst = simplex[n].clone();
        let centroid: Vec<f64> = (0..n).map(|j| simplex[..n].iter().map(|s| s.0[j]).sum::<f64>() / n as f64).collect();
        let along = |t: f64| clamp(centroid.iter().zip(&worst.0).map(|(c, w)| c + t * (c - w)).collect());
        let reflected = along(1.0);
        let fr = eval(&reflected, &mut evaluations);
        if fr < simplex[0].1 {
            let expanded = along(2.0);
            let fe = if evaluations < budget { eval(&expanded, &mut evaluations) } else { f64::INFINITY };
            simplex[n] = if fe < fr { (expanded, fe) } else { (reflected, fr) };
        } else if fr < simplex[n - 1].1 {
            simplex[n] = (reflected, fr);
        } else {
            if evaluations >= budget {
                break;
            }
            let (contracted, fc) = if fr < worst.1 {
                let x = along(0.5);
                let v = eval(&x, &mut evaluations);
                (x, v)
            } else {
                let x = along(-0.5);
                let v = eval(&x, &mut evaluations);
                (x, v)
            };
            if fc < worst.1.min(fr) {
                simplex[n] = (contracted, fc);
            } else {
                // Shrink towards the best vertex.
                let best = simplex[0].0.clone();
                for s in simplex.iter_mut().skip(1) {
                    if evaluations >= budget {
                        break;
                    }
                    let x: Vec<f64> = best.iter().zip(&s.0).map(|(b, v)| b + 0.5 * (v - b)).collect();
                    let v = eval(&x, &mut evaluations);
                    *s = (x, v);
                }
            }
        }
        // Converged: the simplex has collapsed.
        let spread =
            simplex.iter().map(|s| s.0.iter().zip(&simplex[0].0).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)).fold(0.0, f64::max);
        if spread < 1e-4 {
            break;
        }
    }
    let best = simplex.iter().fold(&simplex[0], |b, s| if s.1 < b.1 { s } else { b });
    Found { x: best.0.clone(), value: best.1, start_value, evaluations }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn it_finds_an_interior_minimum_and_a_bound() {
        let mut f = |x: &[f64]| (x[0] - 0.3).powi(2) + 10.0 * (x[1] - 0.7).powi(2);
        let r = minimise(&mut f, &[0.0, 0.0], 0.1, 300);
        assert!((r.x[0] - 0.3).abs() < 1e-2 && (r.x[1] - 0.7).abs() < 1e-2, "{r:?}");
        assert!(r.evaluations <= 300);
        // The minimum outside the cube: on its bound.
        let mut g = |x: &[f64]| (x[0] - 1.5).powi(2);
        let r = minimise(&mut g, &[0.2], 0.1, 100);
        assert!((r.x[0] - 1.0).abs() < 1e-6, "{r:?}");
    }

    #[test]
    fn it_never_ends_worse_than_it_started_and_keeps_the_start_on_a_flat_function() {
        let mut flat = |_: &[f64]| 1.0;
        let r = minimise(&mut flat, &[0.4, 0.6], 0.1, 20);
        assert_eq!(r.x, vec![0.4, 0.6]);
        let mut bumpy = |x: &[f64]| if x[0] == 0.5 { 0.0 } else { 1.0 + x[0] };
        let r = minimise(&mut bumpy, &[0.5], 0.1, 20);
        assert_eq!((r.x[0], r.value), (0.5, 0.0));
        let mut diverging = |x: &[f64]| if x[0] > 0.5 { f64::NAN } else { x[0] };
        let r = minimise(&mut diverging, &[0.5], 0.2, 30);
        assert!(r.value <= 0.5 && r.x[0] <= 0.5);
    }
}
