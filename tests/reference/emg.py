"""Reference fixtures for stance-emg, on real EMG channels of the public corpus.

The chain of Xu et al. 2024 with scipy.signal: remove the mean; band-pass with
sosfiltfilt(butter(2, [lo, hi], btype='band', fs=fs, output='sos')); full-wave
rectify; low-pass sosfiltfilt(butter(2, 6, fs=fs, output='sos')); normalise by
the trial's own peak envelope (stance-emg --mvc-fallback trial-peak); neural
activation u = lfilter([alpha], [1, beta1, beta2], e delayed by round(0.010*fs)
samples with zeros); activation a = expm1(A*u)/expm1(A). Also the RMS-peak MVC
reference (moving RMS over round(0.1*fs) samples of the band-passed signal).
Raw values from ezc3d. Writes fixtures/emg.json. Run from the repository root:

    python3 tests/reference/emg.py
"""
import json
import pathlib

import ezc3d
import numpy as np
from scipy import signal

corpus = pathlib.Path(__file__).resolve().parents[2].parent / "shared" / "data" / "c3d"
C1, C2, A, DELAY = -0.5, -0.5, 1.5, 0.010
files = [
    ("BMClab/Gait.c3d", ["LREC", "RVAS", "LTIB"], (10.0, 400.0)),
    ("c3dio_tests/c3d_org_samples/sample_00/Innovative Sports Training/Gait with EMG.c3d", ["RVAS", "LGAS"], (10.0, 400.0)),
    ("c3dio_tests/c3d_org_samples/sample_00/Motion Analysis Corporation/Sample_Jump2.c3d", ["RREC", "RHAM"], (10.0, 250.0)),
]
out = []
for rel, channels, band in files:
    c = ezc3d.c3d(str(corpus / rel))
    labels = [l.strip() for l in c["parameters"]["ANALOG"]["LABELS"]["value"]]
    fs = float(c["header"]["analogs"]["frame_rate"])
    for ch in channels:
        raw = c["data"]["analogs"][0, labels.index(ch), :].astype(float)
        x = raw - raw.mean()
        bp = signal.sosfiltfilt(signal.butter(2, list(band), btype="band", fs=fs, output="sos"), x)
        env = signal.sosfiltfilt(signal.butter(2, 6.0, fs=fs, output="sos"), np.abs(bp))
        mvc = env.max()
        e = env / mvc
        d = int(round(DELAY * fs))
        delayed = np.concatenate([np.zeros(d), e[:len(e) - d]])
        b1, b2 = C1 + C2, C1 * C2
        u = signal.lfilter([1 + b1 + b2], [1, b1, b2], delayed)
        a = np.expm1(A * u) / np.expm1(A)
        w = int(round(0.1 * fs))
        rms = np.sqrt(np.convolve(bp ** 2, np.ones(w), "valid") / w).max()
        idx = list(range(0, len(raw), 25))
        out.append({"file": rel, "channel": ch, "fs": fs, "band": list(band), "n": len(raw), "mvc_envelope_peak": float(mvc),
                    "mvc_rms_peak": float(rms), "index": idx, "envelope": env[idx].tolist(), "excitation": e[idx].tolist(),
                    "neural": u[idx].tolist(), "activation": a[idx].tolist()})
(pathlib.Path(__file__).parent / "fixtures" / "emg.json").write_text(json.dumps({"c1": C1, "c2": C2, "shape": A, "delay_s": DELAY, "cases": out}))
print("wrote", len(out), "channels")
