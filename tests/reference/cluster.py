"""Reference fixtures for stance-diagnose's cluster permutation test, as
MNE-Python computes it (mne.stats.permutation_cluster_1samp_test).

Writes fixtures/cluster.json. Each case is residual curves X[trial, sample,
channel] from numpy.random.default_rng(20261222) (normal noise, some
channels with a shift added over a window of samples, one with a smooth
bump); every input is stored in the JSON (floats at full precision, Python
repr).

The test (the one stance documents in stages/diagnose/src/cluster.rs):
- statistic per sample and channel: T = mean / sqrt((var + floor**2) / n),
  mean and var (ddof=1) over the n trials, floor per channel; passed to MNE
  as stat_fun;
- clusters: runs of T > u or T < -u along samples within a channel, never
  across channels (adjacency = an all-zero sparse matrix over channels);
  u = scipy.stats.t.ppf(0.975, n - 1) unless the case gives one;
- two-sided (tail=0); with n_permutations=2**n MNE enumerates every sign
  flip ("exact test": 2**(n-1) flips with the identity, each standing for
  itself and its negation); a cluster's P = mean(|H0| >= |its sum|).

Stored per case: threshold, the T map (sample-major as MNE returns it,
transposed to channel-major), and each cluster as channel, first and last
sample, sum of T and P, in MNE's order.

The height (max-T) inference: mne.stats.permutation_t_test on the same
residuals flattened to (n, samples * channels), n_permutations=2**n (exact:
2**(n-1) flips with the identity), two-sided; stored as "height": the
family-wise P of every sample (channel-major) and the number of flips.
MNE's statistic there is the plain one-sample t, which is stance's T with a
negligible floor: the Rust test runs it with floors of 1e-9.
"""

import json
import pathlib

import mne
import numpy as np
import scipy.sparse
import scipy.stats

rng = np.random.default_rng(20261222)


def stat_fun_for(floors):
    def stat(x):
        n = x.shape[0]
        mean = x.mean(axis=0)
        var = x.var(axis=0, ddof=1)
        # x is (n, samples * channels) flattened sample-major by MNE.
        f = np.tile(floors, x.shape[1] // len(floors))
        return mean / np.sqrt((var + f**2) / n)

    return stat


def case(n, samples, channels, shifts, floors, threshold=None, bump=None):
    x = rng.normal(size=(n, samples, channels))
    for channel, start, end, size in shifts:
        x[:, start:end, channel] += size
    if bump is not None:
        channel, centre, width, size = bump
        t = np.arange(samples)
        x[:, :, channel] += size * np.exp(-0.5 * ((t - centre) / width) ** 2)
    floors = np.asarray(floors, dtype=float)
    u = float(scipy.stats.t.ppf(0.975, n - 1)) if threshold is None else threshold
    adjacency = scipy.sparse.coo_matrix((channels, channels))
    t_obs, clusters, p, h0 = mne.stats.permutation_cluster_1samp_test(
        x.copy(),
        threshold=u,
        n_permutations=2**n,
        tail=0,
        stat_fun=stat_fun_for(floors),
        adjacency=adjacency,
        out_type="mask",
        verbose=False,
    )
    found = []
    for mask, pv in zip(clusters, p):
        samples_in, channels_in = np.nonzero(mask)
        assert len(set(channels_in)) == 1
        found.append(
            {
                "channel": int(channels_in[0]),
                "start": int(samples_in.min()),
                "end": int(samples_in.max()),
                "mass": float(t_obs[mask].sum()),
                "p": float(pv),
            }
        )
    _, p_height, h0_height = mne.stats.permutation_t_test(x.reshape(n, -1).copy(), n_permutations=2**n, tail=0, verbose=False)
    p_height = p_height.reshape(samples, channels)
    return {
        "height": {
            "floor": 1e-9,
            "permutations": int(len(h0_height)),
            "p_samples": [[float(v) for v in p_height[:, c]] for c in range(channels)],
        },
        "residuals": [[[float(v) for v in x[k, :, c]] for k in range(n)] for c in range(channels)],
        "floors": [float(f) for f in floors],
        "threshold": u,
        "threshold_given": threshold is not None,
        "statistic": [[float(v) for v in t_obs[:, c]] for c in range(channels)],
        "permutations": int(len(h0)),
        "clusters": found,
    }


cases = {
    "two_channels_one_shift": case(8, 60, 2, [(1, 20, 35, 1.5)], [0.1, 0.1]),
    "three_channels_two_shifts_and_floors": case(10, 80, 3, [(0, 10, 20, 1.2), (2, 50, 70, -0.9)], [0.05, 0.5, 1.0]),
    "a_bump_and_a_given_threshold": case(7, 100, 2, [], [0.2, 0.2], threshold=2.0, bump=(0, 40, 8, 1.5)),
    "noise_only": case(9, 50, 3, [], [0.1, 0.1, 0.1]),
}

out = {
    "generator": "tests/reference/cluster.py",
    "mne": mne.__version__,
    "numpy": np.__version__,
    "scipy": scipy.__version__,
    "cases": cases,
}
path = pathlib.Path(__file__).parent / "fixtures" / "cluster.json"
path.write_text(json.dumps(out, indent=1) + "\n")
print(f"wrote {path}")
