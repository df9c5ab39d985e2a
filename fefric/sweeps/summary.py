"""``DIR/summary.csv``: one row per variant, from its run folder and its attempt.

Columns: ``variant``, the varied keys (one column each), ``status`` (ok / failed /
not run), ``message``, ``steps`` (converged), the final forces ``Fx, Fy, Fz, Fn, Ft1,
Ft2`` (history.csv's last row), the force ratios ``Ft1_Fn, Ft2_Fn, Ft_Fn`` (Ft =
|(Ft1, Ft2)|), ``wear_volume, max_wear_depth`` (scenes with wear), Newton's
``newton_total, newton_mean, newton_max`` iterations per step, ``wall_s`` (the run on
its worker) and ``worker`` (the Dask worker's address). A value that does not exist
(no converged step, no wear, Fn = 0) is an empty cell, never NaN.
"""

import csv
import io
import math
from pathlib import Path

from fefric.io.folder import HISTORY_FILE
from fefric.io.output import atomic_write

from .folders import SUMMARY_NAME

__all__ = ["RESULT_COLUMNS", "columns", "run_row", "empty_row", "write_summary", "format_value"]

FORCES = ("Fx", "Fy", "Fz", "Fn", "Ft1", "Ft2")
RESULT_COLUMNS = (
    "status",
    "message",
    "steps",
    *FORCES,
    "Ft1_Fn",
    "Ft2_Fn",
    "Ft_Fn",
    "wear_volume",
    "max_wear_depth",
    "newton_total",
    "newton_mean",
    "newton_max",
    "wall_s",
    "worker",
)


def columns(keys):
    """The summary's columns for the varied ``keys``."""
    return ("variant", *keys, *RESULT_COLUMNS)


def _history(folder):
    """The complete rows of a variant's history.csv: a last row cut short (a full disk,
    a file size limit) or a row without its step and Newton count is not a step."""
    try:
        text = (Path(folder) / HISTORY_FILE).read_text(encoding="utf-8")
    except (FileNotFoundError, UnicodeDecodeError):
        return []
    lines = text.splitlines(keepends=True)
    if lines and not lines[-1].endswith("\n"):
        lines.pop()
    rows = csv.DictReader(lines)
    return [r for r in rows if _whole(r.get("step")) and _whole(r.get("newton_iterations"))]


def _whole(text):
    return isinstance(text, str) and text.strip().isdigit()


def _number(text):
    try:
        x = float(text)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def _ratio(a, b):
    return a / b if a is not None and b not in (None, 0.0) else None


def empty_row(variant, status="not run", message=""):
    """The row of a variant without a run (yet)."""
    row = {"variant": variant.id, **dict(variant.values)}
    row.update({c: None for c in RESULT_COLUMNS})
    row.update(status=status, message=message)
    return row


def run_row(variant, folder, result):
    """The row of a variant from its published run folder and its attempt's result."""
    row = empty_row(variant, result.status, result.message)
    row.update(wall_s=result.wall_s, worker=result.worker)
    history = _history(folder)
    if not history:
        row["steps"] = 0
        return row
    last = history[-1]
    forces = {k: _number(last.get(k)) for k in FORCES}
    ft = None
    if forces["Ft1"] is not None and forces["Ft2"] is not None:
        ft = math.hypot(forces["Ft1"], forces["Ft2"])
    iterations = [int(r["newton_iterations"]) for r in history]
    row.update(forces)
    row.update(
        steps=int(last["step"]),
        Ft1_Fn=_ratio(forces["Ft1"], forces["Fn"]),
        Ft2_Fn=_ratio(forces["Ft2"], forces["Fn"]),
        Ft_Fn=_ratio(ft, forces["Fn"]),
        wear_volume=_number(last.get("wear_volume")),
        max_wear_depth=_number(last.get("max_wear_depth")),
        newton_total=sum(iterations),
        newton_mean=sum(iterations) / len(iterations),
        newton_max=max(iterations),
    )
    return row


def format_value(value):
    """A cell of the CSV: floats in full precision, lists as TOML, None empty."""
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(format_value(v) for v in value) + "]"
    return str(value)


def write_summary(out_dir, keys, rows):
    """Write ``DIR/summary.csv`` (atomically) from the rows (dicts) in variant order."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    names = columns(keys)
    writer.writerow(names)
    for row in rows:
        writer.writerow([format_value(row.get(c)) for c in names])
    text = buf.getvalue()

    def write(tmp):
        Path(tmp).write_text(text, encoding="utf-8")

    atomic_write(Path(out_dir) / SUMMARY_NAME, write)
