//! The corpus stores some trials in several processor formats. ezc3d cannot
//! read SGI/MIPS files, so these are checked against their Intel twins: the
//! same trial must give the same numbers in every format.

mod common;

use std::path::{Path, PathBuf};

fn dir() -> Option<PathBuf> {
    Some(common::corpus()?.join("BTKData/C3DSamples/c3d.org"))
}

fn same_trial(a: &Path, b: &Path) {
    let x = stance_c3d::read_file(a).unwrap();
    let y = stance_c3d::read_file(b).unwrap();
    let what = format!("{} vs {}", a.display(), b.display());
    assert_ne!(x.processor, y.processor, "{what}: twins in different formats");
    assert_eq!(x.points.labels, y.points.labels, "{what}");
    assert_eq!(x.points.frames, y.points.frames, "{what}");
    assert_eq!(x.analogs.channels, y.analogs.channels, "{what}");
    assert_eq!(x.analogs.samples, y.analogs.samples, "{what}");
    // Float twins agree to float32. Integer twins were quantised separately
    // by their writers: a value may differ by one count (one POINT:SCALE,
    // one ANALOG:SCALE step), never more.
    let (mut worst, mut one_count) = (0.0f64, 0usize);
    let count = if x.float_storage { 0.0 } else { x.scale as f64 * 1.001 };
    for i in 0..x.points.xyz.len() {
        assert_eq!(x.points.residual[i] < 0.0, y.points.residual[i] < 0.0, "{what}: validity of {i}");
        if x.points.residual[i] >= 0.0 {
            for d in 0..3 {
                let (p, q) = (x.points.xyz[i][d] as f64, y.points.xyz[i][d] as f64);
                let e = (p - q).abs();
                if e > 1.2e-7 * p.abs().max(1.0) {
                    assert!(e <= count, "{what}: frame {} point {} axis {d}: {p} vs {q}", i / x.points.count, i % x.points.count);
                    one_count += 1;
                }
                worst = worst.max(e / p.abs().max(1.0));
            }
        }
    }
    let scales = x.parameters.numbers("ANALOG", "SCALE").unwrap_or_default();
    let gen_scale = x.parameters.number("ANALOG", "GEN_SCALE").unwrap_or(1.0);
    let mut worst_analog = 0.0f64;
    for (k, (p, q)) in x.analogs.values.iter().zip(&y.analogs.values).enumerate() {
        let e = (p - q).abs();
        if e > 1.2e-7 * p.abs().max(1.0) {
            let step =
                if x.float_storage { 0.0 } else { (scales.get(k % x.analogs.channels).copied().unwrap_or(1.0) * gen_scale).abs() * 1.001 };
            assert!(e <= step, "{what}: analog value {k}: {p} vs {q}");
            one_count += 1;
        }
        worst_analog = worst_analog.max(e / p.abs().max(1.0));
    }
    let (fx, fy) = (x.force_platforms().unwrap(), y.force_platforms().unwrap());
    assert_eq!(fx.len(), fy.len(), "{what}");
    for (p, q) in fx.iter().zip(&fy) {
        let (wx, wy) = (x.wrenches(p, &Default::default()).unwrap(), y.wrenches(q, &Default::default()).unwrap());
        for (a, b) in wx.iter().zip(&wy) {
            for d in 0..3 {
                assert!((a.force_n[d] - b.force_n[d]).abs() <= 1e-2 * a.force_n[d].abs().max(10.0), "{what}: force");
            }
        }
    }
    eprintln!(
        "{what}: the same trial (worst relative difference: points {worst:.1e}, analogs {worst_analog:.1e}; {one_count} values one count apart)"
    );
}

#[test]
fn mips_and_dec_files_match_their_intel_twins() {
    let Some(d) = dir() else { return };
    same_trial(&d.join("sample01/Eb015pi.c3d"), &d.join("sample01/Eb015si.c3d")); // Intel vs MIPS, integer
    same_trial(&d.join("sample01/Eb015pi.c3d"), &d.join("sample01/Eb015vi.c3d")); // Intel vs DEC, integer
    same_trial(&d.join("sample02/pc_real.c3d"), &d.join("sample02/sgi_real.c3d")); // Intel vs MIPS, float
    same_trial(&d.join("sample02/pc_int.c3d"), &d.join("sample02/DEC_INT.C3D")); // Intel vs DEC, integer
}
