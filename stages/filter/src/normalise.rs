//! Time normalisation: a series resampled to 101 points (0–100 %) between
//! two instants, as Xu et al. 2024 expands each landing phase "into 101 data
//! point curves". Linear interpolation between the neighbouring samples; a
//! point is missing when either neighbour is.

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum NormaliseError {
    #[error("the phase {from_s} s → {to_s} s is empty or reversed")]
    Empty { from_s: f64, to_s: f64 },
    #[error("the phase {from_s} s → {to_s} s is not inside the recording ({first_s} s → {last_s} s)")]
    Outside { from_s: f64, to_s: f64, first_s: f64, last_s: f64 },
}

/// Resample `(t, y)` (t increasing) at `points` instants evenly spaced from
/// `from_s` to `to_s` inclusive.
pub fn normalise(t: &[f64], y: &[Option<f64>], from_s: f64, to_s: f64, points: usize) -> Result<Vec<Option<f64>>, NormaliseError> {
    if to_s.is_nan() || from_s.is_nan() || to_s <= from_s {
        return Err(NormaliseError::Empty { from_s, to_s });
    }
    let (first, last) = (t.first().copied().unwrap_or(f64::NAN), t.last().copied().unwrap_or(f64::NAN));
    if !(from_s >= first && to_s <= last) {
        return Err(NormaliseError::Outside { from_s, to_s, first_s: first, last_s: last });
    }
    Ok((0..points)
        .map(|k| {
            let at = from_s + (to_s - from_s) * k as f64 / (points - 1).max(1) as f64;
            let i = t.partition_point(|&v| v <= at).clamp(1, t.len() - 1);
            let (t0, t1) = (t[i - 1], t[i]);
            match (y[i - 1], y[i]) {
                (Some(a), Some(b)) if t1 > t0 => Some(a + (b - a) * (at - t0) / (t1 - t0)),
                (Some(a), _) if at == t0 => Some(a),
                _ => None,
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_resamples_to_a_line_and_bounds_are_checked() {
        let t: Vec<f64> = (0..11).map(|i| i as f64 * 0.1).collect();
        let y: Vec<Option<f64>> = t.iter().map(|v| Some(2.0 * v + 1.0)).collect();
        let r = normalise(&t, &y, 0.25, 0.75, 101).unwrap();
        assert_eq!(r.len(), 101);
        assert!((r[0].unwrap() - 1.5).abs() < 1e-12 && (r[100].unwrap() - 2.5).abs() < 1e-12);
        assert!((r[50].unwrap() - 2.0).abs() < 1e-12);
        assert!(normalise(&t, &y, 0.5, 0.5, 101).is_err());
        assert!(normalise(&t, &y, -0.1, 0.5, 101).is_err());
        let mut gappy = y.clone();
        gappy[5] = None;
        let r = normalise(&t, &gappy, 0.0, 1.0, 101).unwrap();
        assert!(r[45].is_none() && r[40].is_some());
    }
}
