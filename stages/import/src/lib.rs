//! `stance-import`: a C3D recording → the five stance tables of a trial.
//!
//! * `trial.parquet` — one row: rates, counts, units, processor, manufacturer
//!   and every warning the reader raised;
//! * `markers.parquet` — every point and frame, metres, null where invalid;
//! * `analogs.parquet` — every channel and sample, scaled, in its own unit;
//! * `forces.parquet` — the ground-reaction wrench of each force platform in
//!   the lab frame (see `stance_c3d::forceplate` for the conventions);
//! * `events.parquet` — the trial's events: those the file carries (EVENT
//!   group, header), then each plate's contacts detected on the unfiltered
//!   vertical force (`Force On` / `Force Off`, context `Plate N`, source
//!   `force`; see [`ContactOptions`] and `stance_filter::events`).
//!
//! All tables are built in memory first, so a file that cannot be read
//! leaves nothing behind; each is then written atomically.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, Int64Array, RecordBatch, StringArray};
use stance_c3d::forceplate::WrenchOptions;
use stance_c3d::{C3d, C3dError, length_to_m};
use stance_table::schema::{ANALOGS, EVENTS, FORCES, MARKERS, TRIAL_INFO};

#[derive(Debug, Clone)]
pub struct ImportOptions {
    pub subject: String,
    pub trial: String,
    pub wrench: WrenchOptions,
    pub contact: ContactOptions,
    /// Mirror the recording across the lab's XZ plane (see [`mirror_label`]).
    pub mirror: bool,
}

impl ImportOptions {
    /// A trial's options with the default wrench and contact settings.
    pub fn new(subject: impl Into<String>, trial: impl Into<String>) -> Self {
        ImportOptions {
            subject: subject.into(),
            trial: trial.into(),
            wrench: WrenchOptions::default(),
            contact: ContactOptions::default(),
            mirror: false,
        }
    }
}

/// Contact detection on each plate's unfiltered vertical force: a contact
/// starts at the first sample of a run above `threshold_n` lasting at least
/// `min_duration_s`, and ends at the first sample of as long a run at or
/// below it. A contact already under way at the first sample has no
/// `Force On` (the instant was not recorded), only its `Force Off`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactOptions {
    /// Vertical force above which a plate is loaded (N); Visual3D's and both
    /// studies' 10 N.
    pub threshold_n: f64,
    /// Shortest run that counts (s): a noise spike is not a contact.
    pub min_duration_s: f64,
}

impl Default for ContactOptions {
    fn default() -> Self {
        ContactOptions { threshold_n: 10.0, min_duration_s: 0.01 }
    }
}

/// One detected event, before it becomes a row.
struct ForceEvent {
    label: &'static str,
    plate: usize,
    time_s: f64,
}

/// Each plate's contacts on its unfiltered vertical force, in plate order.
fn force_events(plates: &[(usize, Vec<f64>)], rate_hz: f64, contact: &ContactOptions) -> Vec<ForceEvent> {
    let min_samples = (contact.min_duration_s * rate_hz).round() as usize;
    let mut out = Vec::new();
    for (plate, fz) in plates {
        for c in stance_filter::events::threshold_crossings(fz, contact.threshold_n, min_samples) {
            if c.on > 0 {
                out.push(ForceEvent { label: "Force On", plate: *plate, time_s: c.on as f64 / rate_hz });
            }
            if let Some(off) = c.off {
                out.push(ForceEvent { label: "Force Off", plate: *plate, time_s: off as f64 / rate_hz });
            }
        }
    }
    out
}

#[derive(Debug)]
pub struct Imported {
    pub trial: RecordBatch,
    pub markers: RecordBatch,
    pub analogs: RecordBatch,
    pub forces: RecordBatch,
    pub events: RecordBatch,
    /// Channel label → unit, for the analogs table's metadata.
    pub channel_units: BTreeMap<String, String>,
    pub warnings: Vec<String>,
    /// The file says it was generated, not recorded (STANCE:SYNTHETIC = 1).
    pub synthetic: bool,
}

#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    #[error(transparent)]
    C3d(#[from] C3dError),
    #[error("{path}: {field}: {message}")]
    Field { path: String, field: String, message: String },
    #[error(transparent)]
    Table(#[from] stance_table::TableError),
}

fn strings(v: Vec<String>) -> ArrayRef {
    Arc::new(StringArray::from(v))
}
fn repeat(v: &str, n: usize) -> ArrayRef {
    Arc::new(StringArray::from(vec![v; n]))
}
fn ints(v: Vec<i64>) -> ArrayRef {
    Arc::new(Int64Array::from(v))
}
fn floats(v: Vec<Option<f64>>) -> ArrayRef {
    Arc::new(Float64Array::from(v))
}

/// Labels made unique and non-empty (`name`, `name_2`, ...; `prefixN` for
/// empty ones), with a warning for each change.
fn unique_labels(labels: &[String], prefix: &str, warnings: &mut Vec<String>) -> Vec<String> {
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    labels
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let base = if l.trim().is_empty() { format!("{prefix}{}", i + 1) } else { l.trim().to_string() };
            let n = seen.entry(base.clone()).or_insert(0);
            *n += 1;
            if *n == 1 {
                base
            } else {
                let renamed = format!("{base}_{n}");
                warnings.push(format!("{prefix} label `{base}` appears more than once; occurrence {n} is `{renamed}`"));
                renamed
            }
        })
        .collect()
}

/// A recording's markers as an in-memory `markers` table, for callers that
/// work in-process (benchmarks, tests) without writing Parquet.
pub fn markers_table(path: &Path, options: &ImportOptions) -> Result<stance_table::Table, ImportError> {
    let imported = import(path, options)?;
    Ok(stance_table::Table {
        path: path.to_path_buf(),
        batch: imported.markers,
        table_name: Some(MARKERS.name.to_string()),
        provenance: None,
    })
}

/// A marker label's other side under mirroring: a first letter `L` or `R`
/// (after any `Subject:` prefix) swapped, when the swapped label is also in
/// the trial (`LASI` ↔ `RASI`; `C7`, or a `RHEEL` without an `LHEEL`, stay).
///
/// Mirroring (`ImportOptions::mirror`) reflects the whole recording across
/// the lab's XZ plane, y → −y, so that a left-leg movement is analysed with a
/// right-leg model, as Visual3D's mirroring does: marker y, force y, the
/// centre of pressure's y negated; the moments about the origin, being
/// pseudovectors, become (−Mx, My, −Mz) and the free moment −Tz; marker sides
/// swapped by this rule and event contexts `Left` ↔ `Right`. Analog channels
/// are kept as recorded. For Z-up labs only (the reflection must be in a
/// vertical plane).
/// Whether a trial's leg (a manifest's `leg`: `right`, `R` or empty as
/// recorded, `left` or `L`) is the left one, which a right-leg model needs
/// mirrored.
pub fn leg_is_left(leg: &str) -> Result<bool, String> {
    match leg.trim() {
        "" | "right" | "Right" | "R" | "r" => Ok(false),
        "left" | "Left" | "L" | "l" => Ok(true),
        other => Err(format!("`{other}`: expected right or left (R or L)")),
    }
}

pub fn mirror_label(label: &str, present: &std::collections::BTreeSet<&str>) -> Option<String> {
    let (prefix, name) = label.rsplit_once(':').map_or(("", label), |(p, n)| (p, n));
    let swapped = match name.chars().next()? {
        'L' => format!("R{}", &name[1..]),
        'R' => format!("L{}", &name[1..]),
        _ => return None,
    };
    let full = if prefix.is_empty() { swapped } else { format!("{prefix}:{swapped}") };
    present.contains(full.as_str()).then_some(full)
}

fn mirror_context(context: &str) -> String {
    match context.to_ascii_lowercase().as_str() {
        "left" => "Right".into(),
        "right" => "Left".into(),
        _ => context.to_string(),
    }
}

pub fn import(path: &Path, options: &ImportOptions) -> Result<Imported, ImportError> {
    let bytes = std::fs::read(path).map_err(|source| C3dError::Io { path: path.to_path_buf(), source })?;
    let c3d = C3d::from_bytes(&bytes).map_err(|e| C3dError::File { path: path.to_path_buf(), source: Box::new(e) })?;
    let file = path.to_string_lossy().into_owned();
    let field_err = |field: &str, message: String| ImportError::Field { path: file.clone(), field: field.to_string(), message };
    let mut warnings = c3d.warnings.clone();
    let (s, t) = (options.subject.as_str(), options.trial.as_str());

    // Rates: wrong rates would give every time column wrong.
    let pts = &c3d.points;
    if pts.frames > 0 && !(pts.rate_hz > 0.0 && pts.rate_hz.is_finite()) {
        return Err(field_err("POINT:RATE", format!("{} Hz; expected a positive frame rate", pts.rate_hz)));
    }
    if c3d.analogs.samples > 0 && !(c3d.analogs.rate_hz > 0.0 && c3d.analogs.rate_hz.is_finite()) {
        return Err(field_err("ANALOG:RATE", format!("{} Hz; expected a positive sample rate", c3d.analogs.rate_hz)));
    }
    let contact = &options.contact;
    if !(contact.threshold_n >= 0.0 && contact.threshold_n.is_finite() && contact.min_duration_s >= 0.0 && contact.min_duration_s < 10.0) {
        return Err(field_err(
            "contact detection",
            format!(
                "threshold {} N, minimum duration {} s; expected a finite threshold ≥ 0 N and a duration of 0–10 s",
                contact.threshold_n, contact.min_duration_s
            ),
        ));
    }

    // Markers.
    let to_m = if pts.count == 0 {
        1e-3
    } else {
        length_to_m(&pts.units)
            .ok_or_else(|| field_err("POINT:UNITS", format!("`{}` is not a length unit stance knows (mm, cm, m, in)", pts.units)))?
    };
    let mut labels = unique_labels(&pts.labels, "marker", &mut warnings);
    let sign_y = if options.mirror { -1.0 } else { 1.0 };
    if options.mirror {
        // The reflection must be in a vertical plane: refuse a lab whose
        // markers spread further along Y than along Z (a Y-up lab).
        let spread = |d: usize| {
            let v: Vec<f64> =
                pts.xyz.iter().zip(&pts.residual).filter(|(p, r)| **r >= 0.0 && p[d].is_finite()).map(|(p, _)| p[d] as f64).collect();
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max) - v.iter().copied().fold(f64::INFINITY, f64::min)
        };
        if spread(1) > spread(2) {
            return Err(field_err(
                "POINT:DATA",
                "the markers spread further along lab Y than along Z: mirroring (y → −y) needs a Z-up lab".into(),
            ));
        }
        let present: std::collections::BTreeSet<&str> = labels.iter().map(String::as_str).collect();
        let swapped: Vec<String> = labels.iter().map(|l| mirror_label(l, &present).unwrap_or_else(|| l.clone())).collect();
        labels = swapped;
        warnings.push("mirrored across the lab's XZ plane (y → −y): marker sides and event contexts Left/Right swapped".into());
    }
    let n = pts.count * pts.frames;
    let (mut marker, mut frame, mut time) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    let mut cols: [Vec<Option<f64>>; 4] = Default::default();
    for (k, label) in labels.iter().enumerate() {
        for f in 0..pts.frames {
            let i = pts.index(f, k);
            marker.push(label.clone());
            frame.push(f as i64);
            time.push(Some(f as f64 / pts.rate_hz));
            let valid = pts.residual[i] >= 0.0 && pts.xyz[i].iter().all(|v| v.is_finite());
            for (d, col) in cols.iter_mut().take(3).enumerate() {
                let sign = if d == 1 { sign_y } else { 1.0 };
                col.push(valid.then(|| sign * pts.xyz[i][d] as f64 * to_m));
            }
            cols[3].push(valid.then(|| pts.residual[i] as f64 * to_m));
        }
    }
    let [x, y, z, residual] = cols;
    let markers = RecordBatch::try_new(
        Arc::new(MARKERS.arrow_schema()),
        vec![repeat(s, n), repeat(t, n), strings(marker), ints(frame), floats(time), floats(x), floats(y), floats(z), floats(residual)],
    )
    .expect("markers schema");

    // Analogs.
    let an = &c3d.analogs;
    let channels = unique_labels(&an.labels, "channel", &mut warnings);
    let mut channel_units = BTreeMap::new();
    let m = an.channels * an.samples;
    let (mut ch, mut unit, mut sample, mut atime, mut value) =
        (Vec::with_capacity(m), Vec::with_capacity(m), Vec::with_capacity(m), Vec::with_capacity(m), Vec::with_capacity(m));
    for (c, label) in channels.iter().enumerate() {
        let u = an.units.get(c).cloned().unwrap_or_default();
        channel_units.insert(label.clone(), u.clone());
        for smp in 0..an.samples {
            ch.push(label.clone());
            unit.push(u.clone());
            sample.push(smp as i64);
            atime.push(Some(smp as f64 / an.rate_hz));
            let v = an.value(smp, c);
            value.push(v.is_finite().then_some(v));
        }
    }
    let analogs = RecordBatch::try_new(
        Arc::new(ANALOGS.arrow_schema()),
        vec![repeat(s, m), repeat(t, m), strings(ch), strings(unit), ints(sample), floats(atime), floats(value)],
    )
    .expect("analogs schema");

    // Forces.
    let plates = c3d.force_platforms()?;
    for p in &plates {
        warnings.extend(p.warnings.iter().cloned());
    }
    let mut fcols: [Vec<Option<f64>>; 10] = Default::default();
    let (mut plate_no, mut fsample, mut ftime) = (Vec::new(), Vec::new(), Vec::new());
    let mut vertical: Vec<(usize, Vec<f64>)> = Vec::with_capacity(plates.len());
    for plate in &plates {
        let wrenches = c3d.wrenches(plate, &options.wrench)?;
        vertical.push((plate.index, wrenches.iter().map(|w| w.force_n[2]).collect()));
        for (smp, w) in wrenches.into_iter().enumerate() {
            plate_no.push(plate.index as i64);
            fsample.push(smp as i64);
            ftime.push(Some(smp as f64 / an.rate_hz));
            let cop = w.cop_m.map_or([None; 3], |c| c.map(Some));
            // Under mirroring the force and the centre of pressure are
            // vectors (y negated), the moments pseudovectors (x and z negated).
            let values = [
                Some(w.force_n[0]),
                Some(sign_y * w.force_n[1]),
                Some(w.force_n[2]),
                Some(sign_y * w.moment_nm[0]),
                Some(w.moment_nm[1]),
                Some(sign_y * w.moment_nm[2]),
                cop[0],
                cop[1].map(|y| sign_y * y),
                cop[2],
                w.tz_nm.map(|t| sign_y * t),
            ];
            for (k, v) in values.into_iter().enumerate() {
                fcols[k].push(v.filter(|x| x.is_finite()));
            }
        }
    }
    let nf = plate_no.len();
    let forces = RecordBatch::try_new(
        Arc::new(FORCES.arrow_schema()),
        [repeat(s, nf), repeat(t, nf), ints(plate_no), ints(fsample), floats(ftime)]
            .into_iter()
            .chain(fcols.into_iter().map(floats))
            .collect(),
    )
    .expect("forces schema");

    // Events: the file's, then the plates' contacts on the unfiltered force.
    let detected = force_events(&vertical, an.rate_hz, contact);
    let ms = contact.min_duration_s * 1e3;
    let describe = |e: &ForceEvent| match e.label {
        "Force On" => format!("unfiltered Fz above {} N for at least {ms} ms", contact.threshold_n),
        _ => format!("unfiltered Fz at or below {} N for at least {ms} ms", contact.threshold_n),
    };
    let ne = c3d.events.len() + detected.len();
    let events = RecordBatch::try_new(
        Arc::new(EVENTS.arrow_schema()),
        vec![
            repeat(s, ne),
            repeat(t, ne),
            strings(c3d.events.iter().map(|e| e.label.clone()).chain(detected.iter().map(|e| e.label.to_string())).collect()),
            strings(
                c3d.events
                    .iter()
                    .map(|e| if options.mirror { mirror_context(&e.context) } else { e.context.clone() })
                    .chain(detected.iter().map(|e| format!("Plate {}", e.plate)))
                    .collect(),
            ),
            floats(c3d.events.iter().map(|e| Some(e.time_s)).chain(detected.iter().map(|e| Some(e.time_s))).collect()),
            strings(c3d.events.iter().map(|e| e.description.clone()).chain(detected.iter().map(describe)).collect()),
            strings(c3d.events.iter().map(|e| e.source.to_string()).chain(detected.iter().map(|_| "force".to_string())).collect()),
        ],
    )
    .expect("events schema");

    // Trial.
    let one = |v: &str| repeat(v, 1);
    let int1 = |v: usize| ints(vec![v as i64]);
    let trial = RecordBatch::try_new(
        Arc::new(TRIAL_INFO.arrow_schema()),
        vec![
            one(s),
            one(t),
            one(&file),
            one(&stance_table::hash_bytes(&bytes)),
            one(c3d.processor.name()),
            one(if c3d.float_storage { "float" } else { "integer" }),
            one(&c3d.manufacturer()),
            one(&pts.units),
            floats(vec![Some(pts.rate_hz)]),
            floats(vec![Some(an.rate_hz)]),
            int1(c3d.first_frame),
            int1(pts.frames),
            int1(pts.count),
            int1(an.channels),
            int1(an.samples),
            int1(plates.len()),
            one(&plates.iter().map(|p| p.kind.to_string()).collect::<Vec<_>>().join(" ")),
            int1(warnings.len()),
            one(&warnings.join("\n")),
        ],
    )
    .expect("trial schema");

    Ok(Imported {
        trial,
        markers,
        analogs,
        forces,
        events,
        channel_units,
        warnings,
        synthetic: c3d.parameters.number("STANCE", "SYNTHETIC").is_some_and(|v| v != 0.0),
    })
}
