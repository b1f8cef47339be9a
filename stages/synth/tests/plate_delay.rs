//! A force plate whose clock runs behind the markers' (`--plate-delay-ms`,
//! the diagnosis benchmark's hidden `sync_offset`): the same draw recorded
//! with the plate in step and with it late by D ms has the same markers and
//! events bit for bit, and plate channels that are the in-step recording's
//! shifted by exactly D samples of the 1 kHz analog rate — the shift that
//! best aligns the two is D, and at it they differ by the plate's noise
//! alone.

use stance_sim::scenario::Kind;
use stance_synth::{SynthOptions, write_cohort};

fn recording(delay_ms: f64, dir: &std::path::Path) -> stance_c3d::C3d {
    let mut opts = SynthOptions::new(Kind::Sidestep, 1, 1, 7);
    opts.truth = false;
    opts.plate_delay_ms = delay_ms;
    write_cohort(dir, &opts).unwrap();
    let manifest = std::fs::read_to_string(dir.join("cohort.csv")).unwrap();
    if delay_ms != 0.0 {
        assert!(manifest.contains(&format!("--plate-delay-ms {delay_ms}")), "the manifest's command says the delay: {manifest}");
    }
    stance_c3d::read_file(&dir.join("trials/S01_T01.c3d")).unwrap()
}

/// Σ (a[i] − b[i − shift])² of the vertical force over the samples both have.
fn misfit(a: &stance_c3d::C3d, b: &stance_c3d::C3d, fz: usize, shift: i64) -> (f64, f64) {
    let n = a.analogs.samples as i64;
    let (mut sum, mut worst) = (0.0, 0.0f64);
    for i in 20..n - 20 {
        let d = a.analogs.value(i as usize, fz) - b.analogs.value((i - shift) as usize, fz);
        sum += d * d;
        worst = worst.max(d.abs());
    }
    (sum, worst)
}

#[test]
fn a_late_plate_clock_shifts_the_forces_and_nothing_else() {
    let tmp = std::env::temp_dir().join(format!("stance-plate-delay-{}", std::process::id()));
    let in_step = recording(0.0, &tmp.join("in-step"));
    let fz = in_step.analogs.labels.iter().position(|l| l == "Fz1").expect("a vertical force channel");
    for delay in [5.0, -3.0] {
        let late = recording(delay, &tmp.join(format!("late{delay}")));
        assert_eq!(late.points, in_step.points, "{delay} ms: the markers moved");
        assert_eq!(late.events, in_step.events, "{delay} ms: the events moved");
        assert_eq!(late.analogs.samples, in_step.analogs.samples);
        let fits: Vec<(i64, f64, f64)> = (-10..=10).map(|s| (s, misfit(&late, &in_step, fz, s))).map(|(s, (m, w))| (s, m, w)).collect();
        let best = fits.iter().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
        let (_, _, worst_in_step) = fits.iter().find(|f| f.0 == 0).copied().unwrap();
        eprintln!(
            "plate {delay:+} ms late: best shift {} samples (largest difference {:.1} N there; {:.1} N unshifted)",
            best.0, best.2, worst_in_step
        );
        assert_eq!(best.0 as f64, delay, "the plate is {delay} ms late, the forces best align at {} samples", best.0);
        // The plate's noise (1.5 N per sample) drawn twice: within 8 SD of the difference of two draws.
        assert!(best.2 < 8.0 * 1.5 * 2f64.sqrt(), "{delay} ms: {:.1} N off at the best shift", best.2);
        assert!(worst_in_step > 100.0, "{delay} ms: the impact should differ unshifted ({worst_in_step:.1} N)");
    }
    std::fs::remove_dir_all(&tmp).ok();
}
