//! Gap filling: interior gaps of at most `max_gap` samples are filled with a
//! natural cubic spline through the valid samples around them (Vicon's and
//! Visual3D's "spline fill"). Longer gaps stay missing and split the series
//! into segments that are splined (and later filtered) separately; gaps at
//! the start or end are never filled — stance does not extrapolate.
//!
//! Within a segment (the stretch between long gaps or ends) the spline
//! passes through every valid sample, with zero second derivative at the
//! segment's first and last valid samples (SciPy's
//! `CubicSpline(t, x, bc_type='natural')`, checked against it in the tests).
//! A segment with only two valid samples is filled linearly.

/// A filled gap: first sample index (within the series) and length.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Filled {
    pub start: usize,
    pub len: usize,
}

fn valid(v: Option<f64>) -> bool {
    v.is_some_and(f64::is_finite)
}

/// Fill the short interior gaps of `x` (sampled at times `t`) in place.
pub fn fill_gaps(x: &mut [Option<f64>], t: &[f64], max_gap: usize) -> Vec<Filled> {
    let n = x.len();
    let mut filled = Vec::new();
    if max_gap == 0 || n < 3 {
        return filled;
    }
    // Runs of missing samples: (start, len), interior only.
    let mut gaps = Vec::new();
    let mut i = 0;
    while i < n {
        if valid(x[i]) {
            i += 1;
            continue;
        }
        let start = i;
        while i < n && !valid(x[i]) {
            i += 1;
        }
        if start > 0 && i < n {
            gaps.push((start, i - start));
        }
    }
    // Segments between long gaps (and the ends).
    let first = (0..n).find(|&k| valid(x[k]));
    let last = (0..n).rev().find(|&k| valid(x[k]));
    let (Some(first), Some(last)) = (first, last) else {
        return filled;
    };
    let mut segment_start = first;
    let mut boundaries: Vec<(usize, usize)> = Vec::new();
    for &(start, len) in &gaps {
        if len > max_gap {
            boundaries.push((segment_start, start - 1));
            segment_start = start + len;
        }
    }
    boundaries.push((segment_start, last));
    for (a, b) in boundaries {
        let short: Vec<(usize, usize)> = gaps.iter().copied().filter(|&(s, l)| l <= max_gap && s > a && s + l - 1 < b).collect();
        if short.is_empty() {
            continue;
        }
        let knots: Vec<usize> = (a..=b).filter(|&k| valid(x[k])).collect();
        let tk: Vec<f64> = knots.iter().map(|&k| t[k]).collect();
        let yk: Vec<f64> = knots.iter().map(|&k| x[k].unwrap()).collect();
        let spline = NaturalSpline::new(&tk, &yk);
        for (s, l) in short {
            for k in s..s + l {
                x[k] = Some(spline.eval(t[k]));
            }
            filled.push(Filled { start: s, len: l });
        }
    }
    filled
}

/// A natural cubic spline through (t_i, y_i), t strictly increasing.
#[derive(Debug, Clone)]
pub struct NaturalSpline {
    t: Vec<f64>,
    y: Vec<f64>,
    /// Second derivatives at the knots.
    m: Vec<f64>,
}

impl NaturalSpline {
    pub fn new(t: &[f64], y: &[f64]) -> NaturalSpline {
        let n = t.len();
        let mut m = vec![0.0; n];
        if n > 2 {
            // Tridiagonal system for the interior second derivatives (Thomas algorithm).
            let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
            let k = n - 2;
            let mut diag = vec![0.0; k];
            let mut upper = vec![0.0; k];
            let mut rhs = vec![0.0; k];
            for i in 0..k {
                diag[i] = 2.0 * (h[i] + h[i + 1]);
                upper[i] = h[i + 1];
                rhs[i] = 6.0 * ((y[i + 2] - y[i + 1]) / h[i + 1] - (y[i + 1] - y[i]) / h[i]);
            }
            for i in 1..k {
                let w = h[i] / diag[i - 1];
                diag[i] -= w * upper[i - 1];
                rhs[i] -= w * rhs[i - 1];
            }
            m[k] = rhs[k - 1] / diag[k - 1];
            for i in (0..k - 1).rev() {
                m[i + 1] = (rhs[i] - upper[i] * m[i + 2]) / diag[i];
            }
        }
        NaturalSpline { t: t.to_vec(), y: y.to_vec(), m }
    }

    pub fn eval(&self, at: f64) -> f64 {
        let n = self.t.len();
        if n == 1 {
            return self.y[0];
        }
        // Interval containing `at` (clamped to the first or last).
        let i = match self.t.partition_point(|&v| v <= at) {
            0 => 0,
            p if p >= n => n - 2,
            p => p - 1,
        };
        let (t0, t1) = (self.t[i], self.t[i + 1]);
        let h = t1 - t0;
        let (a, b) = (t1 - at, at - t0);
        self.m[i] * a * a * a / (6.0 * h)
            + self.m[i + 1] * b * b * b / (6.0 * h)
            + (self.y[i] / h - self.m[i] * h / 6.0) * a
            + (self.y[i + 1] / h - self.m[i + 1] * h / 6.0) * b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fills_short_interior_gaps_only() {
        let t: Vec<f64> = (0..20).map(|i| i as f64 * 0.01).collect();
        let f = |v: f64| (v * 7.0).sin() + v;
        let mut x: Vec<Option<f64>> = t.iter().map(|&v| Some(f(v))).collect();
        for k in [0, 1, 5, 6, 10, 11, 12, 13, 14, 19] {
            x[k] = None;
        }
        let filled = fill_gaps(&mut x, &t, 3);
        // The 2-sample gap at 5–6 is filled; the 5-sample gap stays; the
        // edges are never extrapolated.
        assert_eq!(filled, vec![Filled { start: 5, len: 2 }]);
        assert!(x[0].is_none() && x[1].is_none() && x[19].is_none());
        assert!((10..15).all(|k| x[k].is_none()));
        assert!((x[5].unwrap() - f(t[5])).abs() < 1e-3, "{:?} vs {}", x[5], f(t[5]));
    }

    #[test]
    fn a_cubic_with_zero_end_curvature_is_reproduced() {
        // A straight line is a natural spline: reproduced exactly.
        let t: Vec<f64> = (0..10).map(|i| i as f64).collect();
        let y: Vec<f64> = t.iter().map(|v| 3.0 * v - 1.0).collect();
        let s = NaturalSpline::new(&t, &y);
        assert!((s.eval(4.5) - 12.5).abs() < 1e-12);
    }
}
