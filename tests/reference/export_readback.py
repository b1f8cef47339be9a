"""Reads stance's committed export fixtures with the programs' own readers and
writes what they see, for stages/export/tests/readback.rs to compare with the
tables stance exported.

- SPSS .sav and Stata .dta: pyreadstat 1.2.8 (ReadStat), read_sav / read_dta
  with apply_value_formats=False (codes as stored), user_missing=False;
  recorded per column: values (NaN -> null), variable label, value labels,
  measurement level (sav), and the file label.
- Parquet and Feather: pyarrow 18.1.0 (pyarrow.parquet.read_table,
  pyarrow.feather.read_table); values (null as null) and the field metadata
  `unit` and `label`.
- CSV and its data dictionary: Python's csv module (empty cell -> null;
  numbers parsed with float()).

Run from the repository root after regenerating the fixtures
(STANCE_WRITE_EXPORT_FIXTURES=1 cargo test -p stance-export --test readback):

    python3 tests/reference/export_readback.py
"""
import csv
import json
import math
import pathlib

import pyarrow.feather as feather
import pyarrow.parquet as pq
import pyreadstat

HERE = pathlib.Path(__file__).parent / "fixtures" / "export"


def clean(v):
    if v is None:
        return None
    if isinstance(v, float) and math.isnan(v):
        return None
    if hasattr(v, "item"):
        v = v.item()
        if isinstance(v, float) and math.isnan(v):
            return None
    return v


def readstat(path, reader):
    df, meta = reader(str(path), apply_value_formats=False, user_missing=False)
    out = {"file_label": meta.file_label, "columns": {}}
    for name in df.columns:
        col = {
            "values": [clean(v) for v in df[name].tolist()],
            "label": meta.column_names_to_labels.get(name),
            "value_labels": {str(float(k)): v for k, v in meta.variable_value_labels.get(name, {}).items()} or None,
        }
        if getattr(meta, "variable_measure", None):
            col["measure"] = meta.variable_measure.get(name)
        out["columns"][name] = col
    return out


def arrow(table):
    out = {"columns": {}}
    for field in table.schema:
        meta = {k.decode(): v.decode() for k, v in (field.metadata or {}).items()}
        out["columns"][field.name] = {
            "values": [clean(v) for v in table.column(field.name).to_pylist()],
            "unit": meta.get("unit"),
            "label": meta.get("label"),
        }
    return out


def number_or_text(s):
    if s == "":
        return None
    try:
        return float(s)
    except ValueError:
        return s


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {"columns": {k: {"values": [number_or_text(r[k]) for r in rows]} for k in rows[0]}}


def main():
    out = {
        "source": "tests/reference/export_readback.py: pyreadstat %s, pyarrow (pq/feather), csv" % pyreadstat.__version__,
        "metrics.sav": readstat(HERE / "metrics.sav", pyreadstat.read_sav),
        "curves_wide.sav": readstat(HERE / "curves_wide.sav", pyreadstat.read_sav),
        "metrics.dta": readstat(HERE / "metrics.dta", pyreadstat.read_dta),
        "metrics.parquet": arrow(pq.read_table(HERE / "metrics.parquet")),
        "metrics.feather": arrow(feather.read_table(HERE / "metrics.feather")),
        "metrics.csv": read_csv(HERE / "metrics.csv"),
    }
    with open(HERE / "metrics.dictionary.csv", newline="") as f:
        out["metrics.dictionary.csv"] = {r["column"]: r for r in csv.DictReader(f)}
    (HERE / "readback.json").write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")


if __name__ == "__main__":
    main()
