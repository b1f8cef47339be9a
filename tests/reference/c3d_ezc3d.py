"""Reference fixtures for stance's C3D reader, produced with ezc3d.

Writes fixtures/c3d_ezc3d.json: for every .c3d file (case-insensitive
extension, sorted, recursive) under the public corpus, what ezc3d reads from
it -- header, all parameters (values truncated), point/analog values at a few
frames, force-platform outputs at a few samples, and the file's sha256.
Run from the repository root:

    python3 tests/reference/c3d_ezc3d.py [C3D_DIR] [--out PATH]

C3D_DIR defaults to ../shared/data/c3d (relative to the repository root).

Conventions of the JSON (see also C3D_EZC3D_NOTES.md):
  * NaN is written as null, +/-inf as the strings "inf" / "-inf".
  * Parameter values are flattened in C3D storage order (first dimension
    fastest, i.e. numpy order="F") and truncated to the first 16 elements;
    "shape" is the numpy shape of ezc3d's value, "dimension" the C3D
    dimension list as ezc3d stores it, "n" the full element count.
  * Sampled indices are 0-based into ezc3d's arrays: {0, n//3, n//2, n-1},
    deduplicated and sorted. Point frame index i is data frame
    header.points.first_frame + i in C3D numbering... (ezc3d reports
    first_frame 0-based: C3D header word 4 minus 1).
  * camera_mask is ezc3d's 7 booleans per point packed as an int,
    bit k = camera_masks[k].
  * Points are (x, y, z) as ezc3d returns them (already multiplied by
    POINT:SCALE for integer files), analogs are ezc3d's scaled values.
"""
import argparse
import hashlib
import json
import math
import pathlib
import sys
import traceback

import numpy as np
import ezc3d
from ezc3d import ezc3d as ezc3d_swig

MAX_PARAM_ELEMS = 16


def num(x):
    """One scalar to a JSON-safe value (NaN -> None, inf -> string)."""
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        x = float(x)
        if math.isnan(x):
            return None
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return x
    if isinstance(x, str):
        return x
    raise TypeError(f"unexpected scalar {type(x)}")


def arr(a):
    """A numpy array (any shape) to nested lists of JSON-safe scalars."""
    a = np.asarray(a)
    if a.ndim == 0:
        return num(a.item())
    return [arr(v) for v in a]


def sample_indices(n):
    if n <= 0:
        return []
    return sorted({0, n // 3, n // 2, n - 1})


def swig_dimensions(c):
    """(group, param) -> C3D dimension list; last definition wins, like ezc3d's dict."""
    dims = {}
    for g in c.c3d_swig.parameters().groups():
        for p in g.parameters():
            dims[(g.name(), p.name())] = [int(d) for d in p.dimension()]
    return dims


def parameters(c):
    dims = swig_dimensions(c)
    out = {}
    for gname, group in c["parameters"].items():
        g = {}
        for pname, p in group.items():
            if pname == "__METADATA__":
                continue
            v = p["value"]
            entry = {"type": int(p["type"])}
            if isinstance(v, np.ndarray):
                flat = v.reshape(-1, order="F")
                entry["shape"] = list(v.shape)
                entry["n"] = int(flat.size)
                entry["value"] = [num(x) for x in flat[:MAX_PARAM_ELEMS]]
            else:  # CHAR: ezc3d gives a flat list of strings
                v = list(v)
                entry["shape"] = [len(v)]
                entry["n"] = len(v)
                entry["value"] = [str(s) for s in v[:MAX_PARAM_ELEMS]]
            entry["dimension"] = dims.get((gname, pname))
            g[pname] = entry
        out[gname] = g
    return out


def param_strings(c, group, name):
    params = c["parameters"]
    if group in params and name in params[group]:
        return [str(s) for s in params[group][name]["value"]]
    return None


def header(c):
    h = c["header"]
    sh = c.c3d_swig.header()
    ev = h["events"]
    return {
        "points": {k: num(v) for k, v in h["points"].items()},
        "analogs": {k: num(v) for k, v in h["analogs"].items()},
        "events": {
            "size": int(ev["size"]),
            "events_time": [num(t) for t in ev["events_time"]],
            "events_label": [str(s) for s in ev["events_label"]],
            # display flags are not in ezc3d's python dict; read from the swig header
            "events_display": [int(x) for x in sh.eventsDisplay()],
        },
        # raw header words as the swig header exposes them
        "swig": {
            "nb_frames": int(sh.nbFrames()),
            "nb_analog_by_frame": int(sh.nbAnalogByFrame()),
            "nb_analogs_measurement": int(sh.nbAnalogsMeasurement()),
            "scale_factor": num(sh.scaleFactor()),
            "data_start": int(sh.dataStart()),
            "parameters_address": int(sh.parametersAddress()),
            "nb_max_interp_gap": int(sh.nbMaxInterpGap()),
            "nb_events": int(sh.nbEvents()),
            "key_label_present": int(sh.keyLabelPresent()),
            "four_char_present": int(sh.fourCharPresent()),
        },
    }


def points(c):
    pts = c["data"]["points"]  # (4, n_points, n_frames), row 3 is 1 (or NaN)
    meta = c["data"]["meta_points"]
    res = meta["residuals"]  # (1, n_points, n_frames)
    cam = meta["camera_masks"]  # (7, n_points, n_frames) bool
    n = int(pts.shape[2]) if pts.ndim == 3 else 0
    out = {
        "labels": [str(s) for s in c.c3d_swig.pointNames()],
        "units": param_strings(c, "POINT", "UNITS"),
        "shape": list(pts.shape),
        "residuals_shape": list(res.shape),
        "camera_masks_shape": list(cam.shape),
        "n_frames": n,
        "samples": [],
    }
    for i in sample_indices(n):
        s = {"frame": i,
             "x": arr(pts[0, :, i]), "y": arr(pts[1, :, i]), "z": arr(pts[2, :, i])}
        if res.size:
            s["residual"] = arr(res[0, :, i])
        if cam.size:
            bits = np.zeros(cam.shape[1], dtype=np.int64)
            for k in range(cam.shape[0]):
                bits |= cam[k, :, i].astype(np.int64) << k
            s["camera_mask"] = [int(b) for b in bits]
        out["samples"].append(s)
    return out


def analogs(c):
    a = c["data"]["analogs"]  # (1, channels, samples)
    n = int(a.shape[2]) if a.ndim == 3 else 0
    out = {
        "labels": [str(s) for s in c.c3d_swig.channelNames()],
        "units": param_strings(c, "ANALOG", "UNITS"),
        "shape": list(a.shape),
        "n_samples": n,
        "samples": [{"index": i, "values": arr(a[0, :, i])} for i in sample_indices(n)],
    }
    return out


def platforms(c):
    params = c["parameters"]
    types = None
    if "FORCE_PLATFORM" in params and "TYPE" in params["FORCE_PLATFORM"]:
        types = np.asarray(params["FORCE_PLATFORM"]["TYPE"]["value"]).reshape(-1, order="F")
    out = []
    for k, pf in enumerate(c["data"]["platform"]):
        n = int(pf["force"].shape[1])
        e = {
            "type": int(types[k]) if types is not None and k < types.size else None,
            "unit_force": pf["unit_force"],
            "unit_moment": pf["unit_moment"],
            "unit_position": pf["unit_position"],
            "origin": arr(pf["origin"]),
            "corners": arr(pf["corners"]),  # (3, 4): column j = corner j
            "cal_matrix": arr(pf["cal_matrix"]),  # (6, 6) as ezc3d exposes it
            "n_samples": n,
            "shapes": {key: list(np.shape(pf[key]))
                       for key in ("force", "moment", "center_of_pressure", "Tz")},
            "samples": [],
        }
        for i in sample_indices(n):
            e["samples"].append({
                "index": i,
                "force": arr(pf["force"][:, i]),
                "moment": arr(pf["moment"][:, i]),
                "center_of_pressure": arr(pf["center_of_pressure"][:, i]),
                "Tz": arr(pf["Tz"][:, i]),
            })
        out.append(e)
    return out


def err(e):
    return f"{type(e).__name__}: {e}"


def read_one(path):
    data = path.read_bytes()
    entry = {"sha256": hashlib.sha256(data).hexdigest(), "size": len(data)}
    platform_error = None
    try:
        c = ezc3d.c3d(str(path), extract_forceplat_data=True)
    except Exception as e1:  # noqa: BLE001 -- record whatever ezc3d raises
        try:
            c = ezc3d.c3d(str(path))
        except Exception as e2:  # noqa: BLE001
            entry["error"] = err(e2)
            return entry
        platform_error = err(e1)
    try:
        entry["header"] = header(c)
        entry["parameters"] = parameters(c)
        entry["points"] = points(c)
        entry["analogs"] = analogs(c)
        if platform_error is None:
            entry["platforms"] = platforms(c)
        else:
            entry["platform_error"] = platform_error
    except Exception as e:  # noqa: BLE001 -- a bug here, not in ezc3d
        entry["script_error"] = err(e) + "\n" + traceback.format_exc()
    return entry


def main():
    repo = pathlib.Path(__file__).resolve().parents[2]
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("c3d_dir", nargs="?", default=str(repo / ".." / "shared" / "data" / "c3d"))
    ap.add_argument("--out", default=str(repo / "tests" / "reference" / "fixtures" / "c3d_ezc3d.json"))
    args = ap.parse_args()
    root = pathlib.Path(args.c3d_dir).resolve()
    files = sorted((p for p in root.rglob("*") if p.is_file() and p.suffix.lower() == ".c3d"),
                   key=lambda p: p.relative_to(root).as_posix())
    if not files:
        sys.exit(f"no .c3d files under {root}")
    entries = {}
    for p in files:
        rel = p.relative_to(root).as_posix()
        print(rel, file=sys.stderr, flush=True)
        entries[rel] = read_one(p)
    doc = {
        "generator": "tests/reference/c3d_ezc3d.py",
        "ezc3d": ezc3d.__version__,
        "numpy": np.__version__,
        "conventions": {
            "nan": None, "inf": ["inf", "-inf"],
            "param_values": f"flattened order=F, first {MAX_PARAM_ELEMS} elements",
            "sample_indices": "sorted({0, n//3, n//2, n-1}), 0-based into ezc3d arrays",
            "camera_mask": "int, bit k = ezc3d camera_masks[k]",
            "param_type_codes": {"CHAR": ezc3d_swig.CHAR, "BYTE": ezc3d_swig.BYTE,
                                 "INT": ezc3d_swig.INT, "FLOAT": ezc3d_swig.FLOAT},
        },
        "files": entries,
    }
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps(doc, allow_nan=False, separators=(",", ":"))
    out.write_text(text)
    n_err = sum(1 for e in entries.values() if "error" in e)
    n_pf = sum(1 for e in entries.values() if "platform_error" in e)
    n_bug = sum(1 for e in entries.values() if "script_error" in e)
    print(f"wrote {len(entries)} files ({n_err} rejected by ezc3d, {n_pf} platform errors, "
          f"{n_bug} script errors) to {out} ({len(text)} bytes)")
    if n_bug:
        sys.exit(1)


if __name__ == "__main__":
    main()
