//! `stance-id`: thin command-line shell around [`stance_dynamics`] (and
//! [`stance_kinematics`], called in-process for the segment frames).

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Context, Result, bail};
use arrow_array::{Array, ArrayRef, Float64Array, Int64Array, RecordBatch, StringArray};
use clap::Parser;
use stance_dynamics::inertia::Sex;
use stance_dynamics::landing::{initial_contact, landing_metrics};
use stance_dynamics::limb::{GroundLoad, leg_kinetics};
use stance_kinematics::Vector3;
use stance_kinematics::jcs::Side;
use stance_kinematics::cli::{Calibration, Loaded};
use stance_kinematics::model::{Trajectories, angles_of, calibrate_with, check_tracked, limb_frames};
use stance_table::schema::{JOINT_KINETICS, LANDING_CURVES, LANDING_METRICS};
use stance_table::{Provenance, Table, TableBuilder, read_table, write_table};

#[derive(Parser)]
#[command(
    name = "stance-id",
    version,
    about = "Inverse dynamics, joint power and energy, and the landing metrics of a single-leg landing",
    long_about = "Computes the landing leg's segment kinematics from the markers (as \
stance-kinematics does), assigns each loaded force plate to the foot over its centre of pressure, \
and runs Newton-Euler inverse dynamics from the ground reaction up (de Leva 1996 segments). \
Writes a `joint_kinetics` table (internal moments and forces in the distal segment's axes, \
powers, per kg) and a one-row `landing_metrics` table (seed 001's outcome variables)."
)]
struct Args {
    /// The trial's (filtered) markers table.
    markers: PathBuf,
    #[command(flatten)]
    calibration: Calibration,
    /// The trial's (filtered) forces table.
    #[arg(long)]
    forces: PathBuf,
    /// Body mass (kg).
    #[arg(long)]
    mass_kg: Option<String>,
    /// Estimate the body mass from the landing by impulse–momentum when
    /// --mass-kg is empty: m = ∫ΣFz dt / (g·T + v_end − v_ic) from initial
    /// contact to the pelvis's lowest point, the pelvis centre standing in
    /// for the centre of mass. An estimate (a few % on real data), recorded
    /// in the provenance and the metrics' body_mass_kg.
    #[arg(long)]
    mass_from_landing: bool,
    /// F or M, for the segment parameters.
    #[arg(long)]
    sex: Option<String>,
    /// The landing plate (1-based), instead of finding it from the loads.
    #[arg(long)]
    plate: Option<i64>,
    /// The landing side, R or L, instead of the foot over the plate.
    #[arg(long)]
    side: Option<String>,
    /// Vertical force above which a plate counts as loaded (N).
    #[arg(long, default_value_t = 10.0)]
    contact_threshold: f64,
    #[arg(long)]
    out: PathBuf,
    #[arg(long)]
    out_metrics: PathBuf,
    /// Also write the landing phase time-normalised to 101 points.
    #[arg(long)]
    out_curves: Option<PathBuf>,
}

struct Plate {
    time: Vec<f64>,
    force: Vec<Vector3<f64>>,
    cop: Vec<Option<Vector3<f64>>>,
    tz: Vec<f64>,
}

fn plates(t: &Table) -> Result<BTreeMap<i64, Plate>> {
    let plate = t.i64("plate")?;
    let (time, fx, fy, fz) = (t.f64("time_s")?, t.f64("fx_n")?, t.f64("fy_n")?, t.f64("fz_n")?);
    let (cx, cy, cz, tz) = (t.f64("cop_x_m")?, t.f64("cop_y_m")?, t.f64("cop_z_m")?, t.f64("tz_nm")?);
    let mut out: BTreeMap<i64, Plate> = BTreeMap::new();
    for r in 0..t.num_rows() {
        let p = out.entry(plate.value(r)).or_insert(Plate { time: vec![], force: vec![], cop: vec![], tz: vec![] });
        p.time.push(time.value(r));
        p.force.push(Vector3::new(fx.value(r), fy.value(r), fz.value(r)));
        p.cop.push((cx.is_valid(r) && cy.is_valid(r) && cz.is_valid(r)).then(|| Vector3::new(cx.value(r), cy.value(r), cz.value(r))));
        p.tz.push(if tz.is_valid(r) { tz.value(r) } else { 0.0 });
    }
    Ok(out)
}

/// Impulse–momentum body mass: from initial contact to the pelvis's lowest
/// point within 0.6 s, m = ∫ΣFz dt / (g·T + v_end − v_ic), with the pelvis
/// centre's vertical velocity (central differences) standing in for the
/// centre of mass's.
fn impulse_mass(frames: &[Option<stance_kinematics::model::LimbFrames>], frame_time: &[f64], plates: &BTreeMap<i64, Plate>, ic: f64) -> Result<f64> {
    let z: Vec<Option<f64>> = frames.iter().map(|l| l.map(|l| l.pelvis.origin.z)).collect();
    let f_ic = frame_time.iter().position(|t| *t >= ic).context("initial contact after the last frame")?;
    let last = frame_time.iter().position(|t| *t > ic + 0.6).unwrap_or(frame_time.len() - 1);
    let f_end = (f_ic..=last)
        .filter_map(|f| z[f].map(|v| (f, v)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(f, _)| f)
        .context("the pelvis is not tracked after contact")?;
    let h = frame_time[1] - frame_time[0];
    let velocity = |f: usize| -> Option<f64> { Some((z.get(f + 1).copied().flatten()? - z.get(f.checked_sub(1)?).copied().flatten()?) / (2.0 * h)) };
    let (v_ic, v_end) = (velocity(f_ic).context("pelvis velocity at contact")?, velocity(f_end).context("pelvis velocity at the lowest point")?);
    let (t0, t1) = (frame_time[f_ic], frame_time[f_end]);
    let mut impulse = 0.0;
    for p in plates.values() {
        for k in 1..p.time.len() {
            if p.time[k - 1] >= t0 && p.time[k] <= t1 {
                impulse += 0.5 * (p.force[k - 1].z + p.force[k].z) * (p.time[k] - p.time[k - 1]);
            }
        }
    }
    let denominator = 9.81 * (t1 - t0) + v_end - v_ic;
    if denominator.is_nan() || impulse.is_nan() || denominator <= 0.0 || impulse <= 0.0 {
        bail!("the landing gives no usable impulse (∫Fz dt = {impulse:.1} N·s, g·T + Δv = {denominator:.3} m/s)");
    }
    Ok(impulse / denominator)
}

fn main() -> Result<()> {
    let args = Args::parse();
    let given_mass: Option<f64> = match args.mass_kg.as_deref().map(str::trim) {
        None | Some("") if args.mass_from_landing => None,
        None | Some("") => bail!(
            "{}: body mass is not known (empty mass_kg in the manifest); inverse dynamics needs --mass-kg, or --mass-from-landing for an estimate",
            args.markers.display()
        ),
        Some(m) => Some(m.parse().with_context(|| format!("--mass-kg: `{m}` is not a number"))?),
    };
    let sex = match args.sex.as_deref().map(str::trim) {
        Some("F" | "f" | "female") => Sex::Female,
        Some("M" | "m" | "male") => Sex::Male,
        other => bail!("{}: sex is {other:?}; the segment parameters need --sex F or M", args.markers.display()),
    };
    let Loaded { set, measurements, static_trajectories: static_t, static_name } = args.calibration.load()?;
    let trial_name = args.markers.display().to_string();
    // The legs the recording has: a side whose markers are all in the static
    // trial (a recording may instrument one leg only).
    let sides: Vec<Side> = [Side::Right, Side::Left]
        .into_iter()
        .filter(|&s| calibrate_with(&static_t, &static_name, &set, &[s], &measurements).is_ok())
        .collect();
    if sides.is_empty() {
        // Report why the right side fails, naming the missing marker.
        calibrate_with(&static_t, &static_name, &set, &[Side::Right], &measurements)?;
    }
    let model = calibrate_with(&static_t, &static_name, &set, &sides, &measurements)?;
    let table = read_table(&args.markers)?;
    let t = Trajectories::from_table(&table)?;
    check_tracked(&model, &sides, &t, &trial_name)?;
    let frame_time: Vec<f64> = (0..t.frames).map(|f| f as f64 / t.rate_hz).collect();
    let frames = [Side::Right, Side::Left].map(|s| limb_frames(&model, s, &t));
    let forces = read_table(&args.forces)?;
    let plates = plates(&forces)?;
    // Which foot is over each loaded plate: at the plate's peak, the foot
    // whose heel-to-toe midpoint is nearest the centre of pressure.
    let mut assigned: Vec<(i64, Side, f64)> = Vec::new();
    for (&n, p) in &plates {
        let (k, peak) = p.force.iter().enumerate().map(|(k, f)| (k, f.z)).fold((0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a });
        if peak <= args.contact_threshold {
            continue;
        }
        let Some(cop) = p.cop[k] else { continue };
        let frame = ((p.time[k] * t.rate_hz).round() as usize).min(t.frames.saturating_sub(1));
        let dist = |s: usize| frames[s][frame].map(|l| {
            let mid = (l.heel + l.toe) / 2.0;
            ((mid.x - cop.x).powi(2) + (mid.y - cop.y).powi(2)).sqrt()
        });
        let (dr, dl) = (dist(0).unwrap_or(f64::INFINITY), dist(1).unwrap_or(f64::INFINITY));
        if dr < 0.12 && dl < 0.12 {
            bail!("{}: plate {n}: both feet are over its centre of pressure at {:.3} s; a landing needs one foot per plate", args.forces.display(), p.time[k]);
        }
        let side = if dr <= dl { Side::Right } else { Side::Left };
        if dr.min(dl) > 0.25 {
            bail!("{}: plate {n} is loaded ({peak:.0} N at {:.3} s) but neither foot is over it", args.forces.display(), p.time[k]);
        }
        assigned.push((n, side, peak));
    }
    let Some(&(mut landing_plate, mut side, _)) = assigned.iter().max_by(|a, b| a.2.total_cmp(&b.2)) else {
        bail!("{}: no force plate is loaded above {} N: no contact to analyse", args.forces.display(), args.contact_threshold);
    };
    // Per-trial overrides of the automatic assignment.
    if let Some(n) = args.plate {
        if !plates.contains_key(&n) {
            bail!("{}: --plate {n}: the forces table has plates {:?}", args.forces.display(), plates.keys().collect::<Vec<_>>());
        }
        landing_plate = n;
    }
    match args.side.as_deref() {
        None => {}
        Some("R") => side = Side::Right,
        Some("L") => side = Side::Left,
        Some(other) => bail!("--side: `{other}` is neither R nor L"),
    }
    if !sides.contains(&side) {
        bail!("{trial_name}: the landing side has no markers in the static trial");
    }
    let p = &plates[&landing_plate];
    let nearest = |time: f64| -> usize { p.time.partition_point(|&s| s < time).min(p.time.len() - 1) };
    let ground: Vec<Option<GroundLoad>> = frame_time
        .iter()
        .map(|&ft| {
            let k = nearest(ft);
            let f = p.force[k];
            (f.z > args.contact_threshold).then_some(())?;
            Some(GroundLoad { force: f, cop: p.cop[k]?, free_moment_z: p.tz[k] })
        })
        .collect();
    let vgrf: Vec<f64> = frame_time.iter().map(|&ft| p.force[nearest(ft)].z).collect();
    let s_idx = if side == Side::Right { 0 } else { 1 };
    let fz: Vec<f64> = p.force.iter().map(|f| f.z).collect();
    let ic = initial_contact(&fz, &p.time, args.contact_threshold)
        .with_context(|| format!("{}: plate {landing_plate} is never loaded above {} N", args.forces.display(), args.contact_threshold))?;
    let (mass, mass_source) = match given_mass {
        Some(m) => (m, "given".to_string()),
        None => {
            let m = impulse_mass(&frames[s_idx], &frame_time, &plates, ic)
                .with_context(|| format!("{trial_name}: estimating the body mass from the landing"))?;
            (m, format!("impulse-momentum estimate from this landing: {m:.1} kg"))
        }
    };
    let kinetics = leg_kinetics(&frames[s_idx], &ground, t.rate_hz, mass, sex);
    let angles = angles_of(side, &frames[s_idx]);
    let metrics = landing_metrics(side, &frame_time, &angles, &kinetics, &vgrf, ic, mass).with_context(|| trial_name.clone())?;

    let subject = table.str("subject")?.value(0).to_string();
    let trial = table.str("trial")?.value(0).to_string();
    let side_s = if side == Side::Right { "R" } else { "L" };
    let n = t.frames;
    let rep = |v: &str, n: usize| Arc::new(StringArray::from(vec![v; n])) as ArrayRef;
    let mut columns: Vec<ArrayRef> = vec![rep(&subject, n), rep(&trial, n), rep(side_s, n), Arc::new(Int64Array::from((0..n as i64).collect::<Vec<_>>())), Arc::new(Float64Array::from(frame_time.clone()))];
    for j in 0..3 {
        let joint = |k: &stance_dynamics::limb::LegKinetics| match j {
            0 => k.hip,
            1 => k.knee,
            _ => k.ankle,
        };
        for c in 0..3 {
            columns.push(Arc::new(Float64Array::from(kinetics.iter().map(|k| k.map(|k| joint(&k).moment_distal[c] / mass)).collect::<Vec<_>>())));
        }
        for c in 0..3 {
            columns.push(Arc::new(Float64Array::from(kinetics.iter().map(|k| k.map(|k| joint(&k).force_distal[c] / mass)).collect::<Vec<_>>())));
        }
        columns.push(Arc::new(Float64Array::from(kinetics.iter().map(|k| k.map(|k| joint(&k).power / mass)).collect::<Vec<_>>())));
        columns.push(Arc::new(Float64Array::from(kinetics.iter().map(|k| k.map(|k| joint(&k).sagittal_power / mass)).collect::<Vec<_>>())));
    }
    let batch = RecordBatch::try_new(Arc::new(JOINT_KINETICS.arrow_schema()), columns)?;
    // Energy balance: what the body loses over the landing phase, with the
    // pelvis centre (mid-ASIS) standing in for the centre of mass.
    let pelvis: Vec<Option<Vector3<f64>>> = frames[s_idx].iter().map(|l| l.map(|l| l.pelvis.origin)).collect();
    let at = |time: f64| frame_time.iter().position(|t| *t >= time).unwrap_or(frame_time.len() - 1);
    let (f0, f1) = (at(metrics.ic_time_s), at(metrics.landing_end_time_s));
    let com_loss = match (f0.checked_sub(1).and_then(|a| pelvis[a]), pelvis.get(f0 + 1).copied().flatten(), pelvis[f0], pelvis[f1]) {
        (Some(before), Some(after), Some(p0), Some(p1)) => {
            let v = (after - before) * t.rate_hz / 2.0;
            9.81 * (p0.z - p1.z) + 0.5 * v.norm_squared()
        }
        _ => f64::NAN,
    };
    let m = metrics;
    let mut row = TableBuilder::new(&LANDING_METRICS, 1);
    row.text("subject", &subject)?.text("trial", &trial)?.text("side", side_s)?;
    for (name, v) in [
        ("ic_time_s", m.ic_time_s),
        ("landing_end_time_s", m.landing_end_time_s),
        ("aica_deg", m.aica_deg),
        ("arom_deg", m.arom_deg),
        ("pvgrf_n_kg", m.pvgrf_n_kg),
        ("ted_j_kg", m.ted_j_kg),
        ("ankle_energy_j_kg", m.ankle_energy_j_kg),
        ("knee_energy_j_kg", m.knee_energy_j_kg),
        ("hip_energy_j_kg", m.hip_energy_j_kg),
        ("positive_work_j_kg", m.positive_work_j_kg),
        ("peak_ankle_sagittal_moment_nm_kg", m.peak_ankle_sagittal_moment_nm_kg),
        ("peak_knee_sagittal_moment_nm_kg", m.peak_knee_sagittal_moment_nm_kg),
        ("peak_hip_sagittal_moment_nm_kg", m.peak_hip_sagittal_moment_nm_kg),
        ("paia_deg", m.paia_deg),
        ("paim_nm_kg", m.paim_nm_kg),
        ("peak_knee_valgus_moment_nm_kg", m.peak_knee_valgus_moment_nm_kg),
        ("peak_knee_flexion_deg", m.peak_knee_flexion_deg),
        ("body_mass_kg", mass),
        ("com_energy_loss_j_kg", com_loss),
        ("energy_balance_ratio", m.ted_j_kg / com_loss),
    ] {
        row.float(name, v)?;
    }
    let metrics_batch = row.finish()?;
    let params = serde_json::json!({
        "body_mass_kg": mass,
        "body_mass_source": mass_source,
        "sex": if sex == Sex::Female { "F" } else { "M" },
        "segment_parameters": "de Leva 1996 (thigh HJC-KJC, shank KJC-AJC, foot HEEL-TOE)",
        "contact_threshold_n": args.contact_threshold,
        "landing_plate": landing_plate,
        "landing_side": side_s,
        "marker_set": set.name,
        "measurements_m": measurements,
    });
    let synthetic = table.provenance.as_ref().is_some_and(|p| p.synthetic);
    let provenance = Provenance::new("stance-id", env!("CARGO_PKG_VERSION"), params)
        .synthetic(synthetic)
        .with_input(&args.markers)?
        .with_input(&args.calibration.static_markers)?
        .with_input(&args.forces)?
        .with_input(&args.calibration.marker_set)?;
    if let Some(path) = &args.out_curves {
        // Angles, moments and powers between initial contact and the end.
        let mut series: Vec<Vec<Option<f64>>> = Vec::new();
        for j in 0..3 {
            for k in 0..3 {
                series.push(angles.iter().map(|a| a.map(|a| a[j][k])).collect());
            }
        }
        let joint = |k: &stance_dynamics::limb::LegKinetics, j: usize| match j {
            0 => k.hip,
            1 => k.knee,
            _ => k.ankle,
        };
        for j in 0..3 {
            for c in 0..3 {
                series.push(kinetics.iter().map(|k| k.map(|k| joint(&k, j).moment_distal[c] / mass)).collect());
            }
        }
        for j in 0..3 {
            series.push(kinetics.iter().map(|k| k.map(|k| joint(&k, j).sagittal_power / mass)).collect());
        }
        let mut cols: Vec<ArrayRef> = vec![rep(&subject, 101), rep(&trial, 101), rep(side_s, 101), Arc::new(Int64Array::from((0..=100).collect::<Vec<i64>>()))];
        for y in series {
            let r = stance_filter::normalise::normalise(&frame_time, &y, metrics.ic_time_s.max(frame_time[0]), metrics.landing_end_time_s, 101)
                .with_context(|| format!("{trial_name}: time normalisation"))?;
            cols.push(Arc::new(Float64Array::from(r)));
        }
        let curves = RecordBatch::try_new(Arc::new(LANDING_CURVES.arrow_schema()), cols)?;
        write_table(path, &LANDING_CURVES, &curves, &provenance)?;
    }
    write_table(&args.out, &JOINT_KINETICS, &batch, &provenance)?;
    write_table(&args.out_metrics, &LANDING_METRICS, &metrics_batch, &provenance)?;
    Ok(())
}
