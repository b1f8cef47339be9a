"""Reference fixtures for the ACL ligament constitutive law (Xu et al., seed paper eq. 13).

The stress is the hereditary integral of a Weibull-distributed fibre
recruitment density over the strain history, evaluated here directly by
adaptive Gauss-Kronrod quadrature of the integral itself (no closed form):

    sigma(eps, rate) = int_0^eps w(s) * (K*(eps - s) + eta*rate) ds,  eps > 0
    sigma(eps, rate) = 0,                                             eps <= 0
    w(s) = alpha * beta**(-alpha) * s**(alpha - 1) * exp(-(s/beta)**alpha)

with scipy.integrate.quad(epsabs=0, epsrel=1e-13, limit=200). For each case
the elastic part (the K*(eps - s) term) and the viscous part (the eta*rate
term) are integrated separately as well as the whole integrand; the script
fails if any quad error estimate is not below 1e-12 relative to its value,
or if the parts do not add up to the whole to 1e-12 relative. As an
independent check (not stored) the viscous part is compared with its closed
form eta*rate*(1 - exp(-(eps/beta)**alpha)).

Two parameter sets: K = 70e6 Pa, eta = 20e6 Pa*s, alpha = 4.5, beta = 0.3
(defaults) and K = 100e6 Pa, eta = 5e6 Pa*s, alpha = 3.0, beta = 0.2; strains
1e-4 .. 0.5 and strain rates 0 .. 50 1/s. Writes fixtures/acl_law.json with
floats at full precision (Python repr). Pinned: numpy 2.1.3, scipy 1.14.1
(tests/reference/requirements.txt). Run from the repository root:

    python3 tests/reference/acl_law.py
"""
import json
import math
import pathlib
import sys

import numpy as np
import scipy
from scipy import integrate

EPSREL_QUAD = 1e-13
TOL_ERR = 1e-12
PARAM_SETS = [
    # (K [Pa], eta [Pa*s], alpha, beta)
    (70e6, 20e6, 4.5, 0.3),
    (100e6, 5e6, 3.0, 0.2),
]
STRAINS = [1e-4, 1e-3, 0.01, 0.03, 0.05, 0.08, 0.1, 0.12, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5]
RATES = [0.0, 0.1, 1.0, 5.0, 10.0, 20.0, 50.0]


def weibull_density(s, alpha, beta):
    return alpha * beta ** (-alpha) * s ** (alpha - 1.0) * math.exp(-((s / beta) ** alpha))


def quad(f, eps, what):
    val, err = integrate.quad(f, 0.0, eps, epsabs=0.0, epsrel=EPSREL_QUAD, limit=200)
    # A zero value (viscous part at rate 0) must come with a zero error estimate.
    if not (err < TOL_ERR * abs(val) or (val == 0.0 and err == 0.0)):
        raise SystemExit(f"quad error estimate too large for {what}: value {val!r}, error {err!r}")
    return val


def acl_case(K, eta, alpha, beta, eps, rate):
    if eps <= 0.0:
        return 0.0, 0.0, 0.0
    tag = f"K={K} eta={eta} alpha={alpha} beta={beta} eps={eps} rate={rate}"
    w = lambda s: weibull_density(s, alpha, beta)
    total = quad(lambda s: w(s) * (K * (eps - s) + eta * rate), eps, "stress " + tag)
    elastic = quad(lambda s: w(s) * K * (eps - s), eps, "elastic " + tag)
    viscous = quad(lambda s: w(s) * eta * rate, eps, "viscous " + tag)
    if abs(elastic + viscous - total) > TOL_ERR * abs(total):
        raise SystemExit(f"parts do not add up for {tag}: {elastic!r} + {viscous!r} != {total!r}")
    closed = eta * rate * -math.expm1(-((eps / beta) ** alpha))
    if abs(viscous - closed) > TOL_ERR * abs(closed):
        raise SystemExit(f"viscous part disagrees with closed form for {tag}: {viscous!r} vs {closed!r}")
    return total, elastic, viscous


cases = []
for K, eta, alpha, beta in PARAM_SETS:
    for eps in STRAINS:
        for rate in RATES:
            total, elastic, viscous = acl_case(K, eta, alpha, beta, eps, rate)
            cases.append({"K_pa": K, "eta_pa_s": eta, "alpha": alpha, "beta": beta,
                          "strain": eps, "strain_rate_per_s": rate, "stress_pa": total,
                          "elastic_pa": elastic, "viscous_pa": viscous})

if len(cases) != len(PARAM_SETS) * len(STRAINS) * len(RATES):
    sys.exit("wrong number of cases")
source = (f"tests/reference/acl_law.py: scipy.integrate.quad(epsabs=0, epsrel={EPSREL_QUAD}, limit=200) "
          f"of the Xu et al. eq. 13 integral; every quad error estimate < {TOL_ERR} relative; "
          f"numpy {np.__version__}, scipy {scipy.__version__}, Python {sys.version.split()[0]}")
out = pathlib.Path(__file__).parent / "fixtures" / "acl_law.json"
out.write_text(json.dumps({"source": source, "cases": cases}, allow_nan=False, indent=1) + "\n")
print(f"wrote {len(cases)} cases to {out}")
