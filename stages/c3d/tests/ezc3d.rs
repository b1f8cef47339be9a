//! Differential test against ezc3d over the public corpus: counts, rates,
//! labels, points, residuals, analogs and force-platform outputs at the
//! sampled frames of `tests/reference/fixtures/c3d_ezc3d.json` (written by
//! `tests/reference/c3d_ezc3d.py`, ezc3d pinned in requirements.txt).

mod common;
use common::*;

use serde_json::Value;
use stance_c3d::forceplate::WrenchOptions;

fn fixture() -> Value {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/reference/fixtures/c3d_ezc3d.json");
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn num(v: &Value) -> Option<f64> {
    v.as_f64()
}

/// |a − b| within float32 precision of the larger magnitude.
fn close32(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 2e-6 * a.abs().max(b.abs()).max(scale)
}

#[derive(Default)]
struct Tally {
    files: usize,
    points: usize,
    analogs: usize,
    wrenches: usize,
    worst_point: f64,
    worst_analog: f64,
    worst_force: f64,
    worst_cop_mm: f64,
    worst_tz: f64,
    worst_moment: f64,
    skipped: Vec<String>,
    skipped_plates: Vec<String>,
    negative_offsets: usize,
    gap_words: usize,
    failures: Vec<String>,
}

#[test]
fn agrees_with_ezc3d_on_every_file_it_reads() {
    let Some(dir) = corpus() else { return };
    let fx = fixture();
    let files = fx["files"].as_object().unwrap();
    let mut t = Tally::default();
    for (rel, e) in files {
        if e.get("error").is_some() {
            continue;
        }
        // ezc3d takes the layout from the parameters and misreads these
        // (tests/reference/C3D_EZC3D_NOTES.md): nothing to compare against.
        if e.get("ezc3d_known_misread").is_some_and(|v| !v.is_null() && v != &Value::Bool(false)) {
            t.skipped.push(rel.clone());
            continue;
        }
        let path = dir.join(rel);
        let c = match stance_c3d::read_file(&path) {
            Ok(c) => c,
            Err(err) => {
                t.failures.push(format!("{rel}: ezc3d reads it, we do not: {err}"));
                continue;
            }
        };
        t.files += 1;
        let mut fail = |m: String| t.failures.push(format!("{rel}: {m}"));
        let h = &e["header"];
        if h["points"]["size"].as_u64() != Some(c.points.count as u64) {
            fail(format!("points {} vs ezc3d {}", c.points.count, h["points"]["size"]));
        }
        if h["analogs"]["size"].as_u64() != Some(c.analogs.channels as u64) {
            fail(format!("analog channels {} vs ezc3d {}", c.analogs.channels, h["analogs"]["size"]));
        }
        // Points.
        let p = &e["points"];
        if p["n_frames"].as_u64() != Some(c.points.frames as u64) {
            fail(format!("frames {} vs ezc3d {}", c.points.frames, p["n_frames"]));
        }
        let labels: Vec<&str> = p["labels"].as_array().unwrap().iter().map(|l| l.as_str().unwrap_or("")).collect();
        for (k, l) in labels.iter().enumerate().take(c.points.count) {
            if c.points.labels[k] != l.trim() {
                fail(format!("point label {k}: `{}` vs ezc3d `{l}`", c.points.labels[k]));
                break;
            }
        }
        for s in p["samples"].as_array().unwrap() {
            let f = s["frame"].as_u64().unwrap() as usize;
            if f >= c.points.frames {
                continue;
            }
            for k in 0..c.points.count {
                let i = c.points.index(f, k);
                let r = num(&s["residual"][k]);
                let ours_valid = c.points.residual[i] >= 0.0;
                let theirs_valid = num(&s["x"][k]).is_some() || r.is_some_and(|r| r >= 0.0);
                if ours_valid != theirs_valid {
                    // ezc3d keeps a float word of 65535.0 (int16 −1: invalid) as valid.
                    if !ours_valid && r.is_some_and(|r| (r - 255.0 * c.scale as f64).abs() < 1e-3) {
                        t.gap_words += 1;
                        continue;
                    }
                    fail(format!("frame {f} point {k}: valid {ours_valid} vs ezc3d {theirs_valid} (residual {r:?})"));
                    continue;
                }
                if !ours_valid {
                    continue;
                }
                for (d, key) in ["x", "y", "z"].iter().enumerate() {
                    let ours = c.points.xyz[i][d] as f64;
                    let Some(theirs) = num(&s[key][k]) else {
                        if !ours.is_nan() {
                            fail(format!("frame {f} point {k} {key}: {ours} vs ezc3d NaN"));
                        }
                        continue;
                    };
                    t.worst_point = t.worst_point.max((ours - theirs).abs() / theirs.abs().max(1.0));
                    if !close32(ours, theirs, 1.0) {
                        fail(format!("frame {f} point {k} {key}: {ours} vs ezc3d {theirs}"));
                    }
                }
                // ezc3d swaps the two bytes of the residual word: its
                // "residual" is our camera byte × |scale|, its camera mask
                // our residual byte (low 7 bits).
                let scale = c.scale as f64;
                let our_residual_byte = (c.points.residual[i] as f64 / scale).round() as u32;
                if let (Some(r), Some(mask)) = (r, s["camera_mask"][k].as_u64()) {
                    if (c.points.cameras[i] as f64 * scale - r).abs() > 1e-3 * r.abs().max(1.0) {
                        fail(format!("frame {f} point {k}: camera byte {} vs ezc3d residual {r}", c.points.cameras[i]));
                    }
                    if (our_residual_byte & 0x7f) as u64 != mask {
                        fail(format!("frame {f} point {k}: residual byte {our_residual_byte} vs ezc3d camera mask {mask}"));
                    }
                }
                t.points += 1;
            }
        }
        // Analogs. ezc3d subtracts |OFFSET|; skip channels with a negative one.
        let offsets = c.parameters.numbers("ANALOG", "OFFSET").unwrap_or_default();
        let a = &e["analogs"];
        for s in a["samples"].as_array().unwrap() {
            let smp = s["index"].as_u64().unwrap() as usize;
            if smp >= c.analogs.samples {
                continue;
            }
            for (ch, v) in s["values"].as_array().unwrap().iter().enumerate() {
                let Some(theirs) = num(v) else { continue };
                if offsets.get(ch).is_some_and(|o| *o < 0.0) {
                    t.negative_offsets += 1;
                    continue;
                }
                let ours = c.analogs.value(smp, ch);
                t.worst_analog = t.worst_analog.max((ours - theirs).abs() / theirs.abs().max(1e-3));
                if !close32(ours, theirs, 1e-6) {
                    fail(format!("analog sample {smp} channel {ch}: {ours} vs ezc3d {theirs}"));
                }
                t.analogs += 1;
            }
        }
        // Force platforms: ezc3d does not remove the ZERO baseline; compare
        // without it. ezc3d works in mm and N·mm.
        let Some(plats) = e["platforms"].as_array() else { continue };
        let ours = match c.force_platforms() {
            Ok(p) => p,
            Err(err) => {
                fail(format!("force platforms: {err}"));
                continue;
            }
        };
        if ours.len() != plats.len() {
            fail(format!("{} platforms vs ezc3d {}", ours.len(), plats.len()));
            continue;
        }
        let options = WrenchOptions { cop_threshold_n: 0.0, zero_baseline: false };
        let unsigned = c.parameters.string("ANALOG", "FORMAT").is_some_and(|f| f.eq_ignore_ascii_case("UNSIGNED"));
        for (plate, theirs) in ours.iter().zip(plats) {
            // ezc3d departs from the specification here (C3D_EZC3D_NOTES.md):
            // it subtracts |OFFSET| (wrong for UNSIGNED offsets above 32767,
            // stored negative) and reverses a type-3 plate's (a, b) with az0.
            let bad_offset = unsigned && plate.channels.iter().any(|&ch| offsets.get(ch).is_some_and(|o| *o < 0.0));
            let flipped_type3 = plate.kind == 3 && plate.warnings.iter().any(|w| w.contains("az0 > 0"));
            if bad_offset || flipped_type3 {
                t.skipped_plates.push(format!(
                    "{rel} platform {} ({})",
                    plate.index,
                    if bad_offset { "UNSIGNED offset > 32767" } else { "type 3 with az0 > 0" }
                ));
                continue;
            }
            let w = match c.wrenches(plate, &options) {
                Ok(w) => w,
                Err(err) => {
                    fail(format!("platform {}: {err}", plate.index));
                    continue;
                }
            };
            // ezc3d works in POINT:UNITS and N·POINT:UNITS.
            let unit = plate.length_to_m;
            for s in theirs["samples"].as_array().unwrap() {
                let smp = s["index"].as_u64().unwrap() as usize;
                let Some(ours) = w.get(smp) else { continue };
                let force: Vec<Option<f64>> = s["force"].as_array().unwrap().iter().map(num).collect();
                let fscale = force.iter().flatten().fold(1.0f64, |m, v| m.max(v.abs()));
                for (d, theirs) in force.iter().enumerate() {
                    if let Some(f) = *theirs {
                        t.worst_force = t.worst_force.max((ours.force_n[d] - f).abs() / fscale);
                        if (ours.force_n[d] - f).abs() > 1e-6 * fscale {
                            fail(format!("platform {} sample {smp} force[{d}]: {} vs ezc3d {f}", plate.index, ours.force_n[d]));
                        }
                    }
                }
                // ezc3d's moment is about the plate centre; ours about the lab origin.
                let centre = plate.centre_m;
                let f = ours.force_n;
                let cxf = [centre[1] * f[2] - centre[2] * f[1], centre[2] * f[0] - centre[0] * f[2], centre[0] * f[1] - centre[1] * f[0]];
                let moment: Vec<Option<f64>> = s["moment"].as_array().unwrap().iter().map(num).collect();
                let mscale = moment.iter().flatten().fold(fscale * 0.01 / unit, |m, v| m.max(v.abs())) * unit;
                for (d, theirs) in moment.iter().enumerate() {
                    if let Some(m) = *theirs {
                        let err = ((ours.moment_nm[d] - cxf[d]) - m * unit).abs();
                        t.worst_moment = t.worst_moment.max(err / mscale);
                        if err > 1e-6 * mscale {
                            fail(format!(
                                "platform {} sample {smp} moment[{d}]: {} vs ezc3d {} N·m",
                                plate.index,
                                ours.moment_nm[d] - cxf[d],
                                m * unit
                            ));
                        }
                    }
                }
                // COP and Tz where the plate is loaded (|Fz| > 10 N).
                let fz = force[2].unwrap_or(0.0);
                if fz.abs() > 10.0 {
                    let cop: Vec<Option<f64>> = s["center_of_pressure"].as_array().unwrap().iter().map(num).collect();
                    if let (Some(oc), [Some(x), Some(y), Some(z)]) = (ours.cop_m, cop.as_slice()) {
                        for (d, v) in [x, y, z].iter().enumerate() {
                            let err = (oc[d] - **v * unit).abs();
                            t.worst_cop_mm = t.worst_cop_mm.max(err * 1e3);
                            if err > 1e-6 * (v.abs() * unit).max(0.1) {
                                fail(format!("platform {} sample {smp} cop[{d}]: {} m vs ezc3d {} m", plate.index, oc[d], **v * unit));
                            }
                        }
                    }
                    let tz: Vec<Option<f64>> = s["Tz"].as_array().unwrap().iter().map(num).collect();
                    if let (Some(otz), Some(Some(z))) = (ours.tz_nm, tz.get(2)) {
                        let err = (otz - z * unit).abs();
                        t.worst_tz = t.worst_tz.max(err / mscale);
                        if err > 1e-6 * mscale {
                            fail(format!("platform {} sample {smp} Tz: {otz} vs ezc3d {} N·m", plate.index, z * unit));
                        }
                    }
                }
                t.wrenches += 1;
            }
        }
    }
    eprintln!(
        "compared {} files: {} point samples (worst rel {:.1e}), {} analog values (worst rel {:.1e}), {} wrenches (force worst rel {:.1e}, moment worst rel {:.1e}, COP worst {:.1e} mm, Tz worst rel {:.1e})",
        t.files, t.points, t.worst_point, t.analogs, t.worst_analog, t.wrenches, t.worst_force, t.worst_moment, t.worst_cop_mm, t.worst_tz
    );
    eprintln!(
        "not compared: {} files ezc3d misreads {:?}; {} analog values on channels with a negative OFFSET; {} gap words (65535.0) ezc3d takes as valid",
        t.skipped.len(),
        t.skipped,
        t.negative_offsets,
        t.gap_words
    );
    eprintln!("platforms not compared: {} {:?}", t.skipped_plates.len(), t.skipped_plates);
    let n = t.failures.len();
    for f in t.failures.iter().take(60) {
        eprintln!("MISMATCH {f}");
    }
    assert!(n == 0, "{n} mismatches with ezc3d");
}
