//! `stance-mc` on the committed calibrated study models
//! (data/calibrated/sidestep): bit-identical tables on 1 and 2 threads and
//! for any split into shards; the summary against the per-simulation rows;
//! a small study (a man and a woman × 7 series × 200) to its Friedman
//! table; bad input as one clear line.

use std::process::Command;

use stance_e2e::{Project, bin_dir, repo_root};
use stance_table::io::read_table;

fn model(subject: &str) -> String {
    repo_root().join(format!("data/calibrated/sidestep/{subject}_calibrated.toml")).display().to_string()
}

/// Run a binary in the project; (success, stderr).
fn call(p: &Project, bin: &str, args: &[&str], threads: &str) -> (bool, String) {
    let o = Command::new(bin_dir().join(bin)).args(args).env("RAYON_NUM_THREADS", threads).current_dir(&p.dir).output().unwrap();
    (o.status.success(), String::from_utf8_lossy(&o.stderr).into_owned())
}

fn mc(p: &Project, args: &[&str], threads: &str) {
    let (ok, err) = call(p, "stance-mc", args, threads);
    assert!(ok, "stance-mc {args:?}: {err}");
}

#[test]
fn the_tables_are_the_same_bits_on_any_threads_and_shards() {
    let p = Project::new("mc-shards");
    let m = model("S11");
    let run = |extra: &[&str], out: &str, threads: &str| {
        let mut args = vec!["run", "--params", &m, "--id", "S11", "--samples", "41", "--seed", "3", "--out"];
        let sims = format!("{out}.parquet");
        args.push(&sims);
        args.extend(extra);
        mc(&p, &args, threads);
    };
    run(&["--out-summary", "two_summary.parquet"], "two", "2");
    run(&["--out-summary", "one_summary.parquet"], "one", "1");
    for i in 1..=3 {
        run(&["--shard", &format!("{i}/3")], &format!("shard{i}"), "2");
    }
    // The shards in any order.
    mc(
        &p,
        &[
            "merge",
            "shard3.parquet",
            "shard1.parquet",
            "shard2.parquet",
            "--out",
            "merged.parquet",
            "--out-summary",
            "merged_summary.parquet",
        ],
        "2",
    );
    let bytes = |f: &str| std::fs::read(p.path(f)).unwrap();
    for (a, b) in [("two", "one"), ("two", "merged"), ("two_summary", "one_summary"), ("two_summary", "merged_summary")] {
        assert!(bytes(&format!("{a}.parquet")) == bytes(&format!("{b}.parquet")), "{a}.parquet and {b}.parquet differ");
    }
    // The summary counts what the rows say.
    let sims = read_table(&p.path("two.parquet")).unwrap();
    assert_eq!((sims.table_name.as_deref(), sims.num_rows()), (Some("mc_simulations"), 7 * 41));
    let summary = read_table(&p.path("two_summary.parquet")).unwrap();
    assert_eq!((summary.table_name.as_deref(), summary.num_rows()), (Some("mc_summary"), 7));
    let (series, valgus, diverged) =
        (sims.str("series").unwrap(), sims.f64("peak_valgus_moment_nm").unwrap(), sims.bool("diverged").unwrap());
    let flag = sims.bool("injury_valgus").unwrap();
    let (ss, sn, sv, smean) = (
        summary.str("series").unwrap(),
        summary.i64("samples").unwrap(),
        summary.i64("injuries_valgus").unwrap(),
        summary.f64("valgus_mean_nm").unwrap(),
    );
    for r in 0..summary.num_rows() {
        let rows: Vec<usize> = (0..sims.num_rows()).filter(|&k| series.value(k) == ss.value(r)).collect();
        assert_eq!(sn.value(r), rows.len() as i64);
        let ran: Vec<usize> = rows.iter().copied().filter(|&k| !diverged.value(k)).collect();
        assert_eq!(sv.value(r), ran.iter().filter(|&&k| flag.value(k)).count() as i64, "{}", ss.value(r));
        for &k in &ran {
            assert_eq!(flag.value(k), valgus.value(k) > 125.0);
        }
        let mean = ran.iter().map(|&k| valgus.value(k)).sum::<f64>() / ran.len() as f64;
        assert!((smean.value(r) - mean).abs() <= 1e-9 * mean.abs().max(1.0), "{}: {} vs {mean}", ss.value(r), smean.value(r));
    }
    // A shard missing, or given twice, is refused.
    let (ok, err) =
        call(&p, "stance-mc", &["merge", "shard1.parquet", "shard2.parquet", "--out", "x.parquet", "--out-summary", "y.parquet"], "2");
    assert!(!ok && err.contains("missing 3/3"), "{err}");
    let (ok, err) =
        call(&p, "stance-mc", &["merge", "shard1.parquet", "shard1.parquet", "--out", "x.parquet", "--out-summary", "y.parquet"], "2");
    assert!(!ok && err.contains("given twice"), "{err}");
}

#[test]
fn a_small_study_runs_to_its_friedman_table() {
    let p = Project::new("mc-study");
    // The calibrated models' valgus moments stay far under the study's
    // 125 N m (docs/measured.md), so this small study counts injuries at
    // 20 N m to give the test's Friedman table something to rank.
    for s in ["S01", "S02"] {
        let (m, sims, summary) = (model(s), format!("{s}_sims.parquet"), format!("{s}_summary.parquet"));
        mc(
            &p,
            &[
                "run",
                "--params",
                &m,
                "--id",
                s,
                "--samples",
                "200",
                "--valgus-threshold-nm",
                "20",
                "--out",
                &sims,
                "--out-summary",
                &summary,
            ],
            "2",
        );
    }
    let (ok, err) = call(
        &p,
        "stance-stats",
        &[
            "friedman",
            "S01_summary.parquet",
            "S02_summary.parquet",
            "--block",
            "subject",
            "--condition",
            "series",
            "--value",
            "injuries_valgus",
            "--out",
            "friedman.parquet",
            "--out-pairwise",
            "pairwise.parquet",
        ],
        "2",
    );
    assert!(ok, "{err}");
    let f = read_table(&p.path("friedman.parquet")).unwrap();
    assert_eq!((f.table_name.as_deref(), f.num_rows()), (Some("friedman"), 7));
    let ranks = f.f64("mean_rank").unwrap();
    let sum: f64 = (0..7).map(|r| ranks.value(r)).sum();
    assert!((sum - 28.0).abs() < 1e-9, "mean ranks of 7 conditions sum to 7·8/2: {sum}");
    assert_eq!(f.i64("n_blocks").unwrap().value(0), 2);
    let pairwise = read_table(&p.path("pairwise.parquet")).unwrap();
    assert_eq!(pairwise.num_rows(), 21, "every pair of 7 series");
}

#[test]
fn bad_input_is_one_clear_line() {
    let p = Project::new("mc-errors");
    let m = model("S01");
    let text = std::fs::read_to_string(&m).unwrap();
    let without: String = text.lines().filter(|l| !l.starts_with("variability")).map(|l| format!("{l}\n")).collect();
    p.write("no_variability.toml", &without);
    let zero: String = text
        .lines()
        .map(|l| if l.starts_with("variability.") && l.contains('{') { zero_sds(l) } else { l.to_string() })
        .map(|l| format!("{l}\n"))
        .collect();
    p.write("zero_sd.toml", &zero);
    let cases: [(&[&str], &str); 8] = [
        (&["run", "--params", "no_variability.toml", "--id", "S01", "--out", "x.parquet"], "no `variability`"),
        (&["run", "--params", "zero_sd.toml", "--id", "S01", "--out", "x.parquet"], "every SD zero"),
        (
            &["run", "--params", &m, "--id", "S01", "--series", "baseline,hip_flexion_minus_5deg", "--out", "x.parquet"],
            "series `hip_flexion_minus_5deg`",
        ),
        (&["run", "--params", &m, "--id", "S01", "--shard", "4/3", "--out", "x.parquet"], "--shard `4/3`"),
        (&["run", "--params", "missing.toml", "--id", "S01", "--out", "x.parquet"], "missing.toml"),
        (&["run", "--params", &m, "--id", "S01", "--step-s", "0.0003", "--out", "x.parquet"], "must divide 1 ms"),
        (
            &["run", "--params", &m, "--id", "S01", "--integrator", "euler", "--tolerance", "0.01", "--out", "x.parquet"],
            "adaptive steps need integrator = \"ros2\"",
        ),
        (&["run", "--params", &m, "--id", "S01", "--tolerance=-1", "--out", "x.parquet"], "tolerance = -1: expected a positive number"),
    ];
    for (args, expected) in cases {
        let _ = std::fs::remove_file(p.path("x.parquet"));
        let (ok, err) = call(&p, "stance-mc", args, "2");
        assert!(!ok && err.lines().count() == 1 && err.starts_with("stance-mc: error: ") && err.contains(expected), "{args:?}: {err}");
        assert!(!p.path("x.parquet").exists(), "{args:?}: a table was written");
    }
    assert!(zero.contains("hip_flexion_deg = 0.0") && zero.contains("pelvis_m_s = [0.0, 0.0, 0.0]"), "{zero}");
}

/// A `variability.…_sd = { … }` line with every number zero.
fn zero_sds(line: &str) -> String {
    let (head, body) = line.split_once('{').unwrap();
    let zeroed: Vec<String> = body
        .split(' ')
        .map(|token| {
            let core = token.trim_start_matches('[').trim_end_matches([',', ']', '}']);
            if core.parse::<f64>().is_ok() { token.replacen(core, "0.0", 1) } else { token.to_string() }
        })
        .collect();
    format!("{head}{{{}", zeroed.join(" "))
}
