//! A cohort's diagnoses per channel: in how many of the diagnosed
//! subjects a window was located on each channel, how many windows, which
//! way, when and how large (medians over the windows): the cohort's answer
//! to "where does the model miss, and in how many subjects". The physics
//! each subject's diagnosis named is in its `diagnosis_candidates`; a
//! cohort count of it is not built yet.

use std::collections::{BTreeMap, BTreeSet};

/// One located window, as `diagnosis_windows` holds it.
#[derive(Debug, Clone, PartialEq)]
pub struct WindowRow {
    pub subject: String,
    pub channel: String,
    pub t_start_s: f64,
    pub t_end_s: f64,
    pub peak_sd: f64,
    pub peak_physical: f64,
}

/// One channel's line of the summary.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelSummary {
    pub channel: String,
    pub unit: String,
    pub subjects: usize,
    pub located_subjects: usize,
    pub windows: usize,
    pub above_windows: usize,
    pub median_t_start_s: Option<f64>,
    pub median_t_end_s: Option<f64>,
    pub median_abs_peak_sd: Option<f64>,
    pub median_abs_peak_physical: Option<f64>,
}

/// The median (`stance_stats::inference::quantile` at ½: the mean of the
/// middle two for an even count).
fn median(mut v: Vec<f64>) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    stance_stats::inference::quantile(&v, 0.5)
}

/// The summary of `windows` over `subjects` diagnosed, for `channels`
/// (name, unit) in their order.
pub fn summarise(channels: &[(String, String)], subjects: &BTreeSet<String>, windows: &[WindowRow]) -> Vec<ChannelSummary> {
    let mut by_channel: BTreeMap<&str, Vec<&WindowRow>> = BTreeMap::new();
    for w in windows {
        by_channel.entry(w.channel.as_str()).or_default().push(w);
    }
    channels
        .iter()
        .map(|(channel, unit)| {
            let ws = by_channel.get(channel.as_str()).cloned().unwrap_or_default();
            let located: BTreeSet<&str> = ws.iter().map(|w| w.subject.as_str()).collect();
            ChannelSummary {
                channel: channel.clone(),
                unit: unit.clone(),
                subjects: subjects.len(),
                located_subjects: located.len(),
                windows: ws.len(),
                above_windows: ws.iter().filter(|w| w.peak_physical > 0.0).count(),
                median_t_start_s: median(ws.iter().map(|w| w.t_start_s).collect()),
                median_t_end_s: median(ws.iter().map(|w| w.t_end_s).collect()),
                median_abs_peak_sd: median(ws.iter().map(|w| w.peak_sd.abs()).collect()),
                median_abs_peak_physical: median(ws.iter().map(|w| w.peak_physical.abs()).collect()),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn channels_count_their_subjects_and_windows() {
        let w = |s: &str, c: &str, a: f64, p: f64| WindowRow {
            subject: s.into(),
            channel: c.into(),
            t_start_s: a,
            t_end_s: a + 0.01,
            peak_sd: p / 10.0,
            peak_physical: p,
        };
        let windows = [
            w("S01", "grf_z_n", 0.0, -600.0),
            w("S01", "grf_z_n", 0.03, 500.0),
            w("S02", "grf_z_n", 0.002, -400.0),
            w("S02", "knee_flexion_deg", 0.01, -2.0),
        ];
        let subjects: BTreeSet<String> = ["S01", "S02", "S03"].map(String::from).into();
        let channels =
            [("knee_flexion_deg".to_string(), "deg".to_string()), ("grf_z_n".into(), "N".into()), ("grf_x_n".into(), "N".into())];
        let s = summarise(&channels, &subjects, &windows);
        assert_eq!(s.iter().map(|c| c.channel.as_str()).collect::<Vec<_>>(), ["knee_flexion_deg", "grf_z_n", "grf_x_n"]);
        let z = &s[1];
        assert_eq!((z.subjects, z.located_subjects, z.windows, z.above_windows), (3, 2, 3, 1));
        assert_eq!(z.median_t_start_s, Some(0.002));
        assert_eq!(z.median_abs_peak_physical, Some(500.0));
        assert_eq!((s[2].windows, s[2].median_t_start_s), (0, None));
    }
}
