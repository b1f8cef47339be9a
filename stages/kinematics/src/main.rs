//! `stance-kinematics`: thin command-line shell around [`stance_kinematics`].

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Context, Result, bail};
use arrow_array::{ArrayRef, Float64Array, Int64Array, RecordBatch, StringArray};
use clap::Parser;
use stance_kinematics::jcs::Side;
use stance_kinematics::cli::{Calibration, Loaded};
use stance_kinematics::model::{Trajectories, calibrate_with, check_tracked, joint_angles};
use stance_table::schema::JOINT_ANGLES;
use stance_table::{Provenance, read_table, write_table};

#[derive(Parser)]
#[command(
    name = "stance-kinematics",
    version,
    about = "Joint angles from marker trajectories (static calibration, ISB frames, JCS)",
    long_about = "Calibrates the subject from the static trial's markers table (CAST landmarks, \
Harrington 2007 hip centres, epicondyle and malleolus midpoints), fits each segment's cluster in \
every frame of the dynamic markers table, builds ISB anatomical frames and writes hip, knee and \
ankle angles by the joint coordinate system (Grood & Suntay) as a `joint_angles` table."
)]
struct Args {
    /// The trial's markers table (metres; usually filtered).
    markers: PathBuf,
    #[command(flatten)]
    calibration: Calibration,
    /// Sides to compute.
    #[arg(long, value_delimiter = ',', default_values_t = ["R".to_string(), "L".to_string()])]
    sides: Vec<String>,
    #[arg(long)]
    out: PathBuf,
}

fn main() -> Result<()> {
    let args = Args::parse();
    let Loaded { set, measurements, static_trajectories, static_name } = args.calibration.load()?;
    let sides: Vec<Side> = args
        .sides
        .iter()
        .map(|s| match s.as_str() {
            "R" => Ok(Side::Right),
            "L" => Ok(Side::Left),
            other => bail!("--sides: `{other}` is neither R nor L"),
        })
        .collect::<Result<_>>()?;
    let table = read_table(&args.markers)?;
    let trial_name = args.markers.display().to_string();
    let model = calibrate_with(&static_trajectories, &static_name, &set, &sides, &measurements)?;
    let t = Trajectories::from_table(&table)?;
    check_tracked(&model, &sides, &t, &trial_name)?;
    let subject = table.str("subject")?.value(0).to_string();
    let trial = table.str("trial")?.value(0).to_string();
    let mut side_col = Vec::new();
    let mut frame = Vec::new();
    let mut time = Vec::new();
    let mut cols: [Vec<Option<f64>>; 9] = Default::default();
    for &side in &sides {
        let angles = joint_angles(&model, side, &t);
        for (f, a) in angles.iter().enumerate() {
            side_col.push(if side == Side::Right { "R" } else { "L" });
            frame.push(f as i64);
            time.push(f as f64 / t.rate_hz);
            for j in 0..3 {
                for k in 0..3 {
                    cols[3 * j + k].push(a.map(|a| a[j][k]));
                }
            }
        }
    }
    let n = side_col.len();
    if t.rate_hz <= 0.0 || !t.rate_hz.is_finite() {
        bail!("{trial_name}: cannot tell the frame rate from time_s");
    }
    let rep = |v: &str| Arc::new(StringArray::from(vec![v; n])) as ArrayRef;
    let batch = RecordBatch::try_new(
        Arc::new(JOINT_ANGLES.arrow_schema()),
        [
            rep(&subject),
            rep(&trial),
            Arc::new(StringArray::from(side_col)) as ArrayRef,
            Arc::new(Int64Array::from(frame)),
            Arc::new(Float64Array::from(time)),
        ]
        .into_iter()
        .chain(cols.into_iter().map(|c| Arc::new(Float64Array::from(c)) as ArrayRef))
        .collect(),
    )
    .context("building the joint_angles table")?;
    let params = serde_json::json!({
        "marker_set": set.name,
        "measurements_m": measurements,
        "sides": args.sides,
        "hip_centre": "Harrington et al. 2007 (PD, PW, LL)",
        "pelvic_width_m": model.pelvic_width_m,
        "pelvic_depth_m": model.pelvic_depth_m,
    });
    let synthetic = table.provenance.as_ref().is_some_and(|p| p.synthetic);
    let provenance = Provenance::new("stance-kinematics", env!("CARGO_PKG_VERSION"), params)
        .synthetic(synthetic)
        .with_input(&args.markers)?
        .with_input(&args.calibration.static_markers)?
        .with_input(&args.calibration.marker_set)?;
    write_table(&args.out, &JOINT_ANGLES, &batch, &provenance)?;
    Ok(())
}
