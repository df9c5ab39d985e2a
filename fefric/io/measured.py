"""Measured data for the identification of laws (``fefric fit``): CSV columns."""

import csv
import math
from pathlib import Path

import numpy as np

from fefric.errors import InputError

__all__ = ["read_columns"]


def read_columns(path, columns):
    """Columns of a CSV file with a header row, as float arrays (InputError otherwise).

    Lines starting with ``#`` are comments; at least two data rows are required.
    """
    path = Path(path)
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            rows = [r for r in csv.reader(fh) if r and not r[0].lstrip().startswith("#")]
    except OSError as err:
        raise InputError("data", str(path), f"cannot be read: {err.strerror}") from None
    if not rows:
        raise InputError("data", str(path), "is empty", file=str(path))
    header = [h.strip() for h in rows[0]]
    missing = [c for c in columns if c not in header]
    if missing:
        raise InputError(
            "columns", ",".join(header), f"must include {','.join(columns)}", file=str(path)
        )
    out = {c: [] for c in columns}
    for line, row in enumerate(rows[1:], start=2):
        for c in columns:
            text = row[header.index(c)].strip() if header.index(c) < len(row) else ""
            try:
                value = float(text)
            except ValueError:
                raise InputError(f"line {line}: {c}", text, "must be a number", str(path)) from None
            if not math.isfinite(value):
                raise InputError(f"line {line}: {c}", text, "must be finite", str(path))
            out[c].append(value)
    if len(out[columns[0]]) < 2:
        raise InputError("data", str(path), "needs at least 2 data rows", file=str(path))
    return {c: np.array(v) for c, v in out.items()}
