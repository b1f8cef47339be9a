//! A series' outcome from its rows, in sample order: injury counts and
//! percentages, and the mean, SD and percentiles of FD_A and M_Val.
//!
//! Sums run over the samples in order (no parallel reduction), so the
//! summary is the same bits whatever the threads or shards that made the
//! rows. Percentiles are linear between order statistics (numpy's
//! default, `method="linear"`).

use stance_sim::peaks::KneePeaks;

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

/// The `q` quantile (0–1) of sorted values, linear between order statistics.
pub fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    let h = (n - 1) as f64 * q;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    Some(sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo]))
}

fn describe(values: &[f64]) -> [Option<f64>; 5] {
    let n = values.len();
    if n == 0 {
        return [None; 5];
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let sd = (n > 1).then(|| (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt());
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_are_linear_between_order_statistics() {
        let v = [1.0, 2.0, 4.0, 8.0];
        assert_eq!(quantile(&v, 0.0), Some(1.0));
        assert_eq!(quantile(&v, 1.0), Some(8.0));
        // h = 3 × 0.5 = 1.5: halfway between 2 and 4.
        assert_eq!(quantile(&v, 0.5), Some(3.0));
        assert_eq!(quantile(&[], 0.5), None);
    }
}
