"""Reading ``history.csv``, the one row per converged step that ``fefric run`` writes."""

import csv
from pathlib import Path

import numpy as np

from fefric.errors import InputError
from fefric.io.folder import HISTORY_FILE

__all__ = ["read_history"]


def read_history(out_dir):
    """The columns of ``out_dir/history.csv`` as a dict of float arrays (README,
    "Looking at the results"), in the file's column order.

    A missing file raises :class:`~fefric.errors.InputError`.
    """
    path = Path(out_dir) / HISTORY_FILE
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except FileNotFoundError:
        raise InputError("history", str(path), "no such file (not a fefric run folder?)") from None
    if not rows:
        raise InputError("history", str(path), "is empty")
    header, body = rows[0], rows[1:]
    values = np.array(body, dtype=float).reshape(len(body), len(header))
    return {name: values[:, i] for i, name in enumerate(header)}
