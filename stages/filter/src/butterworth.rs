//! Digital Butterworth filters in second-order sections, applied zero-lag.
//!
//! The design follows the textbook route — and exactly the one SciPy takes,
//! so `design(N, ..)` gives `scipy.signal.butter(N, Wn, output='sos', fs=fs)`
//! and [`Sos::filtfilt`] gives `scipy.signal.sosfiltfilt` (checked against
//! fixtures written by `tests/reference/butterworth.py`):
//!
//! 1. analog prototype: poles `p_k = −exp(iπm/2N)`, `m = −N+1, −N+3, …, N−1`;
//! 2. pre-warp each edge, `ω = 4·tan(π·f_c/f_s)` (bilinear transform with
//!    the sample rate normalised to 2), and transform: low-pass `p·ω`;
//!    high-pass `ω/p` with zeros at 0; band-pass and band-stop around
//!    `ω0 = √(ω1·ω2)` with bandwidth `ω2 − ω1` (each prototype pole becomes
//!    two, so a band filter of order N has 2N poles, as in SciPy);
//! 3. bilinear transform `z = (4 + s)/(4 − s)`, zeros at −1 for what the
//!    analog filter lacked;
//! 4. pair poles and zeros into sections, the poles nearest the unit circle
//!    last (SciPy's `zpk2sos` with `pairing='nearest'`), gain in section 0.
//!
//! Zero lag: forward then backward over the signal extended by odd
//! reflection (`padlen = 3·(2·sections + 1 − trailing zeros)`), each pass
//! starting from the section's steady state for the edge value
//! (`sosfilt_zi`), as SciPy does. A filter of order N run both ways has an
//! amplitude response |H|² of order 2N and a −6 dB (not −3 dB) point at
//! f_c: the biomechanics "fourth-order zero-lag Butterworth" is `--order 2`
//! run both ways. Winter's correction (2009, §3.4.4.3) moves the design
//! cutoff so the two-pass filter has its −3 dB point at f_c instead.

use num_complex::Complex64 as C;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Band {
    Lowpass(f64),
    Highpass(f64),
    /// Pass between the two edges (Hz).
    Bandpass(f64, f64),
    /// Stop between the two edges (Hz).
    Bandstop(f64, f64),
}

impl Band {
    pub fn name(&self) -> &'static str {
        match self {
            Band::Lowpass(_) => "lowpass",
            Band::Highpass(_) => "highpass",
            Band::Bandpass(..) => "bandpass",
            Band::Bandstop(..) => "bandstop",
        }
    }

    /// The edge frequencies (one or two), Hz.
    pub fn edges(&self) -> Vec<f64> {
        match *self {
            Band::Lowpass(f) | Band::Highpass(f) => vec![f],
            Band::Bandpass(a, b) | Band::Bandstop(a, b) => vec![a, b],
        }
    }

    /// The same band with every edge replaced by `f(edge)`.
    pub fn map(&self, f: impl Fn(f64) -> f64) -> Band {
        match *self {
            Band::Lowpass(a) => Band::Lowpass(f(a)),
            Band::Highpass(a) => Band::Highpass(f(a)),
            Band::Bandpass(a, b) => Band::Bandpass(f(a), f(b)),
            Band::Bandstop(a, b) => Band::Bandstop(f(a), f(b)),
        }
    }
}

/// A cascade of biquads: each row is `[b0, b1, b2, a0, a1, a2]`, `a0 = 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct Sos {
    pub sections: Vec<[f64; 6]>,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DesignError {
    #[error("filter order must be at least 1, got {0}")]
    Order(usize),
    #[error("cutoff {cutoff_hz} Hz must lie strictly between 0 and the Nyquist frequency {nyquist_hz} Hz (sample rate {fs_hz} Hz)")]
    Cutoff { cutoff_hz: f64, nyquist_hz: f64, fs_hz: f64 },
    #[error("band edges {low_hz} and {high_hz} Hz: the lower edge must be below the upper")]
    Edges { low_hz: f64, high_hz: f64 },
}

/// Design cutoff that puts the −3 dB point of a filter of `order` applied
/// `passes` times at `cutoff_hz` (Winter 2009): the warped frequency is
/// divided by `C = (2^{1/passes} − 1)^{1/(2·order)}`.
pub fn corrected_cutoff(cutoff_hz: f64, fs_hz: f64, order: usize, passes: usize) -> f64 {
    let c = (2f64.powf(1.0 / passes as f64) - 1.0).powf(1.0 / (2.0 * order as f64));
    let warped = (std::f64::consts::PI * cutoff_hz / fs_hz).tan() / c;
    warped.atan() * fs_hz / std::f64::consts::PI
}

pub fn design(order: usize, band: Band, fs_hz: f64) -> Result<Sos, DesignError> {
    if order == 0 {
        return Err(DesignError::Order(order));
    }
    let nyquist = fs_hz / 2.0;
    for cutoff_hz in band.edges() {
        if !(cutoff_hz > 0.0 && cutoff_hz < nyquist && fs_hz.is_finite()) {
            return Err(DesignError::Cutoff { cutoff_hz, nyquist_hz: nyquist, fs_hz });
        }
    }
    if let Band::Bandpass(a, b) | Band::Bandstop(a, b) = band
        && a >= b
    {
        return Err(DesignError::Edges { low_hz: a, high_hz: b });
    }
    let n = order as i64;
    let one = C::new(1.0, 0.0);
    // 1. Analog prototype (no zeros, gain 1).
    let proto: Vec<C> = (0..n)
        .map(|k| {
            let m = (-n + 1 + 2 * k) as f64;
            -C::from_polar(1.0, std::f64::consts::PI * m / (2.0 * n as f64))
        })
        .collect();
    // 2. Pre-warp each edge (fs normalised to 2, so 2·fs = 4) and transform
    //    (SciPy's lp2lp_zpk, lp2hp_zpk, lp2bp_zpk, lp2bs_zpk).
    let fs2 = 4.0;
    let warp = |f: f64| fs2 * (std::f64::consts::PI * (f / nyquist) / 2.0).tan();
    let degree = order;
    let (zeros, poles, gain): (Vec<C>, Vec<C>, f64) = match band {
        Band::Lowpass(f) => {
            let w = warp(f);
            (Vec::new(), proto.iter().map(|p| p * w).collect(), w.powi(order as i32))
        }
        Band::Highpass(f) => {
            let w = warp(f);
            let prod_neg_p = proto.iter().fold(one, |acc, p| acc * -p);
            (vec![C::new(0.0, 0.0); degree], proto.iter().map(|p| w / p).collect(), (one / prod_neg_p).re)
        }
        Band::Bandpass(a, b) => {
            let (wa, wb) = (warp(a), warp(b));
            let (bw, wo) = (wb - wa, (wa * wb).sqrt());
            let scaled: Vec<C> = proto.iter().map(|p| p * (bw / 2.0)).collect();
            let root = |p: &C| (p * p - wo * wo).sqrt();
            let mut poles: Vec<C> = scaled.iter().map(|p| p + root(p)).collect();
            poles.extend(scaled.iter().map(|p| p - root(p)));
            (vec![C::new(0.0, 0.0); degree], poles, bw.powi(degree as i32))
        }
        Band::Bandstop(a, b) => {
            let (wa, wb) = (warp(a), warp(b));
            let (bw, wo) = (wb - wa, (wa * wb).sqrt());
            let inverted: Vec<C> = proto.iter().map(|p| (bw / 2.0) / p).collect();
            let root = |p: &C| (p * p - wo * wo).sqrt();
            let mut poles: Vec<C> = inverted.iter().map(|p| p + root(p)).collect();
            poles.extend(inverted.iter().map(|p| p - root(p)));
            let mut zeros = vec![C::new(0.0, wo); degree];
            zeros.extend(vec![C::new(0.0, -wo); degree]);
            let prod_neg_p = proto.iter().fold(one, |acc, p| acc * -p);
            (zeros, poles, (one / prod_neg_p).re)
        }
    };
    // 3. Bilinear transform.
    let num = zeros.iter().fold(one, |acc, z| acc * (fs2 - z));
    let den = poles.iter().fold(one, |acc, p| acc * (fs2 - p));
    let gain = gain * (num / den).re;
    let mut zd: Vec<C> = zeros.iter().map(|z| (fs2 + z) / (fs2 - z)).collect();
    zd.extend(std::iter::repeat_n(C::new(-1.0, 0.0), poles.len() - zeros.len()));
    let pd: Vec<C> = poles.iter().map(|p| (fs2 + p) / (fs2 - p)).collect();
    // 4. Sections.
    Ok(zpk_to_sos(zd, pd, gain))
}

fn is_real(c: &C) -> bool {
    c.im == 0.0
}

/// Split into one member (positive imaginary part) of each conjugate pair,
/// then the real values, as SciPy's `_cplxreal` (tolerance 100·eps·|z|).
fn complex_then_real(values: &[C]) -> Vec<C> {
    let mut complex = Vec::new();
    let mut real = Vec::new();
    for v in values {
        let tol = 100.0 * f64::EPSILON * v.norm();
        if v.im.abs() <= tol {
            real.push(C::new(v.re, 0.0));
        } else if v.im > 0.0 {
            // Average with the conjugate partner as SciPy does.
            let partner = values
                .iter()
                .filter(|w| w.im < 0.0)
                .min_by(|a, b| (a.conj() - v).norm().total_cmp(&(b.conj() - v).norm()))
                .copied()
                .unwrap_or(v.conj());
            complex.push((v + partner.conj()) / 2.0);
        }
    }
    complex.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.abs().total_cmp(&b.im.abs())));
    real.sort_by(|a, b| a.re.total_cmp(&b.re));
    complex.extend(real);
    complex
}

/// Index in `from` of the value nearest `to`, restricted to real, complex or any.
fn nearest(from: &[C], to: C, which: &str) -> usize {
    let mut order: Vec<usize> = (0..from.len()).collect();
    order.sort_by(|&a, &b| (from[a] - to).norm().total_cmp(&(from[b] - to).norm()));
    *order
        .iter()
        .find(|&&i| match which {
            "real" => is_real(&from[i]),
            "complex" => !is_real(&from[i]),
            _ => true,
        })
        .expect("a value of the requested kind remains")
}

fn section(zeros: &[C], poles: &[C]) -> [f64; 6] {
    // Polynomial coefficients of prod(x − r), right-aligned in three slots.
    fn poly(roots: &[C]) -> [f64; 3] {
        match roots {
            [] => [0.0, 0.0, 1.0],
            [r] => [0.0, 1.0, -r.re],
            [r1, r2] => [1.0, -(r1 + r2).re, (r1 * r2).re],
            _ => unreachable!("a section has at most two roots"),
        }
    }
    // Right-aligned like SciPy's `_single_zpksos`: sos[3-len(b):3] = b.
    let b = poly(zeros);
    let a = poly(poles);
    [b[0], b[1], b[2], a[0], a[1], a[2]]
}

/// SciPy's `zpk2sos` with `pairing='nearest'` (digital filters).
fn zpk_to_sos(mut z: Vec<C>, mut p: Vec<C>, k: f64) -> Sos {
    let zero = C::new(0.0, 0.0);
    while p.len() < z.len() {
        p.push(zero);
    }
    while z.len() < p.len() {
        z.push(zero);
    }
    let n_sections = p.len().div_ceil(2);
    if p.len() % 2 == 1 {
        p.push(zero);
        z.push(zero);
    }
    let mut z = complex_then_real(&z);
    let mut p = complex_then_real(&p);
    let mut sos = vec![[0.0; 6]; n_sections];
    for si in (0..n_sections).rev() {
        let p1_idx = (0..p.len()).min_by(|&a, &b| (1.0 - p[a].norm()).abs().total_cmp(&(1.0 - p[b].norm()).abs())).expect("poles remain");
        let p1 = p.remove(p1_idx);
        let reals_left = p.iter().filter(|c| is_real(c)).count();
        if is_real(&p1) && reals_left == 0 {
            let z1 = z.remove(nearest(&z, p1, "real"));
            sos[si] = section(&[z1, zero], &[p1, zero]);
        } else if p.len() + 1 == z.len() && !is_real(&p1) && reals_left == 1 && z.iter().filter(|c| is_real(c)).count() == 1 {
            let z1 = z.remove(nearest(&z, p1, "complex"));
            sos[si] = section(&[z1, z1.conj()], &[p1, p1.conj()]);
        } else {
            let p2 = if is_real(&p1) {
                let idx = (0..p.len())
                    .filter(|&i| is_real(&p[i]))
                    .min_by(|&a, &b| (p[a].norm() - 1.0).abs().total_cmp(&(p[b].norm() - 1.0).abs()))
                    .expect("a real pole remains");
                p.remove(idx)
            } else {
                p1.conj()
            };
            if z.is_empty() {
                sos[si] = section(&[], &[p1, p2]);
            } else {
                let z1 = z.remove(nearest(&z, p1, "any"));
                if !is_real(&z1) {
                    sos[si] = section(&[z1, z1.conj()], &[p1, p2]);
                } else if !z.is_empty() {
                    let z2 = z.remove(nearest(&z, p1, "real"));
                    sos[si] = section(&[z1, z2], &[p1, p2]);
                } else {
                    sos[si] = section(&[z1], &[p1, p2]);
                }
            }
        }
    }
    for c in &mut sos[0][..3] {
        *c *= k;
    }
    Sos { sections: sos }
}

#[derive(Debug, thiserror::Error, PartialEq)]
#[error("{len} samples are too few: zero-lag filtering with this design pads {padlen} samples at each end and needs more than {padlen}")]
pub struct TooShort {
    pub len: usize,
    pub padlen: usize,
}

/// 2×2 solve by LU with partial pivoting, the operations LAPACK's `gesv`
/// performs, so the steady state matches SciPy's `lfilter_zi` to the last
/// bit (it matters for high-order filters with poles near the unit circle).
fn solve_like_lapack(m: [[f64; 2]; 2], r: [f64; 2]) -> [f64; 2] {
    let (rows, rhs) = if m[0][0].abs() >= m[1][0].abs() { (m, r) } else { ([m[1], m[0]], [r[1], r[0]]) };
    let l = rows[1][0] / rows[0][0];
    let u22 = rows[1][1] - l * rows[0][1];
    let y2 = rhs[1] - l * rhs[0];
    let x2 = y2 / u22;
    let x1 = (rhs[0] - rows[0][1] * x2) / rows[0][0];
    [x1, x2]
}

impl Sos {
    /// SciPy's default `padlen` for `sosfiltfilt`.
    pub fn padlen(&self) -> usize {
        let b2_zero = self.sections.iter().filter(|s| s[2] == 0.0).count();
        let a2_zero = self.sections.iter().filter(|s| s[5] == 0.0).count();
        3 * (2 * self.sections.len() + 1 - b2_zero.min(a2_zero))
    }

    /// Steady-state initial conditions of each section for a unit step
    /// (`sosfilt_zi`): solve (I − Aᵀ)·zi = b[1:] − a[1:]·b0, scaled by the
    /// DC gain of the sections before.
    fn zi(&self) -> Vec<[f64; 2]> {
        let mut scale = 1.0;
        self.sections
            .iter()
            .map(|s| {
                let (b0, b1, b2, a1, a2) = (s[0], s[1], s[2], s[4], s[5]);
                let r = [b1 - a1 * b0, b2 - a2 * b0];
                let z = solve_like_lapack([[1.0 + a1, -1.0], [a2, 1.0]], r);
                let zi = [scale * z[0], scale * z[1]];
                scale *= (b0 + b1 + b2) / (1.0 + a1 + a2);
                zi
            })
            .collect()
    }

    /// Direct form II transposed through every section, in place, from
    /// state `zi·x0` where x0 is the first sample visited; backwards when
    /// `reverse` (the second pass of filtfilt, without copying). One sweep
    /// over the samples carries all sections: the arithmetic per section is
    /// SciPy's `sosfilt`, the memory traffic one pass.
    fn pass(&self, x: &mut [f64], zi: &[[f64; 2]], reverse: bool) {
        let x0 = if reverse { x[x.len() - 1] } else { x[0] };
        let mut state: Vec<[f64; 2]> = zi.iter().map(|z| [z[0] * x0, z[1] * x0]).collect();
        let mut step = |v: &mut f64| {
            let mut xi = *v;
            for (s, z) in self.sections.iter().zip(state.iter_mut()) {
                let y = s[0] * xi + z[0];
                z[0] = s[1] * xi - s[4] * y + z[1];
                z[1] = s[2] * xi - s[5] * y;
                xi = y;
            }
            *v = xi;
        };
        if reverse {
            x.iter_mut().rev().for_each(&mut step);
        } else {
            x.iter_mut().for_each(&mut step);
        }
    }

    /// Zero-lag filtering with odd-extension padding (`sosfiltfilt`).
    pub fn filtfilt(&self, x: &[f64]) -> Result<Vec<f64>, TooShort> {
        let edge = self.padlen();
        if x.len() <= edge {
            return Err(TooShort { len: x.len(), padlen: edge });
        }
        let n = x.len();
        let mut ext = Vec::with_capacity(n + 2 * edge);
        ext.extend((1..=edge).rev().map(|i| 2.0 * x[0] - x[i]));
        ext.extend_from_slice(x);
        ext.extend((1..=edge).map(|i| 2.0 * x[n - 1] - x[n - 1 - i]));
        let zi = self.zi();
        self.pass(&mut ext, &zi, false);
        self.pass(&mut ext, &zi, true);
        ext.truncate(edge + n);
        ext.drain(..edge);
        Ok(ext)
    }
}
