"""Reference fixtures for stance-filter's Butterworth design and zero-lag filtering.

Writes fixtures/butterworth.json: for each case the SOS matrix of
scipy.signal.butter(order, cutoff, btype, output='sos', fs=fs) and the output
of scipy.signal.sosfiltfilt(sos, x) (default odd padding) for a test signal x,
which is stored too. Run from the repository root:

    python3 tests/reference/butterworth.py
"""
import json
import pathlib

import numpy as np
import scipy
from scipy import signal

rng = np.random.default_rng(20261212)
cases = []
for band in ["lowpass", "highpass"]:
    for order in [1, 2, 3, 4, 5, 6]:
        for fs, cutoff, n in [(100.0, 10.0, 120), (1000.0, 20.0, 400), (200.0, 80.0, 90)]:
            t = np.arange(n) / fs
            x = (np.sin(2 * np.pi * 3 * t) + 0.5 * np.sin(2 * np.pi * 0.3 * fs * t)
                 + 0.1 * rng.standard_normal(n) + 2.0)
            sos = signal.butter(order, cutoff, btype=band, output="sos", fs=fs)
            y = signal.sosfiltfilt(sos, x)
            cases.append({"band": band, "order": order, "fs": fs, "cutoff": cutoff,
                          "sos": sos.tolist(), "x": x.tolist(), "y": y.tolist()})
out = pathlib.Path(__file__).parent / "fixtures" / "butterworth.json"
out.write_text(json.dumps({"scipy": scipy.__version__, "numpy": np.__version__, "cases": cases}))
print(f"wrote {len(cases)} cases to {out}")
