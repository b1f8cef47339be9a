//! The per-simulation rows as `mc_simulations` batches, and back.

use arrow_array::{Array, RecordBatch};
use stance_sim::peaks::KneePeaks;
use stance_sim::perturb::{Multipliers, Perturbation};
use stance_table::TableBuilder;
use stance_table::schema::MC_SIMULATIONS;

use crate::experiment::{Row, Thresholds};
use crate::summary::Summary;

/// The perturbation columns, in [`Perturbation`]'s order.
pub const PERTURBATION_COLUMNS: [&str; 21] = [
    "d_hip_flexion_deg",
    "d_hip_adduction_deg",
    "d_hip_rotation_deg",
    "d_knee_flexion_deg",
    "d_ankle_dorsiflexion_deg",
    "d_subtalar_inversion_deg",
    "d_hip_flexion_deg_s",
    "d_hip_adduction_deg_s",
    "d_hip_rotation_deg_s",
    "d_knee_flexion_deg_s",
    "d_ankle_dorsiflexion_deg_s",
    "d_subtalar_inversion_deg_s",
    "d_pelvis_velocity_x_m_s",
    "d_pelvis_velocity_y_m_s",
    "d_pelvis_velocity_z_m_s",
    "d_pelvis_somersault_deg",
    "d_pelvis_tilt_deg",
    "d_pelvis_twist_deg",
    "d_pelvis_angular_velocity_x_deg_s",
    "d_pelvis_angular_velocity_y_deg_s",
    "d_pelvis_angular_velocity_z_deg_s",
];

/// The peak columns, in [`KneePeaks`]' order.
pub const PEAK_COLUMNS: [&str; 7] = [
    "peak_anterior_drawer_n",
    "peak_extension_moment_nm",
    "peak_flexion_moment_nm",
    "peak_valgus_moment_nm",
    "peak_varus_moment_nm",
    "peak_external_rotation_moment_nm",
    "peak_internal_rotation_moment_nm",
];

fn perturbation_values(p: &Perturbation) -> [f64; 21] {
    let mut v = [0.0; 21];
    let parts: [&[f64]; 5] =
        [&p.posture_deg, &p.joint_rates_deg_s, &p.pelvis_velocity_m_s, &p.pelvis_deg, &p.pelvis_angular_velocity_deg_s];
    for (slot, x) in v.iter_mut().zip(parts.into_iter().flatten()) {
        *slot = *x;
    }
    v
}

/// (rectus femoris, vasti, hamstrings) multipliers of a draw.
fn group_multipliers(p: &Perturbation) -> [f64; 3] {
    match p.scheme {
        Multipliers::Two => [p.multipliers[0], p.multipliers[0], p.multipliers[1]],
        Multipliers::Three => [p.multipliers[0], p.multipliers[1], p.multipliers[2]],
    }
}

fn peak_values(p: &KneePeaks) -> [f64; 7] {
    [p.anterior_drawer_n, p.extension_nm, p.flexion_nm, p.valgus_nm, p.varus_nm, p.external_rotation_nm, p.internal_rotation_nm]
}

/// Rows as an `mc_simulations` batch.
pub fn batch(subject: &str, rows: &[Row], t: &Thresholds) -> Result<RecordBatch, stance_table::builder::BuildError> {
    let mut b = TableBuilder::new(&MC_SIMULATIONS, rows.len());
    b.text("subject", subject)?;
    b.texts("series", &rows.iter().map(|r| r.series).collect::<Vec<_>>())?;
    b.ints("sample", rows.iter().map(|r| r.sample as i64))?;
    let d: Vec<[f64; 21]> = rows.iter().map(|r| perturbation_values(&r.perturbation)).collect();
    for (c, name) in PERTURBATION_COLUMNS.iter().enumerate() {
        b.floats(name, d.iter().map(|v| Some(v[c])))?;
    }
    let m: Vec<[f64; 3]> = rows.iter().map(|r| group_multipliers(&r.perturbation)).collect();
    for (c, name) in ["multiplier_rectus_femoris", "multiplier_vasti", "multiplier_hamstrings"].iter().enumerate() {
        b.floats(name, m.iter().map(|v| Some(v[c])))?;
    }
    let peaks: Vec<Option<[f64; 7]>> = rows.iter().map(|r| r.peaks.as_ref().map(peak_values)).collect();
    for (c, name) in PEAK_COLUMNS.iter().enumerate() {
        b.floats(name, peaks.iter().map(|p| p.map(|v| v[c])))?;
    }
    let flags: Vec<Option<(bool, bool)>> = rows.iter().map(|r| r.peaks.as_ref().map(|p| t.flags(p))).collect();
    b.flags("injury_anterior_drawer", flags.iter().map(|f| f.map(|f| f.0)))?;
    b.flags("injury_valgus", flags.iter().map(|f| f.map(|f| f.1)))?;
    b.flags("diverged", rows.iter().map(|r| Some(r.peaks.is_none())))?;
    b.finish()
}

/// The rows of an `mc_simulations` table (its series names resolved
/// against the known series), with the draw's scheme.
pub fn rows(t: &stance_table::Table, scheme: Multipliers, window_s: f64) -> Result<Vec<Row>, String> {
    let path = t.path.display();
    let e = |x: stance_table::TableError| format!("{path}: {x}");
    let (series, sample) = (t.str("series").map_err(e)?, t.i64("sample").map_err(e)?);
    let col = |name: &str| t.f64(name).map_err(e);
    let d: Vec<_> = PERTURBATION_COLUMNS.iter().map(|c| col(c)).collect::<Result<_, _>>()?;
    let m: Vec<_> =
        ["multiplier_rectus_femoris", "multiplier_vasti", "multiplier_hamstrings"].iter().map(|c| col(c)).collect::<Result<_, _>>()?;
    let p: Vec<_> = PEAK_COLUMNS.iter().map(|c| col(c)).collect::<Result<_, _>>()?;
    let mut out = Vec::with_capacity(t.num_rows());
    for r in 0..t.num_rows() {
        let name = series.value(r);
        let s = crate::series::ALL.iter().find(|s| s.name == name).ok_or_else(|| format!("{path}: row {r}: unknown series `{name}`"))?;
        let v = |c: usize| d[c].value(r);
        let multipliers = match scheme {
            Multipliers::Two => vec![m[0].value(r), m[2].value(r)],
            Multipliers::Three => vec![m[0].value(r), m[1].value(r), m[2].value(r)],
        };
        let perturbation = Perturbation {
            posture_deg: std::array::from_fn(v),
            joint_rates_deg_s: std::array::from_fn(|k| v(6 + k)),
            pelvis_velocity_m_s: std::array::from_fn(|k| v(12 + k)),
            pelvis_deg: std::array::from_fn(|k| v(15 + k)),
            pelvis_angular_velocity_deg_s: std::array::from_fn(|k| v(18 + k)),
            multipliers,
            scheme,
        };
        let peaks = p[0].is_valid(r).then(|| KneePeaks {
            window_s: window_s - 1e-3,
            anterior_drawer_n: p[0].value(r),
            extension_nm: p[1].value(r),
            flexion_nm: p[2].value(r),
            valgus_nm: p[3].value(r),
            varus_nm: p[4].value(r),
            external_rotation_nm: p[5].value(r),
            internal_rotation_nm: p[6].value(r),
        });
        let sample = u64::try_from(sample.value(r)).map_err(|_| format!("{path}: row {r}: negative sample"))?;
        out.push(Row { series: s.name, sample, perturbation, peaks });
    }
    Ok(out)
}

/// Summaries as an `mc_summary` batch.
pub fn summary_batch(
    subject: &str,
    s: &[Summary],
    t: &Thresholds,
    window_s: f64,
) -> Result<RecordBatch, stance_table::builder::BuildError> {
    let mut b = TableBuilder::new(&stance_table::schema::MC_SUMMARY, s.len());
    b.text("subject", subject)?.texts("series", &s.iter().map(|x| x.series.as_str()).collect::<Vec<_>>())?;
    b.ints("samples", s.iter().map(|x| x.samples as i64))?.ints("diverged", s.iter().map(|x| x.diverged as i64))?;
    b.ints("injuries_anterior_drawer", s.iter().map(|x| x.injuries_anterior_drawer as i64))?;
    b.ints("injuries_valgus", s.iter().map(|x| x.injuries_valgus as i64))?;
    b.floats("injury_anterior_drawer_percent", s.iter().map(|x| x.injury_anterior_drawer_percent))?;
    b.floats("injury_valgus_percent", s.iter().map(|x| x.injury_valgus_percent))?;
    for (k, stat) in ["mean", "sd", "p05", "p50", "p95"].iter().enumerate() {
        b.floats(&format!("anterior_drawer_{stat}_n"), s.iter().map(|x| x.anterior_drawer_n[k]))?;
        b.floats(&format!("valgus_{stat}_nm"), s.iter().map(|x| x.valgus_nm[k]))?;
    }
    b.float("anterior_drawer_threshold_n", t.anterior_drawer_n)?.float("valgus_threshold_nm", t.valgus_nm)?;
    b.float("window_s", window_s - 1e-3)?;
    b.finish()
}
