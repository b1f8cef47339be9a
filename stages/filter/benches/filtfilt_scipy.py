"""scipy.signal.sosfiltfilt on the data of the `filtfilt` benchmark (beside it).

    python3 stages/filter/benches/filtfilt_scipy.py
"""
import statistics
import time

import numpy as np
from scipy import signal

n = 1_000_000
i = np.arange(n, dtype=float)
x = np.sin(i * 0.001) + 0.1 * np.sin(i * 0.37)
sos = signal.butter(2, 20.0, fs=1000.0, output="sos")
times = []
for _ in range(15):
    t = time.perf_counter()
    y = signal.sosfiltfilt(sos, x)
    times.append(time.perf_counter() - t)
m = statistics.median(times)
print(f"scipy sosfiltfilt, 1e6 samples, order 2 low-pass both ways: {m * 1e3:.2f} ms = {n / m / 1e6:.1f} M samples/s")
