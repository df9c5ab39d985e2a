"""Measured data for the identification of laws (``fefric fit``): CSV columns.

``fefric fit limit`` reads the columns ``beta,t_n``, ``fefric fit wear`` the columns
``beta,t_n,wear_rate`` (README, "Fitting laws to measurements").
"""

import csv
import math
from pathlib import Path

import numpy as np

from fefric.errors import InputError
from fefric.validate import MAX_DATA_ROWS

__all__ = ["read_columns"]


def read_columns(path, columns, bounds=None):
    """Columns of a CSV file with a header row, as float arrays (InputError otherwise).

    Lines starting with ``#`` are comments; at least two and at most
    :data:`fefric.validate.MAX_DATA_ROWS` data rows. ``bounds`` maps a column to the
    interval ``(low, high)`` its values must lie in (``low`` excluded when it is 0).
    """
    path = Path(path)
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            rows = [r for r in csv.reader(fh) if r and not r[0].lstrip().startswith("#")]
    except FileNotFoundError:
        raise InputError("data", str(path), "no such file") from None
    except UnicodeDecodeError:
        raise InputError(
            "data", str(path), "is not a text (UTF-8) CSV file", file=str(path)
        ) from None
    except (OSError, csv.Error) as err:
        reason = getattr(err, "strerror", None) or str(err)
        raise InputError("data", str(path), f"cannot be read: {reason}") from None
    if not rows:
        raise InputError("data", str(path), "is empty", file=str(path))
    header = [h.strip() for h in rows[0]]
    missing = [c for c in columns if c not in header]
    if missing:
        raise InputError(
            "columns", ",".join(header), f"must include {','.join(columns)}", file=str(path)
        )
    if len(rows) - 1 > MAX_DATA_ROWS:
        raise InputError(
            "data", f"{len(rows) - 1} rows", f"at most {MAX_DATA_ROWS} data rows", str(path)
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
            low, high = (bounds or {}).get(c, (-math.inf, math.inf))
            if not (low < value if low == 0.0 else low <= value) or value > high:
                opening = "(" if low == 0.0 else "["
                raise InputError(
                    f"line {line}: {c}",
                    text,
                    f"must be in {opening}{low:g}, {high:g}]",
                    str(path),
                )
            out[c].append(value)
    if len(out[columns[0]]) < 2:
        raise InputError("data", str(path), "needs at least 2 data rows", file=str(path))
    return {c: np.array(v) for c, v in out.items()}
