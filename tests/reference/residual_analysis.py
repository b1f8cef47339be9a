"""Reference fixtures for stance-filter's Winter residual analysis.

The same procedure as stages/filter/src/residual.rs, with scipy's filters:
R(f) = sqrt(mean((x - sosfiltfilt(butter(order, f, fs=fs, output='sos'), x))**2))
on the grid 0.5 Hz .. 0.45*fs in 0.5 Hz steps; a least-squares line through
the grid points f >= 0.25*fs (numpy.polyfit); the cutoff where R first falls
to the line's intercept, interpolated linearly. Writes
fixtures/residual_analysis.json. Run from the repository root:

    python3 tests/reference/residual_analysis.py
"""
import json
import pathlib

import numpy as np
from scipy import signal

rng = np.random.default_rng(11)
cases = []
for fs, n, noise in [(100.0, 300, 0.002), (100.0, 500, 0.01), (1000.0, 1000, 5.0), (200.0, 400, 0.05)]:
    t = np.arange(n) / fs
    # A smooth movement-like signal plus white noise.
    x = 0.1 * np.sin(2 * np.pi * 1.2 * t) + 0.04 * np.sin(2 * np.pi * 3.1 * t + 0.4) + 0.02 * np.cos(2 * np.pi * 5.5 * t)
    if fs == 1000.0:
        x = 800 * np.exp(-((t - 0.4) / 0.08) ** 2) + 300 * np.exp(-((t - 0.25) / 0.02) ** 2)
    x = x + noise * rng.standard_normal(n)
    grid = 0.5 * np.arange(1, int(0.45 * fs / 0.5) + 1)
    grid = grid[grid <= 0.45 * fs]
    order = 2
    r = np.array([np.sqrt(np.mean((x - signal.sosfiltfilt(signal.butter(order, f, fs=fs, output="sos"), x)) ** 2)) for f in grid])
    m = grid >= 0.25 * fs
    slope, intercept = np.polyfit(grid[m], r[m], 1)
    chosen = None
    for k in range(len(r)):
        if r[k] <= intercept:
            chosen = grid[0] if k == 0 else grid[k - 1] + (r[k - 1] - intercept) / (r[k - 1] - r[k]) * (grid[k] - grid[k - 1])
            break
    cases.append({"fs": fs, "order": order, "x": x.tolist(), "cutoffs": grid.tolist(), "residuals": r.tolist(),
                  "noise_rms": float(intercept), "noise_slope": float(slope), "chosen_hz": None if chosen is None else float(chosen)})
out = pathlib.Path(__file__).parent / "fixtures" / "residual_analysis.json"
out.write_text(json.dumps({"cases": cases}))
print(f"wrote {len(cases)} cases to {out}:", [round(c["chosen_hz"], 2) if c["chosen_hz"] else None for c in cases])
