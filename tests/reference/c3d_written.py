"""ezc3d's reading of a C3D file written by stance (the writer's interop check).

Reads tests/reference/fixtures/stance_written.c3d (written by the Rust test
`stages/c3d/tests/roundtrip.rs` with STANCE_REGENERATE_FIXTURES=1) and writes
tests/reference/fixtures/stance_written_ezc3d.json: labels, rates, every point
value (null where ezc3d reports NaN), every analog value, and the events, as
ezc3d reads them. Run from the repository root:

    python3 tests/reference/c3d_written.py
"""
import hashlib
import json
import math
import pathlib

import ezc3d

here = pathlib.Path(__file__).parent / "fixtures"
path = here / "stance_written.c3d"
c = ezc3d.c3d(str(path))
pts = c["data"]["points"]  # (4, n, frames)
an = c["data"]["analogs"]  # (1, channels, samples)
par = c["parameters"]


def labels(group):
    out = list(par[group]["LABELS"]["value"])
    k = 2
    while f"LABELS{k}" in par[group]:
        out += list(par[group][f"LABELS{k}"]["value"])
        k += 1
    return [s.strip() for s in out]


def clean(v):
    return None if math.isnan(v) else float(v)


points = []
for f in range(pts.shape[2]):
    row = []
    for k in range(pts.shape[1]):
        x, y, z = (float(pts[d, k, f]) for d in range(3))
        row.append(None if math.isnan(x) else [x, y, z])
    points.append(row)
analogs = [[clean(an[0, ch, s]) for ch in range(an.shape[1])] for s in range(an.shape[2])]
ev = par.get("EVENT", {})
events = []
if "TIMES" in ev:
    times = ev["TIMES"]["value"]
    for i in range(int(ev["USED"]["value"][0])):
        events.append({"label": ev["LABELS"]["value"][i].strip(), "context": ev["CONTEXTS"]["value"][i].strip(),
                       "time_s": float(times[0, i] * 60 + times[1, i])})
out = {
    "ezc3d": ezc3d.__version__ if hasattr(ezc3d, "__version__") else "unknown",
    "sha256": hashlib.sha256(path.read_bytes()).hexdigest(),
    "point_labels": labels("POINT"),
    "analog_labels": labels("ANALOG"),
    "n_frames": int(pts.shape[2]),
    "point_rate": float(c["header"]["points"]["frame_rate"]),
    "analog_rate": float(c["header"]["analogs"]["frame_rate"]),
    "points": points,
    "analogs": analogs,
    "events": events,
}
(here / "stance_written_ezc3d.json").write_text(json.dumps(out))
print("wrote", here / "stance_written_ezc3d.json")
