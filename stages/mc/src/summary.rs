//! A series' outcome from its rows, in sample order: injury counts and
//! percentages, and the mean, SD and percentiles of FD_A and M_Val.
//!
//! Sums run over the samples in order (no parallel reduction), so the
//! summary is the same bits whatever the threads or shards that made the
//! rows. Percentiles are `stance_stats::inference::quantile`'s (linear
//! between order statistics, numpy's default; checked against numpy) and
//! the SD `stance_stats::inference::sd`'s.

use stance_sim::peaks::KneePeaks;
use stance_stats::inference::quantile;

use crate::experiment::Thresholds;

/// One series' summary.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    pub series: String,
    pub samples: usize,
    pub diverged: usize,
    pub injuries_anterior_drawer: usize,
    pub injuries_valgus: usize,
    /// Of the simulations that ran (`None` when none did).
    pub injury_anterior_drawer_percent: Option<f64>,
    pub injury_valgus_percent: Option<f64>,
    /// mean, SD, 5th, 50th, 95th percentile.
    pub anterior_drawer_n: [Option<f64>; 5],
    pub valgus_nm: [Option<f64>; 5],
}

fn describe(values: &[f64]) -> [Option<f64>; 5] {
    let n = values.len();
    if n == 0 {
        return [None; 5];
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let sd = (n > 1).then(|| stance_stats::inference::sd(values));
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    [Some(mean), sd, quantile(&sorted, 0.05), quantile(&sorted, 0.5), quantile(&sorted, 0.95)]
}

/// The summary of one series from its samples' peaks in sample order
/// (`None`: diverged).
pub fn summarise(series: &str, rows: &[Option<KneePeaks>], t: &Thresholds) -> Summary {
    let ran: Vec<&KneePeaks> = rows.iter().flatten().collect();
    let flags: Vec<(bool, bool)> = ran.iter().map(|p| t.flags(p)).collect();
    let (drawer, valgus) = (flags.iter().filter(|f| f.0).count(), flags.iter().filter(|f| f.1).count());
    let percent = |k: usize| (!ran.is_empty()).then(|| 100.0 * k as f64 / ran.len() as f64);
    Summary {
        series: series.to_string(),
        samples: rows.len(),
        diverged: rows.len() - ran.len(),
        injuries_anterior_drawer: drawer,
        injuries_valgus: valgus,
        injury_anterior_drawer_percent: percent(drawer),
        injury_valgus_percent: percent(valgus),
        anterior_drawer_n: describe(&ran.iter().map(|p| p.anterior_drawer_n).collect::<Vec<_>>()),
        valgus_nm: describe(&ran.iter().map(|p| p.valgus_nm).collect::<Vec<_>>()),
    }
}
