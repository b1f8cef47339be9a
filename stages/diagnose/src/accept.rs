//! Proving a candidate: its extended model's held-out error against the
//! base's, over the same held-out trials, and the verdict.
//!
//! **Errors** ([`score`]). For each tested trial k, the residuals simulated
//! − recorded of every channel in SD units (over the same floored
//! between-trial SD the locating used), for the base and for the extended
//! model, each fold's held-out trials predicted by that fold's fits:
//! E_k = RMS over the located windows' samples (the mismatch to explain)
//! and E_k overall (every channel and sample). Their RMS over the trials
//! are `heldout_rms_*`; the **improvement** is 1 − RMS_model / RMS_base on
//! the windows (and overall). Per channel, the RMS over trials and samples;
//! per window, the share of the base's **mean** residual (the systematic
//! part, averaged over the trials: what no model can remove of a single
//! trial's own variation is left out) the extended model removes.
//!
//! **Test** ([`paired_p`]): one-sided paired sign-flip permutation test of
//! the mean of d_k = E_k(base) − E_k(model) > 0 on the windows, every 2ⁿ
//! sign pattern enumerated up to 16 trials (checked against scipy's
//! `permutation_test`), else seeded random flips.
//!
//! **Verdict** ([`decide`]), with nothing accepted unless a window was
//! located:
//! * a candidate **passes** when its P after Holm's correction across the
//!   fitted candidates is ≤ α, it improves the windows' error by at least
//!   [`Settings::min_improvement`] (0.10: a tenth of the base's — a
//!   consistent but negligible gain is not an explanation), it improves
//!   the overall error too, no channel gets worse by more than
//!   [`Settings::worse`] (5 %), and no held-out prediction of it diverged.
//!   A channel **gets worse** ([`WorseRule::Paired`], the default) when its
//!   error (RMS over the trials and samples) grows by more than 5 % *and*
//!   the trials show it: the one-sided paired sign-flip test that its
//!   per-trial errors exceed 1.05 times the base's ([`worse_p`]) is ≤ α
//!   after Holm's correction across the channels. (On the benchmark's dev
//!   cases the point estimate alone rejected the right candidate wherever
//!   it led on the windows — `foot_friction`, `heel_pad`,
//!   `wobbling_masses` — for one channel 11–22 % worse whose growth beyond
//!   5 % the test over the 12 trials does not confirm, Holm's P 0.15–1.0.
//!   A growth the trials do not show is written in `why`,
//!   not held against the candidate.) [`WorseRule::Point`] is the point
//!   estimate alone;
//! * of the significant candidates, the one with the largest improvement
//!   on the windows is **accepted** if it passes and beats the runner-up's
//!   by [`Settings::margin`] (0.10: ten points of the base's error); within
//!   the margin the verdict is **ambiguous** between the two; when the best
//!   fails a check, nothing is accepted (a weaker candidate is not promoted
//!   over a better one the checks rejected);
//! * a located window is **explained** by the accepted candidate when it
//!   removes at least [`EXPLAINED`] of the window's mean residual; any
//!   window not explained makes the diagnosis **unexplained** — nothing is
//!   forced onto a candidate.
//!
//! One candidate at a time: combining several accepted physics and
//! refitting them together is not built yet.

/// The share of a window's mean residual a candidate must remove to
/// explain it.
pub const EXPLAINED: f64 = 0.5;

/// How "no channel gets worse by more than [`Settings::worse`]" is judged.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WorseRule {
    /// The channel's held-out error (RMS over the trials and samples)
    /// grows by more than `worse`: a point estimate.
    Point,
    /// It grows by more than `worse` and the growth beyond `worse` is
    /// significant: [`worse_p`] ≤ alpha after Holm's correction across the
    /// channels.
    Paired,
}

impl WorseRule {
    pub fn name(self) -> &'static str {
        match self {
            WorseRule::Point => "point",
            WorseRule::Paired => "paired",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "point" => Some(WorseRule::Point),
            "paired" => Some(WorseRule::Paired),
            _ => None,
        }
    }
}

/// The verdict's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    pub alpha: f64,
    /// The largest growth of a channel's error allowed (0.05: 5 %).
    pub worse: f64,
    /// How that growth is judged.
    pub worse_rule: WorseRule,
    /// How far (in improvement, a share of the base's error) the best must
    /// beat the runner-up.
    pub margin: f64,
    /// The least improvement on the windows a candidate must make.
    pub min_improvement: f64,
    pub permutations: usize,
    pub seed: u64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            alpha: 0.05,
            worse: 0.05,
            worse_rule: WorseRule::Paired,
            margin: 0.10,
            min_improvement: 0.10,
            permutations: 10_000,
            seed: 1,
        }
    }
}

/// One candidate's held-out errors against the base's.
#[derive(Debug, Clone, PartialEq)]
pub struct Score {
    /// E_k on the windows, base and model, per tested trial.
    pub trial_base: Vec<f64>,
    pub trial_model: Vec<f64>,
    pub rms_base: f64,
    pub rms_model: f64,
    pub rms_base_overall: f64,
    pub rms_model_overall: f64,
    pub improvement: f64,
    pub improvement_overall: f64,
    /// Per channel: the model's error over the base's (1 = unchanged).
    pub channel_ratio: Vec<f64>,
    /// Per channel: the RMS over the samples of the mean residual over the
    /// trials (the systematic error), the model's over the base's.
    pub channel_bias_ratio: Vec<f64>,
    /// Per channel: the one-sided paired P that the model's error exceeds
    /// (1 + [`Settings::worse`]) times the base's, over the tested trials
    /// ([`worse_p`]), after Holm's correction across the channels.
    pub channel_worse_p_holm: Vec<f64>,
    /// Per channel and tested trial: the RMS residual over the samples, of
    /// the base and of the model.
    pub channel_trial_base: Vec<Vec<f64>>,
    pub channel_trial_model: Vec<Vec<f64>>,
    /// Per located window: the share of its mean residual removed.
    pub window_removed: Vec<f64>,
    /// Over all the windows together.
    pub removed: f64,
    pub p: f64,
    pub exact: bool,
}

impl Score {
    /// The channel whose error grew most, and its ratio (model / base).
    pub fn worst_channel(&self) -> (usize, f64) {
        self.channel_ratio.iter().enumerate().fold((0, 0.0f64), |b, (c, r)| if *r > b.1 { (c, *r) } else { b })
    }

    /// The channel that gets worse by more than `s.worse` under `s`'s rule
    /// (the largest growth of those), and its ratio.
    pub fn worse_channel(&self, s: &Settings) -> Option<(usize, f64)> {
        let counts = |c: usize| match s.worse_rule {
            WorseRule::Point => true,
            WorseRule::Paired => self.channel_worse_p_holm.get(c).is_some_and(|p| *p <= s.alpha),
        };
        self.channel_ratio
            .iter()
            .enumerate()
            .filter(|&(c, r)| *r > 1.0 + s.worse && counts(c))
            .fold(None, |b: Option<(usize, f64)>, (c, r)| if b.is_none_or(|b| *r > b.1) { Some((c, *r)) } else { b })
    }
}

/// Residuals r[c][k][i] (channel, trial, sample) in SD units, the located
/// windows as (channel, first, last sample).
pub fn score(base: &[Vec<Vec<f64>>], model: &[Vec<Vec<f64>>], windows: &[(usize, usize, usize)], settings: &Settings) -> Score {
    let trials = base.first().map_or(0, Vec::len);
    let in_window = |c: usize, i: usize| windows.iter().any(|&(wc, s, e)| wc == c && i >= s && i <= e);
    let per_trial = |r: &[Vec<Vec<f64>>], only_windows: bool| -> Vec<f64> {
        (0..trials)
            .map(|k| {
                let (mut s, mut n) = (0.0, 0usize);
                for (c, ch) in r.iter().enumerate() {
                    for (i, x) in ch[k].iter().enumerate() {
                        if !only_windows || in_window(c, i) {
                            s += x * x;
                            n += 1;
                        }
                    }
                }
                if n == 0 { 0.0 } else { (s / n as f64).sqrt() }
            })
            .collect()
    };
    let rms = |e: &[f64]| (e.iter().map(|x| x * x).sum::<f64>() / e.len().max(1) as f64).sqrt();
    let (trial_base, trial_model) = (per_trial(base, true), per_trial(model, true));
    let (overall_base, overall_model) = (per_trial(base, false), per_trial(model, false));
    let ratio = |m: f64, b: f64| {
        if b > 0.0 {
            m / b
        } else if m > 0.0 {
            f64::INFINITY
        } else {
            1.0
        }
    };
    let improvement_of = |b: f64, m: f64| 1.0 - ratio(m, b);
    let channel_ratio = base
        .iter()
        .zip(model)
        .map(|(b, m)| {
            let ss = |r: &Vec<Vec<f64>>| r.iter().flatten().map(|x| x * x).sum::<f64>();
            ratio(ss(m).sqrt(), ss(b).sqrt())
        })
        .collect();
    let per_channel_trial = |r: &[Vec<Vec<f64>>]| -> Vec<Vec<f64>> {
        r.iter().map(|ch| ch.iter().map(|t| (t.iter().map(|x| x * x).sum::<f64>() / t.len().max(1) as f64).sqrt()).collect()).collect()
    };
    let mean_at = |r: &[Vec<Vec<f64>>], c: usize, i: usize| r[c].iter().map(|t| t[i]).sum::<f64>() / trials.max(1) as f64;
    let removed_over = |ws: &[(usize, usize, usize)]| -> f64 {
        let (mut sb, mut sm) = (0.0, 0.0);
        for &(c, s, e) in ws {
            for i in s..=e {
                sb += mean_at(base, c, i).powi(2);
                sm += mean_at(model, c, i).powi(2);
            }
        }
        if sb > 0.0 { 1.0 - (sm / sb).sqrt() } else { 0.0 }
    };
    let channel_bias_ratio = (0..base.len())
        .map(|c| {
            let n = base[c].first().map_or(0, Vec::len);
            let ss = |r: &[Vec<Vec<f64>>]| (0..n).map(|i| mean_at(r, c, i).powi(2)).sum::<f64>();
            ratio(ss(model).sqrt(), ss(base).sqrt())
        })
        .collect();
    let window_removed = windows.iter().map(|w| removed_over(std::slice::from_ref(w))).collect();
    let (channel_trial_base, channel_trial_model) = (per_channel_trial(base), per_channel_trial(model));
    let channel_worse_p: Vec<f64> = channel_trial_base
        .iter()
        .zip(&channel_trial_model)
        .map(|(b, m)| worse_p(b, m, settings.worse, settings.permutations, settings.seed))
        .collect();
    let channel_worse_p_holm = if channel_worse_p.is_empty() { Vec::new() } else { stance_stats::inference::holm(&channel_worse_p) };
    let d: Vec<f64> = trial_base.iter().zip(&trial_model).map(|(b, m)| b - m).collect();
    let (p, exact) = if windows.is_empty() || d.iter().any(|x| !x.is_finite()) {
        (1.0, true)
    } else {
        paired_p(&d, settings.permutations, settings.seed)
    };
    let (rb, rm) = (rms(&trial_base), rms(&trial_model));
    let (ob, om) = (rms(&overall_base), rms(&overall_model));
    Score {
        trial_base,
        trial_model,
        rms_base: rb,
        rms_model: rm,
        rms_base_overall: ob,
        rms_model_overall: om,
        improvement: improvement_of(rb, rm),
        improvement_overall: improvement_of(ob, om),
        channel_ratio,
        channel_bias_ratio,
        channel_worse_p_holm,
        channel_trial_base,
        channel_trial_model,
        window_removed,
        removed: removed_over(windows),
        p,
        exact,
    }
}

/// One channel's test of getting worse: the one-sided paired sign-flip P
/// ([`paired_p`]) of mean(m_k − (1 + worse)·b_k) > 0 over the trials' RMS
/// errors b_k (base) and m_k (model). 1 when a value is not finite (a
/// diverged prediction is judged elsewhere) or there are no trials.
pub fn worse_p(base: &[f64], model: &[f64], worse: f64, permutations: usize, seed: u64) -> f64 {
    let d: Vec<f64> = base.iter().zip(model).map(|(b, m)| m - (1.0 + worse) * b).collect();
    if d.is_empty() || d.iter().any(|x| !x.is_finite()) {
        return 1.0;
    }
    paired_p(&d, permutations, seed).0
}

/// One-sided P of mean(d) > 0 under random sign flips: exact over all 2ⁿ
/// patterns up to 16 values (the observed counts; ties within scipy's
/// relative tolerance, 100 machine epsilons, count as at least as
/// extreme), else `permutations` seeded random patterns, (count + 1) /
/// (permutations + 1). Returns (P, exact).
pub fn paired_p(d: &[f64], permutations: usize, seed: u64) -> (f64, bool) {
    let n = d.len();
    let observed: f64 = d.iter().sum::<f64>() / n as f64;
    let gamma = (observed * f64::EPSILON * 100.0).abs();
    let mean_with =
        |bits: u64| -> f64 { d.iter().enumerate().map(|(i, x)| if bits >> i & 1 == 1 { -x } else { *x }).sum::<f64>() / n as f64 };
    if n <= 16 {
        let total = 1u64 << n;
        let count = (0..total).filter(|&b| mean_with(b) >= observed - gamma).count();
        return (count as f64 / total as f64, true);
    }
    let mut rng = stance_sim::random::SplitMix64::new(seed);
    let mut count = 0usize;
    for _ in 0..permutations {
        let mut s = 0.0;
        for x in d {
            s += if rng.next_u64() & 1 == 1 { -x } else { *x };
        }
        if s / n as f64 >= observed - gamma {
            count += 1;
        }
    }
    ((count + 1) as f64 / (permutations + 1) as f64, false)
}

/// The verdict over the candidates' scores (in the library's order;
/// `diverged[i]`: a held-out prediction of candidate i diverged).
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// P after Holm's correction, per candidate.
    pub p_holm: Vec<f64>,
    pub passes: Vec<bool>,
    /// Why each candidate was or was not accepted.
    pub why: Vec<String>,
    pub accepted: Option<usize>,
    pub ambiguous: Option<(usize, usize)>,
}

/// The verdict; `located` says whether any window was located, `names`
/// the candidates and `channels` the channels (for the reasons).
pub fn decide(scores: &[Score], diverged: &[bool], located: bool, names: &[&str], channels: &[&str], s: &Settings) -> Verdict {
    let names_of = |i: usize| names.get(i).copied().unwrap_or("another candidate");
    let p: Vec<f64> = scores.iter().map(|x| x.p).collect();
    let p_holm = if p.is_empty() { Vec::new() } else { stance_stats::inference::holm(&p) };
    let mut passes = vec![false; scores.len()];
    let mut why = vec![String::new(); scores.len()];
    for (i, x) in scores.iter().enumerate() {
        let worse = x.worse_channel(s);
        let channel = |c: usize| channels.get(c).copied().unwrap_or("?");
        why[i] = if !located {
            "no window was located: nothing to explain".to_string()
        } else if diverged[i] {
            "a held-out prediction diverged".to_string()
        } else if p_holm[i] > s.alpha {
            format!("P = {:.4} after Holm's correction, above alpha {}", p_holm[i], s.alpha)
        } else if x.improvement < s.min_improvement {
            format!("improves the windows' held-out error by {:.1} %, less than {:.0} %", 100.0 * x.improvement, 100.0 * s.min_improvement)
        } else if x.improvement_overall <= 0.0 {
            format!("the overall held-out error does not fall ({:+.1} %)", -100.0 * x.improvement_overall)
        } else if let Some((c, r)) = worse {
            match s.worse_rule {
                WorseRule::Point => {
                    format!("{} gets worse by {:.1} % (more than {:.0} %)", channel(c), 100.0 * (r - 1.0), 100.0 * s.worse)
                }
                WorseRule::Paired => format!(
                    "{} gets worse by {:.1} % (more than {:.0} %, P = {:.4} after Holm's correction across the channels)",
                    channel(c),
                    100.0 * (r - 1.0),
                    100.0 * s.worse,
                    x.channel_worse_p_holm[c]
                ),
            }
        } else {
            passes[i] = true;
            let (c, r) = x.worst_channel();
            if r > 1.0 + s.worse {
                format!(
                    "passes ({} {:.1} % worse held out, not significantly beyond {:.0} %: P = {:.4} after Holm's correction across the channels)",
                    channel(c),
                    100.0 * (r - 1.0),
                    100.0 * s.worse,
                    x.channel_worse_p_holm.get(c).copied().unwrap_or(1.0)
                )
            } else {
                "passes".to_string()
            }
        };
    }
    // The significant candidates, largest improvement first (the
    // library's order on a tie): the best must pass every check and beat
    // the runner-up by the margin.
    let mut order: Vec<usize> = (0..scores.len()).filter(|&i| located && !diverged[i] && p_holm[i] <= s.alpha).collect();
    order.sort_by(|&a, &b| scores[b].improvement.total_cmp(&scores[a].improvement).then(a.cmp(&b)));
    let (mut accepted, mut ambiguous) = (None, None);
    if let Some(&best) = order.first() {
        let gap = order.get(1).map_or(f64::INFINITY, |&r| scores[best].improvement - scores[r].improvement);
        if !passes[best] {
            for &i in order.iter().skip(1).filter(|&&i| passes[i]) {
                why[i] = format!("passes, but {} explains more of the windows and was not accepted", names_of(best));
            }
        } else if gap >= s.margin {
            accepted = Some(best);
            for &i in order.iter().skip(1).filter(|&&i| passes[i]) {
                why[i] = format!(
                    "passes, but {:.1} points behind the accepted candidate",
                    100.0 * (scores[best].improvement - scores[i].improvement)
                );
            }
        } else {
            let second = order[1];
            ambiguous = Some((best, second));
            for i in [best, second] {
                why[i] = format!(
                    "{}, but within the margin ({:.1} points, under {:.0}) of the other: ambiguous",
                    if passes[i] { "passes" } else { "significant" },
                    100.0 * gap,
                    100.0 * s.margin
                );
            }
        }
    }
    if let Some(a) = accepted {
        // (With the note of a channel worse but not significantly so.)
        why[a] = match why[a].strip_prefix("passes") {
            Some(note) if note.starts_with(" (") => format!("accepted{note}"),
            _ => "accepted".to_string(),
        };
    }
    Verdict { p_holm, passes, why, accepted, ambiguous }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sc(p: f64, improvement: f64) -> Score {
        Score {
            trial_base: vec![],
            trial_model: vec![],
            rms_base: 1.0,
            rms_model: 1.0 - improvement,
            rms_base_overall: 1.0,
            rms_model_overall: 0.9,
            improvement,
            improvement_overall: 0.1,
            channel_ratio: vec![1.0, 0.9],
            channel_bias_ratio: vec![1.0, 0.9],
            channel_worse_p_holm: vec![1.0, 1.0],
            channel_trial_base: vec![],
            channel_trial_model: vec![],
            window_removed: vec![],
            removed: 0.5,
            p,
            exact: true,
        }
    }

    #[test]
    fn the_best_is_accepted_only_by_a_margin() {
        let s = Settings::default();
        let ch = ["a", "b"];
        let v = decide(&[sc(0.001, 0.6), sc(0.001, 0.3), sc(0.5, 0.7)], &[false; 3], true, &["x", "y", "z"], &ch, &s);
        assert_eq!(v.accepted, Some(0));
        assert!(v.why[2].contains("above alpha"), "{:?}", v.why);
        let v = decide(&[sc(0.001, 0.6), sc(0.001, 0.55)], &[false; 2], true, &["x", "y"], &ch, &s);
        assert_eq!((v.accepted, v.ambiguous), (None, Some((0, 1))));
        let v = decide(&[sc(0.001, 0.6)], &[false], false, &["x"], &ch, &s);
        assert_eq!(v.accepted, None);
        let mut worse = sc(0.001, 0.6);
        worse.channel_ratio[1] = 1.2;
        // 20 % worse, but not significantly beyond 5 %: it passes, and says so.
        let v = decide(&[worse.clone(), sc(0.001, 0.4)], &[false; 2], true, &["x", "y"], &ch, &s);
        assert_eq!(v.accepted, Some(0));
        assert!(v.why[0].starts_with("accepted (b 20.0 % worse held out, not significantly"), "{:?}", v.why);
        // The point rule rejects it.
        let point = Settings { worse_rule: WorseRule::Point, ..s };
        let v = decide(&[worse.clone(), sc(0.001, 0.4)], &[false; 2], true, &["x", "y"], &ch, &point);
        assert!(v.accepted.is_none() && v.why[0] == "b gets worse by 20.0 % (more than 5 %)", "{:?}", v.why);
        // Significantly worse: rejected under either rule.
        worse.channel_worse_p_holm[1] = 0.01;
        let v = decide(&[worse.clone(), sc(0.001, 0.4)], &[false; 2], true, &["x", "y"], &ch, &s);
        assert!(v.accepted.is_none() && v.why[0].contains("b gets worse by 20.0 % (more than 5 %, P = 0.0100"), "{:?}", v.why);
        // The weaker candidate is not promoted over the better one the checks rejected.
        assert!(v.why[1].contains("x explains more"), "{:?}", v.why);
        let v = decide(&[sc(0.001, 0.05)], &[false], true, &["x"], &ch, &s);
        assert!(v.accepted.is_none() && v.why[0].contains("less than 10 %"), "{:?}", v.why);
        let v = decide(&[sc(0.001, 0.6)], &[true], true, &["x"], &ch, &s);
        assert!(v.accepted.is_none() && v.why[0].contains("diverged"));
    }

    #[test]
    fn a_channel_is_worse_when_it_grows_beyond_the_allowance_in_the_trials() {
        let base = [1.0, 0.8, 1.2, 0.9, 1.1, 1.0, 0.7, 1.3];
        // 30 % worse in every trial: the smallest P of 8 trials, 1/256.
        let model: Vec<f64> = base.iter().map(|b| 1.3 * b).collect();
        assert_eq!(worse_p(&base, &model, 0.05, 1000, 1), 1.0 / 256.0);
        // 4 % worse everywhere: within the 5 % allowance, never significant.
        let model: Vec<f64> = base.iter().map(|b| 1.04 * b).collect();
        assert_eq!(worse_p(&base, &model, 0.05, 1000, 1), 1.0);
        // One trial far worse, the others better: the mean grows, but not consistently.
        let mut model: Vec<f64> = base.iter().map(|b| 0.9 * b).collect();
        model[0] = 4.0;
        assert!(worse_p(&base, &model, 0.05, 1000, 1) > 0.1);
        assert_eq!(worse_p(&base, &[f64::NAN; 8], 0.05, 1000, 1), 1.0);
    }

    #[test]
    fn a_model_equal_to_the_base_improves_nothing_and_is_not_significant() {
        let r: Vec<Vec<Vec<f64>>> = vec![(0..6).map(|k| (0..20).map(|i| ((i * 7 + k * 3) % 5) as f64 - 2.0).collect()).collect()];
        let x = score(&r, &r, &[(0, 2, 9)], &Settings::default());
        assert_eq!((x.improvement, x.improvement_overall, x.removed), (0.0, 0.0, 0.0));
        assert_eq!(x.p, 1.0);
        assert_eq!(x.channel_ratio, vec![1.0]);
    }
}
