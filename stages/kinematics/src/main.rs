//! `stance-kinematics`: the command-line shell around [`stance_kinematics`]:
//! `calibrate` (a static trial → the subject model) and `run` (a trial and
//! the subject model → segment poses and joint angles).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use stance_kinematics::inertia::Sex;
use stance_kinematics::jcs::Side;
use stance_kinematics::markerset::MarkerSet;
use stance_kinematics::model::{
    OPTIONAL_MEASUREMENTS, Trajectories, angles_of, calibrate_with, check_tracked, frame_times, limb_frames, parse_measurements,
    unknown_measurements,
};
use stance_kinematics::poses::poses_table;
use stance_kinematics::subject::{Subject, model_table, parameters_table};
use stance_table::schema::{JOINT_ANGLES, SEGMENT_PARAMETERS, SEGMENT_POSES, SUBJECT_MODEL};
use stance_table::{Provenance, TableBuilder, read_table, write_table};

#[derive(Parser)]
#[command(
    name = "stance-kinematics",
    version,
    about = "The subject model from a static trial, then segment poses and joint angles of every trial"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Calibrate the subject from the static trial's markers (CAST
    /// landmarks in each cluster's frame, Harrington 2007 hip centres,
    /// epicondyle and malleolus midpoints or Plug-in Gait's chord function)
    /// and write the subject model: `subject_model` (every segment's
    /// tracking markers and landmarks) and `segment_parameters` (the leg
    /// segments' static lengths and de Leva 1996 fractions for the sex).
    Calibrate {
        /// The static trial's markers table (metres; usually filtered).
        static_markers: PathBuf,
        /// Marker set (TOML), e.g. data/markersets/lasem.toml.
        #[arg(long)]
        marker_set: PathBuf,
        /// F or M: which of de Leva's segment tables.
        #[arg(long)]
        sex: Option<String>,
        /// A subject measurement, NAME=METRES (repeatable): the widths the
        /// marker set's chords need, e.g. `knee_width=0.105` (Plug-in
        /// Gait), and optionally `foot_length` (heel to the tip of the
        /// longest toe), which replaces the heel → toe marker distance as
        /// the foot's length. `right_`/`left_` prefixes apply to one side;
        /// an empty value (a blank manifest cell) means not measured.
        #[arg(long = "measurement", value_name = "NAME=METRES")]
        measurements: Vec<String>,
        /// Sides to calibrate (default: every side whose markers are all
        /// in the static trial).
        #[arg(long, value_delimiter = ',')]
        sides: Vec<String>,
        /// The `subject_model` table.
        #[arg(long)]
        out_model: PathBuf,
        /// The `segment_parameters` table.
        #[arg(long)]
        out_segments: PathBuf,
        /// Also the static trial's `segment_poses`, tracked with the model
        /// it defines: the standing (rest) pose, e.g. the ACL's rest lengths.
        #[arg(long)]
        out_poses: Option<PathBuf>,
    },
    /// Track a trial with the subject model: fit each segment's cluster in
    /// every frame, build ISB anatomical frames and write them with the
    /// joint centres (`segment_poses`), and the hip, knee and ankle angles
    /// by the joint coordinate system, Grood & Suntay (`joint_angles`).
    Run {
        /// The trial's markers table (metres; usually filtered).
        markers: PathBuf,
        /// The subject's `subject_model` table (`calibrate`).
        #[arg(long)]
        subject_model: PathBuf,
        /// The subject's `segment_parameters` table (`calibrate`).
        #[arg(long)]
        segments: PathBuf,
        /// Sides to track (default: every calibrated side).
        #[arg(long, value_delimiter = ',')]
        sides: Vec<String>,
        /// The `segment_poses` table.
        #[arg(long)]
        out_poses: PathBuf,
        /// The `joint_angles` table.
        #[arg(long)]
        out_angles: PathBuf,
    },
}

fn parse_sides(sides: &[String]) -> Result<Vec<Side>> {
    sides
        .iter()
        .map(|s| match s.as_str() {
            "R" => Ok(Side::Right),
            "L" => Ok(Side::Left),
            other => bail!("--sides: `{other}` is neither R nor L"),
        })
        .collect()
}

fn code(side: Side) -> &'static str {
    if side == Side::Right { "R" } else { "L" }
}

fn main() -> std::process::ExitCode {
    stance_table::cli::exit("stance-kinematics", real_main())
}

fn real_main() -> Result<()> {
    match Cli::parse().command {
        Command::Calibrate { static_markers, marker_set, sex, measurements, sides, out_model, out_segments, out_poses } => {
            calibrate(&static_markers, &marker_set, sex.as_deref(), &measurements, &sides, &out_model, &out_segments, out_poses.as_ref())
        }
        Command::Run { markers, subject_model, segments, sides, out_poses, out_angles } => {
            run(&markers, &subject_model, &segments, &sides, &out_poses, &out_angles)
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn calibrate(
    static_markers: &Path,
    marker_set: &Path,
    sex: Option<&str>,
    measurements: &[String],
    sides: &[String],
    out_model: &Path,
    out_segments: &Path,
    out_poses: Option<&PathBuf>,
) -> Result<()> {
    let name = static_markers.display().to_string();
    let sex = match sex.map(str::trim) {
        Some("F" | "f" | "female") => Sex::Female,
        Some("M" | "m" | "male") => Sex::Male,
        other => bail!("{name}: sex is {other:?}; the segment parameters need --sex F or M"),
    };
    let set = MarkerSet::load(marker_set)?;
    for w in set.warnings() {
        eprintln!("warning: {}: {w}", marker_set.display());
    }
    let measurements = parse_measurements(measurements).map_err(anyhow::Error::msg)?;
    let known: Vec<String> = set.measurements().into_iter().chain(OPTIONAL_MEASUREMENTS.map(String::from)).collect();
    for name in unknown_measurements(&measurements, &known) {
        eprintln!("warning: --measurement {name}: not one the marker set {} or stance uses ({known:?}); ignored", set.name);
    }
    let table = read_table(static_markers)?;
    let t = Trajectories::from_table(&table)?;
    let sides = if sides.is_empty() {
        // The legs the static trial has: a side whose markers are all in it
        // (a recording may instrument one leg only).
        let mut found = Vec::new();
        for side in [Side::Right, Side::Left] {
            match calibrate_with(&t, &name, &set, &[side], &measurements) {
                Ok(_) => found.push(side),
                // A leg with some of its markers but not all: say why it is left out.
                Err(e) if set.leg_labels(if side == Side::Right { 'R' } else { 'L' }).iter().any(|m| t.markers.contains_key(m)) => {
                    eprintln!("warning: the {} leg is not calibrated: {e}", if side == Side::Right { "right" } else { "left" })
                }
                Err(_) => {}
            }
        }
        if found.is_empty() {
            // Why the right side fails, naming the missing marker.
            calibrate_with(&t, &name, &set, &[Side::Right], &measurements)?;
        }
        found
    } else {
        parse_sides(sides)?
    };
    let model = calibrate_with(&t, &name, &set, &sides, &measurements)?;
    let (subject, trial) = (table.str("subject")?.value(0).to_string(), table.str("trial")?.value(0).to_string());
    let params = serde_json::json!({
        "marker_set": set.name,
        "measurements_m": measurements,
        "sides": sides.iter().map(|s| code(*s)).collect::<Vec<_>>(),
        "sex": if sex == Sex::Female { "F" } else { "M" },
        "hip_centre": "Harrington et al. 2007 (PD, PW, LL)",
        "segment_parameters": "de Leva 1996 (thigh HJC-KJC, shank KJC-AJC, foot HEEL-TOE)",
        "pelvic_width_m": model.pelvic_width_m,
        "pelvic_depth_m": model.pelvic_depth_m,
    });
    let synthetic = table.provenance.as_ref().is_some_and(|p| p.synthetic);
    let provenance = Provenance::new("stance-kinematics calibrate", env!("CARGO_PKG_VERSION"), params)
        .synthetic(synthetic)
        .with_input(static_markers)?
        .with_input(marker_set)?;
    write_table(out_model, &SUBJECT_MODEL, &model_table(&model, &subject, &trial)?, &provenance)?;
    write_table(out_segments, &SEGMENT_PARAMETERS, &parameters_table(&model, &subject, &trial, sex)?, &provenance)?;
    if let Some(path) = out_poses {
        let frames: Vec<(Side, Vec<_>)> = sides.iter().map(|&s| (s, limb_frames(&model, s, &t))).collect();
        write_table(path, &SEGMENT_POSES, &poses_table(&subject, &trial, &frame_times(&table, &t)?, &frames)?, &provenance)?;
    }
    Ok(())
}

fn run(markers: &Path, subject_model: &Path, segments: &Path, sides: &[String], out_poses: &Path, out_angles: &Path) -> Result<()> {
    let subject = Subject::from_tables(&read_table(subject_model)?, &read_table(segments)?)?;
    let sides = if sides.is_empty() { subject.sides() } else { parse_sides(sides)? };
    for s in &sides {
        if !subject.sides().contains(s) {
            bail!(
                "--sides {}: {} has no {} leg (calibrated: {:?})",
                code(*s),
                subject_model.display(),
                code(*s),
                subject.sides().iter().map(|s| code(*s)).collect::<Vec<_>>()
            );
        }
    }
    let table = read_table(markers)?;
    let trial_name = markers.display().to_string();
    let t = Trajectories::from_table(&table)?;
    if t.rate_hz <= 0.0 || !t.rate_hz.is_finite() {
        bail!("{trial_name}: cannot tell the frame rate from time_s");
    }
    check_tracked(&subject.model, &sides, &t, &trial_name)?;
    let (subject_id, trial) = (table.str("subject")?.value(0).to_string(), table.str("trial")?.value(0).to_string());
    if subject_id != subject.subject {
        bail!("{trial_name}: the trial is subject {subject_id}'s but {} is {}'s", subject_model.display(), subject.subject);
    }
    let frames: Vec<(Side, Vec<_>)> = sides.iter().map(|&s| (s, limb_frames(&subject.model, s, &t))).collect();
    let times = frame_times(&table, &t)?;
    // Joint angles, by side and frame.
    let n = frames.iter().map(|(_, f)| f.len()).sum();
    let mut angles = TableBuilder::new(&JOINT_ANGLES, n);
    let rows: Vec<(Side, usize, Option<[[f64; 3]; 3]>)> =
        frames.iter().flat_map(|(s, f)| angles_of(*s, f).into_iter().enumerate().map(move |(k, a)| (*s, k, a))).collect();
    angles.text("subject", &subject_id)?.text("trial", &trial)?;
    angles.texts("side", &rows.iter().map(|r| code(r.0)).collect::<Vec<_>>())?;
    angles.ints("frame", rows.iter().map(|r| r.1 as i64))?;
    angles.floats("time_s", rows.iter().map(|r| Some(r.1 as f64 / t.rate_hz)))?;
    for (j, joint) in ["hip", "knee", "ankle"].iter().enumerate() {
        for (k, axis) in [
            ["flexion", "adduction", "internal_rotation"],
            ["flexion", "adduction", "internal_rotation"],
            ["dorsiflexion", "inversion", "internal_rotation"],
        ][j]
            .iter()
            .enumerate()
        {
            angles.floats(&format!("{joint}_{axis}_deg"), rows.iter().map(|r| r.2.map(|a| a[j][k])))?;
        }
    }
    let params = serde_json::json!({
        "sides": sides.iter().map(|s| code(*s)).collect::<Vec<_>>(),
        "subject_model": subject.static_trial,
        "frames": "ISB (Wu et al. 2002); joint coordinate system (Grood & Suntay 1983)",
    });
    let synthetic = table.provenance.as_ref().is_some_and(|p| p.synthetic);
    let provenance = Provenance::new("stance-kinematics run", env!("CARGO_PKG_VERSION"), params)
        .synthetic(synthetic)
        .with_input(markers)?
        .with_input(subject_model)?
        .with_input(segments)?;
    write_table(
        out_poses,
        &SEGMENT_POSES,
        &poses_table(&subject_id, &trial, &times, &frames).context("building the segment_poses table")?,
        &provenance,
    )?;
    write_table(out_angles, &JOINT_ANGLES, &angles.finish()?, &provenance)?;
    Ok(())
}
