"""Reference fixtures for stance-filter's Butterworth design and zero-lag filtering.

Writes fixtures/butterworth.json: for each case the SOS matrix of
scipy.signal.butter(order, cutoff, btype, output='sos', fs=fs) and the output
of scipy.signal.sosfiltfilt(sos, x) (default odd padding) for a test signal x,
which is stored too. Low-, high-, band-pass and band-stop, orders 1-8, four
rates and cutoffs including edges near Nyquist and signals just longer than
the padding. Run from the repository root:

    python3 tests/reference/butterworth.py
"""
import json
import pathlib

import numpy as np
import scipy
from scipy import signal

rng = np.random.default_rng(20261212)
cases = []
setups = {
    "lowpass": [(100.0, [10.0]), (1000.0, [20.0]), (200.0, [80.0]), (2000.0, [6.0])],
    "highpass": [(100.0, [10.0]), (1000.0, [20.0]), (200.0, [80.0]), (2000.0, [6.0])],
    "bandpass": [(1000.0, [10.0, 400.0]), (100.0, [5.0, 15.0]), (2000.0, [20.0, 450.0]), (200.0, [1.0, 90.0])],
    "bandstop": [(1000.0, [45.0, 55.0]), (100.0, [5.0, 15.0]), (2000.0, [20.0, 450.0]), (200.0, [1.0, 90.0])],
}
for band, configs in setups.items():
    for order in range(1, 9):
        for fs, cutoff, in configs:
            sos = signal.butter(order, cutoff if len(cutoff) > 1 else cutoff[0], btype=band, output="sos", fs=fs)
            padlen = 3 * (2 * len(sos) + 1 - min((sos[:, 2] == 0).sum(), (sos[:, 5] == 0).sum()))
            # Mostly 3·padlen long; some just one sample longer than the padding.
            n = padlen + 1 if (order + int(fs)) % 3 == 0 else max(3 * padlen, 150)
            t = np.arange(n) / fs
            x = (np.sin(2 * np.pi * 3 * t) + 0.5 * np.sin(2 * np.pi * 0.3 * fs * t)
                 + 0.1 * rng.standard_normal(n) + 2.0)
            y = signal.sosfiltfilt(sos, x)
            cases.append({"band": band, "order": order, "fs": fs, "cutoff": cutoff,
                          "sos": sos.tolist(), "x": x.tolist(), "y": y.tolist()})
out = pathlib.Path(__file__).parent / "fixtures" / "butterworth.json"
out.write_text(json.dumps({"scipy": scipy.__version__, "numpy": np.__version__, "cases": cases}))
print(f"wrote {len(cases)} cases to {out}")
