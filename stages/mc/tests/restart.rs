//! A Monte Carlo sample restarted on its series' prepared model is the
//! sample's own parameters prepared and run (`stance_sim::scenario::run`):
//! the same peaks, bit for bit, for draws of every series.

use stance_mc::experiment::{Experiment, Thresholds, WINDOW_S};
use stance_mc::series::ALL;
use stance_sim::perturb::{Multipliers, apply, draw, stream};

#[test]
fn a_restarted_sample_is_the_sample_run_afresh() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/calibrated/sidestep/S02_calibrated.toml");
    let base = stance_sim::scenario::Params::parse(&std::fs::read_to_string(path).unwrap(), path).unwrap();
    let e = Experiment::new("S02", base, Multipliers::Two, 7, WINDOW_S, Thresholds::default()).unwrap();
    for s in [&ALL[0], &ALL[1], &ALL[6]] {
        let model = e.series_model(s).unwrap();
        for k in 0..3 {
            let row = e.simulate(s, &model, k);
            let d = draw(&e.variability, e.scheme, &mut stream(7, stance_mc::experiment::model_key("S02"), s.key, k));
            assert_eq!(row.perturbation, d);
            let afresh = stance_sim::scenario::run(&apply(&model.params, &d)).unwrap();
            let expected = stance_sim::peaks::knee_peaks(&afresh.samples, WINDOW_S).unwrap();
            assert_eq!(row.peaks, Some(expected), "{} sample {k}", s.name);
        }
    }
}
