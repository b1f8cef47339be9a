"""Reference fixture for the benchmark's intervals (stages/diagnose/src/
benchmark.rs, wilson): SciPy's binomtest(k, n).proportion_ci(0.95,
method="wilson") for counts a benchmark gives. Writes fixtures/wilson.json.
"""

import json
import pathlib

import scipy
from scipy import stats

cases = []
for k, n in [(0, 5), (1, 5), (5, 5), (9, 10), (27, 30), (54, 60), (3, 15), (0, 10), (10, 10), (47, 50)]:
    ci = stats.binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    cases.append({"k": k, "n": n, "low": float(ci.low), "high": float(ci.high)})
out = {"generator": "tests/reference/wilson.py", "scipy": scipy.__version__, "cases": cases}
path = pathlib.Path(__file__).parent / "fixtures" / "wilson.json"
path.write_text(json.dumps(out, indent=1) + "\n")
print(f"wrote {path}")
