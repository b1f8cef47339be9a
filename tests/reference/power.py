"""Reference fixture for stance-diagnose's power statement
(stages/diagnose/src/power.rs): the two-sided tail of SciPy's noncentral t,
P(|T'| > c) = nct.sf(c, df, nc) + nct.cdf(-c, df, nc), on a grid of
critical values, degrees of freedom and noncentralities, and the minimum
detectable effect (the standardised mean delta with P(|T'| > c) = 0.8 for
df = n - 1, nc = delta * sqrt(n)) solved by SciPy's brentq.

Writes fixtures/power.json.
"""

import json
import pathlib

import numpy as np
import scipy
from scipy import optimize, stats

tails = []
for df in [1, 2, 4, 7, 11, 29]:
    for c in [1.5, 2.776, 4.0, 6.5]:
        for nc in [0.0, 0.7, 2.0, 4.5, 9.0]:
            p = stats.nct.sf(c, df, nc) + stats.nct.cdf(-c, df, nc)
            tails.append({"c": c, "df": df, "nc": nc, "p": float(p)})


def mde(n, c, power=0.8):
    f = lambda d: stats.nct.sf(c, n - 1, d * np.sqrt(n)) + stats.nct.cdf(-c, n - 1, d * np.sqrt(n)) - power
    return float(optimize.brentq(f, 1e-9, 100.0, xtol=1e-12))


effects = [{"n": n, "c": c, "delta": mde(n, c)} for n, c in [(6, 4.2), (8, 5.1), (12, 4.4), (20, 3.9), (12, 2.2)]]
out = {"generator": "tests/reference/power.py", "scipy": scipy.__version__, "tails": tails, "effects": effects}
path = pathlib.Path(__file__).parent / "fixtures" / "power.json"
path.write_text(json.dumps(out, indent=1) + "\n")
print(f"wrote {path}")
