//! Typed schemas of every table stance writes, with units and conventions.
//!
//! This registry is the single source of truth: the writer checks batches
//! against it and stamps each column's unit and description into the Parquet
//! field metadata, and `stance schemas` renders it as the schema reference in
//! docs/schemas.md (a test keeps that section equal to the registry).
//!
//! # Conventions that hold for every table
//! * SI units; angles in degrees in user-facing tables. The unit is the last
//!   part of each column name (`fz_n`, `time_s`, `x_m`, `knee_flexion_deg`)
//!   and is also in the field metadata key `unit`.
//! * Lab frame: right-handed, **Z vertical up**, X along the direction of
//!   progression, Y to the subject's left at the start of the trial.
//! * Keys `subject` and `trial` are on every row, so tables from a whole
//!   cohort concatenate without joins; time series add `frame` or `sample`
//!   (0-based) and `time_s` (seconds from the first frame of the recording).
//! * Tidy layout: fixed variable sets are wide (one column per variable),
//!   open-ended sets (markers, channels) are long (a `marker` column). Parquet
//!   dictionary-encodes the repeated strings of key columns.

use arrow_schema::{DataType, Field, Schema};
use std::collections::HashMap;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnType {
    Utf8,
    Int64,
    Float64,
    Bool,
}

impl ColumnType {
    pub fn data_type(self) -> DataType {
        match self {
            ColumnType::Utf8 => DataType::Utf8,
            ColumnType::Int64 => DataType::Int64,
            ColumnType::Float64 => DataType::Float64,
            ColumnType::Bool => DataType::Boolean,
        }
    }
    fn name(self) -> &'static str {
        match self {
            ColumnType::Utf8 => "string",
            ColumnType::Int64 => "int64",
            ColumnType::Float64 => "float64",
            ColumnType::Bool => "bool",
        }
    }
}

/// What a column is for. Stages that work on "any stance table" (filtering,
/// statistics) use roles: they group rows by the key columns, order them by
/// the index, read the sample rate from time, and process the values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Identifies a series: `subject`, `trial`, `marker`, `plate`, ...
    Key,
    /// Sample or frame number within a series.
    Index,
    /// Time in seconds.
    Time,
    /// A measured or computed quantity.
    Value,
}

impl Role {
    pub fn name(self) -> &'static str {
        match self {
            Role::Key => "key",
            Role::Index => "index",
            Role::Time => "time",
            Role::Value => "value",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// One row per (keys, sample); one column per variable.
    Wide,
    /// One row per (keys, sample, item); the item is a key column.
    Long,
    /// One row per result (statistics, events, metrics).
    Summary,
}

#[derive(Debug, Clone, Copy)]
pub struct Column {
    pub name: &'static str,
    pub ty: ColumnType,
    /// SI unit symbol, `deg` for angles, `1` for dimensionless, `` for none.
    pub unit: &'static str,
    pub role: Role,
    pub nullable: bool,
    pub description: &'static str,
}

#[derive(Debug, Clone)]
pub struct TableSchema {
    pub name: &'static str,
    pub version: u32,
    pub layout: Layout,
    pub description: &'static str,
    /// Sign conventions and frames specific to this table.
    pub conventions: &'static str,
    pub columns: &'static [Column],
    /// Whether further `float64` value columns may follow the declared ones
    /// (e.g. a filtered copy of a user's table). Each must carry a unit.
    pub open: bool,
}

const fn key(name: &'static str, description: &'static str) -> Column {
    Column { name, ty: ColumnType::Utf8, unit: "", role: Role::Key, nullable: false, description }
}

const fn index(name: &'static str, description: &'static str) -> Column {
    Column { name, ty: ColumnType::Int64, unit: "1", role: Role::Index, nullable: false, description }
}

/// A count (int64, dimensionless, a value).
const fn count(name: &'static str, description: &'static str) -> Column {
    Column { name, ty: ColumnType::Int64, unit: "1", role: Role::Value, nullable: false, description }
}

/// A non-null float64 value that describes a whole table (a rate, say).
const fn scalar(name: &'static str, unit: &'static str, description: &'static str) -> Column {
    Column { name, ty: ColumnType::Float64, unit, role: Role::Value, nullable: false, description }
}

/// A nullable boolean flag (a value).
const fn flag(name: &'static str, description: &'static str) -> Column {
    Column { name, ty: ColumnType::Bool, unit: "", role: Role::Value, nullable: true, description }
}

const TIME: Column = Column {
    name: "time_s",
    ty: ColumnType::Float64,
    unit: "s",
    role: Role::Time,
    nullable: false,
    description: "Time from the first frame of the recording",
};

const fn value(name: &'static str, unit: &'static str, description: &'static str) -> Column {
    Column { name, ty: ColumnType::Float64, unit, role: Role::Value, nullable: true, description }
}

const SUBJECT: Column = key("subject", "Subject identifier from the cohort manifest");
const TRIAL: Column = key("trial", "Trial identifier, unique within the subject");

pub static FORCES: TableSchema = TableSchema {
    name: "forces",
    version: 1,
    layout: Layout::Wide,
    description: "Ground reaction wrench per force plate and analog sample, in the lab frame.",
    conventions: "Lab frame of the recording (stance does not re-orient labs; most are Z up, \
                  some Y up). Force and moment are those the ground exerts on the subject \
                  (reaction, not action): in a Z-up lab fz_n is positive while the subject stands \
                  on the plate. mx_nm, my_nm, \
                  mz_nm are the moment of the reaction **about the lab origin**, so wrenches of \
                  several plates add. The centre of pressure lies on the plate surface; it and tz_nm are \
                  null where the force normal to the plate is below the loading threshold \
                  (default 10 N). tz_nm is the lab-Z component of the free moment (about the \
                  plate normal through the centre of pressure; counter-clockwise seen from above \
                  in a Z-up lab); the moment about the origin is r_cop × F + T.",
    columns: &[
        SUBJECT,
        TRIAL,
        Column { ty: ColumnType::Int64, unit: "1", ..key("plate", "Force plate, numbered from 1 in FORCE_PLATFORM order") },
        index("sample", "Analog sample number, 0-based"),
        TIME,
        value("fx_n", "N", "Ground reaction force, lab X (progression)"),
        value("fy_n", "N", "Ground reaction force, lab Y (left)"),
        value("fz_n", "N", "Ground reaction force, lab Z (up)"),
        value("mx_nm", "N m", "Moment of the ground reaction about the lab origin, X"),
        value("my_nm", "N m", "Moment of the ground reaction about the lab origin, Y"),
        value("mz_nm", "N m", "Moment of the ground reaction about the lab origin, Z"),
        value("cop_x_m", "m", "Centre of pressure, lab X (null when unloaded)"),
        value("cop_y_m", "m", "Centre of pressure, lab Y (null when unloaded)"),
        value("cop_z_m", "m", "Centre of pressure, lab Z (null when unloaded)"),
        value("tz_nm", "N m", "Free moment about the vertical through the centre of pressure"),
    ],
    open: false,
};

pub static MARKERS: TableSchema = TableSchema {
    name: "markers",
    version: 1,
    layout: Layout::Long,
    description: "Marker trajectories, one row per marker and frame, in the lab frame.",
    conventions: "Positions in metres in the lab frame of the recording (C3D files: as the \
                  capture system defined it, usually Z up). A marker that was not seen in a frame \
                  (negative C3D residual) has null coordinates and residual (a gap), never zeros. \
                  `residual` is in metres (field metadata), named as in the import contract.",
    columns: &[
        SUBJECT,
        TRIAL,
        key("marker", "Marker label as in the recording"),
        index("frame", "Video frame number, 0-based"),
        TIME,
        value("x_m", "m", "Position, lab X"),
        value("y_m", "m", "Position, lab Y"),
        value("z_m", "m", "Position, lab Z (up)"),
        value("residual", "m", "Reconstruction residual, metres (null where the marker is invalid)"),
    ],
    open: false,
};

pub static ANALOGS: TableSchema = TableSchema {
    name: "analogs",
    version: 1,
    layout: Layout::Long,
    description: "Analog channels (force-plate channels, EMG, ...), one row per channel and sample.",
    conventions: "`value` is the scaled value, (raw − ANALOG:OFFSET)·ANALOG:SCALE·ANALOG:GEN_SCALE, \
                  in the channel's own unit, which is in `unit` and in the key-value metadata \
                  `stance.channel_units` (JSON: channel → unit). Not converted to SI: channels \
                  hold volts, newtons or N·mm as the system recorded them.",
    columns: &[
        SUBJECT,
        TRIAL,
        key("channel", "Analog channel label (ANALOG:LABELS)"),
        Column { unit: "", ..key("unit", "The channel's unit (ANALOG:UNITS)") },
        index("sample", "Analog sample number, 0-based"),
        TIME,
        value("value", "(unit)", "Scaled value in the channel's unit"),
    ],
    open: false,
};

pub static EVENTS: TableSchema = TableSchema {
    name: "events",
    version: 1,
    layout: Layout::Summary,
    description: "Events of a trial: those the C3D file carries (EVENT group or header), then each force plate's \
                  contacts detected by stance-import on the unfiltered vertical force.",
    conventions: "time_s is from the first frame of the recording, like every time column. `source` says where \
                  an event came from: `EVENT` (parameter group), `header`, or `force` — a `Force On` where the \
                  plate's unfiltered Fz first stays above the threshold (10 N by default, held for 10 ms) and a \
                  `Force Off` where it first stays at or below it, context `Plate N`. Initial contact is the \
                  landing plate's `Force On`: on the 20 Hz-filtered force the threshold is crossed several \
                  milliseconds early. A contact under way at the first sample has no `Force On`.",
    columns: &[
        SUBJECT,
        TRIAL,
        key("label", "Event label, e.g. `Foot Strike` (from the file) or `Force On` / `Force Off` (detected)"),
        key("context", "Context, e.g. `Left` or `Right`, `Plate 1` for a detected event (empty when none)"),
        TIME,
        key("description", "Event description (empty when none); a detected event's states its rule"),
        key("source", "`EVENT` (parameter group), `header` or `force` (detected on the unfiltered force)"),
    ],
    open: false,
};

pub static TRIAL_INFO: TableSchema = TableSchema {
    name: "trial",
    version: 1,
    layout: Layout::Summary,
    description: "One row per imported recording: what it holds and every inconsistency read around.",
    conventions: "Rates in Hz. `warnings` holds each warning on its own line (empty when none); \
                  `n_warnings` counts them.",
    columns: &[
        SUBJECT,
        TRIAL,
        key("file", "The recording as given to stance-import"),
        key("file_blake3", "BLAKE3 of the file's content"),
        key("processor", "C3D processor format: Intel, DEC or SGI/MIPS"),
        key("storage", "`integer` or `float`"),
        key("manufacturer", "MANUFACTURER:COMPANY, SOFTWARE and VERSION_LABEL"),
        key("point_units", "POINT:UNITS as stored (coordinates are converted to metres)"),
        scalar("point_rate_hz", "Hz", "Marker frame rate"),
        scalar("analog_rate_hz", "Hz", "Analog sample rate"),
        count("first_frame", "First frame number (1-based, header)"),
        count("frames", "Frames read"),
        count("markers", "Points per frame"),
        count("analog_channels", "Analog channels"),
        count("analog_samples", "Samples per analog channel"),
        count("force_plates", "Force platforms"),
        key("plate_types", "FORCE_PLATFORM:TYPE of each plate, space-separated"),
        count("n_warnings", "Number of warnings"),
        key("warnings", "Every warning, one per line"),
    ],
    open: false,
};

pub static DESCRIBE: TableSchema = TableSchema {
    name: "describe",
    version: 1,
    layout: Layout::Summary,
    description: "Descriptive statistics of every value column of a set of tables, one row per \
                  subject, trial, series and variable (`stance-stats describe`).",
    conventions: "`sd` is the sample standard deviation (n − 1). `time_of_max_s` is the time of \
                  the first maximum. Nulls are excluded and counted in `n_missing`. The unit of \
                  mean, sd, min and max is the variable's unit, given in `unit`.",
    columns: &[
        SUBJECT,
        TRIAL,
        key("table", "Schema name of the source table"),
        Column { nullable: true, ..key("series", "Other key values of the series (e.g. marker or plate), `k=v;...`") },
        key("variable", "Source column"),
        Column { unit: "", ..key("unit", "Unit of the source column") },
        count("n", "Number of non-null samples"),
        count("n_missing", "Number of null samples"),
        value("mean", "(unit)", "Mean"),
        value("sd", "(unit)", "Sample standard deviation"),
        value("min", "(unit)", "Minimum"),
        value("max", "(unit)", "Maximum"),
        value("time_of_max_s", "s", "Time of the first maximum"),
    ],
    open: false,
};

pub static RESIDUALS: TableSchema = TableSchema {
    name: "residual_analysis",
    version: 1,
    layout: Layout::Summary,
    description: "Winter's residual analysis: the low-pass cutoff chosen for each series and column \
                  (`stance-filter --residuals`, used by `--lowpass auto`).",
    conventions: "noise_rms is the intercept at 0 Hz of the line fitted to the residual at cutoffs \
                  ≥ 0.25·fs (the noise amplitude, in the column's unit, see `unit`); \
                  chosen_cutoff_hz is where the residual first falls to it (null if never). \
                  Grid 0.5 Hz to 0.45·fs in 0.5 Hz steps; zero-lag Butterworth of `order`.",
    columns: &[
        SUBJECT,
        TRIAL,
        key("table", "Schema name of the filtered table"),
        Column { nullable: true, ..key("series", "Other key values of the series (e.g. marker), `k=v;...`") },
        key("column", "The filtered column"),
        Column { unit: "", ..key("unit", "Unit of the column") },
        value("chosen_cutoff_hz", "Hz", "Cutoff where the residual meets the noise level"),
        value("noise_rms", "(unit)", "Noise amplitude: intercept of the noise line"),
        value("noise_slope", "(unit)/Hz", "Slope of the noise line"),
        value("sample_rate_hz", "Hz", "Sample rate of the series"),
        count("order", "Order of the Butterworth design (run both ways)"),
    ],
    open: false,
};

pub static EMG: TableSchema = TableSchema {
    name: "emg",
    version: 1,
    layout: Layout::Long,
    description: "EMG-driven muscle activation per muscle and analog sample (`stance-emg`).",
    conventions: "`envelope` is the linear envelope in the channel's unit (`unit`); `excitation` \
                  is the envelope divided by the muscle's MVC reference (dimensionless, 1 = MVC); \
                  `neural_activation` is u(t) of Xu et al. 2024 eq. 1 and `activation` a(t) of eq. 2. \
                  Time as in the source analogs table.",
    columns: &[
        SUBJECT,
        TRIAL,
        key("muscle", "Muscle name, as mapped in pipeline.toml"),
        key("channel", "The analog channel it was recorded on"),
        Column { unit: "", ..key("unit", "Unit of the channel (and of `envelope`)") },
        index("sample", "Analog sample number, 0-based"),
        TIME,
        value("envelope", "(unit)", "Linear envelope: band-passed, rectified, low-passed"),
        value("excitation", "1", "Envelope normalised by the MVC reference, e(t)"),
        value("neural_activation", "1", "Neural activation u(t), Xu et al. 2024 eq. 1"),
        value("activation", "1", "Muscle activation a(t), Xu et al. 2024 eq. 2"),
    ],
    open: false,
};

pub static EMG_PHASE: TableSchema = TableSchema {
    name: "emg_phase",
    version: 1,
    layout: Layout::Long,
    description: "The `emg` signals time-normalised to 101 points (0–100 %) of a phase between two events.",
    conventions: "Linear interpolation at 0, 1, …, 100 % of the phase; `from_event` and `to_event` \
                  name the events (label, and context when given) that bound it.",
    columns: &[
        SUBJECT,
        TRIAL,
        key("muscle", "Muscle name"),
        key("from_event", "Event starting the phase"),
        key("to_event", "Event ending the phase"),
        index("percent", "Percent of the phase, 0–100"),
        value("envelope", "(unit)", "Linear envelope"),
        value("excitation", "1", "Normalised excitation e"),
        value("neural_activation", "1", "Neural activation u"),
        value("activation", "1", "Muscle activation a"),
    ],
    open: false,
};

/// The joint angles of `joint_angles`, shared by the tables that carry them.
const JOINT_ANGLE_VALUES: [Column; 9] = [
    value("hip_flexion_deg", "deg", "Hip flexion (+) / extension (−)"),
    value("hip_adduction_deg", "deg", "Hip adduction (+) / abduction (−)"),
    value("hip_internal_rotation_deg", "deg", "Hip internal (+) / external (−) rotation"),
    value("knee_flexion_deg", "deg", "Knee flexion (+) / extension (−)"),
    value("knee_adduction_deg", "deg", "Knee adduction, varus (+) / abduction, valgus (−)"),
    value("knee_internal_rotation_deg", "deg", "Knee (tibial) internal (+) / external (−) rotation"),
    value("ankle_dorsiflexion_deg", "deg", "Ankle dorsiflexion (+) / plantarflexion (−)"),
    value("ankle_inversion_deg", "deg", "Ankle inversion (+) / eversion (−)"),
    value("ankle_internal_rotation_deg", "deg", "Ankle internal rotation, adduction (+) / external (−)"),
];

/// The internal loads and powers of `joint_kinetics`, shared likewise.
const JOINT_KINETIC_VALUES: [Column; 24] = [
    value("hip_moment_x_nm_kg", "N m/kg", "Hip internal moment, distal segment X axis, per kg"),
    value("hip_moment_y_nm_kg", "N m/kg", "Hip internal moment, distal segment Y axis, per kg"),
    value("hip_moment_z_nm_kg", "N m/kg", "Hip internal moment, distal segment Z axis, per kg"),
    value("hip_force_x_n_kg", "N/kg", "Hip internal force, distal segment X axis, per kg"),
    value("hip_force_y_n_kg", "N/kg", "Hip internal force, distal segment Y axis, per kg"),
    value("hip_force_z_n_kg", "N/kg", "Hip internal force, distal segment Z axis, per kg"),
    value("hip_power_w_kg", "W/kg", "Hip power M·(ω_distal − ω_proximal), per kg"),
    value("hip_sagittal_power_w_kg", "W/kg", "Hip power about the distal segment's Z (flexion) axis, per kg"),
    value("knee_moment_x_nm_kg", "N m/kg", "Knee internal moment, distal segment X axis, per kg"),
    value("knee_moment_y_nm_kg", "N m/kg", "Knee internal moment, distal segment Y axis, per kg"),
    value("knee_moment_z_nm_kg", "N m/kg", "Knee internal moment, distal segment Z axis, per kg"),
    value("knee_force_x_n_kg", "N/kg", "Knee internal force, distal segment X axis, per kg"),
    value("knee_force_y_n_kg", "N/kg", "Knee internal force, distal segment Y axis, per kg"),
    value("knee_force_z_n_kg", "N/kg", "Knee internal force, distal segment Z axis, per kg"),
    value("knee_power_w_kg", "W/kg", "Knee power M·(ω_distal − ω_proximal), per kg"),
    value("knee_sagittal_power_w_kg", "W/kg", "Knee power about the distal segment's Z (flexion) axis, per kg"),
    value("ankle_moment_x_nm_kg", "N m/kg", "Ankle internal moment, distal segment X axis, per kg"),
    value("ankle_moment_y_nm_kg", "N m/kg", "Ankle internal moment, distal segment Y axis, per kg"),
    value("ankle_moment_z_nm_kg", "N m/kg", "Ankle internal moment, distal segment Z axis, per kg"),
    value("ankle_force_x_n_kg", "N/kg", "Ankle internal force, distal segment X axis, per kg"),
    value("ankle_force_y_n_kg", "N/kg", "Ankle internal force, distal segment Y axis, per kg"),
    value("ankle_force_z_n_kg", "N/kg", "Ankle internal force, distal segment Z axis, per kg"),
    value("ankle_power_w_kg", "W/kg", "Ankle power M·(ω_distal − ω_proximal), per kg"),
    value("ankle_sagittal_power_w_kg", "W/kg", "Ankle power about the distal segment's Z (flexion) axis, per kg"),
];

/// The concatenation of column lists as one array of `N` (a compile-time
/// error when the lengths do not add up to `N`).
const fn columns<const N: usize>(parts: &[&[Column]]) -> [Column; N] {
    let mut out = [TIME; N];
    let (mut i, mut p) = (0, 0);
    while p < parts.len() {
        let mut k = 0;
        while k < parts[p].len() {
            out[i] = parts[p][k];
            i += 1;
            k += 1;
        }
        p += 1;
    }
    assert!(i == N, "column lists do not add up to N");
    out
}

/// Per frame and side: each segment's anatomical frame and the joint
/// centres and landmarks the later stages use.
const SEGMENT_POSE_VALUES: [Column; 66] = [
    value("pelvis_origin_x_m", "m", "Origin of the pelvis (origin mid-ASIS), lab x"),
    value("pelvis_origin_y_m", "m", "Origin of the pelvis (origin mid-ASIS), lab y"),
    value("pelvis_origin_z_m", "m", "Origin of the pelvis (origin mid-ASIS), lab z"),
    value("pelvis_x_axis_x", "1", "The pelvis's X axis, lab x component"),
    value("pelvis_x_axis_y", "1", "The pelvis's X axis, lab y component"),
    value("pelvis_x_axis_z", "1", "The pelvis's X axis, lab z component"),
    value("pelvis_y_axis_x", "1", "The pelvis's Y axis, lab x component"),
    value("pelvis_y_axis_y", "1", "The pelvis's Y axis, lab y component"),
    value("pelvis_y_axis_z", "1", "The pelvis's Y axis, lab z component"),
    value("pelvis_z_axis_x", "1", "The pelvis's Z axis, lab x component"),
    value("pelvis_z_axis_y", "1", "The pelvis's Z axis, lab y component"),
    value("pelvis_z_axis_z", "1", "The pelvis's Z axis, lab z component"),
    value("thigh_origin_x_m", "m", "Origin of the thigh (origin the hip centre), lab x"),
    value("thigh_origin_y_m", "m", "Origin of the thigh (origin the hip centre), lab y"),
    value("thigh_origin_z_m", "m", "Origin of the thigh (origin the hip centre), lab z"),
    value("thigh_x_axis_x", "1", "The thigh's X axis, lab x component"),
    value("thigh_x_axis_y", "1", "The thigh's X axis, lab y component"),
    value("thigh_x_axis_z", "1", "The thigh's X axis, lab z component"),
    value("thigh_y_axis_x", "1", "The thigh's Y axis, lab x component"),
    value("thigh_y_axis_y", "1", "The thigh's Y axis, lab y component"),
    value("thigh_y_axis_z", "1", "The thigh's Y axis, lab z component"),
    value("thigh_z_axis_x", "1", "The thigh's Z axis, lab x component"),
    value("thigh_z_axis_y", "1", "The thigh's Z axis, lab y component"),
    value("thigh_z_axis_z", "1", "The thigh's Z axis, lab z component"),
    value("shank_origin_x_m", "m", "Origin of the shank (origin the ankle centre), lab x"),
    value("shank_origin_y_m", "m", "Origin of the shank (origin the ankle centre), lab y"),
    value("shank_origin_z_m", "m", "Origin of the shank (origin the ankle centre), lab z"),
    value("shank_x_axis_x", "1", "The shank's X axis, lab x component"),
    value("shank_x_axis_y", "1", "The shank's X axis, lab y component"),
    value("shank_x_axis_z", "1", "The shank's X axis, lab z component"),
    value("shank_y_axis_x", "1", "The shank's Y axis, lab x component"),
    value("shank_y_axis_y", "1", "The shank's Y axis, lab y component"),
    value("shank_y_axis_z", "1", "The shank's Y axis, lab z component"),
    value("shank_z_axis_x", "1", "The shank's Z axis, lab x component"),
    value("shank_z_axis_y", "1", "The shank's Z axis, lab y component"),
    value("shank_z_axis_z", "1", "The shank's Z axis, lab z component"),
    value("foot_origin_x_m", "m", "Origin of the foot (origin the heel), lab x"),
    value("foot_origin_y_m", "m", "Origin of the foot (origin the heel), lab y"),
    value("foot_origin_z_m", "m", "Origin of the foot (origin the heel), lab z"),
    value("foot_x_axis_x", "1", "The foot's X axis, lab x component"),
    value("foot_x_axis_y", "1", "The foot's X axis, lab y component"),
    value("foot_x_axis_z", "1", "The foot's X axis, lab z component"),
    value("foot_y_axis_x", "1", "The foot's Y axis, lab x component"),
    value("foot_y_axis_y", "1", "The foot's Y axis, lab y component"),
    value("foot_y_axis_z", "1", "The foot's Y axis, lab z component"),
    value("foot_z_axis_x", "1", "The foot's Z axis, lab x component"),
    value("foot_z_axis_y", "1", "The foot's Z axis, lab y component"),
    value("foot_z_axis_z", "1", "The foot's Z axis, lab z component"),
    value("hip_centre_x_m", "m", "Hip joint centre (Harrington 2007, carried by the thigh), lab x"),
    value("hip_centre_y_m", "m", "Hip joint centre (Harrington 2007, carried by the thigh), lab y"),
    value("hip_centre_z_m", "m", "Hip joint centre (Harrington 2007, carried by the thigh), lab z"),
    value("knee_centre_x_m", "m", "Knee joint centre as the thigh carries it (femoral), lab x"),
    value("knee_centre_y_m", "m", "Knee joint centre as the thigh carries it (femoral), lab y"),
    value("knee_centre_z_m", "m", "Knee joint centre as the thigh carries it (femoral), lab z"),
    value("tibial_knee_centre_x_m", "m", "Knee joint centre as the shank carries it (tibial), lab x"),
    value("tibial_knee_centre_y_m", "m", "Knee joint centre as the shank carries it (tibial), lab y"),
    value("tibial_knee_centre_z_m", "m", "Knee joint centre as the shank carries it (tibial), lab z"),
    value("ankle_centre_x_m", "m", "Ankle joint centre (malleoli midpoint, carried by the shank), lab x"),
    value("ankle_centre_y_m", "m", "Ankle joint centre (malleoli midpoint, carried by the shank), lab y"),
    value("ankle_centre_z_m", "m", "Ankle joint centre (malleoli midpoint, carried by the shank), lab z"),
    value("heel_x_m", "m", "Heel landmark, lab x"),
    value("heel_y_m", "m", "Heel landmark, lab y"),
    value("heel_z_m", "m", "Heel landmark, lab z"),
    value("toe_x_m", "m", "Toe landmark, lab x"),
    value("toe_y_m", "m", "Toe landmark, lab y"),
    value("toe_z_m", "m", "Toe landmark, lab z"),
];

pub static SEGMENT_POSES: TableSchema = TableSchema {
    name: "segment_poses",
    version: 1,
    layout: Layout::Wide,
    description: "Each segment's anatomical frame and the joint centres per side and frame \
                  (`stance-kinematics run`), from the subject model and the trial's markers: \
                  computed once per trial, read by the joint angles, inverse dynamics and ACL \
                  stages.",
    conventions: "Lab frame of the recording, metres. ISB anatomical frames (Wu et al. 2002): X \
                  anterior, Y superior (along the segment), Z to the right on both sides; \
                  `thigh_x_axis_y` is the lab y component of the thigh's X axis, so the three \
                  `{segment}_{X}_axis_*` triples are the columns of the segment's rotation from \
                  its axes to the lab's. The pelvis appears on each side's rows. Null where a \
                  segment of that side is not tracked in the frame. `time_s` is the markers \
                  table's time of the frame.",
    columns: &columns::<71>(&[
        &[SUBJECT, TRIAL, key("side", "`R` or `L`"), index("frame", "Video frame number, 0-based"), TIME],
        &SEGMENT_POSE_VALUES,
    ]),
    open: false,
};

pub static SUBJECT_MODEL: TableSchema = TableSchema {
    name: "subject_model",
    version: 1,
    layout: Layout::Long,
    description: "A subject's static calibration (`stance-kinematics calibrate`): per segment its \
                  tracking markers and anatomical landmarks in the segment's technical frame, \
                  the CAST model every later trial of the subject is tracked with.",
    conventions: "One row per segment, role and point. The technical frame of a segment has \
                  its origin at the static mean of its tracking markers and the lab's axes in \
                  the static trial. `tracking` rows are the cluster in its fitting order \
                  (`@hip_centre`, `@knee_centre`, `@ankle_centre`: a joint centre the proximal \
                  segment carries, as Plug-in Gait's chain-tracked segments); `landmark` rows \
                  are the anatomical points (hip centre by Harrington 2007; knee and ankle \
                  centres at the epicondyles' and malleoli's midpoints or by the chord \
                  function). Segments: `pelvis`, `right_thigh`, `right_shank`, `right_foot` and \
                  the left ones where calibrated.",
    columns: &[
        SUBJECT,
        key("trial", "The static trial the model was calibrated from"),
        key("segment", "`pelvis`, `right_thigh`, `right_shank`, `right_foot`, `left_…`"),
        key("role", "`tracking` (a cluster marker) or `landmark` (an anatomical point)"),
        key("point", "The marker label (tracking) or the landmark's name"),
        index("order", "Position in the segment's tracking cluster (landmarks: in name order)"),
        value("x_m", "m", "Position in the segment's technical frame, x"),
        value("y_m", "m", "Position in the segment's technical frame, y"),
        value("z_m", "m", "Position in the segment's technical frame, z"),
    ],
    open: false,
};

pub static SEGMENT_PARAMETERS: TableSchema = TableSchema {
    name: "segment_parameters",
    version: 2,
    layout: Layout::Summary,
    description: "The leg segments' inertial parameters and definitions from the static \
                  calibration (`stance-kinematics calibrate`): lengths between the segment's \
                  endpoints and de Leva's (1996) fractions for the subject's sex.",
    conventions: "Thigh hip centre → knee centre, shank knee centre → ankle centre (de Leva's \
                  KJC–AJC shank), foot heel → toe, each length between the static calibration's \
                  points; a measured foot length (`--measurement foot_length=METRES`, heel to \
                  the tip of the longest toe as de Leva's foot) replaces the foot's. Mass as a \
                  fraction of body mass (the body mass is the inverse dynamics'); centre of mass \
                  as a fraction of the length from the proximal endpoint, along the endpoints' \
                  line; radii of gyration as fractions of the length about the medio-lateral \
                  (de Leva's sagittal), the third (transverse) and the long axes — the long axis \
                  is Y for thigh and shank, X (heel → metatarsal heads) for the foot.",
    columns: &[
        SUBJECT,
        key("trial", "The static trial the parameters were calibrated from"),
        key("side", "`R` or `L`"),
        key("segment", "`thigh`, `shank` or `foot`"),
        key("sex", "`F` or `M`: which of de Leva's tables"),
        key("proximal", "The proximal endpoint"),
        key("distal", "The distal endpoint"),
        key(
            "mediolateral_axis",
            "Where the segment's Z axis comes from in each frame: `landmarks` (its own), or `shank` (a Plug-in Gait foot)",
        ),
        scalar("length_m", "m", "Static distance between the endpoints, or the foot's measured length"),
        key(
            "length_source",
            "`landmarks` (the static calibration's endpoints) or, for a foot, `measurement` (the `foot_length` subject measurement)",
        ),
        scalar("mass_fraction", "1", "Segment mass / body mass"),
        scalar("com_fraction", "1", "Centre of mass from the proximal endpoint / length"),
        scalar("rg_sagittal", "1", "Radius of gyration about the medio-lateral axis / length"),
        scalar(
            "rg_transverse",
            "1",
            "Radius of gyration about the axis perpendicular to the long and medio-lateral axes (thigh, shank: antero-posterior; foot: vertical) / length",
        ),
        scalar("rg_longitudinal", "1", "Radius of gyration about the long axis / length"),
    ],
    open: false,
};

pub static JOINT_ANGLES: TableSchema = TableSchema {
    name: "joint_angles",
    version: 1,
    layout: Layout::Wide,
    description: "Hip, knee and ankle angles per side and frame, by the joint coordinate system \
                  (`stance-kinematics`).",
    conventions: "Grood & Suntay (1983) joint coordinate system on ISB segment axes (Wu et al. \
                  2002): flexion about the proximal segment's medio-lateral axis, adduction about \
                  the floating axis, internal rotation about the distal segment's long axis. \
                  Positive: hip flexion, adduction, internal rotation; knee flexion, adduction \
                  (varus), internal rotation; ankle dorsiflexion, inversion, internal rotation — \
                  on both sides (the left side's frontal and transverse angles are mirrored). \
                  Null where a segment is not tracked in that frame.",
    columns: &columns::<14>(&[
        &[SUBJECT, TRIAL, key("side", "`R` or `L`"), index("frame", "Video frame number, 0-based"), TIME],
        &JOINT_ANGLE_VALUES,
    ]),
    open: false,
};

/// The simulation model's 12 coordinates (McLean et al. 2008's degrees of
/// freedom), shared by `model_coordinates` and `synth_truth` (`q_` there).
const MODEL_COORDINATE_VALUES: [Column; 12] = [
    value("pelvis_x_m", "m", "Pelvis origin (the model's pelvis frame), lab X"),
    value("pelvis_y_m", "m", "Pelvis origin, lab Y"),
    value("pelvis_z_m", "m", "Pelvis origin, lab Z"),
    value("pelvis_somersault_deg", "deg", "Pelvis anterior (+) / posterior (−) tilt against upright, about its lateral axis"),
    value("pelvis_tilt_deg", "deg", "Pelvis list, right side down (+), about its forward axis"),
    value("pelvis_twist_deg", "deg", "Pelvis rotation, front turning left (+), about its long axis"),
    value("hip_flexion_deg", "deg", "Hip flexion (+), the model's first hip axis (Gait2392 Z)"),
    value("hip_adduction_deg", "deg", "Hip adduction (+), the model's second hip axis (X)"),
    value("hip_rotation_deg", "deg", "Hip internal (+) rotation, the model's third hip axis (Y)"),
    value("knee_flexion_deg", "deg", "Knee flexion (+) about the model's knee axis (Gait2392's knee_angle with its sign reversed)"),
    value("ankle_dorsiflexion_deg", "deg", "Talocrural dorsiflexion (+) about the model's oblique ankle axis"),
    value("subtalar_inversion_deg", "deg", "Subtalar inversion (+) about the model's oblique subtalar axis"),
];

pub static MODEL_COORDINATES: TableSchema = TableSchema {
    name: "model_coordinates",
    version: 1,
    layout: Layout::Wide,
    description: "The simulation model's own 12 coordinates per frame by inverse kinematics \
                  (`stance-sim ik`): the subject's scaled leg fitted to the markers by weighted \
                  least squares, with their rates and the fit's marker errors.",
    conventions: "The model (Gait2392's right leg as `stance-sim` simulates it) stands at zero \
                  joint coordinates in the standing trial, so the hip, knee, ankle and subtalar \
                  coordinates are normalised to standing (McLean et al. 2008). The pelvis's \
                  position and orientation are in the lab: upright (0, 0, 0) faces lab +X with \
                  lab +Z up; the angles are Gait2392's sequence (lateral, forward, long axis) \
                  and the quaternion [x, y, z, w] is the free joint's (exact; the angles are \
                  for reading). Rates are central differences of neighbouring frames; the \
                  pelvis's velocity is in the lab, its angular velocity in lab axes. Null where \
                  the frame has too few markers (three on the pelvis, two on each other segment).",
    columns: &columns::<36>(&[
        &[SUBJECT, TRIAL, key("side", "`R` (the simulation model's leg)"), index("frame", "Video frame number, 0-based"), TIME],
        &MODEL_COORDINATE_VALUES,
        &[
            value("pelvis_qx", "1", "Pelvis orientation quaternion, x (the free joint's, against the lab)"),
            value("pelvis_qy", "1", "Pelvis orientation quaternion, y"),
            value("pelvis_qz", "1", "Pelvis orientation quaternion, z"),
            value("pelvis_qw", "1", "Pelvis orientation quaternion, w"),
            value("pelvis_vx_m_s", "m/s", "Pelvis origin velocity, lab X"),
            value("pelvis_vy_m_s", "m/s", "Pelvis origin velocity, lab Y"),
            value("pelvis_vz_m_s", "m/s", "Pelvis origin velocity, lab Z"),
            value("pelvis_wx_deg_s", "deg/s", "Pelvis angular velocity, lab X"),
            value("pelvis_wy_deg_s", "deg/s", "Pelvis angular velocity, lab Y"),
            value("pelvis_wz_deg_s", "deg/s", "Pelvis angular velocity, lab Z"),
            value("hip_flexion_deg_s", "deg/s", "Rate of hip_flexion_deg"),
            value("hip_adduction_deg_s", "deg/s", "Rate of hip_adduction_deg"),
            value("hip_rotation_deg_s", "deg/s", "Rate of hip_rotation_deg"),
            value("knee_flexion_deg_s", "deg/s", "Rate of knee_flexion_deg"),
            value("ankle_dorsiflexion_deg_s", "deg/s", "Rate of ankle_dorsiflexion_deg"),
            value("subtalar_inversion_deg_s", "deg/s", "Rate of subtalar_inversion_deg"),
            value("rms_marker_error_m", "m", "Root mean square distance between the model's markers and the measured ones"),
            value("max_marker_error_m", "m", "Largest distance between a model marker and its measured one"),
            count("markers_used", "Markers in the fit (0 where the frame was not solved)"),
        ],
    ]),
    open: false,
};

pub static MARKER_ERRORS: TableSchema = TableSchema {
    name: "marker_errors",
    version: 1,
    layout: Layout::Long,
    description: "Per frame and marker, the distance between the inverse kinematics' model \
                  marker and the measured one (`stance-sim ik --out-errors`).",
    conventions: "Lab metres; null where the marker was not visible or the frame not solved.",
    columns: &[
        SUBJECT,
        TRIAL,
        key("marker", "Marker label"),
        key("segment", "The model body it rides on: pelvis, thigh, shank or foot"),
        index("frame", "Video frame number, 0-based"),
        TIME,
        value("error_m", "m", "Distance between the model's marker and the measured one"),
    ],
    open: false,
};

pub static JOINT_KINETICS: TableSchema = TableSchema {
    name: "joint_kinetics",
    version: 1,
    layout: Layout::Wide,
    description: "Inverse dynamics of the landing leg per frame (`stance-id`): internal joint \
                  moments and forces and joint powers, per kg of body mass.",
    conventions: "Internal loads: what the proximal segment applies on the distal one, moments \
                  about the joint centre, resolved in the distal segment's ISB axes (X anterior, \
                  Y proximal, Z to the right; hip → thigh, knee → shank, ankle → foot). Newton–Euler \
                  from the ground reaction up, de Leva 1996 segment parameters. Sagittal support \
                  moments: ankle plantarflexor = −ankle_moment_z, knee extensor = +knee_moment_z, \
                  hip extensor = −hip_moment_z. Power positive when the joint generates energy.",
    columns: &columns::<29>(&[
        &[SUBJECT, TRIAL, key("side", "`R` or `L`"), index("frame", "Video frame number, 0-based"), TIME],
        &JOINT_KINETIC_VALUES,
    ]),
    open: false,
};

pub static LANDING_METRICS: TableSchema = TableSchema {
    name: "landing_metrics",
    version: 3,
    layout: Layout::Summary,
    description: "One row per landing: Xu et al. 2024's outcome variables from the inverse dynamics \
                  (`stance-id`). The ACL stage's peaks are in `acl_metrics`; the statistics \
                  stages and `stance export` join the two on subject, trial and side.",
    conventions: "Landing phase from initial contact (landing plate vertical force > 10 N) to the \
                  maximum knee flexion within 1 s. Energies are the negative sagittal work, \
                  reported positive. Moments are internal, per kg; the knee valgus moment is the \
                  external valgus moment, i.e. the internal adduction (varus) moment.",
    columns: &[
        SUBJECT,
        TRIAL,
        key("side", "Landing side, `R` or `L`"),
        value("ic_time_s", "s", "Initial contact: the landing plate's Force On event (unfiltered vertical force above 10 N)"),
        value("landing_end_time_s", "s", "End of the landing phase: maximum knee flexion"),
        value("aica_deg", "deg", "Ankle plantarflexion at initial contact (plantarflexion positive)"),
        value("arom_deg", "deg", "Ankle sagittal range of motion over the landing phase"),
        value("pvgrf_n_kg", "N/kg", "Peak vertical ground reaction force, per kg"),
        value("ted_j_kg", "J/kg", "Total energy dissipation: ankle + knee + hip"),
        value("ankle_energy_j_kg", "J/kg", "Ankle energy dissipation (negative sagittal work, as a positive number)"),
        value("knee_energy_j_kg", "J/kg", "Knee energy dissipation"),
        value("hip_energy_j_kg", "J/kg", "Hip energy dissipation"),
        value("positive_work_j_kg", "J/kg", "Positive sagittal work of the three joints"),
        value("peak_ankle_sagittal_moment_nm_kg", "N m/kg", "Peak ankle plantarflexor moment (internal)"),
        value("peak_knee_sagittal_moment_nm_kg", "N m/kg", "Peak knee extensor moment (internal)"),
        value("peak_hip_sagittal_moment_nm_kg", "N m/kg", "Peak hip extensor moment (internal)"),
        value("paia_deg", "deg", "Peak ankle inversion angle"),
        value("paim_nm_kg", "N m/kg", "Peak ankle inversion moment (internal)"),
        value("peak_knee_valgus_moment_nm_kg", "N m/kg", "Peak external knee valgus moment (= internal adduction moment)"),
        value("peak_knee_flexion_deg", "deg", "Peak knee flexion"),
        value("body_mass_kg", "kg", "Body mass used for normalisation"),
        value(
            "com_energy_loss_j_kg",
            "J/kg",
            "Loss of potential + kinetic energy of the pelvis centre (proxy for the body's centre of mass) over the landing phase",
        ),
        value("energy_balance_ratio", "1", "TED / com_energy_loss: the share of the body's energy loss the leg's joints absorb"),
    ],
    open: false,
};

pub static ACL_METRICS: TableSchema = TableSchema {
    name: "acl_metrics",
    version: 1,
    layout: Layout::Summary,
    description: "One row per landing: the ACL stage's peaks and injury flags (`stance-acl run`), \
                  joined with `landing_metrics` on subject, trial and side by the statistics \
                  stages and `stance export`.",
    conventions: "Peak force and strains over the landing phase of `landing_metrics` (initial \
                  contact to peak knee flexion); peak loads over the injury window from initial \
                  contact (100 ms by default). Anterior shear and valgus moment are external \
                  loads in the tibial frame with McLean et al. 2008's signs (see the `acl` table).",
    columns: &[
        SUBJECT,
        TRIAL,
        key("side", "Landing side, `R` or `L`"),
        value("paf_n", "N", "Peak ACL force (both bundles) over the landing phase"),
        value("paf_n_kg", "N/kg", "Peak ACL force per kg"),
        value("peak_acl_strain", "1", "Peak strain of either ACL bundle over the landing phase"),
        value("peak_am_strain", "1", "Peak anteromedial bundle strain over the landing phase"),
        value("peak_pl_strain", "1", "Peak posterolateral bundle strain over the landing phase"),
        value("peak_anterior_shear_n", "N", "Peak anterior tibial shear (drawer) over the injury window from initial contact"),
        value("peak_valgus_moment_nm", "N m", "Peak external knee valgus moment over the injury window"),
        flag("acl_injury_anterior_shear", "Peak anterior shear above its threshold (McLean et al. 2008: 2000 N)"),
        flag("acl_injury_valgus", "Peak valgus moment above its threshold (McLean et al. 2008: 125 N m)"),
    ],
    open: false,
};

pub static NORMALITY: TableSchema = TableSchema {
    name: "normality",
    version: 1,
    layout: Layout::Summary,
    description: "Normality of each numeric variable (`stance-stats normality`): Shapiro–Wilk and \
                  Kolmogorov–Smirnov with the Lilliefors correction, as SPSS reports them.",
    conventions: "Missing values dropped per variable. Shapiro–Wilk by algorithm AS R94 (Royston \
                  1995). Lilliefors P by the Dallal & Wilkinson (1986) approximation, calibrated \
                  for P ≤ 0.1: above it P is reported as 0.1 with `lilliefors_p_is_lower_bound`. \
                  Skewness and kurtosis (excess) are the bias-corrected G1 and G2 (SPSS).",
    columns: &[
        key("variable", "The variable tested"),
        key("unit", "Its unit"),
        count("n", "Values used"),
        value("mean", "", "Mean, in the variable's unit"),
        value("sd", "", "Standard deviation (n − 1), in the variable's unit"),
        value("skewness", "1", "Skewness G1"),
        value("kurtosis", "1", "Excess kurtosis G2"),
        value("shapiro_w", "1", "Shapiro–Wilk W"),
        value("shapiro_p", "1", "Shapiro–Wilk P"),
        value("ks_d", "1", "Kolmogorov–Smirnov D against the fitted normal"),
        value("lilliefors_p", "1", "Lilliefors-corrected P of D"),
        flag("lilliefors_p_is_lower_bound", "P is at least `lilliefors_p` (the approximation's limit)"),
    ],
    open: false,
};

pub static CORRELATIONS: TableSchema = TableSchema {
    name: "correlations",
    version: 1,
    layout: Layout::Summary,
    description: "Pearson correlation of every numeric variable with each predictor \
                  (`stance-stats correlate`): Xu et al. 2024's Table.",
    conventions: "Complete pairs only (n per row). P two-sided from Student's t with n − 2 df; 95 % \
                  CI by Fisher's z, tanh(atanh r ± 1.95996/√(n − 3)); the least-squares line \
                  variable = intercept + slope·predictor, in the variables' units.",
    columns: &[
        key("variable", "The outcome variable"),
        key("variable_unit", "Its unit (of slope's numerator, intercept, mean, SD)"),
        key("predictor", "The predictor"),
        key("predictor_unit", "Its unit"),
        count("n", "Complete pairs"),
        value("r", "1", "Pearson's r"),
        value("r2", "1", "r²"),
        value("p", "1", "Two-sided P"),
        value("ci_low", "1", "95 % CI of r, lower"),
        value("ci_high", "1", "95 % CI of r, upper"),
        value("slope", "", "Slope of the line (variable unit per predictor unit)"),
        value("intercept", "", "Intercept of the line (variable unit)"),
        value("variable_mean", "", "Mean of the variable over the pairs"),
        value("variable_sd", "", "SD (n − 1) of the variable over the pairs"),
        value("predictor_mean", "", "Mean of the predictor over the pairs"),
        value("predictor_sd", "", "SD (n − 1) of the predictor over the pairs"),
    ],
    open: false,
};

pub static GROUP_COMPARISON: TableSchema = TableSchema {
    name: "group_comparison",
    version: 1,
    layout: Layout::Long,
    description: "One-way ANOVA of every numeric variable across the groups of a column \
                  (`stance-stats compare`), one row per variable and group: McLean et al. 2008's Table 2.",
    conventions: "Missing values dropped per variable. The test columns repeat on each group's \
                  row. Bonferroni alpha = 0.05 / (variables tested). For two groups: Cohen's d = \
                  (mean₁ − mean₂)/s_pooled, Hedges' g = d·(1 − 3/(4N − 9)), and the effect size r = \
                  t/√(t² + N − 2) of the pooled two-sample t (Rosenthal 1991); groups in sorted order.",
    columns: &[
        key("variable", "The variable compared"),
        key("unit", "Its unit (of mean and SD)"),
        key("group", "The group's value of the grouping column"),
        count("n", "Values in the group"),
        value("mean", "", "Group mean, in the variable's unit"),
        value("sd", "", "Group SD (n − 1)"),
        value("f", "1", "F statistic"),
        value("df_between", "1", "Degrees of freedom between groups"),
        value("df_within", "1", "Degrees of freedom within groups"),
        value("p", "1", "P of F"),
        value("alpha_bonferroni", "1", "0.05 divided by the number of variables tested"),
        flag("significant", "p < alpha_bonferroni"),
        value("eta2", "1", "η² = SS_between / SS_total"),
        value("cohen_d", "1", "Cohen's d (two groups)"),
        value("hedges_g", "1", "Hedges' g (two groups)"),
        value("effect_r", "1", "Effect size r (two groups)"),
    ],
    open: false,
};

pub static FRIEDMAN: TableSchema = TableSchema {
    name: "friedman",
    version: 1,
    layout: Layout::Long,
    description: "Friedman test of a value across conditions within blocks (`stance-stats \
                  friedman`), one row per condition: McLean et al. 2008's Fig. 4.",
    conventions: "Blocks with a missing condition are dropped (listwise). Ranks within each block, \
                  ties averaged; χ² tie-corrected, df = k − 1; Kendall's W = χ²/(n(k − 1)).",
    columns: &[
        key("condition", "The condition"),
        value("mean_rank", "1", "Mean rank of the condition over the blocks"),
        count("n_blocks", "Complete blocks"),
        value("chi2", "1", "Friedman χ²"),
        value("df", "1", "Degrees of freedom"),
        value("p", "1", "P of χ²"),
        value("kendall_w", "1", "Kendall's coefficient of concordance W"),
    ],
    open: false,
};

pub static PAIRWISE: TableSchema = TableSchema {
    name: "pairwise_wilcoxon",
    version: 1,
    layout: Layout::Summary,
    description: "Wilcoxon signed-rank follow-up of every pair of conditions with Holm's \
                  correction (`stance-stats friedman --out-pairwise`).",
    conventions: "Pairs of conditions within complete blocks; zero differences dropped; the exact \
                  null distribution for at most 50 pairs without a zero difference (SciPy's rule, \
                  tied ranks rounded conservatively), else the normal approximation with the \
                  tie-corrected variance and no continuity correction.",
    columns: &[
        key("condition_a", "First condition"),
        key("condition_b", "Second condition"),
        count("n", "Pairs with a non-zero difference"),
        value("statistic", "1", "min(W₊, W₋)"),
        value("p", "1", "Two-sided P"),
        value("p_holm", "1", "Holm-adjusted P across the pairs"),
        key("method", "`exact` or `normal`"),
    ],
    open: false,
};

pub static RISK: TableSchema = TableSchema {
    name: "injury_risk",
    version: 1,
    layout: Layout::Summary,
    description: "Xu et al. 2024's normalised injury risk against a predictor and the balanced value \
                  where two risks cross (`stance-stats risk`), one row per risk variable.",
    conventions: "Risk = (value − min)/(max − min) over the complete cases, fitted linearly \
                  against the predictor. Balanced value: where the first two risks' lines cross \
                  (an error when they do not cross in the predictor's range); balanced range: \
                  where the lines differ by at most `tolerance`, clipped to the data range.",
    columns: &[
        key("variable", "The risk variable"),
        key("variable_unit", "Its unit (of min and max)"),
        key("predictor", "The predictor"),
        key("predictor_unit", "Its unit (of the balanced value and range; slope per this unit)"),
        count("n", "Complete cases"),
        value("min", "", "Minimum of the variable (risk 0)"),
        value("max", "", "Maximum of the variable (risk 1)"),
        value("slope", "", "Slope of the normalised risk per predictor unit"),
        value("intercept", "1", "Intercept of the normalised risk"),
        value("r", "1", "Pearson's r of risk and predictor"),
        value("p", "1", "Two-sided P of r"),
        value("balanced_value", "", "Predictor value where the two risks cross"),
        value("balanced_risk", "1", "The normalised risk there"),
        value("balanced_low", "", "Balanced range, lower end"),
        value("balanced_high", "", "Balanced range, upper end"),
        value("tolerance", "1", "Tolerance on the normalised scale for the balanced range"),
    ],
    open: false,
};

pub static KNEE_MUSCLE_FORCES: TableSchema = TableSchema {
    name: "knee_muscle_forces",
    version: 1,
    layout: Layout::Wide,
    description: "Quadriceps and hamstring forces per frame (from simulation), for the anterior \
                  drawer of `stance-acl --muscle-forces`.",
    conventions: "Tensile forces, positive; frames as the trial's video frames.",
    columns: &[
        SUBJECT,
        TRIAL,
        key("side", "`R` or `L`"),
        index("frame", "Video frame number, 0-based"),
        TIME,
        value("quadriceps_force_n", "N", "Quadriceps (patellar tendon) force"),
        value("hamstrings_force_n", "N", "Hamstrings force"),
    ],
    open: false,
};

pub static SIM_STANCE: TableSchema = TableSchema {
    name: "sim_stance",
    version: 2,
    layout: Layout::Wide,
    description: "A simulated stance (`stance-sim run`) at 1 ms: McLean et al. 2008's twelve variables (ground \
                  reaction force, pelvis, hip, knee and ankle angles) and the knee loads in the \
                  tibial frame.",
    conventions: "World axes: x forward, y to the left, z up; GRF is the ground's force on the foot. \
                  Pelvis angles: its orientation against upright by Gait2392's sequence (somersault \
                  about the lateral axis, then tilt about the forward axis, then twist about the long \
                  axis). Joint angles are the model's coordinates in degrees: hip flexion, adduction, \
                  internal rotation; knee flexion; ankle dorsiflexion; subtalar inversion. Knee loads \
                  are the external loads on the joint from the femur–tibia wrench (the hinge's \
                  constraint moments included), in the tibia's axes, McLean et al. 2008's signs: anterior \
                  drawer (intersegmental; no tendon-angle curve for the muscles' part), extension, \
                  valgus, external rotation positive.",
    columns: &[
        SUBJECT,
        TRIAL,
        TIME,
        value("grf_x_n", "N", "Ground reaction force, forward"),
        value("grf_y_n", "N", "Ground reaction force, to the left"),
        value("grf_z_n", "N", "Ground reaction force, up"),
        value("cop_x_m", "m", "Centre of pressure, forward (null when unloaded)"),
        value("cop_y_m", "m", "Centre of pressure, to the left (null when unloaded)"),
        value("pelvis_somersault_deg", "deg", "Pelvis rotation about its lateral axis, anterior tilt (front down) +"),
        value("pelvis_tilt_deg", "deg", "Pelvis rotation about the forward axis (list), right side down +"),
        value("pelvis_twist_deg", "deg", "Pelvis rotation about its long axis, front turning to the left +"),
        value("hip_flexion_deg", "deg", "Hip flexion"),
        value("hip_adduction_deg", "deg", "Hip adduction"),
        value("hip_rotation_deg", "deg", "Hip internal rotation"),
        value("knee_flexion_deg", "deg", "Knee flexion"),
        value("ankle_dorsiflexion_deg", "deg", "Ankle (talocrural) dorsiflexion"),
        value("subtalar_inversion_deg", "deg", "Subtalar inversion (supination +, pronation −)"),
        value("anterior_drawer_n", "N", "External anterior tibial shear, intersegmental"),
        value("knee_extension_moment_nm", "N m", "External knee extension moment"),
        value("knee_valgus_moment_nm", "N m", "External knee valgus moment"),
        value("knee_external_rotation_moment_nm", "N m", "External knee external-rotation moment"),
        value("anterior_drawer_quadriceps_n", "N", "The quadriceps' pull on the tibia along the plateau, F_q·sin θ_PT (anterior +)"),
        value("anterior_drawer_hamstrings_n", "N", "The hamstrings' pull on the tibia along the plateau, −F_h·sin θ_H (anterior +)"),
        value("anterior_drawer_total_n", "N", "Anterior drawer on the knee's passive structures: intersegmental + quadriceps + hamstrings"),
    ],
    open: false,
};

/// The simulation's own coordinates in `synth_truth`.
const TRUTH_MODEL_COORDINATES: [Column; 12] = [
    value("q_pelvis_x_m", "m", "The simulation's own coordinate: `model_coordinates`' pelvis_x_m"),
    value("q_pelvis_y_m", "m", "The simulation's own coordinate: `model_coordinates`' pelvis_y_m"),
    value("q_pelvis_z_m", "m", "The simulation's own coordinate: `model_coordinates`' pelvis_z_m"),
    value("q_pelvis_somersault_deg", "deg", "The simulation's own coordinate: `model_coordinates`' pelvis_somersault_deg"),
    value("q_pelvis_tilt_deg", "deg", "The simulation's own coordinate: `model_coordinates`' pelvis_tilt_deg"),
    value("q_pelvis_twist_deg", "deg", "The simulation's own coordinate: `model_coordinates`' pelvis_twist_deg"),
    value("q_hip_flexion_deg", "deg", "The simulation's own coordinate: `model_coordinates`' hip_flexion_deg"),
    value("q_hip_adduction_deg", "deg", "The simulation's own coordinate: `model_coordinates`' hip_adduction_deg"),
    value("q_hip_rotation_deg", "deg", "The simulation's own coordinate: `model_coordinates`' hip_rotation_deg"),
    value("q_knee_flexion_deg", "deg", "The simulation's own coordinate: `model_coordinates`' knee_flexion_deg"),
    value("q_ankle_dorsiflexion_deg", "deg", "The simulation's own coordinate: `model_coordinates`' ankle_dorsiflexion_deg"),
    value("q_subtalar_inversion_deg", "deg", "The simulation's own coordinate: `model_coordinates`' subtalar_inversion_deg"),
];

pub static SYNTH_TRUTH: TableSchema = TableSchema {
    name: "synth_truth",
    version: 3,
    layout: Layout::Wide,
    description: "The truth behind a synthetic recording (`stance-sim synth`) at 1 kHz on the \
                  recording's clock: joint angles, internal joint moments, forces and powers, \
                  activations and excitations of the EMG muscles, ground reaction, knee loads and \
                  ACL bundle lengths.",
    conventions: "As `joint_angles` and `joint_kinetics`, computed from the simulated bodies \
                  (not by the measured chain): angles of the model's ISB anatomical frames (on its \
                  joint centres and body axes) by Grood & Suntay's floating axis; internal moments \
                  (proximal on distal) about the joint centres in the distal segment's anatomical \
                  axes, per kg of body mass, from the simulation's joint wrenches (muscles, \
                  controller and constraint). Lab axes: X forward, Y left, Z up; GRF is the \
                  ground's force on the foot. `contact` is 1 from initial contact on. The `q_` \
                  columns are the simulated model's own coordinates (the state the simulator \
                  integrated), in `model_coordinates`' units and signs, the pelvis position in \
                  the recording's lab.",
    columns: &columns::<70>(&[
        &[
            SUBJECT,
            TRIAL,
            index("sample", "Analog sample number (1 kHz), 0-based"),
            TIME,
            flag("contact", "1 from initial contact on (the simulated stance), 0 in flight"),
        ],
        &JOINT_ANGLE_VALUES,
        &JOINT_KINETIC_VALUES,
        &[
            value("activation_vastus_lateralis", "1", "Simulated activation of the muscle behind the EMG channel (0–1)"),
            value("excitation_vastus_lateralis", "1", "Simulated excitation (stimulation) of the muscle (0–1)"),
            value("activation_gastrocnemius", "1", "Simulated activation of the muscle behind the EMG channel (0–1)"),
            value("excitation_gastrocnemius", "1", "Simulated excitation (stimulation) of the muscle (0–1)"),
            value("activation_biceps_femoris", "1", "Simulated activation of the muscle behind the EMG channel (0–1)"),
            value("excitation_biceps_femoris", "1", "Simulated excitation (stimulation) of the muscle (0–1)"),
            value("activation_tibialis_anterior", "1", "Simulated activation of the muscle behind the EMG channel (0–1)"),
            value("excitation_tibialis_anterior", "1", "Simulated excitation (stimulation) of the muscle (0–1)"),
            value("grf_x_n", "N", "Ground reaction force, forward"),
            value("grf_y_n", "N", "Ground reaction force, to the left"),
            value("grf_z_n", "N", "Ground reaction force, up"),
            value("anterior_drawer_n", "N", "External anterior tibial shear, intersegmental (McLean et al. 2008 signs)"),
            value("knee_extension_moment_nm", "N m", "External knee extension moment (tibial frame)"),
            value("knee_valgus_moment_nm", "N m", "External knee valgus moment (tibial frame)"),
            value("knee_external_rotation_moment_nm", "N m", "External knee external-rotation moment (tibial frame)"),
            value("anterior_drawer_quadriceps_n", "N", "The quadriceps' pull on the tibia along the plateau, F_q·sin θ_PT (anterior +)"),
            value("anterior_drawer_hamstrings_n", "N", "The hamstrings' pull on the tibia along the plateau, −F_h·sin θ_H (anterior +)"),
            value(
                "anterior_drawer_total_n",
                "N",
                "Anterior drawer on the knee's passive structures: intersegmental + quadriceps + hamstrings",
            ),
            value(
                "acl_am_length_m",
                "m",
                "ACL anteromedial bundle mean fibre length (Lenhart 2015 fibres fixed in the simulated thigh and shank)",
            ),
            value("acl_pl_length_m", "m", "ACL posterolateral bundle mean fibre length"),
        ],
        &TRUTH_MODEL_COORDINATES,
    ]),
    open: false,
};

pub static SIM_MUSCLES: TableSchema = TableSchema {
    name: "sim_muscles",
    version: 1,
    layout: Layout::Long,
    description: "Muscle forces, activations and excitations of a simulated stance at 1 ms \
                  (`stance-sim run`).",
    conventions: "Tendon force (tensile positive); activation and excitation 0–1.",
    columns: &[
        SUBJECT,
        TRIAL,
        key("muscle", "Gait2392 muscle name"),
        key("group", "Functional group (McLean et al. 2008's 12)"),
        TIME,
        value("force_n", "N", "Tendon force"),
        value("activation", "1", "Activation"),
        value("excitation", "1", "Excitation (the group's stimulation)"),
    ],
    open: false,
};

pub static ACL: TableSchema = TableSchema {
    name: "acl",
    version: 1,
    layout: Layout::Wide,
    description: "ACL bundles and knee loads per frame of the landing leg (`stance-acl`): bundle \
                  length, strain, strain rate, stress and force by Xu et al. 2024's strain-rate-dependent \
                  law, and the external knee loads in the tibial frame.",
    conventions: "Bundles: Lenhart 2015 ACL fibres (anteromedial `am`, posterolateral `pl`), bundle \
                  length the mean of six fibres; strain ε = (L − Lr)/Lr, stretch λ = L/Lr, strain \
                  rate the central difference of ε. Stress is σ(ε, ε̇) of eq. 13, or force/area when \
                  the law is scaled to the maximum isometric force (the provenance names the \
                  scaling). Knee loads are external, in the shank's ISB axes, with McLean et al. 2008's \
                  signs: anterior tibial shear (drawer), extension, valgus and external rotation \
                  positive.",
    columns: &[
        SUBJECT,
        TRIAL,
        key("side", "Landing side, `R` or `L`"),
        index("frame", "Video frame number, 0-based"),
        TIME,
        value("knee_flexion_deg", "deg", "Knee flexion (JCS), for reference"),
        value("am_length_m", "m", "Anteromedial bundle length"),
        value("am_strain", "1", "Anteromedial strain (L − Lr)/Lr"),
        value("am_stretch", "1", "Anteromedial stretch L/Lr"),
        value("am_strain_rate_per_s", "1/s", "Anteromedial strain rate"),
        value("am_stress_pa", "Pa", "Anteromedial nominal stress"),
        value("am_force_n", "N", "Anteromedial force"),
        value("pl_length_m", "m", "Posterolateral bundle length"),
        value("pl_strain", "1", "Posterolateral strain (L − Lr)/Lr"),
        value("pl_stretch", "1", "Posterolateral stretch L/Lr"),
        value("pl_strain_rate_per_s", "1/s", "Posterolateral strain rate"),
        value("pl_stress_pa", "Pa", "Posterolateral nominal stress"),
        value("pl_force_n", "N", "Posterolateral force"),
        value("acl_force_n", "N", "ACL force: anteromedial + posterolateral"),
        value("anterior_shear_n", "N", "External anterior tibial shear (drawer): intersegmental, plus muscle contributions when given"),
        value("knee_extension_moment_nm", "N m", "External knee extension moment"),
        value("knee_valgus_moment_nm", "N m", "External knee valgus moment"),
        value("knee_external_rotation_moment_nm", "N m", "External knee external-rotation moment"),
    ],
    open: false,
};

pub static LANDING_CURVES: TableSchema = TableSchema {
    name: "landing_curves",
    version: 1,
    layout: Layout::Wide,
    description: "The landing phase time-normalised to 101 points (0–100 %): joint angles, \
                  internal moments and sagittal powers (`stance-id --out-curves`).",
    conventions: "As `joint_angles` and `joint_kinetics`; linear interpolation at 0, 1, …, 100 % \
                  of the landing phase (initial contact to maximum knee flexion).",
    columns: &[
        SUBJECT,
        TRIAL,
        key("side", "Landing side"),
        index("percent", "Percent of the landing phase, 0–100"),
        value("hip_flexion_deg", "deg", "Hip flexion"),
        value("hip_adduction_deg", "deg", "Hip adduction"),
        value("hip_internal_rotation_deg", "deg", "Hip internal rotation"),
        value("knee_flexion_deg", "deg", "Knee flexion"),
        value("knee_adduction_deg", "deg", "Knee adduction"),
        value("knee_internal_rotation_deg", "deg", "Knee internal rotation"),
        value("ankle_dorsiflexion_deg", "deg", "Ankle dorsiflexion"),
        value("ankle_inversion_deg", "deg", "Ankle inversion"),
        value("ankle_internal_rotation_deg", "deg", "Ankle internal rotation"),
        value("hip_moment_x_nm_kg", "N m/kg", "Hip internal moment, distal X axis"),
        value("hip_moment_y_nm_kg", "N m/kg", "Hip internal moment, distal Y axis"),
        value("hip_moment_z_nm_kg", "N m/kg", "Hip internal moment, distal Z axis"),
        value("knee_moment_x_nm_kg", "N m/kg", "Knee internal moment, distal X axis"),
        value("knee_moment_y_nm_kg", "N m/kg", "Knee internal moment, distal Y axis"),
        value("knee_moment_z_nm_kg", "N m/kg", "Knee internal moment, distal Z axis"),
        value("ankle_moment_x_nm_kg", "N m/kg", "Ankle internal moment, distal X axis"),
        value("ankle_moment_y_nm_kg", "N m/kg", "Ankle internal moment, distal Y axis"),
        value("ankle_moment_z_nm_kg", "N m/kg", "Ankle internal moment, distal Z axis"),
        value("hip_sagittal_power_w_kg", "W/kg", "Hip sagittal power"),
        value("knee_sagittal_power_w_kg", "W/kg", "Knee sagittal power"),
        value("ankle_sagittal_power_w_kg", "W/kg", "Ankle sagittal power"),
    ],
    open: false,
};

pub static CALIBRATION_TARGETS: TableSchema = TableSchema {
    name: "calibration_targets",
    version: 1,
    layout: Layout::Long,
    description: "A subject's calibration targets (`stance-calibrate targets`, McLean et al. 2008 \
                  eq. 1): the ensemble mean and between-trial SD over the subject's trials of the \
                  study's 12 variables at 1 ms over the 200 ms after heel strike.",
    conventions: "Heel strike is the landing plate's Force On (unfiltered vertical force above \
                  10 N). Variables: the nine rotations of `model_coordinates` (the model's own \
                  coordinates, normalised to standing, in its signs; deg) and the landing plate's \
                  ground reaction in the lab (`grf_x_n`, `grf_y_n`, `grf_z_n`: the ground's force \
                  on the foot, N). Coordinates are interpolated between frames by cubic Hermite \
                  curves, forces linearly. `sd` is the sample SD (n − 1) over trials at that \
                  sample; `sd_mean` is eq. 1's SD_j, `sd` averaged over the 200 samples. The \
                  trials are in the provenance, and how the initial conditions' rates at heel strike \
                  were estimated (`initial_rates`: `flight:100`, a quadratic through the 100 ms before \
                  it, or `centred`). Where the provenance has `stance_lowpass_hz` (the diagnosis's \
                  chain), the coordinates are the unfiltered markers' and the nine rotations are \
                  low-passed over the 200 ms from heel strike on only (second-order Butterworth, zero \
                  lag, ends reflected); a simulation compared with them gets the same filter, its \
                  curves taken from its own Force On (simulated vertical force above 10 N).",
    columns: &[
        SUBJECT,
        key("variable", "`model_coordinates` column or GRF component (grf_x_n, grf_y_n, grf_z_n)"),
        Column { unit: "", ..key("unit", "The variable's unit: deg or N") },
        index("sample", "Milliseconds after heel strike, 0–199"),
        Column { description: "Time after heel strike", ..TIME },
        value("mean", "(unit)", "Ensemble mean over the trials"),
        value("sd", "(unit)", "Between-trial sample SD at this sample"),
        value("sd_mean", "(unit)", "SD_j: the between-trial SD averaged over the 200 samples (eq. 1)"),
        count("trials", "Trials in the ensemble"),
    ],
    open: false,
};

pub static CALIBRATION_FIT: TableSchema = TableSchema {
    name: "calibration_fit",
    version: 1,
    layout: Layout::Summary,
    description: "How well a calibrated model reproduces its subject's recordings (`stance-calibrate \
                  run`): per variable, the RMS difference between the calibrated simulation and the \
                  target mean over the 200 ms after heel strike, and each trial's prediction from its \
                  own initial conditions over the first 100 ms.",
    conventions: "RMS over the window's samples (1 ms) of simulated − measured: for `fit` rows the \
                  calibrated simulation against the targets' mean over 0–199 ms, for `prediction` rows \
                  the simulation from the trial's own initial conditions with the calibrated \
                  stimulation against that trial over 0–100 ms. `rms_sd` divides by the targets' SD_j \
                  (eq. 1's), `rms` is in the variable's unit (deg or N), `rms_bw` in body weights (GRF \
                  only). A simulation's curves start at its own Force On (vertical force above 10 N), \
                  as a recording's do. McLean et al. 2008 accept fits within 1 SD for kinematics and 2 \
                  SD for forces.",
    columns: &[
        SUBJECT,
        key("trial", "`mean` for the fit to the targets, else the predicted trial"),
        key(
            "kind",
            "`fit` (0–199 ms, the calibrated simulation against the ensemble mean) or `prediction` (0–100 ms, the simulation from the trial's own initial conditions against that trial)",
        ),
        key("variable", "Calibration variable (`calibration_targets`' names)"),
        Column { unit: "", ..key("unit", "The variable's unit: deg or N") },
        scalar("window_s", "s", "The compared window after heel strike: 0.199 (fit) or 0.1 (prediction)"),
        value("rms_sd", "1", "RMS error in between-trial SDs (the targets' SD_j)"),
        value("rms", "(unit)", "RMS error in the variable's unit"),
        value("rms_bw", "BW", "RMS error in body weights (GRF components; null for angles)"),
    ],
    open: false,
};

pub static CALIBRATION_CURVES: TableSchema = TableSchema {
    name: "calibration_curves",
    version: 1,
    layout: Layout::Long,
    description: "A calibrated model's simulated curves beside its targets (`stance-calibrate run \
                  --out-curves`): McLean et al. 2008's 12 variables at 1 ms over the 200 ms after \
                  heel strike, the calibrated simulation and the recordings' ensemble mean and \
                  between-trial SD. The calibrated model's knee loads are `stance-sim run`'s \
                  `sim_stance` of the calibrated parameter file.",
    conventions: "As `calibration_targets`: the nine rotations are the model's own coordinates \
                  (normalised to standing, deg), the GRF the ground's force on the foot in the lab \
                  (N); `simulated` is the calibrated model's own state (its coordinates) and the \
                  ground reaction at it, sample i at i ms after heel strike.",
    columns: &[
        SUBJECT,
        key("variable", "Calibration variable (`calibration_targets`' names)"),
        Column { unit: "", ..key("unit", "The variable's unit: deg or N") },
        index("sample", "Milliseconds after heel strike, 0–199"),
        Column { description: "Time after heel strike", ..TIME },
        value("simulated", "(unit)", "The calibrated model's simulation"),
        value("mean", "(unit)", "The targets' ensemble mean over the trials"),
        value("sd", "(unit)", "The targets' between-trial sample SD at this sample"),
    ],
    open: false,
};

pub static CALIBRATION_MOMENTS: TableSchema = TableSchema {
    name: "calibration_moments",
    version: 1,
    layout: Layout::Summary,
    description: "A calibrated model's joint moments by source over the 200 ms after heel strike \
                  (`stance-calibrate run --out-moments`): per joint coordinate, the net moment's RMS \
                  and peak, the muscles', the joint-range limits' and the reserve actuators' parts, and \
                  the reserve's and limits' shares of the net moment.",
    conventions: "The net moment is the actuation's generalized force at the coordinate (what inverse \
                  dynamics of the simulated motion gives): muscles + limits + reserve. Limits are the \
                  model's fixed joint-range moments (the same for every subject, never fitted); a \
                  reserve is any other joint torque (a controller), as in OpenSim. Shares: RMS over \
                  RMS of the net moment, and peak |·| over peak |net|. Clinical signs: hip flexion, \
                  adduction, internal rotation; knee flexion; ankle dorsiflexion; subtalar inversion.",
    columns: &[
        SUBJECT,
        key(
            "coordinate",
            "Joint coordinate: hip_flexion, hip_adduction, hip_rotation, knee_flexion, ankle_dorsiflexion or subtalar_inversion",
        ),
        scalar("window_s", "s", "The window after heel strike: its last sample's time"),
        value("net_rms_nm", "N m", "RMS of the net joint moment"),
        value("net_peak_nm", "N m", "Peak |net joint moment|"),
        value("muscles_rms_nm", "N m", "RMS of the muscles' moment"),
        value("limits_rms_nm", "N m", "RMS of the joint-range limits' moment"),
        value("reserve_rms_nm", "N m", "RMS of the reserve actuators' moment"),
        value("reserve_peak_nm", "N m", "Peak |reserve moment|"),
        value("reserve_share_rms", "1", "RMS(reserve) / RMS(net)"),
        value("reserve_share_peak", "1", "Peak |reserve| / peak |net|"),
        value("limits_share_rms", "1", "RMS(limits) / RMS(net)"),
        value("limits_share_peak", "1", "Peak |limits| / peak |net|"),
        flag("reserve_within_limit", "The reserve's RMS share is at most 10 % (the calibration's rule for a muscle-driven model)"),
    ],
    open: false,
};

pub static KNEE_LOAD_PEAKS: TableSchema = TableSchema {
    name: "knee_load_peaks",
    version: 1,
    layout: Layout::Summary,
    description: "Peak knee loads of a simulated stance over the window from heel strike (`stance-sim run \
                  --out-peaks`; 0-200 ms by default): McLean et al. 2008's Table 2 measures, one row per \
                  simulation. `stance-stats compare --group sex` gives the table's ANOVA and effect size.",
    conventions: "External loads in the tibial frame with McLean et al. 2008's signs (the `sim_stance` \
                  table). Each measure is the largest value over the window of a signed load: the anterior \
                  drawer on the knee's passive structures (intersegmental + quadriceps + hamstrings; \
                  negative when posterior throughout), and for each moment the opposing peaks (extension \
                  and flexion, valgus and varus, external and internal rotation), negative when the load \
                  never turns that way. Injury thresholds: drawer above 2000 N, valgus above 125 N m.",
    columns: &[
        SUBJECT,
        key("simulation", "Which simulation: the parameters' `trial`, else their file's name without extension (e.g. S01_calibrated)"),
        scalar("window_s", "s", "The window after heel strike: its last sample's time"),
        value("peak_anterior_drawer_n", "N", "FD_A: peak anterior drawer, including the quadriceps' and hamstrings' pull"),
        value("peak_extension_moment_nm", "N m", "M_Ext: peak external knee extension moment"),
        value("peak_flexion_moment_nm", "N m", "M_Fle: peak external knee flexion moment"),
        value("peak_valgus_moment_nm", "N m", "M_Val: peak external knee valgus moment"),
        value("peak_varus_moment_nm", "N m", "M_Var: peak external knee varus moment"),
        value("peak_external_rotation_moment_nm", "N m", "M_ER: peak external knee external-rotation moment"),
        value("peak_internal_rotation_moment_nm", "N m", "M_IR: peak external knee internal-rotation moment"),
    ],
    open: false,
};

pub static DIAGNOSIS_RESIDUALS: TableSchema = TableSchema {
    name: "diagnosis_residuals",
    version: 1,
    layout: Layout::Long,
    description: "Each held-out trial's residual curves (`stance-diagnose`): the base model, calibrated \
                  without the trial, predicted from the trial's own initial conditions, against the \
                  trial's recording, per channel at 1 ms over the 200 ms after heel strike.",
    conventions: "Channels as `calibration_targets`' variables (the model's own coordinates, deg; the \
                  landing plate's ground reaction in the lab, N). residual = simulated − recorded; \
                  residual_sd divides it by the recordings' between-trial SD at the sample, floored \
                  (0.5 deg, 0.02 body weights).",
    columns: &[
        SUBJECT,
        TRIAL,
        key("channel", "The channel (a calibration variable)"),
        Column { unit: "", ..key("unit", "The channel's unit: deg or N") },
        count("fold", "The cross-validation fold the trial was held out in (from 1)"),
        index("sample", "Milliseconds after heel strike, 0–199"),
        Column { description: "Time after heel strike", ..TIME },
        value("recorded", "(unit)", "The trial's recording"),
        value("simulated", "(unit)", "The held-out prediction from the trial's own initial conditions"),
        value("residual", "(unit)", "simulated − recorded"),
        value("residual_sd", "1", "The residual over the floored between-trial SD"),
    ],
    open: false,
};

pub static DIAGNOSIS_CURVES: TableSchema = TableSchema {
    name: "diagnosis_curves",
    version: 1,
    layout: Layout::Long,
    description: "Per channel and sample, the held-out predictions against the recordings over the tested \
                  trials (`stance-diagnose`): means, between-trial SDs, the mean residual and the cluster \
                  test's statistic.",
    conventions: "As `diagnosis_residuals`. statistic is T = mean residual / sqrt((s² + floor²)/n) over \
                  the n tested trials (s the residuals' sample SD). threshold is, for the default max-T \
                  inference, the critical |T| (samples reaching it have a family-wise P at most alpha and \
                  form the windows of `diagnosis_windows`), for cluster-mass inference the \
                  cluster-forming threshold.",
    columns: &[
        SUBJECT,
        key("channel", "The channel (a calibration variable)"),
        Column { unit: "", ..key("unit", "The channel's unit: deg or N") },
        index("sample", "Milliseconds after heel strike, 0–199"),
        Column { description: "Time after heel strike", ..TIME },
        value("recorded_mean", "(unit)", "The recordings' mean"),
        value("recorded_sd", "(unit)", "The recordings' between-trial sample SD"),
        value("simulated_mean", "(unit)", "The held-out predictions' mean"),
        value("simulated_sd", "(unit)", "The held-out predictions' sample SD"),
        value("residual_mean", "(unit)", "The mean residual (simulated − recorded)"),
        value("residual_mean_sd", "1", "The mean residual over the floored between-trial SD"),
        value("statistic", "1", "The cluster test's T"),
        scalar("floor", "(unit)", "The floor under the channel's SD"),
        value(
            "threshold",
            "1",
            "The critical |T| (max-T; null when the trials are too few for any P to reach alpha) or the cluster-forming threshold (mass)",
        ),
    ],
    open: false,
};

pub static DIAGNOSIS_WINDOWS: TableSchema = TableSchema {
    name: "diagnosis_windows",
    version: 1,
    layout: Layout::Summary,
    description: "The located windows (`stance-diagnose`): where the held-out predictions differ from the \
                  recordings beyond trial-to-trial variation (a sign-flip permutation test, max-T or \
                  cluster mass, with the family-wise error controlled over every channel and sample), \
                  strongest first, with their signatures.",
    conventions: "Times after heel strike. peak_sd and peak_physical are the mean residual (simulated − \
                  recorded) at the window's largest |residual| in SD units, signed: positive where the \
                  simulation is above the recordings. lag_s is the simulated mean's delay behind the \
                  recorded mean that best aligns them around the window (positive: the simulation is late).",
    columns: &[
        SUBJECT,
        index("window", "Rank of the window, 1 = strongest"),
        key("channel", "The channel"),
        Column { unit: "", ..key("unit", "The channel's unit: deg or N") },
        scalar("t_start_s", "s", "First sample of the window"),
        scalar("t_end_s", "s", "Last sample of the window"),
        scalar("peak_time_s", "s", "Time of the largest |mean residual| in SD units"),
        scalar("peak_sd", "1", "The mean residual there over the floored between-trial SD"),
        scalar("peak_physical", "(unit)", "The mean residual there"),
        scalar("mass", "1", "Sum of T over the window (its mass)"),
        scalar("p", "1", "Family-wise corrected P"),
        value("lag_s", "s", "The simulated mean's lag behind the recorded mean (null for windows under 5 ms)"),
        value("lag_correlation", "1", "The correlation of the means at that lag"),
        value("dominant_hz", "Hz", "The mean residual's dominant frequency over the window (null under 4 ms)"),
    ],
    open: false,
};

pub static DIAGNOSIS_CANDIDATES: TableSchema = TableSchema {
    name: "diagnosis_candidates",
    version: 1,
    layout: Layout::Summary,
    description: "The candidate physics a diagnosis fitted (`stance-diagnose`), one row per candidate and parameter: \
                  the estimate on every trial with its 95 % interval, and the candidate's held-out error against \
                  the base's with the test that accepts or rejects it.",
    conventions: "value is the parameter fitted on every trial (the base calibrated to them all); ci_low and ci_high \
                  the delete-a-group jackknife's 95 % interval over the folds; null the value at which the candidate \
                  is the base. Held-out errors are RMS residuals (simulated - recorded) in floored between-trial SDs \
                  on the located windows; improvement is 1 - model / base (positive: the candidate fits the held-out \
                  trials better). p is the one-sided paired sign-flip test of that improvement over the held-out \
                  trials, p_holm after Holm's correction across the candidates.",
    columns: &[
        SUBJECT,
        key("candidate", "The candidate's name"),
        Column { unit: "", ..key("kind", "physics (the model changes) or measurement (the recordings' processing)") },
        flag("accepted", "Whether the diagnosis accepted the candidate"),
        key("parameter", "The parameter"),
        Column { unit: "", ..key("unit", "The parameter's unit") },
        value("value", "(unit)", "The estimate on every trial"),
        value("null", "(unit)", "The value at which the candidate is the base"),
        value("lower", "(unit)", "The fit's lower bound"),
        value("upper", "(unit)", "The fit's upper bound"),
        value("ci_low", "(unit)", "95 % interval, lower end (jackknife over the folds)"),
        value("ci_high", "(unit)", "95 % interval, upper end"),
        value("heldout_rms_base", "1", "The base's held-out RMS residual on the located windows (SD units)"),
        value("heldout_rms_model", "1", "The extended model's (null: a prediction diverged)"),
        value("improvement", "1", "1 - model / base on the located windows"),
        value("improvement_overall", "1", "1 - model / base over every channel and sample"),
        value("p", "1", "One-sided paired sign-flip P of the improvement"),
        value("p_holm", "1", "P after Holm's correction across the candidates"),
        Column { unit: "", ..key("why", "Why the candidate was or was not accepted") },
    ],
    open: false,
};

pub static DIAGNOSIS_HELDOUT: TableSchema = TableSchema {
    name: "diagnosis_heldout",
    version: 1,
    layout: Layout::Long,
    description: "Each candidate's held-out error per trial and channel beside the base's (`stance-diagnose`): \
                  the before and after on trials no fit has seen, from which the candidates' scores follow.",
    conventions: "One row per candidate, tested trial and channel. rms_base and rms_model are the RMS over the \
                  channel's 200 samples of the residual (simulated - recorded) in floored between-trial SDs, of \
                  the base refitted as the candidates were and of the candidate's extended model, each trial \
                  predicted from its own initial conditions by the fold it was held out in. A candidate whose \
                  prediction diverged has null rms_model.",
    columns: &[
        SUBJECT,
        key("candidate", "The candidate's name"),
        TRIAL,
        count("fold", "The cross-validation fold the trial was held out in (from 1)"),
        key("channel", "The channel (a calibration variable)"),
        value("rms_base", "1", "The base's RMS residual over the channel's samples (SD units)"),
        value("rms_model", "1", "The extended model's (SD units; null: a prediction diverged)"),
    ],
    open: false,
};

pub static DIAGNOSIS_SUMMARY: TableSchema = TableSchema {
    name: "diagnosis_summary",
    version: 1,
    layout: Layout::Summary,
    description: "A cohort's diagnoses per channel (`stance-diagnose summary`): in how many subjects a window \
                  was located on the channel, how many windows, which way, when and how large (medians over \
                  the windows).",
    conventions: "Windows as `diagnosis_windows` (times after heel strike; peaks are the mean residual \
                  simulated − recorded). Medians are of the windows' values; a channel with no window has \
                  null medians.",
    columns: &[
        key("channel", "The channel"),
        Column { unit: "", ..key("unit", "The channel's unit: deg or N") },
        count("subjects", "Subjects diagnosed"),
        count("located_subjects", "Subjects with at least one window on the channel"),
        count("windows", "Windows on the channel over all subjects"),
        count("above_windows", "Of them, windows where the simulation is above the recordings"),
        value("median_t_start_s", "s", "Median first sample of the windows"),
        value("median_t_end_s", "s", "Median last sample of the windows"),
        value("median_abs_peak_sd", "1", "Median |peak| in floored between-trial SDs"),
        value("median_abs_peak_physical", "(unit)", "Median |peak| in the channel's unit"),
    ],
    open: false,
};

/// The perturbation and outcome columns of a Monte Carlo simulation.
pub static MC_SIMULATIONS: TableSchema = TableSchema {
    name: "mc_simulations",
    version: 1,
    layout: Layout::Summary,
    description: "One row per Monte Carlo simulation (`stance-mc run`): McLean et al. 2008's perturbations of a \
                  calibrated model — every change applied to its initial conditions and the stimulation \
                  multipliers drawn — and the peak knee loads and injury flags over the window from heel \
                  strike (0-100 ms by default).",
    conventions: "d_* columns are what was added to the calibrated model's initial conditions (the series' \
                  prescribed change is in the series, not here): joint angles and rates in the model's \
                  signs (flexion, adduction, internal rotation, dorsiflexion, inversion +), the pelvis's \
                  velocity and angular velocity in the world (forward, left, up), its angles as \
                  `model_coordinates`. Multipliers are N(1, 1) draws before the stimulation they scale \
                  is limited to [0, 1]; with two multipliers rectus femoris and vasti share one. Peaks \
                  as `knee_load_peaks`; a diverged simulation has null peaks and flags. Rows in series \
                  then sample order.",
    columns: &[
        SUBJECT,
        key("series", "The Monte Carlo series (baseline or a prescribed change)"),
        index("sample", "Sample number within the series, from 0"),
        value("d_hip_flexion_deg", "deg", "Added to the initial hip flexion"),
        value("d_hip_adduction_deg", "deg", "Added to the initial hip adduction"),
        value("d_hip_rotation_deg", "deg", "Added to the initial hip internal rotation"),
        value("d_knee_flexion_deg", "deg", "Added to the initial knee flexion"),
        value("d_ankle_dorsiflexion_deg", "deg", "Added to the initial ankle dorsiflexion"),
        value("d_subtalar_inversion_deg", "deg", "Added to the initial subtalar inversion"),
        value("d_hip_flexion_deg_s", "deg/s", "Added to the initial hip flexion rate"),
        value("d_hip_adduction_deg_s", "deg/s", "Added to the initial hip adduction rate"),
        value("d_hip_rotation_deg_s", "deg/s", "Added to the initial hip internal rotation rate"),
        value("d_knee_flexion_deg_s", "deg/s", "Added to the initial knee flexion rate"),
        value("d_ankle_dorsiflexion_deg_s", "deg/s", "Added to the initial ankle dorsiflexion rate"),
        value("d_subtalar_inversion_deg_s", "deg/s", "Added to the initial subtalar inversion rate"),
        value("d_pelvis_velocity_x_m_s", "m/s", "Added to the pelvis's forward velocity"),
        value("d_pelvis_velocity_y_m_s", "m/s", "Added to the pelvis's leftward velocity"),
        value("d_pelvis_velocity_z_m_s", "m/s", "Added to the pelvis's upward velocity"),
        value("d_pelvis_somersault_deg", "deg", "Added to the pelvis's somersault"),
        value("d_pelvis_tilt_deg", "deg", "Added to the pelvis's tilt"),
        value("d_pelvis_twist_deg", "deg", "Added to the pelvis's twist"),
        value("d_pelvis_angular_velocity_x_deg_s", "deg/s", "Added to the pelvis's angular velocity about forward"),
        value("d_pelvis_angular_velocity_y_deg_s", "deg/s", "Added to the pelvis's angular velocity about left"),
        value("d_pelvis_angular_velocity_z_deg_s", "deg/s", "Added to the pelvis's angular velocity about up"),
        value("multiplier_rectus_femoris", "1", "The rectus femoris' stimulation multiplier"),
        value("multiplier_vasti", "1", "The vasti's stimulation multiplier"),
        value("multiplier_hamstrings", "1", "The hamstrings' stimulation multiplier"),
        value("peak_anterior_drawer_n", "N", "FD_A: peak anterior drawer, including the quadriceps' and hamstrings' pull"),
        value("peak_extension_moment_nm", "N m", "Peak external knee extension moment"),
        value("peak_flexion_moment_nm", "N m", "Peak external knee flexion moment"),
        value("peak_valgus_moment_nm", "N m", "M_Val: peak external knee valgus moment"),
        value("peak_varus_moment_nm", "N m", "Peak external knee varus moment"),
        value("peak_external_rotation_moment_nm", "N m", "Peak external knee external-rotation moment"),
        value("peak_internal_rotation_moment_nm", "N m", "Peak external knee internal-rotation moment"),
        flag("injury_anterior_drawer", "FD_A above the anterior-drawer threshold (2000 N by default)"),
        flag("injury_valgus", "M_Val above the valgus threshold (125 N m by default)"),
        flag("diverged", "The simulation diverged before the window's end"),
    ],
    open: false,
};

pub static MC_SUMMARY: TableSchema = TableSchema {
    name: "mc_summary",
    version: 1,
    layout: Layout::Summary,
    description: "A Monte Carlo's outcome per model and series (`stance-mc run`, `stance-mc merge`): injury \
                  counts and percentages, and the distribution of FD_A and M_Val. `stance-stats friedman \
                  --block subject --condition series --value injuries_valgus` gives McLean et al. 2008's \
                  Friedman test and Fig. 4's mean ranks.",
    conventions: "Percentages are of the simulations that ran to the window's end (`samples` − `diverged`). \
                  Percentiles are linear between order statistics (numpy's default). Each figure is \
                  computed in sample order, so it does not depend on threads or shards.",
    columns: &[
        SUBJECT,
        key("series", "The Monte Carlo series"),
        count("samples", "Simulations in the series"),
        count("diverged", "Simulations that diverged"),
        count("injuries_anterior_drawer", "Simulations with FD_A above its threshold"),
        count("injuries_valgus", "Simulations with M_Val above its threshold"),
        value("injury_anterior_drawer_percent", "%", "Their share of the simulations that ran"),
        value("injury_valgus_percent", "%", "Their share of the simulations that ran"),
        value("anterior_drawer_mean_n", "N", "Mean FD_A"),
        value("anterior_drawer_sd_n", "N", "Sample SD of FD_A"),
        value("anterior_drawer_p05_n", "N", "5th percentile of FD_A"),
        value("anterior_drawer_p50_n", "N", "Median FD_A"),
        value("anterior_drawer_p95_n", "N", "95th percentile of FD_A"),
        value("valgus_mean_nm", "N m", "Mean M_Val"),
        value("valgus_sd_nm", "N m", "Sample SD of M_Val"),
        value("valgus_p05_nm", "N m", "5th percentile of M_Val"),
        value("valgus_p50_nm", "N m", "Median M_Val"),
        value("valgus_p95_nm", "N m", "95th percentile of M_Val"),
        scalar("anterior_drawer_threshold_n", "N", "The anterior-drawer injury threshold"),
        scalar("valgus_threshold_nm", "N m", "The valgus injury threshold"),
        scalar("window_s", "s", "The window after heel strike: its last sample's time"),
    ],
    open: false,
};

/// Every schema stance writes.
pub fn registry() -> &'static [&'static TableSchema] {
    static ALL: [&TableSchema; 43] = [
        &TRIAL_INFO,
        &MARKERS,
        &ANALOGS,
        &FORCES,
        &EVENTS,
        &EMG,
        &EMG_PHASE,
        &SUBJECT_MODEL,
        &SEGMENT_PARAMETERS,
        &SEGMENT_POSES,
        &JOINT_ANGLES,
        &MODEL_COORDINATES,
        &MARKER_ERRORS,
        &JOINT_KINETICS,
        &LANDING_METRICS,
        &ACL_METRICS,
        &LANDING_CURVES,
        &ACL,
        &KNEE_MUSCLE_FORCES,
        &SIM_STANCE,
        &SIM_MUSCLES,
        &SYNTH_TRUTH,
        &CALIBRATION_TARGETS,
        &CALIBRATION_FIT,
        &CALIBRATION_CURVES,
        &CALIBRATION_MOMENTS,
        &KNEE_LOAD_PEAKS,
        &DIAGNOSIS_RESIDUALS,
        &DIAGNOSIS_CURVES,
        &DIAGNOSIS_WINDOWS,
        &DIAGNOSIS_CANDIDATES,
        &DIAGNOSIS_HELDOUT,
        &DIAGNOSIS_SUMMARY,
        &MC_SIMULATIONS,
        &MC_SUMMARY,
        &DESCRIBE,
        &RESIDUALS,
        &NORMALITY,
        &CORRELATIONS,
        &GROUP_COMPARISON,
        &FRIEDMAN,
        &PAIRWISE,
        &RISK,
    ];
    &ALL
}

pub fn lookup(name: &str) -> Option<&'static TableSchema> {
    registry().iter().copied().find(|s| s.name == name)
}

impl TableSchema {
    pub fn column(&self, name: &str) -> Option<&Column> {
        self.columns.iter().find(|c| c.name == name)
    }

    /// The Arrow schema with each field's `unit`, `role` and `description`
    /// metadata. (Arrow serialises metadata in sorted key order, so this is
    /// deterministic.)
    pub fn arrow_schema(&self) -> Schema {
        Schema::new(self.columns.iter().map(Column::field).collect::<Vec<_>>())
    }

    /// Render the schema as a Markdown section (for docs/schemas.md).
    pub fn markdown(&self) -> String {
        let mut s = format!(
            "### `{}` (v{}, {})\n\n{}\n\n**Conventions.** {}\n\n| column | type | unit | role | description |\n|---|---|---|---|---|\n",
            self.name,
            self.version,
            match self.layout {
                Layout::Wide => "wide",
                Layout::Long => "long",
                Layout::Summary => "summary",
            },
            self.description,
            self.conventions
        );
        for c in self.columns {
            s.push_str(&format!(
                "| `{}` | {}{} | {} | {} | {} |\n",
                c.name,
                c.ty.name(),
                if c.nullable { ", nullable" } else { "" },
                if c.unit.is_empty() { "—" } else { c.unit },
                c.role.name(),
                c.description
            ));
        }
        if self.open {
            s.push_str("| … | float64, nullable | in name | value | further value columns of the source table |\n");
        }
        s
    }
}

impl Column {
    pub fn field(&self) -> Field {
        let mut md = HashMap::new();
        md.insert("unit".to_string(), self.unit.to_string());
        md.insert("role".to_string(), self.role.name().to_string());
        md.insert("description".to_string(), self.description.to_string());
        Field::new(self.name, self.ty.data_type(), self.nullable).with_metadata(md)
    }
}

/// The whole schema reference as Markdown.
pub fn reference_markdown() -> String {
    let mut s = String::from("Generated from `stages/table/src/schema.rs` by `stance schemas`; do not edit by hand.\n\n");
    s.push_str(
        "Every table is Parquet. Its key-value metadata holds `stance.table` (the schema name), \
         `stance.columns` (unit, role and description per column) and `stance.provenance` \
         (JSON: `stage`, `stage_version`, `params`, `inputs` with BLAKE3 content hashes, and \
         `synthetic` when the data were generated rather than recorded).\n\n\
         Common conventions: SI units, angles in degrees; the unit is the last part of each column \
         name and the field metadata key `unit`. Lab frame right-handed with Z vertical up, X along \
         the direction of progression, Y to the left. `subject` and `trial` are on every row.\n\n",
    );
    for t in registry() {
        s.push_str(&t.markdown());
        s.push('\n');
    }
    s
}
