//! Zero-lag 4th-order (2nd-order design, both ways) low-pass over 1e6
//! samples: samples per second.
//!
//!     cargo bench -p stance-filter --bench filtfilt
//!     python3 stages/filter/benches/filtfilt_scipy.py   # scipy on the same data

use std::time::Instant;

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let n = 1_000_000;
    // The same signal the scipy script builds.
    let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.001).sin() + 0.1 * (i as f64 * 0.37).sin()).collect();
    let sos = stance_filter::design(2, stance_filter::Band::Lowpass(20.0), 1000.0).unwrap();
    let mut times = Vec::new();
    let mut check = 0.0;
    for _ in 0..15 {
        let t = Instant::now();
        let y = sos.filtfilt(&x).unwrap();
        times.push(t.elapsed().as_secs_f64());
        check += y[n / 2];
    }
    times.sort_by(f64::total_cmp);
    let m = times[times.len() / 2];
    println!(
        "stance-filter filtfilt, 1e6 samples, order 2 low-pass both ways: {:.2} ms = {:.1} M samples/s (checksum {check:.6})",
        m * 1e3,
        n as f64 / m / 1e6
    );
}
