//! sample10 holds one trial stored with a type-2 and with a type-4 platform.
//! Our lab-frame wrenches from the two agree as far as the files allow: the
//! type-2 file's channels are the type-4 file's channels times per-channel
//! gains that differ from CAL_MATRIX's diagonal by 0.74–1.01 (the files were
//! calibrated differently), so they cannot agree exactly.
//! Precisely: each type-2 channel is a gain times the *uncalibrated* type-4
//! channel, so the type-2 file also lacks CAL_MATRIX's cross-talk terms.
//! This test measures that, rather than assuming it.

mod common;
use common::corpus;

use stance_c3d::forceplate::WrenchOptions;

#[test]
fn type2_and_type4_give_the_same_wrench_up_to_the_files_gains() {
    let Some(corpus) = corpus() else { return };
    let dir = corpus.join("BTKData/C3DSamples/c3d.org/sample10");
    let t2 = stance_c3d::read_file(&dir.join("TYPE-2.C3D")).unwrap();
    let t4 = stance_c3d::read_file(&dir.join("TYPE-4.C3D")).unwrap();
    assert_eq!(t2.points.xyz, t4.points.xyz, "the same trial");
    let (p2, p4) = (&t2.force_platforms().unwrap()[0], &t4.force_platforms().unwrap()[0]);
    assert_eq!((p2.kind, p4.kind), (2, 4));
    // Channel relation: type-2 channel k = g_k · raw type-4 channel k.
    let cal = p4.cal_matrix.unwrap();
    let n = t2.analogs.samples;
    let mut gains = [0.0; 6];
    let mut worst_fit = 0.0f64;
    for (k, gain) in gains.iter_mut().enumerate() {
        let a: Vec<f64> = (0..n).map(|s| t2.analogs.value(s, p2.channels[k])).collect();
        let b: Vec<f64> = (0..n).map(|s| t4.analogs.value(s, p4.channels[k])).collect();
        let g = a.iter().zip(&b).map(|(x, y)| x * y).sum::<f64>() / b.iter().map(|y| y * y).sum::<f64>();
        *gain = g;
        let peak = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let fit = a.iter().zip(&b).map(|(x, y)| (x - g * y).abs()).fold(0.0f64, f64::max) / peak;
        worst_fit = worst_fit.max(fit);
    }
    let relative: Vec<f64> = (0..6).map(|k| gains[k] / cal[k][k]).collect();
    eprintln!("type-2 channel = g · raw type-4 channel; g / CAL diagonal = {relative:.3?}; worst fit residual {worst_fit:.1e} of peak");
    assert!(worst_fit < 1e-3, "the two files are not the same trial up to channel gains");
    assert!(relative.iter().any(|g| (g - 1.0).abs() > 0.05), "the gains match CAL: the wrenches must then agree exactly");
    // The wrenches, lab frame, where the plate is loaded.
    let opts = WrenchOptions::default();
    let (w2, w4) = (t2.wrenches(p2, &opts).unwrap(), t4.wrenches(p4, &opts).unwrap());
    let peak = w2.iter().map(|w| w.force_n[2]).fold(0.0f64, f64::max);
    let (mut df, mut dcop, mut rms, mut m) = (0.0f64, 0.0f64, 0.0f64, 0usize);
    for (a, b) in w2.iter().zip(&w4) {
        if a.force_n[2] < 100.0 {
            continue;
        }
        for d in 0..3 {
            df = df.max((a.force_n[d] - b.force_n[d]).abs());
        }
        rms += (a.force_n[2] - b.force_n[2]).powi(2);
        m += 1;
        if let (Some(c2), Some(c4)) = (a.cop_m, b.cop_m) {
            dcop = dcop.max(((c2[0] - c4[0]).powi(2) + (c2[1] - c4[1]).powi(2)).sqrt());
        }
    }
    let rms = (rms / m as f64).sqrt();
    eprintln!(
        "{m} loaded samples, peak Fz {peak:.0} N: max |ΔF| {df:.1} N ({:.1} % of peak), rms ΔFz {rms:.1} N, max |ΔCOP| {:.1} mm",
        100.0 * df / peak,
        dcop * 1e3
    );
    assert!(df < 0.03 * peak && dcop < 0.025);
}
