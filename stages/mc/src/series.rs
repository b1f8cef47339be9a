//! McLean et al. 2008's seven Monte Carlo series (§2.5): the baseline and
//! six prescribed changes of the calibrated model's initial contact — the
//! combined hip and knee flexion by −5° / +5°, the hip internal rotation by
//! −5° / +5°, the hip internal rotation velocity by −100 / +100 °/s ("based
//! on mean inter-trial variations"). Each series' number is its key in the
//! random streams, so a series draws the same perturbations whichever
//! other series run beside it.

use stance_sim::scenario::Params;

/// A series: its name, stream key and prescribed change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Series {
    pub name: &'static str,
    pub key: u64,
    /// Added to both the hip's and the knee's initial flexion (deg).
    pub hip_knee_flexion_deg: f64,
    /// Added to the hip's initial internal rotation (deg).
    pub hip_internal_rotation_deg: f64,
    /// Added to the hip's initial internal rotation rate (deg/s).
    pub hip_internal_rotation_deg_s: f64,
}

const fn series(name: &'static str, key: u64, flexion: f64, rotation: f64, rate: f64) -> Series {
    Series { name, key, hip_knee_flexion_deg: flexion, hip_internal_rotation_deg: rotation, hip_internal_rotation_deg_s: rate }
}

/// The study's seven series, in its order.
pub const ALL: [Series; 7] = [
    series("baseline", 0, 0.0, 0.0, 0.0),
    series("hip_knee_flexion_minus_5deg", 1, -5.0, 0.0, 0.0),
    series("hip_knee_flexion_plus_5deg", 2, 5.0, 0.0, 0.0),
    series("hip_internal_rotation_minus_5deg", 3, 0.0, -5.0, 0.0),
    series("hip_internal_rotation_plus_5deg", 4, 0.0, 5.0, 0.0),
    series("hip_internal_rotation_velocity_minus_100deg_s", 5, 0.0, 0.0, -100.0),
    series("hip_internal_rotation_velocity_plus_100deg_s", 6, 0.0, 0.0, 100.0),
];

/// Series by name (`all`, or names separated by commas), in the study's
/// order; an unknown name is an error listing the known ones.
pub fn parse(list: &str) -> Result<Vec<Series>, String> {
    if list == "all" {
        return Ok(ALL.to_vec());
    }
    let mut out = Vec::new();
    for name in list.split(',').map(str::trim) {
        let s = ALL.iter().find(|s| s.name == name).ok_or_else(|| {
            format!("series `{name}`: expected all or some of {}", ALL.iter().map(|s| s.name).collect::<Vec<_>>().join(", "))
        })?;
        if out.contains(s) {
            return Err(format!("series `{name}` is given twice"));
        }
        out.push(*s);
    }
    out.sort_by_key(|s| s.key);
    Ok(out)
}

/// The model's parameters with the series' change applied to its initial
/// conditions. A change to an initial condition the model leaves to the
/// scenario's default is an error naming it (the change is relative to the
/// calibrated value).
pub fn apply(base: &Params, s: &Series) -> Result<Params, String> {
    let mut p = base.clone();
    let need = |x: &mut Option<f64>, d: f64, what: &str| -> Result<(), String> {
        if d == 0.0 {
            return Ok(());
        }
        match x {
            Some(v) => {
                *v += d;
                Ok(())
            }
            None => Err(format!("series {}: the model sets no initial {what}, which the series changes", s.name)),
        }
    };
    need(&mut p.posture.hip_flexion_deg, s.hip_knee_flexion_deg, "hip_flexion_deg")?;
    need(&mut p.posture.knee_flexion_deg, s.hip_knee_flexion_deg, "knee_flexion_deg")?;
    need(&mut p.posture.hip_rotation_deg, s.hip_internal_rotation_deg, "hip_rotation_deg")?;
    need(&mut p.velocity.hip_rotation_deg_s, s.hip_internal_rotation_deg_s, "hip_rotation_deg_s (velocity)")?;
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_parse_in_the_studys_order_and_unknown_ones_are_named() {
        assert_eq!(parse("all").unwrap().len(), 7);
        let two = parse("hip_internal_rotation_plus_5deg,baseline").unwrap();
        assert_eq!(two.iter().map(|s| s.key).collect::<Vec<_>>(), vec![0, 4]);
        let e = parse("baseline,hip_flexion_minus_5deg").unwrap_err();
        assert!(e.contains("series `hip_flexion_minus_5deg`") && e.contains("hip_knee_flexion_minus_5deg"), "{e}");
        assert!(parse("baseline,baseline").unwrap_err().contains("twice"));
    }

    #[test]
    fn a_series_changes_only_its_initial_conditions() {
        let mut base = Params::parse("scenario = \"sidestep\"\n", "t").unwrap();
        base.posture.hip_flexion_deg = Some(40.0);
        base.posture.knee_flexion_deg = Some(20.0);
        base.posture.hip_rotation_deg = Some(3.0);
        base.velocity.hip_rotation_deg_s = Some(30.0);
        let down = apply(&base, &ALL[1]).unwrap();
        assert_eq!((down.posture.hip_flexion_deg, down.posture.knee_flexion_deg), (Some(35.0), Some(15.0)));
        assert_eq!((down.posture.hip_rotation_deg, down.velocity.hip_rotation_deg_s), (Some(3.0), Some(30.0)));
        assert_eq!(apply(&base, &ALL[6]).unwrap().velocity.hip_rotation_deg_s, Some(130.0));
        assert_eq!(apply(&base, &ALL[0]).unwrap(), base);
        base.velocity.hip_rotation_deg_s = None;
        let e = apply(&base, &ALL[5]).unwrap_err();
        assert!(e.contains("sets no initial hip_rotation_deg_s"), "{e}");
    }
}
