//! A user's mistake ends a stage binary with one line on standard error —
//! `NAME: error: …` naming the file — and status 1, also when the
//! environment asks Rust for backtraces (`RUST_BACKTRACE=1`): a backtrace is
//! for a bug, not for a missing or foreign input.

use stance_e2e::bin_dir;
use std::process::Command;

/// Each stage binary with arguments that read a file that is not there.
const CASES: &[(&str, &[&str])] = &[
    ("stance-import", &["/nonexistent/trial.c3d", "--out", "/nonexistent/out"]),
    ("stance-filter", &["/nonexistent/markers.parquet", "--out", "/nonexistent/out.parquet", "--lowpass", "20"]),
    ("stance-emg", &["/nonexistent/emg.parquet", "--out", "/nonexistent/out.parquet", "--muscle", "VL"]),
    (
        "stance-id",
        &[
            "--poses",
            "/nonexistent/poses.parquet",
            "--subject-model",
            "/nonexistent/model.parquet",
            "--segments",
            "/nonexistent/segments.parquet",
            "--forces",
            "/nonexistent/forces.parquet",
            "--out",
            "/nonexistent/kinetics.parquet",
            "--out-metrics",
            "/nonexistent/metrics.parquet",
        ],
    ),
    (
        "stance-kinematics",
        &[
            "calibrate",
            "/nonexistent/static.parquet",
            "--marker-set",
            "/nonexistent/set.toml",
            "--out-model",
            "/nonexistent/m.parquet",
            "--out-segments",
            "/nonexistent/s.parquet",
        ],
    ),
    ("stance-sim", &["run", "--scenario", "drop-landing", "--params", "/nonexistent/params.toml", "--out", "/nonexistent/out.parquet"]),
    (
        "stance-calibrate",
        &[
            "run",
            "--targets",
            "/nonexistent/targets.parquet",
            "--initial",
            "/nonexistent/initial.toml",
            "--out",
            "/nonexistent/c.toml",
            "--out-fit",
            "/nonexistent/fit.parquet",
        ],
    ),
    (
        "stance-diagnose",
        &[
            "--coordinates",
            "/nonexistent/coordinates.parquet",
            "--forces",
            "/nonexistent/forces.parquet",
            "--events",
            "/nonexistent/events.parquet",
            "--base",
            "/nonexistent/base.toml",
            "--out",
            "/nonexistent/diagnosis",
        ],
    ),
    ("stance-mc", &["run", "--params", "/nonexistent/params.toml", "--id", "S01", "--out", "/nonexistent/simulations.parquet"]),
    ("stance-stats", &["describe", "/nonexistent/metrics.parquet", "--out", "/nonexistent/out.parquet"]),
    (
        "stance-report",
        &["--metrics", "/nonexistent/metrics.parquet", "--out", "/nonexistent/report.html", "--figures", "/nonexistent/figures"],
    ),
];

#[test]
fn a_missing_input_is_one_line_without_a_backtrace() {
    for (bin, args) in CASES {
        let out = Command::new(bin_dir().join(bin)).args(*args).env("RUST_BACKTRACE", "1").output().expect("run the binary");
        let stderr = String::from_utf8_lossy(&out.stderr);
        if stderr.starts_with("error: ") && stderr.contains("Usage:") {
            // clap's own message for an argument list this test got wrong
            panic!("{bin}: the test's arguments are not accepted: {stderr}");
        }
        assert_eq!(out.status.code(), Some(1), "{bin}: exit status, stderr: {stderr}");
        let lines: Vec<&str> = stderr.lines().collect();
        assert_eq!(lines.len(), 1, "{bin}: one line expected, got:\n{stderr}");
        assert!(lines[0].starts_with(&format!("{bin}: error: ")), "{bin}: {stderr}");
        assert!(lines[0].contains("/nonexistent/"), "{bin}: the file is not named: {stderr}");
        assert!(!stderr.contains("backtrace") && !stderr.contains("Caused by"), "{bin}: {stderr}");
    }
}
