//! `stance-id`: the command-line shell around [`stance_dynamics`]: reads a
//! trial's segment poses, the subject's segment parameters and the forces,
//! and writes the joint kinetics, the landing metrics and the curves.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Parser;
use stance_dynamics::landing::{com_energy_loss, force_on, impulse_mass, initial_contact, landing_metrics};
use stance_dynamics::limb::leg_kinetics;
use stance_dynamics::plates::{assign, ground_loads, landing, plates, vertical_force};
use stance_kinematics::jcs::Side;
use stance_kinematics::model::angles_of;
use stance_kinematics::poses::read_poses;
use stance_kinematics::subject::Subject;
use stance_table::schema::{JOINT_KINETICS, LANDING_CURVES, LANDING_METRICS};
use stance_table::{Provenance, Table, TableBuilder, read_table, write_table};

#[derive(Parser)]
#[command(
    name = "stance-id",
    version,
    about = "Inverse dynamics, joint power and energy, and the landing metrics of a single-leg landing",
    long_about = "From a trial's segment poses (stance-kinematics run) and the subject's segment \
parameters (stance-kinematics calibrate): assigns each loaded force plate to the foot over its centre \
of pressure and runs Newton-Euler inverse dynamics from the ground reaction up (de Leva 1996 \
segments). Writes a `joint_kinetics` table (internal moments and forces in the distal segment's \
axes, powers, per kg) and a one-row `landing_metrics` table (Xu et al. 2024's outcome variables)."
)]
struct Args {
    /// The trial's `segment_poses` table (stance-kinematics run).
    #[arg(long)]
    poses: PathBuf,
    /// The subject's `subject_model` table (stance-kinematics calibrate).
    #[arg(long)]
    subject_model: PathBuf,
    /// The subject's `segment_parameters` table (stance-kinematics calibrate).
    #[arg(long)]
    segments: PathBuf,
    /// The trial's (filtered) forces table.
    #[arg(long)]
    forces: PathBuf,
    /// The trial's `events` table (stance-import): initial contact is the
    /// landing plate's `Force On`, detected on the unfiltered force. Without
    /// it, the same rule runs on --forces, which lands several milliseconds
    /// early when they are filtered.
    #[arg(long)]
    events: Option<PathBuf>,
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
    /// The landing plate (1-based), instead of finding it from the loads.
    #[arg(long)]
    plate: Option<i64>,
    /// The landing side, R or L, instead of the foot over the plate.
    #[arg(long)]
    side: Option<String>,
    /// Vertical force above which a plate counts as loaded (N): for the
    /// plate assignment and the ground loads, and for initial contact when
    /// no --events are given.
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

/// A plate's sample rate from its sample times.
fn plate_rate(time: &[f64]) -> f64 {
    match time {
        [a, b, ..] if b > a => 1.0 / (b - a),
        _ => 1000.0,
    }
}

/// The events table must be the trial's.
fn check_trial(events: &Table, name: &str, subject: &str, trial: &str) -> Result<()> {
    let (s, t) = (events.str("subject")?, events.str("trial")?);
    if let Some(r) = (0..events.num_rows()).find(|&r| s.value(r) != subject || t.value(r) != trial) {
        bail!("{name}: row {r} is subject {} trial {}, but the poses are subject {subject} trial {trial}", s.value(r), t.value(r));
    }
    Ok(())
}

fn main() -> std::process::ExitCode {
    stance_table::cli::exit("stance-id", real_main())
}

fn real_main() -> Result<()> {
    let args = Args::parse();
    let given_mass: Option<f64> = match args.mass_kg.as_deref().map(str::trim) {
        None | Some("") if args.mass_from_landing => None,
        None | Some("") => bail!(
            "{}: body mass is not known (empty mass_kg in the manifest); inverse dynamics needs --mass-kg, or --mass-from-landing for an estimate",
            args.poses.display()
        ),
        Some(m) => Some(m.parse().with_context(|| format!("--mass-kg: `{m}` is not a number"))?),
    };
    let subject = Subject::from_tables(&read_table(&args.subject_model)?, &read_table(&args.segments)?)?;
    let poses_table = read_table(&args.poses)?;
    let poses = read_poses(&poses_table)?;
    let trial_name = args.poses.display().to_string();
    if poses.subject != subject.subject {
        bail!("{trial_name}: the trial is subject {}'s but {} is {}'s", poses.subject, args.subject_model.display(), subject.subject);
    }
    let (rate_hz, n) = (poses.rate_hz, poses.frames);
    if !(rate_hz > 0.0 && rate_hz.is_finite()) {
        bail!("{trial_name}: cannot tell the frame rate from time_s");
    }
    let frame_time: Vec<f64> = (0..n).map(|f| f as f64 / rate_hz).collect();
    let none = vec![None; n];
    let frames = [Side::Right, Side::Left].map(|s| poses.side(s).unwrap_or(&none).to_vec());
    let forces = read_table(&args.forces)?;
    let plates = plates(&forces)?;
    let fname = args.forces.display().to_string();
    let assigned = assign(&plates, &frames[0], &frames[1], rate_hz, args.contact_threshold).with_context(|| fname.clone())?;
    let found = landing(&assigned, args.contact_threshold).with_context(|| fname.clone())?;
    let (mut landing_plate, mut side) = (found.plate, found.side);
    // Per-trial overrides of the automatic assignment.
    if let Some(n) = args.plate {
        if !plates.contains_key(&n) {
            bail!("{fname}: --plate {n}: the forces table has plates {:?}", plates.keys().collect::<Vec<_>>());
        }
        landing_plate = n;
    }
    match args.side.as_deref() {
        None => {}
        Some("R") => side = Side::Right,
        Some("L") => side = Side::Left,
        Some(other) => bail!("--side: `{other}` is neither R nor L"),
    }
    let Some(segments) = subject.leg(side) else {
        bail!(
            "{trial_name}: the landing side has no markers in the static trial ({} calibrates {:?})",
            args.subject_model.display(),
            subject.sides()
        );
    };
    let p = &plates[&landing_plate];
    let ground = ground_loads(p, &frame_time, args.contact_threshold);
    let vgrf = vertical_force(p, &frame_time);
    let s_idx = if side == Side::Right { 0 } else { 1 };
    let (ic, ic_source) = match &args.events {
        Some(path) => {
            let events = read_table(path)?;
            let ename = path.display().to_string();
            check_trial(&events, &ename, &poses.subject, &poses.trial)?;
            let ic = force_on(&events, landing_plate)?.with_context(|| {
                format!("{ename}: no `Force On` event of Plate {landing_plate} (stance-import detects them on the unfiltered force)")
            })?;
            (ic, format!("`Force On` of Plate {landing_plate} in the events table (unfiltered force)"))
        }
        None => {
            let fz: Vec<f64> = p.force.iter().map(|f| f.z).collect();
            let ic = initial_contact(&fz, &p.time, args.contact_threshold, (0.01 * plate_rate(&p.time)).round() as usize).with_context(
                || format!("{fname}: plate {landing_plate} is never loaded above {} N after the first sample", args.contact_threshold),
            )?;
            (ic, format!("{} N on the given forces (no events table)", args.contact_threshold))
        }
    };
    let pelvis: Vec<Option<nalgebra::Vector3<f64>>> = frames[s_idx].iter().map(|l| l.map(|l| l.pelvis.origin)).collect();
    let (mass, mass_source) = match given_mass {
        Some(m) => (m, "given".to_string()),
        None => {
            let pelvis_z: Vec<Option<f64>> = pelvis.iter().map(|p| p.map(|p| p.z)).collect();
            let vertical: Vec<(&[f64], Vec<f64>)> =
                plates.values().map(|p| (p.time.as_slice(), p.force.iter().map(|f| f.z).collect())).collect();
            let m = impulse_mass(&pelvis_z, &frame_time, &vertical, ic)
                .with_context(|| format!("{trial_name}: estimating the body mass from the landing"))?;
            (m, format!("impulse-momentum estimate from this landing: {m:.1} kg"))
        }
    };
    let kinetics = leg_kinetics(&frames[s_idx], &ground, rate_hz, mass, segments);
    let angles = angles_of(side, &frames[s_idx]);
    let metrics = landing_metrics(side, &frame_time, &angles, &kinetics, &vgrf, ic, mass).with_context(|| trial_name.clone())?;

    let (subject_id, trial) = (poses.subject.clone(), poses.trial.clone());
    let side_s = if side == Side::Right { "R" } else { "L" };
    const JOINTS: [&str; 3] = ["hip", "knee", "ankle"];
    let joint = |k: &stance_dynamics::limb::LegKinetics, j: usize| match j {
        0 => k.hip,
        1 => k.knee,
        _ => k.ankle,
    };
    let mut table = TableBuilder::new(&JOINT_KINETICS, n);
    table
        .text("subject", &subject_id)?
        .text("trial", &trial)?
        .text("side", side_s)?
        .ints("frame", 0..n as i64)?
        .floats("time_s", frame_time.iter().map(|t| Some(*t)))?;
    for (j, name) in JOINTS.iter().enumerate() {
        for (c, axis) in ["x", "y", "z"].iter().enumerate() {
            table
                .floats(&format!("{name}_moment_{axis}_nm_kg"), kinetics.iter().map(|k| k.map(|k| joint(&k, j).moment_distal[c] / mass)))?;
            table.floats(&format!("{name}_force_{axis}_n_kg"), kinetics.iter().map(|k| k.map(|k| joint(&k, j).force_distal[c] / mass)))?;
        }
        table.floats(&format!("{name}_power_w_kg"), kinetics.iter().map(|k| k.map(|k| joint(&k, j).power / mass)))?;
        table.floats(&format!("{name}_sagittal_power_w_kg"), kinetics.iter().map(|k| k.map(|k| joint(&k, j).sagittal_power / mass)))?;
    }
    let batch = table.finish()?;
    // Energy balance: what the body loses over the landing phase.
    let com_loss = com_energy_loss(&pelvis, &frame_time, rate_hz, metrics.ic_time_s, metrics.landing_end_time_s);
    let m = metrics;
    let mut row = TableBuilder::new(&LANDING_METRICS, 1);
    row.text("subject", &subject_id)?.text("trial", &trial)?.text("side", side_s)?;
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
    let leg = subject.leg(side).expect("checked above");
    let params = serde_json::json!({
        "body_mass_kg": mass,
        "body_mass_source": mass_source,
        "sex": if leg.sex == stance_kinematics::inertia::Sex::Female { "F" } else { "M" },
        "segment_parameters": "de Leva 1996 (thigh HJC-KJC, shank KJC-AJC, foot HEEL-TOE) at the static calibration's lengths",
        "segment_lengths_m": {"thigh": leg.lengths_m[0], "shank": leg.lengths_m[1], "foot": leg.lengths_m[2]},
        "contact_threshold_n": args.contact_threshold,
        "initial_contact": ic_source,
        "landing_plate": landing_plate,
        "landing_side": side_s,
        "subject_model": subject.static_trial,
    });
    let synthetic = poses_table.provenance.as_ref().is_some_and(|p| p.synthetic);
    let provenance = Provenance::new("stance-id", env!("CARGO_PKG_VERSION"), params)
        .synthetic(synthetic)
        .with_input(&args.poses)?
        .with_input(&args.subject_model)?
        .with_input(&args.segments)?
        .with_input(&args.forces)?;
    let provenance = match &args.events {
        Some(e) => provenance.with_input(e)?,
        None => provenance,
    };
    if let Some(path) = &args.out_curves {
        // Angles, moments and powers between initial contact and the end,
        // time-normalised.
        let mut curves = TableBuilder::new(&LANDING_CURVES, 101);
        curves.text("subject", &subject_id)?.text("trial", &trial)?.text("side", side_s)?.ints("percent", 0..=100)?;
        let normalised = |y: Vec<Option<f64>>| {
            stance_filter::normalise::normalise(&frame_time, &y, metrics.ic_time_s.max(frame_time[0]), metrics.landing_end_time_s, 101)
                .with_context(|| format!("{trial_name}: time normalisation"))
        };
        for (j, name) in JOINTS.iter().enumerate() {
            let axes =
                if j == 2 { ["dorsiflexion", "inversion", "internal_rotation"] } else { ["flexion", "adduction", "internal_rotation"] };
            for (k, axis) in axes.iter().enumerate() {
                curves.floats(&format!("{name}_{axis}_deg"), normalised(angles.iter().map(|a| a.map(|a| a[j][k])).collect())?)?;
            }
            for (c, axis) in ["x", "y", "z"].iter().enumerate() {
                curves.floats(
                    &format!("{name}_moment_{axis}_nm_kg"),
                    normalised(kinetics.iter().map(|k| k.map(|k| joint(&k, j).moment_distal[c] / mass)).collect())?,
                )?;
            }
            curves.floats(
                &format!("{name}_sagittal_power_w_kg"),
                normalised(kinetics.iter().map(|k| k.map(|k| joint(&k, j).sagittal_power / mass)).collect())?,
            )?;
        }
        write_table(path, &LANDING_CURVES, &curves.finish()?, &provenance)?;
    }
    write_table(&args.out, &JOINT_KINETICS, &batch, &provenance)?;
    write_table(&args.out_metrics, &LANDING_METRICS, &metrics_batch, &provenance)?;
    Ok(())
}
