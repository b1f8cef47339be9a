//! Every statistic against SciPy 1.14.1, pingouin 0.5.5 and statsmodels
//! 0.14.4 (tests/reference/stats.py → fixtures/stats.json: random data with
//! ties, small n and missing values). Statistics to 1e-10 relative,
//! P-values to 1e-8 relative (absolute below 1e-300).

use serde_json::Value;
use stance_stats::inference::{
    WilcoxonMethod, anova, bonferroni, friedman, holm, ks_normal_d, lilliefors_dallal_wilkinson, normality, pearson, sd, shapiro_wilk,
    skewness_kurtosis, wilcoxon,
};

fn fixture() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/reference/fixtures/stats.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn nums(v: &Value) -> Vec<Option<f64>> {
    v.as_array().unwrap().iter().map(Value::as_f64).collect()
}

fn complete(v: &Value) -> Vec<f64> {
    nums(v).into_iter().flatten().collect()
}

thread_local! {
    static WORST: std::cell::Cell<(f64, f64)> = const { std::cell::Cell::new((0.0, 0.0)) };
}

/// Print the worst relative differences seen by this test (statistics, P).
fn report(test: &str) {
    let (s, p) = WORST.with(|w| w.get());
    eprintln!("{test}: worst relative difference {s:.1e} (statistics), {p:.1e} (P-values)");
}

#[track_caller]
fn close(ours: f64, theirs: &Value, rel: f64, what: &str) {
    let t = theirs.as_f64().unwrap_or_else(|| panic!("{what}: expected a number, fixture has {theirs}"));
    if t.abs() >= 1e-300 {
        let r = ((ours - t) / t).abs();
        WORST.with(|w| {
            let (s, p) = w.get();
            w.set(if rel == P { (s, p.max(r)) } else { (s.max(r), p) });
        });
    }
    let ok = if t.abs() < 1e-300 { ours.abs() < 1e-300 } else { ((ours - t) / t).abs() <= rel || (ours - t).abs() <= 1e-300 };
    assert!(ok, "{what}: ours {ours:e} vs reference {t:e} (relative {:e})", ((ours - t) / t).abs());
}

const STAT: f64 = 1e-10;
const P: f64 = 1e-8;

#[test]
fn pearson_matches_scipy() {
    let f = fixture();
    for c in f["pearson"].as_array().unwrap() {
        let (x, y) = (nums(&c["x"]), nums(&c["y"]));
        let (a, b): (Vec<f64>, Vec<f64>) = x.iter().zip(&y).filter_map(|(a, b)| Some(((*a)?, (*b)?))).unzip();
        let e = &c["expected"];
        let label = c["label"].as_str().unwrap();
        let r = pearson(&a, &b).unwrap_or_else(|| panic!("{label}"));
        assert_eq!(r.n as u64, e["n"].as_u64().unwrap(), "{label}");
        close(r.r, &e["r"], STAT, &format!("{label} r"));
        close(r.p, &e["p"], P, &format!("{label} p"));
        close(r.slope, &e["slope"], STAT, &format!("{label} slope"));
        close(r.intercept, &e["intercept"], STAT, &format!("{label} intercept"));
        close(r.sd_x, &e["sd_x"], STAT, &format!("{label} sd_x"));
        close(r.mean_y, &e["mean_y"], STAT, &format!("{label} mean_y"));
        if e["ci_low"].is_null() {
            assert!(r.ci_low.is_nan(), "{label}: no CI at n = 3");
        } else {
            close(r.ci_low, &e["ci_low"], STAT, &format!("{label} ci_low"));
            close(r.ci_high, &e["ci_high"], STAT, &format!("{label} ci_high"));
        }
    }
    report("pearson_matches_scipy");
}

#[test]
fn shapiro_wilk_matches_scipy() {
    for c in fixture()["shapiro"].as_array().unwrap() {
        let label = c["label"].as_str().unwrap();
        let (w, p) = shapiro_wilk(&complete(&c["x"])).unwrap_or_else(|| panic!("{label}"));
        let e = &c["expected"];
        close(w, &e["W"], STAT, &format!("{label} W"));
        let pt = e["p"].as_f64().unwrap();
        if pt < 1e-12 {
            // n = 3 at its bound: W = 0.75 and P ≈ 0 (SciPy 7.8e-16).
            assert!(p < 1e-12, "{label}: p {p}");
        } else {
            close(p, &e["p"], P, &format!("{label} p"));
        }
    }
    report("shapiro_wilk_matches_scipy");
}

#[test]
fn lilliefors_matches_statsmodels() {
    for c in fixture()["lilliefors"].as_array().unwrap() {
        let label = c["label"].as_str().unwrap();
        let x = complete(&c["x"]);
        let e = &c["expected"];
        let d = ks_normal_d(&x).unwrap();
        close(d, &e["D"], STAT, &format!("{label} D"));
        close(lilliefors_dallal_wilkinson(d, x.len()), &e["pval_lf_raw"], P, &format!("{label} Dallal–Wilkinson"));
        let n = normality(&x).unwrap();
        if e["approx_used_table"].as_bool().unwrap() {
            // statsmodels falls back to its simulated table above 0.1; we
            // report the approximation's limit as a lower bound.
            assert!(n.lilliefors_p_is_lower_bound && n.lilliefors_p == 0.1, "{label}");
        } else {
            assert!(!n.lilliefors_p_is_lower_bound, "{label}");
            close(n.lilliefors_p, &e["p_approx"], P, &format!("{label} p"));
        }
    }
    report("lilliefors_matches_statsmodels");
}

#[test]
fn anova_and_effect_sizes_match_scipy_and_pingouin() {
    for c in fixture()["anova"].as_array().unwrap() {
        let label = c["label"].as_str().unwrap();
        let groups: Vec<Vec<f64>> = c["groups"].as_array().unwrap().iter().map(complete).collect();
        let e = &c["expected"];
        let a = anova(&groups).unwrap_or_else(|| panic!("{label}"));
        close(a.f, &e["F"], STAT, &format!("{label} F"));
        close(a.p, &e["p"], P, &format!("{label} p"));
        close(a.eta2, &e["eta_squared"], STAT, &format!("{label} eta²"));
        assert_eq!(a.df_within, e["df_within"].as_f64().unwrap());
        for (k, m) in a.means.iter().enumerate() {
            close(*m, &e["group_means"][k], STAT, &format!("{label} mean {k}"));
            close(a.sds[k], &e["group_sds"][k], STAT, &format!("{label} sd {k}"));
        }
        if groups.len() == 2 {
            close(a.cohen_d.unwrap(), &e["cohen_d"], STAT, &format!("{label} d"));
            close(a.hedges_g.unwrap(), &e["hedges_g"], STAT, &format!("{label} g"));
            // r from the pooled t.
            let t = e["t"].as_f64().unwrap();
            let r = t / (t * t + e["t_df"].as_f64().unwrap()).sqrt();
            assert!((a.effect_r.unwrap() - r).abs() <= STAT * r.abs(), "{label} r");
        }
    }
    report("anova_and_effect_sizes_match_scipy_and_pingouin");
}

#[test]
fn friedman_matches_scipy_and_pingouin() {
    for c in fixture()["friedman"].as_array().unwrap() {
        let label = c["label"].as_str().unwrap();
        // Listwise: blocks with a missing condition are dropped.
        let blocks: Vec<Vec<f64>> = c["data"]
            .as_array()
            .unwrap()
            .iter()
            .map(nums)
            .filter(|b| b.iter().all(Option::is_some))
            .map(|b| b.into_iter().flatten().collect())
            .collect();
        let e = &c["expected"];
        let r = friedman(&blocks).unwrap_or_else(|| panic!("{label}"));
        close(r.chi2, &e["statistic"], STAT, &format!("{label} χ²"));
        close(r.p, &e["p"], P, &format!("{label} p"));
        close(r.kendall_w, &e["kendall_w"], STAT, &format!("{label} W"));
        for (k, m) in r.mean_ranks.iter().enumerate() {
            close(*m, &e["mean_ranks"][k], STAT, &format!("{label} rank {k}"));
        }
    }
    report("friedman_matches_scipy_and_pingouin");
}

#[test]
fn wilcoxon_matches_scipy() {
    for c in fixture()["wilcoxon"].as_array().unwrap() {
        let label = c["label"].as_str().unwrap();
        let e = &c["expected"];
        // Pairs with a missing value are dropped.
        let (x, y): (Vec<f64>, Vec<f64>) = nums(&c["x"]).into_iter().zip(nums(&c["y"])).filter_map(|(a, b)| Some((a?, b?))).unzip();
        let w = wilcoxon(&x, &y).unwrap_or_else(|| panic!("{label}"));
        let method = if w.method == WilcoxonMethod::Exact { "exact" } else { "approx" };
        assert_eq!(method, e["method_used"].as_str().unwrap(), "{label}");
        close(w.statistic, &e["statistic"], STAT, &format!("{label} statistic"));
        close(w.p, &e["p"], P, &format!("{label} p"));
    }
    report("wilcoxon_matches_scipy");
}

#[test]
fn holm_and_bonferroni_match_statsmodels() {
    for c in fixture()["holm"].as_array().unwrap() {
        let p = complete(&c["p"]);
        for (ours, theirs) in [(holm(&p), &c["expected"]["holm"]), (bonferroni(&p), &c["expected"]["bonferroni"])] {
            for (k, v) in ours.iter().enumerate() {
                close(*v, &theirs[k], STAT, c["label"].as_str().unwrap());
            }
        }
    }
    report("holm_and_bonferroni_match_statsmodels");
}

#[test]
fn descriptives_match_scipy() {
    for c in fixture()["describe"].as_array().unwrap() {
        let label = c["label"].as_str().unwrap();
        let x = complete(&c["x"]);
        let e = &c["expected"];
        close(sd(&x), &e["sd"], STAT, &format!("{label} sd"));
        let (sk, ku) = skewness_kurtosis(&x);
        close(sk.unwrap(), &e["skewness"], STAT, &format!("{label} skewness"));
        match ku {
            Some(k) => close(k, &e["kurtosis"], STAT, &format!("{label} kurtosis")),
            None => assert!(e["kurtosis"].is_null(), "{label}"),
        }
    }
    report("descriptives_match_scipy");
}
