//! The typical sidestep (`stance_sim::sidestep`): the committed strategy is
//! what its header says and a typical sidestep; the tuner is deterministic.

use stance_sim::anneal::Settings;
use stance_sim::scenario::SubjectSpec;
use stance_sim::sidestep::{Features, PARAMETERS, Strategy, TARGETS, assess, targets, tune};

fn reference() -> SubjectSpec {
    SubjectSpec { sex: "M".into(), mass_kg: 81.9, height_m: 1.847, thigh_m: None, shank_m: None, foot_m: None, wobbling_masses: None }
}

#[test]
fn the_committed_strategies_are_typical_sidesteps_as_their_headers_say() {
    for (sex, file, mass, height) in [("M", "male", 81.9, 1.847), ("F", "female", 76.1, 1.76)] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../data/scenarios/sidestep_typical_{file}.toml"));
        let text = std::fs::read_to_string(&path).unwrap();
        let st = Strategy::typical_for(sex);
        assert_eq!(st.values.len(), PARAMETERS.len());
        assert_eq!((st.reference_mass_kg, st.reference_height_m), (mass, height), "{file}: McLean et al. 2008's mean subject");
        let subject = SubjectSpec { sex: sex.into(), mass_kg: mass, height_m: height, ..reference() };
        let f = assess(&st.params(subject.clone(), 5.0)).unwrap();
        let t = targets(sex);
        assert!(f.misses(&t).is_empty(), "{file}: {}", f.misses(&t));
        // The tuner's cost, as the header gives it: zero for the men's; the
        // women's knee-load ranges are not all met under every variation.
        let cost = stance_sim::sidestep::robust_cost(&st, &subject, 5.0);
        let header: f64 =
            text.lines().find_map(|l| l.split_once(", cost ").map(|(_, r)| r.split_whitespace().next().unwrap().parse().unwrap())).unwrap();
        assert!((cost - header).abs() <= 6e-5, "{file}: cost {cost}, header {header}");
        assert!(if sex == "M" { cost == 0.0 } else { cost < 0.5 }, "{file}: cost {cost}");
        // The header's features (3 decimals) are this code's on this file.
        for (t, v) in t.iter().zip(f.values()) {
            let line = text
                .lines()
                .find(|l| l.trim_start_matches(['#', ' ']).starts_with(&format!("{} = ", t.name)))
                .unwrap_or_else(|| panic!("{file} {}: not in the header", t.name));
            let written: f64 = line.split('=').nth(1).unwrap().split_whitespace().next().unwrap().parse().unwrap();
            assert!((written - v).abs() <= 6e-4, "{file} {}: header {written}, now {v:.4}: rerun the command in the header", t.name);
        }
        eprintln!("typical sidestep ({file}): {f:?}");
    }
}

#[test]
fn features_measure_the_stance() {
    // A strategy outside the ranges is told so, feature by feature.
    let mut st = Strategy::typical();
    let k = PARAMETERS.iter().position(|p| p.name == "stiffness_nm_per_rad").unwrap();
    st.values[k] = PARAMETERS[k].lower;
    let soft = assess(&st.params(reference(), 5.0)).unwrap();
    let typical = assess(&Strategy::typical().params(reference(), 5.0)).unwrap();
    assert!(soft.com_drop_m > typical.com_drop_m && soft.peak_knee_flexion_deg > typical.peak_knee_flexion_deg, "{soft:?} vs {typical:?}");
    let none = Features { contact_fraction: 0.5, ..typical };
    assert!(none.penalty(&TARGETS) > 100.0 && none.misses(&TARGETS).contains("contact_fraction 0.500"), "{}", none.misses(&TARGETS));
    assert_eq!(none.task_misses(), "contact_fraction 0.500 (range ≥ 1)");
    // Women's knee loads have their own ranges (McLean et al. 2008 Table 2).
    let women = targets("F");
    let light = Features { peak_flexion_moment_nm: 100.0, ..typical };
    assert!(light.misses(&TARGETS).contains("peak_flexion_moment_nm") && !light.misses(&women).contains("peak_flexion_moment_nm"));
    assert!(light.task_misses().is_empty(), "loads are not the task");
    // A feature that could not be measured is a miss, not a pass.
    let unmeasured = Features { deflection_deg: f64::NAN, ..typical };
    assert!(
        unmeasured.task_penalty().is_infinite() && unmeasured.task_misses().contains("deflection_deg NaN"),
        "{}",
        unmeasured.task_misses()
    );
    // A strategy moved onto another body keeps its stiffness per size.
    let woman = SubjectSpec { sex: "F".into(), mass_kg: 60.0, height_m: 1.65, ..reference() };
    let (a, b) = (Strategy::typical(), Strategy::typical().on(&woman));
    let k = |s: &Strategy| s.params(woman.clone(), 5.0).control.unwrap().stiffness_nm_per_rad.unwrap();
    assert!((k(&a) - k(&b)).abs() < 1e-9 * k(&a) || b.get("stiffness_nm_per_rad") == PARAMETERS[15].lower, "{} vs {}", k(&a), k(&b));
    assert_eq!((b.reference_mass_kg, b.reference_height_m), (60.0, 1.65));
}

#[test]
fn the_tuner_is_deterministic_and_never_worse_than_its_start() {
    let start = Strategy::centre();
    let s = Settings {
        temperature: 20.0,
        cooling: 0.7,
        cycles: 1,
        adjustments: 1,
        good_enough: 0.0,
        ..Settings::goffe(PARAMETERS.len(), 25, 3)
    };
    let a = tune(&reference(), 5.0, &start, &s).unwrap();
    let b = tune(&reference(), 5.0, &start, &s).unwrap();
    assert_eq!(a.strategy, b.strategy);
    assert_eq!(a.outcome, b.outcome);
    let first = stance_sim::sidestep::robust_cost(&start, &reference(), 5.0);
    assert!(a.outcome.value <= first, "{} > {first}", a.outcome.value);
    assert!(a.strategy.values.iter().zip(&PARAMETERS).all(|(v, p)| (p.lower..=p.upper).contains(v)));
}
