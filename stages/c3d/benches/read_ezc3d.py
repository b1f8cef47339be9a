"""ezc3d's read time on the files of the `read` benchmark (beside it).

    python3 stages/c3d/benches/read_ezc3d.py

ezc3d reads from the path (it has no in-memory reader); the file is read once
first so it is in the page cache. Median of 30 reads, with and without its
force-platform extraction.
"""
import pathlib
import statistics
import time

import ezc3d

corpus = pathlib.Path(__file__).resolve().parents[4] / "shared" / "data" / "c3d"
for rel in ["c3dio_tests/c3d_org_samples/sample_00/Advanced Realtime Tracking GmbH/arthuman-sample.c3d",
            "psbiomech_lasem/Baseline/FAILT01_SLDJ01.c3d"]:
    path = corpus / rel
    mb = path.stat().st_size / 1e6
    path.read_bytes()
    for plates in (False, True):
        times = []
        for _ in range(30):
            t = time.perf_counter()
            ezc3d.c3d(str(path), extract_forceplat_data=plates)
            times.append(time.perf_counter() - t)
        m = statistics.median(times)
        print(f"{rel}\n  {mb:.2} MB: ezc3d {'with' if plates else 'without'} force platforms {m * 1e3:.2f} ms = {mb / m:.0f} MB/s")
