//! The cluster permutation test against MNE-Python 1.8.0's
//! `permutation_cluster_1samp_test` (tests/reference/cluster.py →
//! fixtures/cluster.json: random residual curves with shifts and a bump,
//! the floored t statistic as MNE's `stat_fun`, every sign flip
//! enumerated), and the height (max-T) inference against its
//! `permutation_t_test` on the same curves.

use stance_diagnose::cluster::{Inference, Settings, test};

#[test]
fn the_cluster_test_matches_mne() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/reference/fixtures/cluster.json");
    let fixture: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let cases = fixture["cases"].as_object().unwrap();
    assert_eq!(cases.len(), 4);
    let floats = |v: &serde_json::Value| -> Vec<f64> { v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect() };
    for (name, case) in cases {
        let residuals: Vec<Vec<Vec<f64>>> =
            case["residuals"].as_array().unwrap().iter().map(|c| c.as_array().unwrap().iter().map(floats).collect()).collect();
        let floors = floats(&case["floors"]);
        let threshold = case["threshold"].as_f64().unwrap();
        let given = case["threshold_given"].as_bool().unwrap();
        let settings = Settings { inference: Inference::Mass, threshold: given.then_some(threshold), ..Settings::default() };
        let out = test(&residuals, &floors, &settings).unwrap();
        assert!((out.threshold - threshold).abs() < 1e-9, "{name}: threshold {} vs SciPy's {threshold}", out.threshold);
        assert!(out.exact && out.permutations == case["permutations"].as_u64().unwrap() as usize, "{name}: {} flips", out.permutations);
        for (c, expected) in case["statistic"].as_array().unwrap().iter().enumerate() {
            for (i, e) in floats(expected).iter().enumerate() {
                assert!((out.statistic[c][i] - e).abs() <= 1e-10 * e.abs().max(1.0), "{name}: T[{c}][{i}] {} vs {e}", out.statistic[c][i]);
            }
        }
        let mut ours: Vec<(usize, usize, usize)> = out.clusters.iter().map(|k| (k.channel, k.start, k.end)).collect();
        let mut theirs: Vec<(usize, usize, usize)> = case["clusters"]
            .as_array()
            .unwrap()
            .iter()
            .map(|k| (k["channel"].as_u64().unwrap() as usize, k["start"].as_u64().unwrap() as usize, k["end"].as_u64().unwrap() as usize))
            .collect();
        ours.sort();
        theirs.sort();
        assert_eq!(ours, theirs, "{name}: the clusters");
        for k in case["clusters"].as_array().unwrap() {
            let key = (k["channel"].as_u64().unwrap() as usize, k["start"].as_u64().unwrap() as usize);
            let mine = out.clusters.iter().find(|c| (c.channel, c.start) == key).unwrap();
            let (mass, p) = (k["mass"].as_f64().unwrap(), k["p"].as_f64().unwrap());
            assert!((mine.mass - mass).abs() <= 1e-9 * mass.abs().max(1.0), "{name} {key:?}: mass {} vs {mass}", mine.mass);
            assert_eq!(mine.p, p, "{name} {key:?}: P");
        }
        // Max-T: every sample's family-wise P, and the windows are the runs at P ≤ 0.05.
        let height = &case["height"];
        let floor = height["floor"].as_f64().unwrap();
        let out = test(&residuals, &vec![floor; floors.len()], &Settings::default()).unwrap();
        assert!(out.exact && out.permutations == height["permutations"].as_u64().unwrap() as usize, "{name}: {} flips", out.permutations);
        let mut located = 0;
        for (c, expected) in height["p_samples"].as_array().unwrap().iter().enumerate() {
            for (i, e) in floats(expected).iter().enumerate() {
                assert_eq!(out.p_samples[c][i], *e, "{name}: P[{c}][{i}]");
                located += usize::from(*e <= 0.05);
            }
        }
        let in_windows: usize = out.clusters.iter().map(|w| w.end - w.start + 1).sum();
        assert_eq!(in_windows, located, "{name}: the windows cover exactly the samples at P ≤ 0.05");
        assert!(out.clusters.iter().all(|w| w.p <= 0.05));
    }
}

/// The paired test of a candidate against the base against SciPy 1.14's
/// `permutation_test` (paired samples, mean difference, one-sided, every
/// permutation; tests/reference/paired.py → fixtures/paired.json).
#[test]
fn the_paired_test_matches_scipy() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/reference/fixtures/paired.json");
    let fixture: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let cases = fixture["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 8);
    let floats = |v: &serde_json::Value| -> Vec<f64> { v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect() };
    for case in cases {
        let (base, model) = (floats(&case["base"]), floats(&case["model"]));
        let d: Vec<f64> = base.iter().zip(&model).map(|(b, m)| b - m).collect();
        let (p, exact) = stance_diagnose::accept::paired_p(&d, 10_000, 1);
        let want = case["p"].as_f64().unwrap();
        assert!(exact, "{} pairs enumerated", d.len());
        assert!((p - want).abs() < 1e-12, "{} ({} pairs): P {p} vs SciPy's {want}", case["kind"], d.len());
    }
}

/// The power statement's noncentral t tail against SciPy's `nct`, and the
/// minimum detectable effect against SciPy's root of the same equation
/// (tests/reference/power.py → fixtures/power.json); the smallest P
/// values of five trials (the real drop jumps' count).
#[test]
fn the_power_statement_matches_scipy() {
    use stance_diagnose::power::{Power, detectable_effect, least_trials, nct_two_sided};
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/reference/fixtures/power.json");
    let fixture: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let tails = fixture["tails"].as_array().unwrap();
    assert_eq!(tails.len(), 120);
    for t in tails {
        let (c, df, nc, p) = (t["c"].as_f64().unwrap(), t["df"].as_f64().unwrap(), t["nc"].as_f64().unwrap(), t["p"].as_f64().unwrap());
        let ours = nct_two_sided(c, df, nc);
        assert!((ours - p).abs() < 1e-7, "P(|T'| > {c}) df {df} nc {nc}: {ours} vs SciPy's {p}");
    }
    for e in fixture["effects"].as_array().unwrap() {
        let (n, c, delta) = (e["n"].as_u64().unwrap() as usize, e["c"].as_f64().unwrap(), e["delta"].as_f64().unwrap());
        let ours = detectable_effect(n, c, 0.8).unwrap();
        assert!((ours - delta).abs() < 1e-6, "n {n}, critical {c}: {ours} vs SciPy's {delta}");
    }
    assert_eq!(detectable_effect(5, f64::INFINITY, 0.8), None);
    // Five trials: 2^4 distinct flips for the location, 2^5 for the paired
    // test; Holm over 5 candidates puts the best one's smallest P at 5/32.
    let five = Power::new(5, 0.05, (1.0 / 16.0, f64::INFINITY), 5, 10_000);
    assert!(!five.locatable() && !five.acceptable());
    assert_eq!((five.accept_p_min, five.accept_p_min_holm), (1.0 / 32.0, 5.0 / 32.0));
    assert!(five.statement().contains("no mismatch of any size can be located"), "{}", five.statement());
    assert_eq!(least_trials(0.05), 6);
}

/// The benchmark's intervals against SciPy's Wilson interval
/// (`binomtest(k, n).proportion_ci(method="wilson")`,
/// tests/reference/wilson.py → fixtures/wilson.json).
#[test]
fn the_benchmarks_intervals_match_scipys_wilson() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/reference/fixtures/wilson.json");
    let fixture: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    for c in fixture["cases"].as_array().unwrap() {
        let (k, n) = (c["k"].as_u64().unwrap() as usize, c["n"].as_u64().unwrap() as usize);
        let (lo, hi) = stance_diagnose::benchmark::wilson(k, n);
        assert!(
            (lo - c["low"].as_f64().unwrap()).abs() < 1e-12 && (hi - c["high"].as_f64().unwrap()).abs() < 1e-12,
            "{k}/{n}: {lo}–{hi} vs {c}"
        );
    }
}
