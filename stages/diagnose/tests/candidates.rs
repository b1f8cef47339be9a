//! The candidate library's nesting: every candidate at its null is the base
//! exactly — the same simulation bit for bit — on a base with wobbling
//! masses (the study model) and on one without (rigid); away from its null
//! every candidate changes what is compared with the recordings.

use stance_diagnose::candidates::library;
use stance_sim::scenario::{Params, Sample, run};

fn base(rigid: bool) -> Params {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/calibrated/sidestep/S01_calibrated.toml");
    let mut p = Params::parse(&std::fs::read_to_string(path).unwrap(), path).unwrap();
    p.duration_s = Some(0.06);
    if rigid {
        p.subject.as_mut().unwrap().wobbling_masses = Some(false);
    }
    p
}

fn curves(p: &Params) -> Vec<[f64; 12]> {
    let samples: Vec<Sample> = run(p).unwrap_or_else(|e| panic!("{e}")).samples;
    samples.iter().map(|s| std::array::from_fn(|j| if j < 9 { s.angles_deg[j] } else { s.grf[j - 9] })).collect()
}

fn bits(c: &[[f64; 12]]) -> Vec<u64> {
    c.iter().flatten().map(|x| x.to_bits()).collect()
}

#[test]
fn every_candidate_at_its_null_is_the_base_bit_for_bit() {
    for rigid in [false, true] {
        let b = base(rigid);
        let reference = curves(&b);
        for c in library() {
            let null = c.null(&b);
            let extended = c.apply(&b, &null);
            let mut got = curves(&extended);
            c.adjust(&null, &mut got);
            assert_eq!(bits(&got), bits(&reference), "{} (rigid base: {rigid}) at its null {null:?} differs from the base", c.name);
        }
    }
}

#[test]
fn away_from_its_null_every_candidate_changes_the_comparison() {
    for c in library() {
        let mut b = base(true);
        if c.name == "end_range_stiffness" {
            // It acts only past the end of a joint's range (S01's first
            // 60 ms reach none): the ankle started 4° beyond its 20° of
            // dorsiflexion.
            b.posture.ankle_dorsiflexion_deg = Some(24.0);
        }
        let reference = curves(&b);
        let null = c.null(&b);
        // A quarter of the way from the null towards the far bound.
        let values: Vec<f64> = c
            .parameters
            .iter()
            .zip(&null)
            .map(|(q, v)| {
                let u = q.to_unit(*v);
                q.from_unit(if u < 0.5 { u + 0.25 } else { u - 0.25 })
            })
            .collect();
        let mut got = curves(&c.apply(&b, &values));
        c.adjust(&values, &mut got);
        let moved = |js: std::ops::Range<usize>| {
            got.iter().zip(&reference).map(|(a, r)| js.clone().map(|j| (a[j] - r[j]).abs()).fold(0.0, f64::max)).fold(0.0, f64::max)
        };
        let (force, angle) = (moved(9..12), moved(0..9));
        assert!(
            force > 5.0 || angle > 0.5,
            "{} at {values:?}: the ground reaction moved by {force} N, the angles {angle}° at most",
            c.name
        );
    }
}
