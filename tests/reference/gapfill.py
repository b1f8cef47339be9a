"""Reference fixtures for stance-filter's gap filling.

For signals with holes (at the edges, short and long), fills every interior
gap of at most max_gap samples with scipy.interpolate.CubicSpline(...,
bc_type='natural') through the valid samples of its segment — the stretch
between gaps longer than max_gap (or the ends) — and leaves the rest
missing. Writes fixtures/gapfill.json. Run from the repository root:

    python3 tests/reference/gapfill.py
"""
import json
import pathlib

import numpy as np
from scipy.interpolate import CubicSpline

rng = np.random.default_rng(7)


def reference_fill(t, x, max_gap):
    x = x.copy()
    n = len(x)
    ok = np.isfinite(x)
    runs, i = [], 0
    while i < n:
        if ok[i]:
            i += 1
            continue
        s = i
        while i < n and not ok[i]:
            i += 1
        if s > 0 and i < n:
            runs.append((s, i - s))
    if not ok.any():
        return x
    first, last = np.flatnonzero(ok)[[0, -1]]
    cuts = [first]
    bounds = []
    for s, l in runs:
        if l > max_gap:
            bounds.append((cuts[-1], s - 1))
            cuts.append(s + l)
    bounds.append((cuts[-1], last))
    for a, b in bounds:
        short = [(s, l) for s, l in runs if l <= max_gap and a < s and s + l - 1 < b]
        if not short:
            continue
        knots = [k for k in range(a, b + 1) if ok[k]]
        if len(knots) == 2:
            f = lambda v, k=knots: np.interp(v, t[k], x[k])
        else:
            f = CubicSpline(t[knots], x[knots], bc_type="natural")
        for s, l in short:
            x[s:s + l] = f(t[s:s + l])
    return x


cases = []
for case in range(12):
    n = int(rng.integers(40, 300))
    fs = [100.0, 200.0, 1000.0][case % 3]
    t = np.arange(n) / fs
    x = np.sin(2 * np.pi * 2.5 * t) + 0.3 * np.cos(2 * np.pi * 7 * t) + 0.05 * rng.standard_normal(n)
    holes = x.copy()
    for _ in range(int(rng.integers(2, 7))):
        s = int(rng.integers(0, n - 1))
        l = int(rng.integers(1, 25))
        holes[s:s + l] = np.nan
    if case % 4 == 0:
        holes[:3] = np.nan  # a gap at the start
    if case % 4 == 1:
        holes[-5:] = np.nan  # and at the end
    max_gap = [5, 10, 20][case % 3]
    y = reference_fill(t, holes, max_gap)
    tojson = lambda a: [None if not np.isfinite(v) else float(v) for v in a]
    cases.append({"fs": fs, "max_gap": max_gap, "t": t.tolist(), "x": tojson(holes), "y": tojson(y)})
out = pathlib.Path(__file__).parent / "fixtures" / "gapfill.json"
out.write_text(json.dumps({"cases": cases}))
print(f"wrote {len(cases)} cases to {out}")
