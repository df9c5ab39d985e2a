"""The correction paths of Newton's method (``fefric.solve.newton``): their protocol, their
statistics, and the registry that builds them by name.

``solver.linear`` of a scene: "condensed", "sparse", "full", "iterative" or "auto". A
path is any object with the methods of :class:`CorrectionPath`; :data:`PATH_BUILDERS`
maps each name to the function that builds one, so a new path is one entry there.

"auto" takes the path with the cheaper factorization of J whose memory fits (BENCHMARKS.md,
the scaling section): the condensed path (a dense factorization of n_c contact DOFs,
about 0.3 of the sparse LU of J in a 3D block, far more in a block one element thick),
or the sparse path, then the iterative one. Up to :data:`AUTO_ANALYSIS_LIMIT` contact
DOFs the condensed path is taken; above, PARDISO's analysis of J's pattern gives the
flops and bytes of its sparse factor, and the condensed path needs a Cholesky factor of
the same pattern (its Schur complement session) and dense n_c × n_c arrays: H, the
session's own copy of H and one kept factorization of J with the columns of its update
(a sixth of its size at most); it keeps more where the memory left then allows
(``fefric.solve.jacobian_bases.dense_capacity``).
"""

from typing import Protocol, runtime_checkable

import numpy as np
import scipy.sparse as sp

from ..machine import available_memory
from .condensed import CondensedPath
from .factorization import factor_cost, resolve_backend
from .sparse import SparsePath
from .statistics import PathStatistics

__all__ = [
    "CorrectionPath",
    "PathStatistics",
    "PATH_BUILDERS",
    "PATHS",
    "AUTO_ANALYSIS_LIMIT",
    "AUTO_CONDENSED_LIMIT",
    "make_path",
    "auto_path",
]


@runtime_checkable
class CorrectionPath(Protocol):
    """What :func:`fefric.solve.newton.newton` asks of a path. ``x`` is the path's own
    iterate (z, or the contact DOFs u_c); ``forces`` (nc, dim) are contact forces."""

    name: str

    def begin(self, load, z0):
        """The iterate of the start ``z0`` (reduced DOFs) for the reduced ``load``."""

    def contact_displacement(self, x):
        """(nc, dim) displacements of the contact DOFs at ``x``."""

    def elastic_residual(self, x):
        """K̄ z − F̄ in the path's unknowns."""

    def subtract_forces(self, elastic, forces):
        """The residual: ``elastic`` less the contact forces on the path's unknowns."""

    def correct(self, blocks, residual, rtol):
        """The correction J⁻¹ residual to ``rtol`` (blocks: (nc, dim, dim) contact
        tangents), or None if J is singular."""

    def finish(self, x, forces, z0, interior=True):
        """The reduced z of the last iterate (off the contact DOFs ``z0`` when
        ``interior`` is False, where the path allows it)."""

    def contact_compliance(self, blocks, forces):
        """(nc, dim, m): the contact DOFs' answer Pᵀ J⁻¹ P f to m sets of contact forces
        (nc, dim, m), J at the tangent ``blocks`` (the wear's pressure sensitivities,
        ``fefric.solve.wear_sensitivity``), leaving the path's kept state as it is."""

    def warm_state(self):
        """Arrays that let a resumed run take the same iterates (for a checkpoint)."""

    def restore(self, state):
        """Take the arrays of :meth:`warm_state`."""

    def statistics(self):
        """The :class:`PathStatistics` so far."""


def _iterative(stiffness, contact_index, symmetric, backend, near_null):
    from .iterative import IterativePath  # pyamg, an optional dependency

    return IterativePath(stiffness, contact_index, symmetric, backend, near_null)


#: name → builder(stiffness, contact_index, symmetric, backend, near_null) of a path
PATH_BUILDERS = {
    "condensed": lambda k, index, symmetric, backend, near_null: CondensedPath(
        k, index, symmetric, backend
    ),
    "sparse": lambda k, index, symmetric, backend, near_null: SparsePath(
        k, index, symmetric, backend, reuse=True
    ),
    "full": lambda k, index, symmetric, backend, near_null: SparsePath(
        k, index, symmetric, backend, reuse=False
    ),
    "iterative": _iterative,
}
#: the values of ``solver.linear``
PATHS = ("auto", *PATH_BUILDERS)

#: "auto" takes the condensed path up to this many contact DOFs without PARDISO's analysis
#: (a dense LU of J: at most (2/3)·3000³ = 18 GFlop, a second or two), and without MKL
#: up to :data:`AUTO_CONDENSED_LIMIT`
AUTO_ANALYSIS_LIMIT = 3000
#: ... and, without MKL (no estimate of the sparse factors), up to this many
AUTO_CONDENSED_LIMIT = 6000
#: the share of the available memory a path may plan to use
_MEMORY_SHARE = 0.8


def auto_path(stiffness, contact_index, symmetric, backend="auto", memory=None, limit=None):
    """The path "auto" takes (see the module docstring); ``memory``: bytes available
    (default: :func:`fefric.machine.available_memory`, unlimited where unknown);
    ``limit``: contact DOFs up to which the condensed path is taken without an estimate
    (default :data:`AUTO_ANALYSIS_LIMIT`, or :data:`AUTO_CONDENSED_LIMIT` without MKL)."""
    n_c = np.size(contact_index)
    mkl = resolve_backend(backend) == "pardiso"
    if limit is None:
        limit = AUTO_ANALYSIS_LIMIT if mkl else AUTO_CONDENSED_LIMIT
    if n_c <= limit:
        return "condensed"
    if not mkl:
        return "sparse"  # no estimate
    # one analysis of J's pattern (K̄'s): the factor's bytes and flops; a Cholesky factor
    # of the same pattern holds half an LU's entries
    jacobian, flops = factor_cost(stiffness, symmetric=symmetric)
    cholesky = jacobian if symmetric else 0.5 * jacobian
    memory = available_memory() if memory is None else memory
    budget = _MEMORY_SHARE * (float("inf") if memory is None else memory)
    matrices = 3 * 12.0 * sp.csr_matrix(stiffness).nnz  # K, K̄ and J's values and pattern
    # H, J's copy and one kept factorization with its columns: more are kept only where
    # the memory left then allows (``dense_capacity``)
    dense = 2 + 7 / 6
    condensed = cholesky + dense * 8.0 * n_c**2 + matrices <= budget
    # the cheaper factorization of J: the dense one of n_c DOFs or the sparse one (in a
    # 3D block the dense LU is about 0.3 of the sparse, in a strip one element thick
    # thousands of times it: BENCHMARKS.md)
    if condensed and (1.0 if symmetric else 2.0) * n_c**3 / 3.0 <= flops:
        return "condensed"
    if jacobian + matrices <= budget:
        return "sparse"
    if condensed:
        return "condensed"
    try:
        import pyamg  # noqa: F401
    except ImportError:
        return "sparse"  # the only path left; PARDISO reports it if the memory runs out
    return "iterative"


def make_path(kind, stiffness, contact_index, symmetric, backend="auto", near_null=None):
    """The path ``kind`` (:data:`PATHS`) for the reduced stiffness and contact DOFs."""
    if kind == "auto":
        kind = auto_path(stiffness, contact_index, symmetric, backend)
    if kind not in PATH_BUILDERS:
        raise ValueError(f"solver.linear = {kind!r}: must be one of {PATHS}")
    return PATH_BUILDERS[kind](stiffness, contact_index, symmetric, backend, near_null)
