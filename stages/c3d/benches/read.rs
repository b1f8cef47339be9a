//! Read throughput on the largest file of the public corpus.
//!
//!     cargo bench -p stance-c3d --bench read
//!     python3 stages/c3d/benches/read_ezc3d.py     # ezc3d on the same file
//!
//! Reports the median over repeated reads of the whole file (bytes already in
//! memory, so the disk is not measured), with and without force platforms.

use std::path::Path;
use std::time::Instant;

const FILE: &str = "c3dio_tests/c3d_org_samples/sample_00/Advanced Realtime Tracking GmbH/arthuman-sample.c3d";

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/c3d");
    if !corpus.is_dir() {
        eprintln!("*** SKIPPED: the public C3D corpus {} is absent ***", corpus.display());
        return;
    }
    for rel in [FILE, "psbiomech_lasem/Baseline/FAILT01_SLDJ01.c3d"] {
        let path = corpus.join(rel);
        let bytes = std::fs::read(&path).unwrap();
        let mb = bytes.len() as f64 / 1e6;
        let mut times = Vec::new();
        let mut with_plates = Vec::new();
        for _ in 0..30 {
            let t = Instant::now();
            let c = stance_c3d::C3d::from_bytes(&bytes).unwrap();
            times.push(t.elapsed().as_secs_f64());
            let t = Instant::now();
            let c = std::hint::black_box(c);
            for p in c.force_platforms().unwrap() {
                std::hint::black_box(c.wrenches(&p, &Default::default()).unwrap());
            }
            with_plates.push(times.last().unwrap() + t.elapsed().as_secs_f64());
        }
        let (m, w) = (median(times), median(with_plates));
        println!("{rel}\n  {mb:.2} MB: read {:.2} ms = {:.0} MB/s; with force platforms {:.2} ms", m * 1e3, mb / m, w * 1e3);
    }
}
