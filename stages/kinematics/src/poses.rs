//! Segment poses as a table: each frame's anatomical frames and joint
//! centres of a side ([`LimbFrames`]), computed once per trial by
//! `stance-kinematics run` and read back by the joint-angle, inverse
//! dynamics and ACL stages (`segment_poses`). Values go through Parquet as
//! f64 unchanged, so a stage reading the poses computes what it would from
//! the markers in-process, to the bit; the frame rate is recovered from the
//! frames' times as [`Trajectories::from_table`] recovers it.

use arrow_array::{Array, Float64Array, RecordBatch};
use nalgebra::{Matrix3, Vector3};
use stance_table::schema::SEGMENT_POSES;
use stance_table::{Table, TableBuilder};

use crate::jcs::Side;
use crate::model::{AnatomicalFrame, LimbFrames};

const SEGMENTS: [&str; 4] = ["pelvis", "thigh", "shank", "foot"];
const POINTS: [&str; 6] = ["hip_centre", "knee_centre", "tibial_knee_centre", "ankle_centre", "heel", "toe"];
const XYZ: [&str; 3] = ["x", "y", "z"];

fn frames_of(l: &LimbFrames) -> [AnatomicalFrame; 4] {
    [l.pelvis, l.thigh, l.shank, l.foot]
}

fn points_of(l: &LimbFrames) -> [Vector3<f64>; 6] {
    [l.hip_centre, l.knee_centre, l.tibial_knee_centre, l.ankle_centre, l.heel, l.toe]
}

/// One side's poses over a trial.
#[derive(Debug, Clone, PartialEq)]
pub struct SidePoses {
    pub side: Side,
    /// Per frame; `None` where a segment is not tracked.
    pub frames: Vec<Option<LimbFrames>>,
}

/// The poses of a trial, read back.
#[derive(Debug, Clone, PartialEq)]
pub struct Poses {
    pub subject: String,
    pub trial: String,
    pub frames: usize,
    pub rate_hz: f64,
    pub sides: Vec<SidePoses>,
}

impl Poses {
    pub fn side(&self, side: Side) -> Option<&[Option<LimbFrames>]> {
        self.sides.iter().find(|s| s.side == side).map(|s| s.frames.as_slice())
    }
}

fn code(side: Side) -> &'static str {
    match side {
        Side::Right => "R",
        Side::Left => "L",
    }
}

/// The `segment_poses` rows of a trial: per side (in the order given) every
/// frame, at the markers table's times `time_s`.
pub fn poses_table(
    subject: &str,
    trial: &str,
    time_s: &[f64],
    sides: &[(Side, Vec<Option<LimbFrames>>)],
) -> Result<RecordBatch, stance_table::builder::BuildError> {
    let n: usize = sides.iter().map(|(_, f)| f.len()).sum();
    let rows: Vec<(Side, usize, Option<&LimbFrames>)> =
        sides.iter().flat_map(|(s, f)| f.iter().enumerate().map(move |(k, l)| (*s, k, l.as_ref()))).collect();
    let mut b = TableBuilder::new(&SEGMENT_POSES, n);
    b.text("subject", subject)?.text("trial", trial)?;
    b.texts("side", &rows.iter().map(|r| code(r.0)).collect::<Vec<_>>())?;
    b.ints("frame", rows.iter().map(|r| r.1 as i64))?;
    b.floats("time_s", rows.iter().map(|r| Some(time_s[r.1])))?;
    for (k, seg) in SEGMENTS.iter().enumerate() {
        for (c, axis) in XYZ.iter().enumerate() {
            b.floats(&format!("{seg}_origin_{axis}_m"), rows.iter().map(|r| r.2.map(|l| frames_of(l)[k].origin[c])))?;
        }
        for (a, axis) in XYZ.iter().enumerate() {
            for (c, comp) in XYZ.iter().enumerate() {
                b.floats(&format!("{seg}_{axis}_axis_{comp}"), rows.iter().map(|r| r.2.map(|l| frames_of(l)[k].axes[(c, a)])))?;
            }
        }
    }
    for (k, p) in POINTS.iter().enumerate() {
        for (c, comp) in XYZ.iter().enumerate() {
            b.floats(&format!("{p}_{comp}_m"), rows.iter().map(|r| r.2.map(|l| points_of(l)[k][c])))?;
        }
    }
    b.finish()
}

#[derive(Debug, thiserror::Error)]
pub enum PosesError {
    #[error(transparent)]
    Table(#[from] stance_table::TableError),
    #[error("{path}: {message}")]
    Content { path: String, message: String },
}

/// Read a `segment_poses` table back.
pub fn read_poses(t: &Table) -> Result<Poses, PosesError> {
    let err = |message: String| PosesError::Content { path: t.path.display().to_string(), message };
    if t.table_name.as_deref() != Some(SEGMENT_POSES.name) {
        return Err(err(format!(
            "is a `{}` table, expected `segment_poses` (stance-kinematics run)",
            t.table_name.as_deref().unwrap_or("foreign")
        )));
    }
    if t.num_rows() == 0 {
        return Err(err("has no rows".into()));
    }
    let (side, frame, time) = (t.str("side")?, t.i64("frame")?, t.f64("time_s")?);
    let col = |name: String| t.f64(&name);
    let mut seg_cols: Vec<([&Float64Array; 3], [[&Float64Array; 3]; 3])> = Vec::new();
    for seg in SEGMENTS {
        let origin = [col(format!("{seg}_origin_x_m"))?, col(format!("{seg}_origin_y_m"))?, col(format!("{seg}_origin_z_m"))?];
        let mut axes = Vec::new();
        for a in XYZ {
            axes.push([col(format!("{seg}_{a}_axis_x"))?, col(format!("{seg}_{a}_axis_y"))?, col(format!("{seg}_{a}_axis_z"))?]);
        }
        seg_cols.push((origin, [axes[0], axes[1], axes[2]]));
    }
    let point_cols: Vec<[&Float64Array; 3]> = POINTS
        .iter()
        .map(|p| Ok([col(format!("{p}_x_m"))?, col(format!("{p}_y_m"))?, col(format!("{p}_z_m"))?]))
        .collect::<Result<_, stance_table::TableError>>()?;
    let frames = (0..t.num_rows()).map(|r| frame.value(r) + 1).max().unwrap_or(0).max(0) as usize;
    // The rate as the markers table gives it: from the first and last frames' times.
    let (mut first, mut last) = (None::<(i64, f64)>, None::<(i64, f64)>);
    for r in 0..t.num_rows() {
        let fv = (frame.value(r), time.value(r));
        if first.is_none_or(|a| fv.0 < a.0) {
            first = Some(fv);
        }
        if last.is_none_or(|a| fv.0 > a.0) {
            last = Some(fv);
        }
    }
    let rate_hz = match (first, last) {
        (Some(a), Some(b)) if b.0 > a.0 => (b.0 - a.0) as f64 / (b.1 - a.1),
        _ => f64::NAN,
    };
    let mut sides: Vec<SidePoses> = Vec::new();
    for r in 0..t.num_rows() {
        let s = match side.value(r) {
            "R" => Side::Right,
            "L" => Side::Left,
            other => return Err(err(format!("row {r}: side `{other}`: expected R or L"))),
        };
        let f = frame.value(r);
        if f < 0 {
            return Err(err(format!("row {r}: frame {f} is negative")));
        }
        let i = match sides.iter().position(|x| x.side == s) {
            Some(i) => i,
            None => {
                sides.push(SidePoses { side: s, frames: vec![None; frames] });
                sides.len() - 1
            }
        };
        let v = |c: &[&Float64Array; 3]| -> Option<Vector3<f64>> {
            c.iter().all(|a| a.is_valid(r)).then(|| Vector3::new(c[0].value(r), c[1].value(r), c[2].value(r)))
        };
        let pose = (|| {
            let mut f4 = [AnatomicalFrame { origin: Vector3::zeros(), axes: Matrix3::zeros() }; 4];
            for (k, (origin, axes)) in seg_cols.iter().enumerate() {
                f4[k] = AnatomicalFrame { origin: v(origin)?, axes: Matrix3::from_columns(&[v(&axes[0])?, v(&axes[1])?, v(&axes[2])?]) };
            }
            let p: Vec<Vector3<f64>> = point_cols.iter().map(v).collect::<Option<_>>()?;
            Some(LimbFrames {
                pelvis: f4[0],
                thigh: f4[1],
                shank: f4[2],
                foot: f4[3],
                hip_centre: p[0],
                knee_centre: p[1],
                tibial_knee_centre: p[2],
                ankle_centre: p[3],
                heel: p[4],
                toe: p[5],
            })
        })();
        sides[i].frames[f as usize] = pose;
    }
    Ok(Poses { subject: t.str("subject")?.value(0).to_string(), trial: t.str("trial")?.value(0).to_string(), frames, rate_hz, sides })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poses_read_back_are_the_poses_written() {
        let frame = |k: f64| LimbFrames {
            pelvis: AnatomicalFrame {
                origin: Vector3::new(0.1 * k, 0.2, 1.0),
                axes: Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.6, -0.8, 0.0, 0.8, 0.6),
            },
            thigh: AnatomicalFrame { origin: Vector3::new(0.3, -0.1, 0.9 + k), axes: Matrix3::identity() },
            shank: AnatomicalFrame {
                origin: Vector3::new(0.1, 0.2, 0.3),
                axes: Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0),
            },
            foot: AnatomicalFrame { origin: Vector3::new(1.0 / 3.0, 0.0, 0.05), axes: Matrix3::identity() },
            hip_centre: Vector3::new(0.3, -0.1, 0.9),
            knee_centre: Vector3::new(0.31, -0.1, 0.5),
            tibial_knee_centre: Vector3::new(0.312, -0.1, 0.501),
            ankle_centre: Vector3::new(0.3, -0.1, 0.09),
            heel: Vector3::new(0.25, -0.1, 0.05),
            toe: Vector3::new(0.5, -0.1, 0.05),
        };
        let right = vec![Some(frame(0.0)), None, Some(frame(2.0))];
        let left = vec![None, Some(frame(1.0)), None];
        let time = [0.0, 0.005, 0.01];
        let batch = poses_table("S01", "T01", &time, &[(Side::Right, right.clone()), (Side::Left, left.clone())]).unwrap();
        assert_eq!(batch.num_rows(), 6);
        let t = Table { path: "poses.parquet".into(), batch, table_name: Some("segment_poses".into()), provenance: None };
        let p = read_poses(&t).unwrap();
        assert_eq!((p.frames, p.subject.as_str(), p.trial.as_str()), (3, "S01", "T01"));
        assert_eq!(p.rate_hz, 2.0 / 0.01);
        assert_eq!(p.side(Side::Right).unwrap(), right.as_slice());
        assert_eq!(p.side(Side::Left).unwrap(), left.as_slice());
        let wrong = Table { table_name: Some("markers".into()), ..t };
        assert!(read_poses(&wrong).unwrap_err().to_string().contains("expected `segment_poses`"));
    }
}
