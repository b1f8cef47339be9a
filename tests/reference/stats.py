"""Reference fixtures for stance-stats: correlation, normality tests, group
comparisons and descriptives, as SciPy / statsmodels / pingouin compute them.

Writes fixtures/stats.json. All input data come from
numpy.random.default_rng(20261212) (then rounded where a case needs ties) or
are written out literally; every input is stored in the JSON (floats at full
precision, Python repr; a missing value is null). Where a case has nulls the
expected values are computed on the listwise-complete data (the complete
pairs, the complete blocks, or the non-null values of each group) and the
n used is recorded. Undefined results are stored as null.

Cases (the key in the JSON; "expected" holds the numbers):

pearson     pairs (x, y), n 3..60 after deletion, ties, a large offset.
            n, r and p = scipy.stats.pearsonr(x, y) (two-sided; SciPy 1.14
            takes p from the null distribution of r, a beta distribution on
            (-1, 1) with a = b = n/2 - 1: p = 2*beta.sf(|r|), identical to the
            Student t test t = r*sqrt((n-2)/(1-r^2)) with n-2 df), r2 = r**2,
            ci_low/ci_high = tanh(atanh(r) -/+ 1.959963984540054/sqrt(n-3))
            (Fisher z, 95 %; null when n <= 3), scipy_ci_low/scipy_ci_high =
            pearsonr(x, y).confidence_interval(0.95) (the same Fisher formula
            with special.ndtri(0.975); SciPy returns (-1, 1) when n <= 3),
            slope, intercept, slope_stderr, intercept_stderr =
            scipy.stats.linregress(x, y), mean and SD (ddof=1) of x and y.
shapiro     samples x, n 3..60, some with ties: W, p = scipy.stats.shapiro(x).
lilliefors  samples x, n 5..150 (normal, uniform, skewed, exponential,
            bimodal, tied): D, p_approx =
            statsmodels.stats.diagnostic.lilliefors(x, dist='norm',
            pvalmethod='approx'); p_table = the same with pvalmethod='table';
            pval_lf_raw = statsmodels.stats._lilliefors.pval_lf(D, n), the
            Dallal-Wilkinson formula (for n > 100 it uses D*(n/100)**0.49 and
            n = 100); approx_used_table = pval_lf_raw > 0.1, in which case
            'approx' returned the table p-value (statsmodels 0.14.4
            kstest_fit). The table p-value is clamped to [0.001, 0.99].
anova       k = 2..4 groups (sizes 3..30, ties, nulls): F, p =
            scipy.stats.f_oneway(*groups); df_between = k-1, df_within = N-k;
            ss_between, ss_within, ms_between, ms_within, eta_squared =
            ss_between/(ss_between+ss_within) (numpy, two-pass sums);
            group n, means, SDs (ddof=1). For k == 2 also cohen_d =
            pingouin.compute_effsize(g1, g2, paired=False, eftype='cohen')
            (mean difference over the pooled SD with nx+ny-2 df), hedges_g =
            eftype='hedges' (pingouin: d*(1 - 3/(4*(nx+ny) - 9))), and t, p of
            scipy.stats.ttest_ind(g1, g2) (equal_var=True).
friedman    blocks x conditions matrices (blocks 4..20, conditions 3..7,
            integer data with ties within blocks, null cells -> the whole
            block is dropped): statistic, p =
            scipy.stats.friedmanchisquare(*columns) (chi-square with ties
            correction), df = k-1; pingouin_Q, pingouin_p, kendall_w from
            pingouin.friedman(data=long_df, dv='value', within='condition',
            subject='block', method='chisq') (columns Q, p-unc, W); mean_ranks
            per condition = mean over blocks of scipy.stats.rankdata(row)
            (average ties), in the stored column order.
wilcoxon    paired (x, y), n 5..60 after deletion, with and without zero
            differences and ties: statistic, p = scipy.stats.wilcoxon(x, y)
            with the SciPy 1.14.1 defaults (zero_method='wilcox',
            correction=False, alternative='two-sided', method='auto');
            method_used is the method that call took (see WILCOXON_NOTES,
            read from scipy/stats/_wilcoxon.py 1.14.1, and checked here by
            re-running with that method named); r_plus, r_minus (rank sums
            of the non-zero differences, average ranks); approx_z, approx_p =
            wilcoxon(x, y, method='approx') (correction=False) and
            approx_p_cc = wilcoxon(x, y, method='approx', correction=True),
            given for every case; warnings = the messages SciPy warned.
holm        lists of p-values: holm = statsmodels.stats.multitest.
            multipletests(p, method='holm')[1], bonferroni = the same with
            method='bonferroni' (both capped at 1; alpha=0.05 default).
describe    samples with nulls: n (non-null), n_missing, mean, SD (ddof=1),
            SE = SD/sqrt(n), min, max, median (numpy), skewness =
            scipy.stats.skew(x, bias=False) and kurtosis =
            scipy.stats.kurtosis(x, fisher=True, bias=False) (SPSS's G1 and
            G2; null when n < 3 resp. n < 4), and SPSS's standard errors
            se_skewness = sqrt(6n(n-1)/((n-2)(n+1)(n+3))) and se_kurtosis =
            2*se_skewness*sqrt((n^2-1)/((n-3)(n+5))).

Pinned (tests/reference/requirements.txt): numpy 2.1.3, scipy 1.14.1,
statsmodels 0.14.4, pingouin 0.5.5, pandas 2.2.3. Run from the repository
root:

    python3 tests/reference/stats.py
"""
import json
import math
import pathlib
import warnings

import numpy as np
import pandas as pd
import pingouin
import scipy
import statsmodels
from scipy import stats
from statsmodels.stats import _lilliefors
from statsmodels.stats.diagnostic import lilliefors
from statsmodels.stats.multitest import multipletests

Z975 = 1.959963984540054

WILCOXON_NOTES = (
    "scipy 1.14.1 wilcoxon(x, y) defaults: zero_method='wilcox', correction=False, "
    "alternative='two-sided', method='auto'. d = x - y. Method rule "
    "(_wilcoxon.py::_wilcoxon_iv): with method='auto', 'exact' if len(d) <= 50 (length "
    "BEFORE zeros are dropped) and no d == 0, else 'approx'. Ties among non-zero |d| do "
    "NOT switch to 'approx': the exact null distribution of r_plus for count = number of "
    "non-zero d is used, and a non-integral r_plus (ties give .5 rank sums) is handled "
    "conservatively: p = min(1, 2*min(sf(floor(r_plus)), cdf(ceil(r_plus)))), with sf(k) = "
    "P(T >= k) and cdf(k) = P(T <= k) of the exact distribution (WilcoxonDistribution). "
    "If method='exact' is requested and zeros exist SciPy warns and switches to approx. "
    "'wilcox' zero handling: d == 0 are dropped before ranking (count = n non-zero); "
    "ranks of |d| are average ranks. Approx: mn = count(count+1)/4, "
    "se = sqrt((count(count+1)(2count+1) - sum(t^3 - t)/2)/24) over tie groups t of the "
    "non-zero |d|, z = (r_plus - mn)/se; continuity correction (only if correction=True, "
    "NOT the default) z -= sign(z)*0.5/se; p = 2*norm.sf(|z|). statistic = "
    "min(r_plus, r_minus) for two-sided. SciPy warns 'Sample size too small for normal "
    "approximation.' when 0 < len(d) < 10 and method is approx (result is still returned)."
)

rng = np.random.default_rng(20261212)


def fl(v):
    """float or None for non-finite."""
    v = float(v)
    return v if math.isfinite(v) else None


def fl_list(a):
    return [None if (v is None or (isinstance(v, float) and math.isnan(v))) else float(v) for v in a]


def with_nulls(a, idx):
    out = [float(v) for v in a]
    for i in idx:
        out[i] = None
    return out


def complete_pairs(x, y):
    keep = [i for i in range(len(x)) if x[i] is not None and y[i] is not None]
    return np.array([x[i] for i in keep]), np.array([y[i] for i in keep])


def sd1(a):
    return float(np.std(a, ddof=1))


# ---------------------------------------------------------------- pearson
def pearson_case(x, y, label):
    xc, yc = complete_pairs(x, y)
    n = len(xc)
    res = stats.pearsonr(xc, yc)
    r = float(res.statistic)
    sci = res.confidence_interval(0.95)
    if n > 3:
        z = math.atanh(r)
        h = Z975 / math.sqrt(n - 3)
        lo, hi = math.tanh(z - h), math.tanh(z + h)
    else:
        lo = hi = None
    lr = stats.linregress(xc, yc)
    # sanity: beta p equals Student t p
    t = r * math.sqrt((n - 2) / (1 - r * r))
    pt = 2 * stats.t.sf(abs(t), n - 2)
    assert abs(pt - float(res.pvalue)) <= 1e-9 * max(pt, 1e-300) + 1e-15, (label, pt, res.pvalue)
    return {"label": label, "x": x, "y": y, "expected": {
        "n": n, "r": r, "p": float(res.pvalue), "r2": r * r,
        "ci_low": lo, "ci_high": hi,
        "scipy_ci_low": float(sci.low), "scipy_ci_high": float(sci.high),
        "slope": float(lr.slope), "intercept": float(lr.intercept),
        "slope_stderr": float(lr.stderr), "intercept_stderr": float(lr.intercept_stderr),
        "mean_x": float(np.mean(xc)), "mean_y": float(np.mean(yc)),
        "sd_x": sd1(xc), "sd_y": sd1(yc)}}


def correlated(n, rho, sx=1.0, sy=1.0, mx=0.0, my=0.0):
    a = rng.standard_normal(n)
    b = rng.standard_normal(n)
    return mx + sx * a, my + sy * (rho * a + math.sqrt(1 - rho * rho) * b)


pearson = []
pearson.append(pearson_case([1.0, 2.0, 4.0], [2.0, 3.5, 3.0], "n3 literal"))
pearson.append(pearson_case([0.5, 1.5, 1.0, 3.0], [1.0, 2.5, 2.0, 2.0], "n4 literal ties"))
x, y = correlated(6, 0.7)
pearson.append(pearson_case(with_nulls(x, [2]), [float(v) for v in y], "n6 one null -> n5"))
x, y = correlated(8, 0.5, 3, 3, 10, 20)
pearson.append(pearson_case(fl_list(np.round(x)), fl_list(np.round(y)), "n8 integers"))
x, y = correlated(22, 0.6, 2.0, 5.0, 50.0, 100.0)
pearson.append(pearson_case(with_nulls(x, [3, 17]), [float(v) for v in y], "n22 two nulls in x"))
x, y = correlated(32, -0.55, 1.0, 1.0, 5.0, 5.0)
pearson.append(pearson_case(with_nulls(np.round(x * 2) / 2, [0, 9]), with_nulls(np.round(y * 2) / 2, [9, 30]),
                            "n32 halves, nulls both (shared row)"))
x, y = correlated(45, 0.15)
pearson.append(pearson_case(fl_list(x), fl_list(y), "n45 weak"))
x, y = correlated(60, 0.95, 10.0, 4.0, 170.0, 65.0)
pearson.append(pearson_case(fl_list(x), fl_list(y), "n60 strong"))
x, y = correlated(12, 0.0)
pearson.append(pearson_case(fl_list(x), fl_list(y), "n12 null corr"))
a = rng.integers(1, 6, 50).astype(float)
b = np.clip(a + rng.integers(-2, 3, 50), 1, 5).astype(float)
pearson.append(pearson_case(with_nulls(a, [7]), with_nulls(b, [44]), "n50 likert ties, nulls"))
x, y = correlated(25, 0.8, 0.01, 0.02, 1000.0, -2000.0)
pearson.append(pearson_case(fl_list(x), fl_list(y), "n25 large offset small spread"))
x, y = correlated(7, -0.9)
pearson.append(pearson_case(fl_list(x), fl_list(y), "n7 strong negative"))
x, y = correlated(20, 0.3)
pearson.append(pearson_case(with_nulls(x, [1, 2, 3]), with_nulls(y, [4, 5]), "n20 five nulls -> n15"))

# ---------------------------------------------------------------- shapiro
def shapiro_case(x, label):
    x = [float(v) for v in x]
    res = stats.shapiro(np.array(x))
    return {"label": label, "x": x, "expected": {"n": len(x), "W": float(res.statistic), "p": float(res.pvalue)}}


shapiro = [
    shapiro_case([1.0, 2.0, 4.0], "n3 literal"),
    shapiro_case([1.0, 1.0, 2.0], "n3 tie (W=0.75)"),
    shapiro_case(rng.standard_normal(3), "n3 normal"),
    shapiro_case(rng.standard_normal(4), "n4 normal"),
    shapiro_case(rng.standard_normal(5) * 3 + 10, "n5 normal"),
    shapiro_case(np.round(rng.standard_normal(6) * 2), "n6 integers"),
    shapiro_case(rng.exponential(1.0, 7), "n7 exponential"),
    shapiro_case(rng.standard_normal(8), "n8 normal"),
    shapiro_case(np.round(rng.standard_normal(10) * 2 + 5), "n10 integers ties"),
    shapiro_case(rng.standard_normal(11), "n11 normal (odd, n>11 branch edge)"),
    shapiro_case(rng.uniform(0, 1, 12), "n12 uniform"),
    shapiro_case(rng.standard_normal(20) * 15 + 100, "n20 normal"),
    shapiro_case(rng.uniform(-1, 1, 25), "n25 uniform"),
    shapiro_case(rng.exponential(2.0, 30), "n30 exponential"),
    shapiro_case(np.round(rng.standard_normal(40) * 4) / 2, "n40 halves ties"),
    shapiro_case(rng.lognormal(0, 0.8, 50), "n50 lognormal"),
    shapiro_case(rng.standard_normal(60), "n60 normal"),
]

# ---------------------------------------------------------------- lilliefors
def lilliefors_case(x, label):
    x = [float(v) for v in x]
    xa = np.array(x)
    d, p_approx = lilliefors(xa, dist="norm", pvalmethod="approx")
    d2, p_table = lilliefors(xa, dist="norm", pvalmethod="table")
    assert d == d2
    raw = float(_lilliefors.pval_lf(float(d), len(x)))
    return {"label": label, "x": x, "expected": {
        "n": len(x), "D": float(d), "p_approx": float(p_approx), "p_table": float(p_table),
        "pval_lf_raw": raw, "approx_used_table": bool(raw > 0.1)}}


bimodal = np.concatenate([rng.normal(-2, 0.5, 30), rng.normal(2, 0.5, 30)])
lillie = [
    lilliefors_case(rng.standard_normal(5), "n5 normal"),
    lilliefors_case([1.0, 1.1, 1.2, 1.3, 9.0], "n5 outlier"),
    lilliefors_case(rng.exponential(1.0, 8), "n8 exponential"),
    lilliefors_case(rng.standard_normal(10), "n10 normal"),
    lilliefors_case(rng.exponential(1.0, 15) ** 2, "n15 squared exponential"),
    lilliefors_case(rng.standard_normal(20) * 5 + 50, "n20 normal"),
    lilliefors_case(rng.exponential(1.0, 30), "n30 exponential"),
    lilliefors_case(np.round(rng.standard_normal(30) * 1.5), "n30 integers ties"),
    lilliefors_case(rng.uniform(0, 1, 40), "n40 uniform"),
    lilliefors_case(rng.lognormal(0, 1.0, 50), "n50 lognormal"),
    lilliefors_case(bimodal, "n60 bimodal"),
    lilliefors_case(rng.standard_normal(80), "n80 normal"),
    lilliefors_case(rng.chisquare(3, 100), "n100 chi2(3)"),
    lilliefors_case(rng.standard_normal(100), "n100 normal"),
    lilliefors_case(rng.gamma(4.0, 1.0, 150), "n150 gamma(4) (n>100 scaling branch)"),
]

# ---------------------------------------------------------------- anova
def anova_case(groups, label):
    clean = [np.array([v for v in g if v is not None], dtype=float) for g in groups]
    k = len(clean)
    N = sum(len(g) for g in clean)
    res = stats.f_oneway(*clean)
    grand = np.concatenate(clean).mean()
    ssb = float(sum(len(g) * (g.mean() - grand) ** 2 for g in clean))
    ssw = float(sum(((g - g.mean()) ** 2).sum() for g in clean))
    exp = {"k": k, "N": N, "F": float(res.statistic), "p": float(res.pvalue),
           "df_between": k - 1, "df_within": N - k,
           "ss_between": ssb, "ss_within": ssw, "ms_between": ssb / (k - 1), "ms_within": ssw / (N - k),
           "eta_squared": ssb / (ssb + ssw),
           "group_n": [len(g) for g in clean],
           "group_means": [float(g.mean()) for g in clean],
           "group_sds": [sd1(g) for g in clean]}
    if k == 2:
        g1, g2 = clean
        t = stats.ttest_ind(g1, g2)
        exp.update({"cohen_d": float(pingouin.compute_effsize(g1, g2, paired=False, eftype="cohen")),
                    "hedges_g": float(pingouin.compute_effsize(g1, g2, paired=False, eftype="hedges")),
                    "t": float(t.statistic), "t_p": float(t.pvalue), "t_df": N - 2})
        assert abs(exp["t"] ** 2 - exp["F"]) <= 1e-9 * max(1.0, exp["F"])
    return {"label": label, "groups": groups, "expected": exp}


def grp(n, mu, sd, step=None, nulls=()):
    a = rng.normal(mu, sd, n)
    if step is not None:
        a = np.round(a / step) * step
    return with_nulls(a, nulls)


anova = [
    anova_case([[1.0, 2.0, 3.0], [4.0, 5.0, 7.0]], "k2 n3+3 literal"),
    anova_case([grp(3, 10, 2), grp(4, 12, 2)], "k2 n3+4"),
    anova_case([grp(10, 0, 1), grp(15, 0.8, 1.3)], "k2 n10+15"),
    anova_case([grp(30, 50, 10, 0.5), grp(25, 55, 8, 0.5)], "k2 n30+25 halves"),
    anova_case([grp(6, 5, 1, 1.0, (2,)), grp(9, 6, 1.5, 1.0, (0, 8))], "k2 integers nulls -> n5+7"),
    anova_case([grp(20, 1.0, 0.2), grp(20, 1.0, 0.2)], "k2 n20+20 same mean"),
    anova_case([grp(3, 1, 1), grp(5, 2, 1), grp(4, 3, 1)], "k3 small"),
    anova_case([grp(12, 100, 15), grp(18, 110, 15), grp(25, 95, 15)], "k3 moderate"),
    anova_case([grp(10, 3, 1, 1.0), grp(10, 3, 1, 1.0), grp(10, 4, 1, 1.0)], "k3 integers ties"),
    anova_case([grp(8, 0, 1, None, (1,)), grp(8, 0.5, 1, None, (3, 4)), grp(8, 1, 1)], "k3 nulls"),
    anova_case([grp(3, 20, 3), grp(7, 22, 3), grp(15, 25, 3), grp(30, 21, 3)], "k4 unequal 3..30"),
    anova_case([grp(15, 0, 1, 0.5), grp(15, 0, 1, 0.5), grp(15, 0, 1, 0.5), grp(15, 0, 1, 0.5)], "k4 null halves"),
    anova_case([grp(5, 1000.0, 0.05), grp(6, 1000.02, 0.05), grp(4, 1000.1, 0.05), grp(7, 999.98, 0.05)],
               "k4 large offset"),
]

# ---------------------------------------------------------------- friedman
def friedman_case(rows, label):
    full = [r for r in rows if all(v is not None for v in r)]
    X = np.array(full, dtype=float)
    n, k = X.shape
    res = stats.friedmanchisquare(*[X[:, j] for j in range(k)])
    long = pd.DataFrame([{"block": i, "condition": f"c{j}", "value": X[i, j]} for i in range(n) for j in range(k)])
    pg = pingouin.friedman(data=long, dv="value", within="condition", subject="block", method="chisq")
    ranks = np.array([stats.rankdata(r) for r in X])
    exp = {"blocks": n, "k": k, "statistic": float(res.statistic), "p": float(res.pvalue), "df": k - 1,
           "pingouin_Q": float(pg["Q"].iloc[0]), "pingouin_p": float(pg["p-unc"].iloc[0]),
           "kendall_w": float(pg["W"].iloc[0]),
           "mean_ranks": [float(v) for v in ranks.mean(axis=0)]}
    assert abs(exp["pingouin_Q"] - exp["statistic"]) <= 1e-9 * max(1.0, exp["statistic"]), label
    return {"label": label, "data": rows, "expected": exp}


def fmat(n, k, shift, sd=1.0, step=None, nulls=()):
    base = rng.normal(0, 2, (n, 1))
    X = base + np.asarray(shift)[None, :] + rng.normal(0, sd, (n, k))
    if step is not None:
        X = np.round(X / step) * step
    rows = [[float(v) for v in r] for r in X]
    for i, j in nulls:
        rows[i][j] = None
    return rows


friedman = [
    friedman_case([[1.0, 2.0, 3.0], [2.0, 3.0, 1.0], [1.0, 3.0, 2.0], [1.0, 2.0, 3.0]], "4x3 literal"),
    friedman_case(fmat(5, 3, [0, 0.5, 1.0]), "5x3"),
    friedman_case(fmat(6, 4, [0, 0, 0, 0], 1.0, 1.0), "6x4 integers ties"),
    friedman_case(fmat(8, 3, [0, 1, 2], 1.0, 1.0), "8x3 integers ties"),
    friedman_case(fmat(10, 5, [0, 0.3, 0.6, 0.9, 1.2]), "10x5"),
    friedman_case(fmat(12, 3, [0, 0.2, 0.1], 1.0, 0.5, [(4, 1), (9, 0)]), "12x3 halves nulls -> 10"),
    friedman_case(fmat(15, 6, [0, 1, 0, 1, 0, 1], 1.0, 1.0), "15x6 integers"),
    friedman_case(fmat(20, 3, [0, 0.4, 0.8]), "20x3"),
    friedman_case(fmat(20, 7, [0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6], 1.0, 1.0, [(0, 6)]), "20x7 integers null -> 19"),
    friedman_case(fmat(4, 7, [0, 0, 1, 1, 2, 2, 3]), "4x7"),
    friedman_case(fmat(9, 4, [0, 0.5, 0.5, 1.0], 0.7, 1.0), "9x4 heavy ties"),
    friedman_case([[1.0, 1.0, 1.0], [1.0, 2.0, 3.0], [3.0, 2.0, 1.0], [2.0, 2.0, 3.0], [1.0, 3.0, 3.0]],
                  "5x3 literal, one all-tied block"),
]

# ---------------------------------------------------------------- wilcoxon
def wilcoxon_case(x, y, label):
    xc, yc = complete_pairs(x, y)
    d = xc - yc
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        res = stats.wilcoxon(xc, yc)
    msgs = sorted({str(m.message) for m in w})
    method_used = "exact" if (len(d) <= 50 and not np.any(d == 0)) else "approx"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        chk = stats.wilcoxon(xc, yc, method=method_used)
        ap = stats.wilcoxon(xc, yc, method="approx")
        apc = stats.wilcoxon(xc, yc, method="approx", correction=True)
    assert float(chk.pvalue) == float(res.pvalue) and float(chk.statistic) == float(res.statistic), label
    nz = d[d != 0]
    r = stats.rankdata(np.abs(nz))
    rp, rm = float(r[nz > 0].sum()), float(r[nz < 0].sum())
    assert min(rp, rm) == float(res.statistic), label
    _, counts = np.unique(np.abs(nz), return_counts=True)
    return {"label": label, "x": x, "y": y, "expected": {
        "n": len(d), "n_zero": int(np.sum(d == 0)), "n_nonzero": len(nz),
        "has_ties": bool(np.any(counts > 1)),
        "statistic": float(res.statistic), "p": float(res.pvalue), "method_used": method_used,
        "r_plus": rp, "r_minus": rm,
        "approx_z": float(ap.zstatistic), "approx_p": float(ap.pvalue), "approx_p_cc": float(apc.pvalue),
        "warnings": msgs}}


def wpair(n, shift, sd=1.0, step=None, nulls_x=(), nulls_y=(), no_zero=False):
    a = rng.normal(10, 2, n)
    b = a + rng.normal(-shift, sd, n)
    if step is not None:
        a = np.round(a / step) * step
        b = np.round(b / step) * step
        if no_zero:
            b = np.where(a == b, b + step, b)
    return with_nulls(a, nulls_x), with_nulls(b, nulls_y)


wilcoxon = [
    wilcoxon_case([1.0, 2.0, 3.0, 4.0, 5.0], [1.5, 2.75, 2.0, 5.5, 6.25], "n5 literal no ties"),
    wilcoxon_case(*wpair(6, 0.5), "n6 continuous exact"),
    wilcoxon_case([3.0, 4.0, 5.0, 6.0, 7.0, 8.0], [3.0, 3.0, 6.0, 4.0, 5.0, 8.5], "n6 literal one zero (approx, warns)"),
    wilcoxon_case([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0], [0.5, 2.5, 2.0, 2.0, 8.0, 4.5, 3.0, 13.0],
                  "n8 literal ties no zeros (exact, half-integer r_plus)"),
    wilcoxon_case(*wpair(10, 1.0, 1.0, 1.0), "n10 integers (zeros/ties)"),
    wilcoxon_case(*wpair(12, 0.8, 1.0, 0.5, no_zero=True), "n12 halves ties no zeros (exact)"),
    wilcoxon_case(*wpair(15, 0.3), "n15 continuous"),
    wilcoxon_case(*wpair(20, 0.5, 1.0, 1.0), "n20 integers"),
    wilcoxon_case(*wpair(25, 0.0, 1.0, 0.5, no_zero=True), "n25 halves no zeros, no shift"),
    wilcoxon_case(*wpair(32, 0.4, 1.0, None, (5,), (5, 20)), "n32 nulls -> n30 continuous"),
    wilcoxon_case(*wpair(40, 0.6, 1.0, 0.5, (0,), (39,)), "n40 halves nulls -> n38"),
    wilcoxon_case(*wpair(40, 0.2), "n40 continuous"),
    wilcoxon_case(*wpair(50, 0.3), "n50 continuous (exact boundary)"),
    wilcoxon_case(*wpair(51, 0.3), "n51 continuous (approx boundary)"),
    wilcoxon_case(*wpair(60, 0.3, 1.0, 0.5), "n60 halves zeros/ties"),
]
for c in wilcoxon:
    if c["expected"]["n"] > 50:
        assert c["expected"]["method_used"] == "approx"
assert any(c["expected"]["method_used"] == "exact" and c["expected"]["r_plus"] % 1 == 0.5 for c in wilcoxon)
assert any(c["expected"]["n_zero"] > 0 for c in wilcoxon)


def holm_case(p, label):
    p = [float(v) for v in p]
    h = multipletests(p, method="holm")[1]
    b = multipletests(p, method="bonferroni")[1]
    return {"label": label, "p": p, "expected": {"holm": [float(v) for v in h], "bonferroni": [float(v) for v in b]}}


holm = [
    holm_case([0.01, 0.04, 0.03, 0.005], "4 unsorted"),
    holm_case([0.2], "single"),
    holm_case([0.01, 0.01, 0.02, 0.5, 0.9], "ties and caps"),
    holm_case([0.001, 0.002, 0.003, 0.004, 0.005, 0.006, 0.007, 0.008, 0.009, 0.01], "10 increasing"),
    holm_case([0.04, 0.03, 0.02, 0.01], "decreasing, monotone enforced"),
    holm_case(rng.uniform(0, 0.2, 7), "7 random"),
    holm_case([0.3, 0.0, 1.0, 0.05, 0.012, 0.049], "with 0 and 1"),
]

# ---------------------------------------------------------------- describe
def describe_case(x, label):
    a = np.array([v for v in x if v is not None], dtype=float)
    n = len(a)
    sd = sd1(a) if n > 1 else None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sk = fl(stats.skew(a, bias=False)) if n >= 3 else None
        ku = fl(stats.kurtosis(a, fisher=True, bias=False)) if n >= 4 else None
    ses = math.sqrt(6.0 * n * (n - 1) / ((n - 2) * (n + 1) * (n + 3))) if n >= 3 else None
    sek = 2 * ses * math.sqrt((n * n - 1.0) / ((n - 3) * (n + 5))) if n >= 4 else None
    return {"label": label, "x": x, "expected": {
        "n": n, "n_missing": len(x) - n, "mean": float(a.mean()), "sd": sd,
        "se": sd / math.sqrt(n) if sd is not None else None,
        "min": float(a.min()), "max": float(a.max()), "median": float(np.median(a)),
        "skewness": sk, "kurtosis": ku, "se_skewness": ses, "se_kurtosis": sek}}


describe = [
    describe_case([2.0, None, 4.0, 9.0], "n3 with null (kurtosis undefined)"),
    describe_case([1.0, 2.0, 2.0, 3.0, None, 10.0], "n5 literal skewed"),
    describe_case(with_nulls(rng.standard_normal(8), [3]), "n7 normal"),
    describe_case(with_nulls(np.round(rng.normal(50, 10, 24)), [0, 11, 23]), "n21 integers ties"),
    describe_case(with_nulls(rng.exponential(3.0, 40), [5, 6]), "n38 exponential"),
    describe_case(with_nulls(rng.normal(1000.0, 0.01, 60), [59]), "n59 large offset"),
    describe_case(with_nulls(np.round(rng.uniform(0, 10, 30) * 2) / 2, [2, 12, 22]), "n27 uniform halves"),
]

doc = {
    "source": "tests/reference/stats.py",
    "versions": {"numpy": np.__version__, "scipy": scipy.__version__, "statsmodels": statsmodels.__version__,
                 "pingouin": pingouin.__version__, "pandas": pd.__version__},
    "seed": 20261212,
    "notes": {
        "wilcoxon": WILCOXON_NOTES,
        "pearson": "p = 2*beta(n/2-1, n/2-1, loc=-1, scale=2).sf(|r|) (scipy 1.14), equal to the t test "
                   "with n-2 df; ci = tanh(atanh(r) -/+ 1.959963984540054/sqrt(n-3)), null for n <= 3 "
                   "(scipy's confidence_interval gives (-1, 1) there).",
        "lilliefors": "statsmodels 0.14.4 kstest_fit: z = (x - mean)/std(ddof=1), D = max(D+, D-) vs norm.cdf; "
                      "'approx' = Dallal-Wilkinson pval_lf(D, n) unless > 0.1, then the table p-value "
                      "(interpolated, clamped to [0.001, 0.99]).",
        "missing": "null inputs are removed listwise per analysis (pairs, blocks, or per group/sample).",
    },
    "pearson": pearson, "shapiro": shapiro, "lilliefors": lillie, "anova": anova,
    "friedman": friedman, "wilcoxon": wilcoxon, "holm": holm, "describe": describe,
}
out = pathlib.Path(__file__).parent / "fixtures" / "stats.json"
out.write_text(json.dumps(doc, allow_nan=False, indent=1) + "\n")
print(f"wrote {out} ({out.stat().st_size} bytes): " +
      ", ".join(f"{k} {len(doc[k])}" for k in ["pearson", "shapiro", "lilliefors", "anova", "friedman",
                                               "wilcoxon", "holm", "describe"]))
