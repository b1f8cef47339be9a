//! McLean et al. 2008's perturbations (§2.5), shared by Monte Carlo and the
//! muscle-driven synthetic trials: Gaussian noise on the initial
//! coordinates and rates, zero mean and SD the subject's between-trial SD
//! at heel strike ([`Variability`]), and the optimised stimulation of the
//! knee extensors and flexors multiplied by Gaussian numbers of mean 1 and
//! SD 1, the result limited to [0, 1].
//!
//! **Multipliers.** The study's text ("the optimised stimulation of the
//! knee extensors (rectus femoris and vasti) and of the knee flexors
//! (hamstrings)") reads as two multipliers, one for the extensors and one
//! for the flexors ([`Multipliers::Two`], the default), or as one per
//! muscle group ([`Multipliers::Three`]: rectus femoris, vasti,
//! hamstrings). A multiplier scales all five nodes of its groups. The knee
//! flexors are the hamstrings group only (not the short head of biceps
//! femoris, which the study does not name).
//!
//! **Streams.** Each perturbation draws from its own stream keyed by
//! (seed, model, series, sample) ([`stream`]), so a draw never depends on
//! which draws came before it, on how many threads run them or on how
//! they are split into shards. A draw always takes the same 21 normals for
//! the initial conditions (in [`Perturbation`]'s field order; a zero SD
//! gives zero noise) and then one per multiplier.

use std::collections::BTreeMap;

use crate::random::SplitMix64;
use crate::scenario::{DEFAULT_STIMULATION, Params, Variability};

/// How the stimulation multipliers are drawn (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Multipliers {
    /// Knee extensors (rectus femoris and vasti) and knee flexors (hamstrings).
    #[default]
    Two,
    /// Rectus femoris, vasti and hamstrings each.
    Three,
}

impl Multipliers {
    /// The muscle groups each multiplier scales.
    pub fn groups(self) -> &'static [&'static [&'static str]] {
        match self {
            Multipliers::Two => &[&["rectus_femoris", "vasti"], &["hamstrings"]],
            Multipliers::Three => &[&["rectus_femoris"], &["vasti"], &["hamstrings"]],
        }
    }

    /// `two` or `three`.
    pub fn name(self) -> &'static str {
        match self {
            Multipliers::Two => "two",
            Multipliers::Three => "three",
        }
    }

    pub fn parse(s: &str) -> Result<Multipliers, String> {
        match s {
            "two" => Ok(Multipliers::Two),
            "three" => Ok(Multipliers::Three),
            other => Err(format!(
                "multipliers `{other}`: expected two (knee extensors, knee flexors) or three (rectus femoris, vasti, hamstrings)"
            )),
        }
    }
}

/// SplitMix64's output function: a bijective mix of 64 bits.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The random stream of one perturbation: keyed by the seed, the model
/// (subject), the series and the sample, independent of every other key's.
pub fn stream(seed: u64, model: u64, series: u64, sample: u64) -> SplitMix64 {
    let mut h = mix(seed ^ 0x5EED_0F5E_ED0F);
    for k in [model, series, sample] {
        h = mix(h ^ mix(k.wrapping_add(0x9E37_79B9_7F4A_7C15)));
    }
    SplitMix64::new(h)
}

/// One draw: what is added to the initial conditions and the stimulation
/// multipliers.
#[derive(Debug, Clone, PartialEq)]
pub struct Perturbation {
    /// Hip flexion, adduction, rotation, knee flexion, ankle dorsiflexion,
    /// subtalar inversion (deg).
    pub posture_deg: [f64; 6],
    /// Their rates (deg/s).
    pub joint_rates_deg_s: [f64; 6],
    /// The pelvis's velocity (world; m/s).
    pub pelvis_velocity_m_s: [f64; 3],
    /// The pelvis's somersault, tilt and twist (deg).
    pub pelvis_deg: [f64; 3],
    /// The pelvis's angular velocity (world; deg/s).
    pub pelvis_angular_velocity_deg_s: [f64; 3],
    /// One per [`Multipliers::groups`] entry, before the stimulation is
    /// limited to [0, 1] (may be negative).
    pub multipliers: Vec<f64>,
    pub scheme: Multipliers,
}

fn sd6(p: &crate::scenario::PostureSpec) -> [f64; 6] {
    [p.hip_flexion_deg, p.hip_adduction_deg, p.hip_rotation_deg, p.knee_flexion_deg, p.ankle_dorsiflexion_deg, p.subtalar_inversion_deg]
        .map(|v| v.unwrap_or(0.0))
}

/// An SD that is not a finite non-negative number is an error naming it.
pub fn check(v: &Variability) -> Result<(), String> {
    let p = &v.posture_sd;
    let named: [(&str, Option<f64>); 6] = [
        ("hip_flexion_deg", p.hip_flexion_deg),
        ("hip_adduction_deg", p.hip_adduction_deg),
        ("hip_rotation_deg", p.hip_rotation_deg),
        ("knee_flexion_deg", p.knee_flexion_deg),
        ("ankle_dorsiflexion_deg", p.ankle_dorsiflexion_deg),
        ("subtalar_inversion_deg", p.subtalar_inversion_deg),
    ];
    let bad = |x: f64| !x.is_finite() || x < 0.0;
    for (name, x) in named {
        if x.is_some_and(bad) {
            return Err(format!("variability.posture_sd.{name} = {}: an SD is a finite number ≥ 0", x.unwrap()));
        }
    }
    let r = v.velocity_sd.leg_deg_s();
    for (k, name) in
        ["hip_flexion", "hip_adduction", "hip_rotation", "knee_flexion", "ankle_dorsiflexion", "subtalar_inversion"].iter().enumerate()
    {
        if r[k].is_some_and(bad) {
            return Err(format!("variability.velocity_sd.{name}_deg_s = {}: an SD is a finite number ≥ 0", r[k].unwrap()));
        }
    }
    let vectors =
        [("velocity_sd.pelvis_m_s", v.velocity_sd.pelvis_m_s), ("pelvis_sd.angular_velocity_deg_s", v.pelvis_sd.angular_velocity_deg_s)];
    for (name, x) in vectors {
        if x.is_some_and(|x| x.iter().any(|c| bad(*c))) {
            return Err(format!("variability.{name} = {:?}: SDs are finite numbers ≥ 0", x.unwrap()));
        }
    }
    let pl = &v.pelvis_sd;
    for (name, x) in [("somersault_deg", pl.somersault_deg), ("tilt_deg", pl.tilt_deg), ("twist_deg", pl.twist_deg)] {
        if x.is_some_and(bad) {
            return Err(format!("variability.pelvis_sd.{name} = {}: an SD is a finite number ≥ 0", x.unwrap()));
        }
    }
    if let Some(c) = pl.clearance_mm {
        return Err(format!("variability.pelvis_sd.clearance_mm = {c}: the start's clearance is a setting, not a perturbed quantity"));
    }
    Ok(())
}

/// The parameter-file lines (TOML, dotted keys under `variability`) of a
/// variability, read back by [`Params::parse`]; fields without an SD are
/// left out.
pub fn to_toml(v: &Variability) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# The between-trial SD of each initial condition at heel strike{}: Monte Carlo's and the synthetic trials' perturbations (a run ignores them).",
        v.trials.map_or(String::new(), |n| format!(" over {n} trials"))
    );
    if let Some(n) = v.trials {
        let _ = writeln!(s, "variability.trials = {n}");
    }
    let f = |x: f64| format!("{x:.6}");
    let f3 = |x: [f64; 3]| format!("[{}, {}, {}]", f(x[0]), f(x[1]), f(x[2]));
    let line = |s: &mut String, name: &str, fields: Vec<(&str, Option<String>)>| {
        let set: Vec<String> = fields.into_iter().filter_map(|(k, v)| v.map(|v| format!("{k} = {v}"))).collect();
        if !set.is_empty() {
            let _ = writeln!(s, "variability.{name} = {{ {} }}", set.join(", "));
        }
    };
    let p = &v.posture_sd;
    line(
        &mut s,
        "posture_sd",
        vec![
            ("hip_flexion_deg", p.hip_flexion_deg.map(f)),
            ("hip_adduction_deg", p.hip_adduction_deg.map(f)),
            ("hip_rotation_deg", p.hip_rotation_deg.map(f)),
            ("knee_flexion_deg", p.knee_flexion_deg.map(f)),
            ("ankle_dorsiflexion_deg", p.ankle_dorsiflexion_deg.map(f)),
            ("subtalar_inversion_deg", p.subtalar_inversion_deg.map(f)),
        ],
    );
    let r = &v.velocity_sd;
    line(
        &mut s,
        "velocity_sd",
        vec![
            ("pelvis_m_s", r.pelvis_m_s.map(f3)),
            ("hip_flexion_deg_s", r.hip_flexion_deg_s.map(f)),
            ("hip_adduction_deg_s", r.hip_adduction_deg_s.map(f)),
            ("hip_rotation_deg_s", r.hip_rotation_deg_s.map(f)),
            ("knee_flexion_deg_s", r.knee_flexion_deg_s.map(f)),
            ("ankle_dorsiflexion_deg_s", r.ankle_dorsiflexion_deg_s.map(f)),
            ("subtalar_inversion_deg_s", r.subtalar_inversion_deg_s.map(f)),
        ],
    );
    let pl = &v.pelvis_sd;
    line(
        &mut s,
        "pelvis_sd",
        vec![
            ("somersault_deg", pl.somersault_deg.map(f)),
            ("tilt_deg", pl.tilt_deg.map(f)),
            ("twist_deg", pl.twist_deg.map(f)),
            ("angular_velocity_deg_s", pl.angular_velocity_deg_s.map(f3)),
        ],
    );
    s
}

/// Draw one perturbation from `rng` (see the module doc for the order).
pub fn draw(v: &Variability, scheme: Multipliers, rng: &mut SplitMix64) -> Perturbation {
    let mut normal = |sd: f64| rng.normal() * sd;
    let posture = sd6(&v.posture_sd);
    let rates = v.velocity_sd.leg_deg_s().map(|x| x.unwrap_or(0.0));
    let pv = v.velocity_sd.pelvis_m_s.unwrap_or([0.0; 3]);
    let pl = &v.pelvis_sd;
    let pa = [pl.somersault_deg, pl.tilt_deg, pl.twist_deg].map(|x| x.unwrap_or(0.0));
    let pw = pl.angular_velocity_deg_s.unwrap_or([0.0; 3]);
    let posture_deg = posture.map(&mut normal);
    let joint_rates_deg_s = rates.map(&mut normal);
    let pelvis_velocity_m_s = pv.map(&mut normal);
    let pelvis_deg = pa.map(&mut normal);
    let pelvis_angular_velocity_deg_s = pw.map(&mut normal);
    let multipliers = scheme.groups().iter().map(|_| 1.0 + rng.normal()).collect();
    Perturbation { posture_deg, joint_rates_deg_s, pelvis_velocity_m_s, pelvis_deg, pelvis_angular_velocity_deg_s, multipliers, scheme }
}

fn add(x: &mut Option<f64>, d: f64) {
    if let Some(v) = x.as_mut() {
        *v += d;
    }
}

/// The parameters of one perturbed simulation: `base` (a calibrated model)
/// with the perturbation added to every initial condition it sets (one it
/// leaves to the scenario is not perturbed) and the multipliers applied to
/// its groups' stimulation, limited to [0, 1].
pub fn apply(base: &Params, p: &Perturbation) -> Params {
    let mut out = base.clone();
    let q = &mut out.posture;
    for (x, d) in [
        &mut q.hip_flexion_deg,
        &mut q.hip_adduction_deg,
        &mut q.hip_rotation_deg,
        &mut q.knee_flexion_deg,
        &mut q.ankle_dorsiflexion_deg,
        &mut q.subtalar_inversion_deg,
    ]
    .into_iter()
    .zip(p.posture_deg)
    {
        add(x, d);
    }
    let v = &mut out.velocity;
    for (x, d) in [
        &mut v.hip_flexion_deg_s,
        &mut v.hip_adduction_deg_s,
        &mut v.hip_rotation_deg_s,
        &mut v.knee_flexion_deg_s,
        &mut v.ankle_dorsiflexion_deg_s,
        &mut v.subtalar_inversion_deg_s,
    ]
    .into_iter()
    .zip(p.joint_rates_deg_s)
    {
        add(x, d);
    }
    if let Some(pv) = v.pelvis_m_s.as_mut() {
        (0..3).for_each(|c| pv[c] += p.pelvis_velocity_m_s[c]);
    }
    let pl = &mut out.pelvis;
    for (x, d) in [&mut pl.somersault_deg, &mut pl.tilt_deg, &mut pl.twist_deg].into_iter().zip(p.pelvis_deg) {
        add(x, d);
    }
    if let Some(w) = pl.angular_velocity_deg_s.as_mut() {
        (0..3).for_each(|c| w[c] += p.pelvis_angular_velocity_deg_s[c]);
    }
    let level = base.default_stimulation.unwrap_or(DEFAULT_STIMULATION);
    let stimulation: &mut BTreeMap<String, [f64; 5]> = &mut out.stimulation;
    for (groups, m) in p.scheme.groups().iter().zip(&p.multipliers) {
        for g in *groups {
            let nodes = stimulation.entry(g.to_string()).or_insert([level; 5]);
            *nodes = nodes.map(|x| (x * m).clamp(0.0, 1.0));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{PelvisSpec, PostureSpec, VelocitySpec};

    fn variability() -> Variability {
        Variability {
            trials: Some(10),
            posture_sd: PostureSpec { knee_flexion_deg: Some(2.0), hip_rotation_deg: Some(3.0), ..Default::default() },
            velocity_sd: VelocitySpec { knee_flexion_deg_s: Some(40.0), pelvis_m_s: Some([0.1, 0.0, 0.05]), ..Default::default() },
            pelvis_sd: PelvisSpec { somersault_deg: Some(1.5), ..Default::default() },
        }
    }

    fn base() -> Params {
        Params::parse(
            r#"
scenario = "drop-landing"
subject = { sex = "F", mass_kg = 60.0, height_m = 1.65 }
posture = { hip_flexion_deg = 20.0, hip_rotation_deg = 2.0, knee_flexion_deg = 15.0, ankle_dorsiflexion_deg = -25.0 }
velocity = { pelvis_m_s = [0.2, 0.0, -2.5], knee_flexion_deg_s = 150.0 }
pelvis = { somersault_deg = 4.0 }
stimulation = { vasti = [0.3, 0.6, 0.6, 0.4, 0.3], hamstrings = [0.5, 0.5, 0.5, 0.5, 0.5] }
"#,
            "test",
        )
        .unwrap()
    }

    fn mean_sd(x: &[f64]) -> (f64, f64) {
        let n = x.len() as f64;
        let m = x.iter().sum::<f64>() / n;
        (m, (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt())
    }

    #[test]
    fn the_noise_has_the_subjects_sds_and_the_multipliers_mean_one_sd_one() {
        let v = variability();
        let n = 10_000;
        let draws: Vec<Perturbation> = (0..n).map(|k| draw(&v, Multipliers::Two, &mut stream(7, 0, 0, k))).collect();
        // Within 4 standard errors: the mean's SE is σ/√n, the SD's ≈ σ/√(2n).
        let within = |x: Vec<f64>, sd: f64, mean: f64, what: &str| {
            let (m, s) = mean_sd(&x);
            let n = x.len() as f64;
            assert!((m - mean).abs() < 4.0 * sd / n.sqrt(), "{what}: mean {m}, expected {mean}");
            assert!((s - sd).abs() < 4.0 * sd / (2.0 * n).sqrt(), "{what}: SD {s}, expected {sd}");
        };
        within(draws.iter().map(|d| d.posture_deg[3]).collect(), 2.0, 0.0, "knee flexion");
        within(draws.iter().map(|d| d.posture_deg[2]).collect(), 3.0, 0.0, "hip rotation");
        within(draws.iter().map(|d| d.joint_rates_deg_s[3]).collect(), 40.0, 0.0, "knee flexion rate");
        within(draws.iter().map(|d| d.pelvis_velocity_m_s[2]).collect(), 0.05, 0.0, "pelvis vertical velocity");
        within(draws.iter().map(|d| d.pelvis_deg[0]).collect(), 1.5, 0.0, "pelvis somersault");
        within(draws.iter().map(|d| d.multipliers[0]).collect(), 1.0, 1.0, "extensor multiplier");
        within(draws.iter().map(|d| d.multipliers[1]).collect(), 1.0, 1.0, "flexor multiplier");
        // No SD, no noise; the two multipliers are independent.
        assert!(draws.iter().all(|d| d.posture_deg[0] == 0.0 && d.pelvis_velocity_m_s[1] == 0.0));
        let (a, b): (Vec<f64>, Vec<f64>) = draws.iter().map(|d| (d.multipliers[0] - 1.0, d.multipliers[1] - 1.0)).unzip();
        let r = a.iter().zip(&b).map(|(x, y)| x * y).sum::<f64>() / n as f64;
        assert!(r.abs() < 4.0 / (n as f64).sqrt(), "correlation {r}");
    }

    #[test]
    fn applied_stimulation_is_limited_to_zero_and_one() {
        let (v, b) = (variability(), base());
        let mut clipped = [0, 0];
        for k in 0..2000 {
            let d = draw(&v, Multipliers::Two, &mut stream(1, 2, 3, k));
            let p = apply(&b, &d);
            for (g, nodes) in &p.stimulation {
                assert!(nodes.iter().all(|x| (0.0..=1.0).contains(x)), "{g}: {nodes:?}");
            }
            let vasti = p.stimulation["vasti"];
            let expect = b.stimulation["vasti"].map(|x| (x * d.multipliers[0]).clamp(0.0, 1.0));
            assert_eq!(vasti, expect);
            // Rectus femoris takes the default level, times the extensors' multiplier.
            assert_eq!(p.stimulation["rectus_femoris"], [(DEFAULT_STIMULATION * d.multipliers[0]).clamp(0.0, 1.0); 5]);
            assert_eq!(p.stimulation["hamstrings"], [(0.5 * d.multipliers[1]).clamp(0.0, 1.0); 5]);
            clipped[0] += (d.multipliers[1] < 0.0) as usize;
            clipped[1] += (d.multipliers[1] > 2.0) as usize;
            // Other groups and unset conditions are untouched.
            assert!(!p.stimulation.contains_key("soleus"));
            assert_eq!(p.posture.subtalar_inversion_deg, None);
            assert_eq!(p.posture.hip_flexion_deg, Some(20.0));
            assert_eq!(p.posture.knee_flexion_deg, Some(15.0 + d.posture_deg[3]));
            assert_eq!(p.velocity.knee_flexion_deg_s, Some(150.0 + d.joint_rates_deg_s[3]));
            assert_eq!(p.pelvis.somersault_deg, Some(4.0 + d.pelvis_deg[0]));
        }
        // N(1, 1) falls below 0 about 16 % of the time, and (×0.5) above 1 about 16 %.
        assert!(clipped.iter().all(|&c| (200..450).contains(&c)), "{clipped:?}");
        let three = draw(&v, Multipliers::Three, &mut stream(1, 2, 3, 0));
        assert_eq!(three.multipliers.len(), 3);
        let p = apply(&b, &three);
        assert_eq!(p.stimulation["vasti"], b.stimulation["vasti"].map(|x| (x * three.multipliers[1]).clamp(0.0, 1.0)));
    }

    #[test]
    fn streams_depend_on_their_keys_only() {
        let v = variability();
        let a = draw(&v, Multipliers::Two, &mut stream(5, 1, 2, 3));
        // The same key in another order of generation: the same draw.
        for k in (0..50).rev() {
            let _ = draw(&v, Multipliers::Two, &mut stream(5, 1, 2, k));
        }
        assert_eq!(draw(&v, Multipliers::Two, &mut stream(5, 1, 2, 3)), a);
        for other in [stream(6, 1, 2, 3), stream(5, 0, 2, 3), stream(5, 1, 1, 3), stream(5, 1, 2, 4), stream(5, 2, 1, 3)] {
            let mut o = other;
            assert_ne!(draw(&v, Multipliers::Two, &mut o), a);
        }
        assert_eq!(Multipliers::parse("three"), Ok(Multipliers::Three));
        assert!(Multipliers::parse("four").unwrap_err().contains("expected two"));
    }

    #[test]
    fn variability_reads_back_from_its_toml() {
        let v = variability();
        let text = format!("{}{}", "scenario = \"drop-landing\"\nsubject = { sex = \"M\", mass_kg = 80.0, height_m = 1.8 }\n", to_toml(&v));
        let back = Params::parse(&text, "test").unwrap().variability.unwrap();
        assert_eq!(back, v);
        assert!(Params::parse("scenario = \"drop-landing\"\nvariability.posture_sd = { knee = 1.0 }\n", "t").is_err(), "unknown key");
    }

    #[test]
    fn bad_sds_are_named() {
        let mut v = variability();
        check(&v).unwrap();
        v.posture_sd.knee_flexion_deg = Some(-1.0);
        assert!(check(&v).unwrap_err().contains("posture_sd.knee_flexion_deg"));
        let mut v = variability();
        v.velocity_sd.pelvis_m_s = Some([0.1, f64::NAN, 0.0]);
        assert!(check(&v).unwrap_err().contains("velocity_sd.pelvis_m_s"));
    }
}
