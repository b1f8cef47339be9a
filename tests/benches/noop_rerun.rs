//! Benchmark: how long a no-op `stance run` (and `stance status`) takes on a
//! 300-trial synthetic cohort (60 subjects × 5 trials) with the default
//! pipeline — 1981 tasks. Run with
//!
//!     cargo bench -p stance-e2e --bench noop_rerun
//!
//! `noop_make.sh` beside this file times GNU make's no-op on the same task
//! graph (timestamps only, no hashing) as the floor to compare against.

use std::time::{Duration, Instant};

use stance_e2e::demo_project;

fn time<F: FnMut()>(runs: usize, mut f: F) -> Vec<Duration> {
    let mut v: Vec<Duration> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed()
        })
        .collect();
    v.sort();
    v
}

fn report(name: &str, v: &[Duration]) {
    let ms = |d: &Duration| d.as_secs_f64() * 1e3;
    println!(
        "{name:<34} min {:>7.1} ms   median {:>7.1} ms   max {:>7.1} ms   ({} runs)",
        ms(&v[0]),
        ms(&v[v.len() / 2]),
        ms(&v[v.len() - 1]),
        v.len()
    );
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        // `cargo test --benches` lists benches; nothing to list here.
        return;
    }
    let p = demo_project("bench-noop", 60, 5);
    let t = Instant::now();
    let first = p.stance(&["run"]);
    assert_eq!(first.code, Some(0), "{first:?}");
    println!("first run: {} in {:.1} s", first.summary(), t.elapsed().as_secs_f64());
    // Let every output age past the hash cache's 2 s racy window, then warm
    // the cache once, as any second run of a real project would.
    std::thread::sleep(Duration::from_millis(2100));
    assert_eq!(p.stance(&["run"]).summary(), "0 run, 1981 up to date, 0 failed");
    let runs = time(10, || {
        let r = p.stance(&["run"]);
        assert_eq!(r.summary(), "0 run, 1981 up to date, 0 failed");
    });
    report("no-op `stance run` (1981 tasks)", &runs);
    let status = time(10, || {
        let r = p.stance(&["status"]);
        assert!(r.stdout.ends_with("0 stale, 1981 up to date\n"));
    });
    report("`stance status` (1981 tasks)", &status);
    // Cold hash cache: every input and output is hashed again.
    let cold = time(5, || {
        std::fs::remove_file(p.path("out/.stance/hashes.json")).unwrap();
        let r = p.stance(&["run"]);
        assert_eq!(r.summary(), "0 run, 1981 up to date, 0 failed");
    });
    report("no-op run, cold hash cache", &cold);
    let bytes: u64 = p.snapshot("").iter().map(|(_, b)| b.len() as u64).sum();
    println!("(project holds {:.1} MB of tables)", bytes as f64 / 1e6);
    println!("\nfor the floor, run: bash tests/benches/noop_make.sh {}", p.dir.display());
    std::mem::forget(p); // keep the project for noop_make.sh
}
