"""The correction paths of Newton's method (``fefric.solve.newton``), chosen by name.

``solver.linear`` of a scene: "condensed", "sparse", "full", "iterative" or "auto".
"""

import numpy as np

from .condensed import CondensedPath
from .sparse import SparsePath

__all__ = ["PATHS", "AUTO_CONDENSED_LIMIT", "make_path"]

PATHS = ("auto", "condensed", "sparse", "full", "iterative")

#: "auto" takes the condensed path up to this many contact DOFs, the sparse path above
#: (the crossover measured in BENCHMARKS.md, the scaling section)
AUTO_CONDENSED_LIMIT = 6000


def make_path(kind, stiffness, contact_index, symmetric, backend="auto", near_null=None):
    """The path ``kind`` (:data:`PATHS`) for the reduced stiffness and contact DOFs."""
    if kind == "auto":
        kind = "condensed" if np.size(contact_index) <= AUTO_CONDENSED_LIMIT else "sparse"
    if kind == "condensed":
        return CondensedPath(stiffness, contact_index, symmetric, backend)
    if kind in ("sparse", "full"):
        return SparsePath(stiffness, contact_index, symmetric, backend, reuse=kind == "sparse")
    if kind == "iterative":
        from .iterative import IterativePath

        return IterativePath(stiffness, contact_index, symmetric, backend, near_null)
    raise ValueError(f"solver.linear = {kind!r}: must be one of {PATHS}")
