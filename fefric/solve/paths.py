"""The correction paths of Newton's method (``fefric.solve.newton``), chosen by name.

``solver.linear`` of a scene: "condensed", "sparse", "full", "iterative" or "auto".

"auto" takes the fastest path whose memory fits (BENCHMARKS.md, the scaling section):
the condensed path (a dense factorization of n_c contact DOFs costs about a third of a
sparse Cholesky of a 3D block's stiffness, the sparse path's LU of J about 2.5 of them),
then the sparse path, then the iterative one. Up to :data:`AUTO_CONDENSED_LIMIT` contact
DOFs the condensed path always fits; above, PARDISO's analysis estimates the sparse
factors, and the condensed path needs them (its Schur complement session) and dense
n_c × n_c arrays: H, the session's own copy of H and the kept factorizations of J
(``fefric.solve.jacobian_bases.dense_capacity``), each with the columns of its update (a
sixth of its size at most).
"""

import numpy as np
import scipy.sparse as sp

from .condensed import CondensedPath
from .contact_jacobian import KEEP
from .factorization import available_memory, factor_memory
from .jacobian_bases import dense_capacity
from .sparse import SparsePath

__all__ = ["PATHS", "AUTO_CONDENSED_LIMIT", "make_path", "auto_path"]

PATHS = ("auto", "condensed", "sparse", "full", "iterative")

#: "auto" takes the condensed path up to this many contact DOFs without an estimate
AUTO_CONDENSED_LIMIT = 6000
#: the share of the available memory a path may plan to use
_MEMORY_SHARE = 0.8


def auto_path(
    stiffness, contact_index, symmetric, backend="auto", memory=None, limit=AUTO_CONDENSED_LIMIT
):
    """The path "auto" takes (see the module docstring); ``memory``: bytes available
    (default: :func:`fefric.solve.factorization.available_memory`); ``limit``: contact
    DOFs up to which the condensed path is taken without an estimate."""
    n_c = np.size(contact_index)
    if n_c <= limit:
        return "condensed"
    budget = _MEMORY_SHARE * (available_memory() if memory is None else memory)
    cholesky = factor_memory(stiffness, symmetric=True)
    if cholesky is None:  # SuperLU only: no estimate
        return "sparse"
    matrices = 3 * 12.0 * sp.csr_matrix(stiffness).nnz  # K, K̄ and J's values and pattern
    dense = 2 + 7 / 6 * min(KEEP, dense_capacity(n_c))
    if cholesky + dense * 8.0 * n_c**2 + matrices <= budget:
        return "condensed"
    jacobian = cholesky if symmetric else factor_memory(stiffness, symmetric=False)
    if jacobian + matrices <= budget:
        return "sparse"
    try:
        import pyamg  # noqa: F401
    except ImportError:
        return "sparse"  # the only path left; PARDISO reports it if the memory runs out
    return "iterative"


def make_path(kind, stiffness, contact_index, symmetric, backend="auto", near_null=None):
    """The path ``kind`` (:data:`PATHS`) for the reduced stiffness and contact DOFs."""
    if kind == "auto":
        kind = auto_path(stiffness, contact_index, symmetric, backend)
    if kind == "condensed":
        return CondensedPath(stiffness, contact_index, symmetric, backend)
    if kind in ("sparse", "full"):
        return SparsePath(stiffness, contact_index, symmetric, backend, reuse=kind == "sparse")
    if kind == "iterative":
        from .iterative import IterativePath

        return IterativePath(stiffness, contact_index, symmetric, backend, near_null)
    raise ValueError(f"solver.linear = {kind!r}: must be one of {PATHS}")
