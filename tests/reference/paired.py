"""Reference fixture for stance-diagnose's paired test of a candidate
against the base (stages/diagnose/src/accept.rs, paired_p): SciPy's
permutation_test on paired samples (permutation_type="samples": each pair's
two values swapped, i.e. the sign of its difference flipped), statistic the
mean difference, alternative "greater", every permutation enumerated.

Writes fixtures/paired.json: differences from numpy.random.default_rng(
20261222) of 4 to 16 pairs, some shifted (a real improvement), some null,
some with ties and zeros, each with SciPy's P; inputs at full precision.
"""

import json
import pathlib

import numpy as np
from scipy import stats

rng = np.random.default_rng(20261222)
cases = []
for n, shift, kind in [(4, 0.0, "null"), (6, 0.5, "shifted"), (8, 0.0, "null"), (9, 1.0, "shifted"),
                       (12, 0.3, "shifted"), (12, 0.0, "ties"), (14, -0.4, "worse"), (16, 0.8, "shifted")]:
    d = rng.normal(shift, 1.0, size=n)
    if kind == "ties":
        d = np.round(d * 2.0) / 2.0
    base = rng.normal(3.0, 0.5, size=n)
    model = base - d
    res = stats.permutation_test((base, model), lambda x, y, axis: np.mean(x - y, axis=axis), permutation_type="samples",
                                 alternative="greater", n_resamples=np.inf, vectorized=True)
    cases.append({"kind": kind, "base": [float(v) for v in base], "model": [float(v) for v in model], "p": float(res.pvalue)})
out = {"generator": "tests/reference/paired.py", "scipy": __import__("scipy").__version__, "cases": cases}
path = pathlib.Path(__file__).parent / "fixtures" / "paired.json"
path.write_text(json.dumps(out, indent=1) + "\n")
print(f"wrote {path}")
