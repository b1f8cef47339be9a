//! Inverse kinematics to the model's 12 coordinates: the time to solve one
//! synthetic drop landing (the committed OpenSim comparison's problem:
//! 146 frames at 200 Hz, 16 markers), warm-started frame to frame, single
//! thread. Beside it, `ik_opensim.py` times OpenSim 4.6's
//! InverseKinematicsSolver on the same problem:
//!
//!     cargo bench -p stance-synth --bench ik
//!     python3 stages/synth/benches/ik_opensim.py

#[path = "../tests/common/ik_problem.rs"]
mod ik_problem;

use std::time::Instant;

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let dir = std::env::temp_dir().join(format!("stance-ik-bench-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (mm, _) = ik_problem::opensim_problem(&dir);
    std::fs::remove_dir_all(&dir).unwrap();
    let problem: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(ik_problem::fixture_dir().join("problem.json")).unwrap()).unwrap();
    let t = ik_problem::problem_trajectories(&mm, &problem);
    let _ = mm.solve(&t);
    let mut times: Vec<f64> = (0..21)
        .map(|_| {
            let start = Instant::now();
            let solved = mm.solve(&t);
            assert!(solved.iter().all(Option::is_some));
            start.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    let median = times[times.len() / 2];
    println!(
        "stance inverse kinematics: median {:.2} ms per trial of {} frames ({} markers), {:.0} us per frame (21 runs)",
        median * 1e3,
        t.frames,
        mm.markers.len(),
        median * 1e6 / t.frames as f64
    );
}
