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
    deduplicated and sorted. ezc3d's header first_frame/last_frame are
    0-based (C3D header words 4/5 minus 1).
  * Strings that are not valid UTF-8 are decoded like Rust's
    String::from_utf8_lossy (U+FFFD per bad byte); each such string is
    listed with its raw bytes (hex) in the entry's "non_utf8" list.
  * "raw_header" is read by this script straight from the file's first
    block (not by ezc3d), so a test can see where ezc3d overrides the header
    with parameters; "ezc3d_known_misread" flags files where that override
    makes ezc3d's data wrong (see C3D_EZC3D_NOTES.md).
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

# Files where ezc3d 1.7.2 returns wrong data without raising (verified against
# an independent parse of the data section; see C3D_EZC3D_NOTES.md).
_ANALOG_USED_0 = ("ANALOG:USED=0 but header word 3 and the file size say there are analog "
                  "words in every frame; ezc3d reads frames without them, so points after "
                  "frame 0 are misaligned garbage and analogs/platform samples are empty")
KNOWN_MISREADS = {
    "BTKData/C3DSamples/c3d.org/sample20/phasespace_sample.c3d":
        "POINT:USED=0, POINT:FRAMES=0 and zero rates in the parameters; the header (40 points x "
        "701 frames, matching the file size) is ignored, so ezc3d returns no point data",
    "BTKData/C3DSamples/c3d.org/sample28/dynamic.C3D": _ANALOG_USED_0,
    "BTKData/C3DSamples/c3d.org/sample28/standing.C3D": _ANALOG_USED_0,
    "BTKData/C3DSamples/c3d.org/sample28/type1.C3D": _ANALOG_USED_0,
    "BTKData/C3DSamples/others/561xxa01_anonym.C3D": _ANALOG_USED_0,
    "c3dio_tests/c3d_org_samples/sample_11/evart.c3d":
        "header says 17 analog samples per frame (matches the file size); ezc3d uses "
        "floor(ANALOG:RATE/POINT:RATE)=floor(1000/60)=16, so every frame after 0 is misaligned",
    "c3dio_tests/c3d_org_samples/sample_27/kyowadengyo.c3d":
        "header says 11 points x 152 frames (smooth trajectories); ezc3d uses POINT:USED=12 and "
        "POINT:FRAMES=145, so every frame after 0 is misaligned",
}

_NON_UTF8 = []  # (where, hex) for the file being read


def text(x, where=""):
    """ezc3d string -> valid JSON text; non-UTF-8 bytes become U+FFFD (Rust lossy)."""
    x = str(x)
    try:
        x.encode("utf-8")
        return x
    except UnicodeEncodeError:
        raw = x.encode("utf-8", "surrogateescape")
        _NON_UTF8.append({"where": where, "hex": raw.hex()})
        return raw.decode("utf-8", "replace")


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
        return text(x)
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
        gname_json = text(gname, "group name")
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
                entry["value"] = [text(s, f"{gname}:{pname}[{i}]")
                                  for i, s in enumerate(v[:MAX_PARAM_ELEMS])]
            entry["dimension"] = dims.get((gname, pname))
            g[text(pname, f"{gname}: parameter name")] = entry
        out[gname_json] = g
    return out


def param_strings(c, group, name):
    params = c["parameters"]
    if group in params and name in params[group]:
        return [text(s, f"{group}:{name}[{i}]") for i, s in enumerate(params[group][name]["value"])]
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
            "events_label": [text(s, "header events_label") for s in ev["events_label"]],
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
        "labels": [text(s, "pointNames") for s in c.c3d_swig.pointNames()],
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
        "labels": [text(s, "channelNames") for s in c.c3d_swig.channelNames()],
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
            "unit_force": text(pf["unit_force"], "unit_force"),
            "unit_moment": text(pf["unit_moment"], "unit_moment"),
            "unit_position": text(pf["unit_position"], "unit_position"),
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


def _dec_float(b):
    """DEC (VAX F) 4 bytes -> float: swap 16-bit words, read IEEE LE, divide by 4."""
    import struct
    if b == b"\0\0\0\0":
        return 0.0
    return struct.unpack("<f", b[2:4] + b[0:2])[0] / 4.0


def raw_header(data):
    """The C3D header block as stored, read by this script (not ezc3d)."""
    import struct
    if len(data) < 512:
        return None
    pblock = data[0]
    proc_at = 512 * (pblock - 1) + 3
    proc = data[proc_at] if pblock >= 1 and proc_at < len(data) else None
    e = ">" if proc == 86 else "<"
    w = struct.unpack(e + "256h", data[:512])
    if proc == 85:
        f = _dec_float
    else:
        f = lambda b: struct.unpack(e + "f", b)[0]  # noqa: E731
    return {
        "parameter_block": int(pblock), "key": int(data[1]),
        "processor": {84: "Intel", 85: "DEC", 86: "MIPS"}.get(proc, proc),
        "n_points": w[1], "analog_words_per_frame": w[2],
        "first_frame": w[3], "last_frame": w[4], "max_gap": w[5],
        "scale": num(f(data[12:16])), "data_start": w[8],
        "analog_samples_per_frame": w[9], "frame_rate": num(f(data[20:24])),
    }


def err(e):
    return f"{type(e).__name__}: {e}"


def read_one(path, rel):
    data = path.read_bytes()
    entry = {"sha256": hashlib.sha256(data).hexdigest(), "size": len(data)}
    try:
        entry["raw_header"] = raw_header(data)
    except Exception as e:  # noqa: BLE001
        entry["raw_header"] = {"error": err(e)}
    if rel in KNOWN_MISREADS:
        entry["ezc3d_known_misread"] = KNOWN_MISREADS[rel]
    _NON_UTF8.clear()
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
    if _NON_UTF8:
        entry["non_utf8"] = list(_NON_UTF8)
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
        entries[rel] = read_one(p, rel)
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
    missing = sorted(set(KNOWN_MISREADS) - set(entries))
    if missing:
        print(f"warning: KNOWN_MISREADS not in corpus: {missing}", file=sys.stderr)
    if n_bug:
        sys.exit(1)


if __name__ == "__main__":
    main()
