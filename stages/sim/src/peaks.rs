//! Peak knee loads of a simulated stance: McLean et al. 2008's Table 2
//! measures and the quantities their Monte Carlo counts injuries by.
//!
//! Over the window from heel strike (the simulation's start), each measure is
//! the largest value of a signed load in the tibial frame with the study's
//! signs (`sim_stance`): the anterior drawer FD_A on the knee's passive
//! structures (intersegmental shear plus the quadriceps' and hamstrings'
//! pull along the plateau), and for each moment the opposing peaks — the
//! largest external extension and flexion, valgus and varus, external and
//! internal rotation moments. A peak is signed: FD_A is negative when the
//! drawer is posterior throughout (as the study's −524 N mean), and so is a
//! moment's peak when the load never turns that way.

use crate::scenario::Sample;

/// McLean et al. 2008's injury thresholds: anterior drawer above 2000 N
/// (Woo et al. 1991) or an external valgus moment above 125 N m (Seering et
/// al. 1980).
pub const ACL_DRAWER_LIMIT_N: f64 = 2000.0;
/// See [`ACL_DRAWER_LIMIT_N`].
pub const ACL_VALGUS_LIMIT_NM: f64 = 125.0;

/// The study's stance window: 0–200 ms after heel strike.
pub const STANCE_WINDOW_S: f64 = 0.2;

/// The seven peak loads of Table 2 over a window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KneePeaks {
    /// The window's last sample, s after heel strike.
    pub window_s: f64,
    /// FD_A: peak anterior drawer (N), including the muscles' contributions.
    pub anterior_drawer_n: f64,
    /// M_Ext: peak external extension moment (N m).
    pub extension_nm: f64,
    /// M_Fle: peak external flexion moment (N m).
    pub flexion_nm: f64,
    /// M_Val: peak external valgus moment (N m).
    pub valgus_nm: f64,
    /// M_Var: peak external varus moment (N m).
    pub varus_nm: f64,
    /// M_ER: peak external external-rotation moment (N m).
    pub external_rotation_nm: f64,
    /// M_IR: peak external internal-rotation moment (N m).
    pub internal_rotation_nm: f64,
}

impl KneePeaks {
    /// The drawer or the valgus moment above the study's injury threshold.
    pub fn injury(&self) -> (bool, bool) {
        (self.anterior_drawer_n > ACL_DRAWER_LIMIT_N, self.valgus_nm > ACL_VALGUS_LIMIT_NM)
    }
}

/// The total anterior drawer of a sample: intersegmental + quadriceps +
/// hamstrings (N, anterior +), as `sim_stance`'s `anterior_drawer_total_n`.
pub fn total_drawer(s: &Sample) -> f64 {
    s.knee[0] + s.knee_muscle_drawer[0] + s.knee_muscle_drawer[1]
}

/// One millisecond's knee loads, what the peaks are taken of: the
/// intersegmental drawer and the extension, valgus and external-rotation
/// moments ([`Sample::knee`]) and the muscles' drawer
/// ([`Sample::knee_muscle_drawer`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KneeLoads {
    pub time_s: f64,
    pub knee: [f64; 4],
    pub muscle_drawer: [f64; 2],
}

/// The peaks over the samples with time before `window_s` (0–199 ms of a
/// 1 ms simulation for the study's 200 ms); `None` when no sample is in it.
pub fn knee_peaks(samples: &[Sample], window_s: f64) -> Option<KneePeaks> {
    let loads: Vec<KneeLoads> =
        samples.iter().map(|s| KneeLoads { time_s: s.time_s, knee: s.knee, muscle_drawer: s.knee_muscle_drawer }).collect();
    peaks_of(&loads, window_s)
}

/// [`knee_peaks`] of the loads alone (a Monte Carlo sample records no more).
pub fn peaks_of(loads: &[KneeLoads], window_s: f64) -> Option<KneePeaks> {
    let inside: Vec<&KneeLoads> = loads.iter().filter(|s| s.time_s < window_s - 1e-9).collect();
    let last = inside.last()?.time_s;
    let max = |f: &dyn Fn(&KneeLoads) -> f64| inside.iter().map(|s| f(s)).fold(f64::NEG_INFINITY, f64::max);
    Some(KneePeaks {
        window_s: last,
        anterior_drawer_n: max(&|s| s.knee[0] + s.muscle_drawer[0] + s.muscle_drawer[1]),
        extension_nm: max(&|s| s.knee[1]),
        flexion_nm: max(&|s| -s.knee[1]),
        valgus_nm: max(&|s| s.knee[2]),
        varus_nm: max(&|s| -s.knee[2]),
        external_rotation_nm: max(&|s| s.knee[3]),
        internal_rotation_nm: max(&|s| -s.knee[3]),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use stance_body::spatial::V3;

    fn sample(t: f64, knee: [f64; 4], drawer: [f64; 2]) -> Sample {
        Sample {
            time_s: t,
            grf: V3::zeros(),
            cop: V3::zeros(),
            angles_deg: [0.0; 9],
            knee,
            knee_muscle_drawer: drawer,
            muscle_forces: vec![],
            activations: vec![],
            excitations: vec![],
        }
    }

    #[test]
    fn opposing_peaks_in_the_window_only() {
        let s = vec![
            sample(0.0, [-300.0, 20.0, -5.0, 3.0], [100.0, -50.0]),
            sample(0.1, [-100.0, -250.0, 40.0, -7.0], [80.0, -200.0]),
            // outside the 0.2 s window: ignored
            sample(0.2, [5000.0, 900.0, 900.0, 900.0], [0.0, 0.0]),
        ];
        let p = knee_peaks(&s, STANCE_WINDOW_S).unwrap();
        assert_eq!(p.window_s, 0.1);
        assert_eq!(p.anterior_drawer_n, -220.0); // max(-250, -220): posterior throughout
        assert_eq!((p.extension_nm, p.flexion_nm), (20.0, 250.0));
        assert_eq!((p.valgus_nm, p.varus_nm), (40.0, 5.0));
        assert_eq!((p.external_rotation_nm, p.internal_rotation_nm), (3.0, 7.0));
        assert_eq!(p.injury(), (false, false));
        assert!(knee_peaks(&s[2..], STANCE_WINDOW_S).is_none());
    }
}
