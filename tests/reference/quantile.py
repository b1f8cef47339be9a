"""Reference fixture for stance-stats' quantile: numpy.quantile with its
default method ("linear": between order statistics, h = (n - 1) q).

Writes fixtures/quantile.json: samples from numpy.random.default_rng(20261222)
(sizes 1..50, some rounded for ties), each with the quantiles at q = 0, 0.05,
0.25, 0.5, 0.95, 1 and a few others; every input stored at full precision.
"""

import json
import pathlib

import numpy as np

rng = np.random.default_rng(20261222)
qs = [0.0, 0.05, 0.1, 0.25, 0.5, 0.73, 0.95, 1.0]
cases = []
for n in [1, 2, 3, 4, 5, 7, 10, 20, 33, 50]:
    x = rng.normal(50.0, 20.0, size=n)
    if n in (7, 20):
        x = np.round(x / 5.0) * 5.0
    cases.append({"x": [float(v) for v in x], "q": qs, "quantile": [float(np.quantile(x, q)) for q in qs]})
out = {"generator": "tests/reference/quantile.py", "numpy": np.__version__, "cases": cases}
path = pathlib.Path(__file__).parent / "fixtures" / "quantile.json"
path.write_text(json.dumps(out, indent=1) + "\n")
print(f"wrote {path}")
