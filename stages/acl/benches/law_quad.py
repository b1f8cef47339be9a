"""Times SciPy's adaptive quadrature of Xu et al. 2024's eq. 13 for comparison with
`cargo bench -p stance-acl --bench acl` (pinned: scipy 1.14.1, numpy 2.1.3).

    python3 stages/acl/benches/law_quad.py
"""
import math
import time

from scipy.integrate import quad

K, ETA, ALPHA, BETA = 70e6, 20e6, 4.5, 0.3


def stress(eps, rate):
    f = lambda s: ALPHA * BETA ** -ALPHA * s ** (ALPHA - 1) * math.exp(-((s / BETA) ** ALPHA)) * (K * (eps - s) + ETA * rate)
    return quad(f, 0.0, eps, epsrel=1e-10)[0]


n = 20000
best = []
for _ in range(3):
    t0 = time.perf_counter()
    for k in range(n):
        stress(0.5 * (k + 0.5) / n, float(k % 51))
    best.append(time.perf_counter() - t0)
t = sorted(best)[1]
print(f"scipy quad: {n / t / 1e3:.1f} k evaluations/s ({t / n * 1e6:.1f} us each, median of 3)")
