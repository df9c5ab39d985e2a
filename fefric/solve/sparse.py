"""The sparse and full paths: corrections with the whole reduced Jacobian.

The iterate is z (all reduced DOFs); the correction solves J Δz = R̂ with the sparse
J = K̄ + P K_c Pᵀ (nonsymmetric with friction, symmetric positive definite without).
The interior equations are linear, so the first correction puts the interior DOFs in
equilibrium for the contact DOFs, and from then on the contact DOFs are the condensed
path's iterates (the condensed path eliminates the interior exactly from the start, so
it may accept a start that the residual of an unequilibrated interior does not). No
factorization but J's is kept: at 10⁶ DOFs a second one would not fit in memory.

* ``sparse`` (:class:`SparsePath`, ``reuse=True``): the factorization of an earlier J
  preconditions GMRES (``fefric.solve.contact_jacobian``) and PARDISO analyses J's
  pattern once; its memory is that of one sparse factorization.
* ``full`` (``reuse=False``): J factored at every iteration, the reference.
"""

import time as _time

import numpy as np
import scipy.linalg as sla

from ..errors import ConvergenceError
from .contact_jacobian import ContactJacobian
from .factorization import factorize
from .jacobian_bases import SparseBase
from .reduced import ReducedIterate
from .statistics import PathStatistics

__all__ = ["SparsePath"]


class SparsePath(ReducedIterate):
    """Corrections with the sparse J (see the module docstring); the iterate is z
    (:class:`~fefric.solve.reduced.ReducedIterate`)."""

    def __init__(self, stiffness, contact_index, symmetric, backend="auto", reuse=True):
        start = _time.perf_counter()
        super().__init__(stiffness, contact_index)
        self.name = "sparse" if reuse else "full"
        base = SparseBase(self.stiffness, self.contact_index, symmetric, backend)
        self.jacobian = ContactJacobian(base, reuse=reuse)
        self.timings = {"setup": _time.perf_counter() - start, "jacobian": 0.0}

    # --- the path interface of fefric.solve.newton.newton ---------------------------
    def correct(self, blocks, residual, rtol):
        """Solve J step = residual to ``rtol``; None if J is singular."""
        t = _time.perf_counter()
        try:
            return self.jacobian.solve(blocks, residual, rtol)
        except ConvergenceError:  # the factorization does not fit in memory
            raise
        except (sla.LinAlgError, RuntimeError, ValueError):  # SuperLU: singular
            return None
        finally:
            self.timings["jacobian"] += _time.perf_counter() - t

    def contact_compliance(self, blocks, forces):
        """(nc, dim, m): Pᵀ J⁻¹ P f for m sets of contact forces ``forces`` (nc, dim, m),
        with a factorization of J of its own (the kept ones stay as they are)."""
        base = self.jacobian.base
        factor = factorize(base.matrix_at(blocks), base.symmetric, base.refactorization.backend)
        rhs = np.zeros((self.stiffness.shape[0], forces.shape[-1]))
        rhs[self.contact_index.ravel()] = forces.reshape(-1, forces.shape[-1])
        return factor.solve(rhs)[self.contact_index.ravel()].reshape(forces.shape)

    def statistics(self):
        """:class:`fefric.solve.paths.PathStatistics` of the path's corrections."""
        stats = self.jacobian.stats
        return PathStatistics(
            dict(self.timings), stats["factorizations"], stats["solves"], stats["krylov"]
        )

    # --- the warm state of a resumed run -----------------------------------------------
    def warm_state(self):
        """The kept factorizations of the corrections (``ContactJacobian.warm_state``)."""
        return self.jacobian.warm_state()

    def restore(self, state):
        """Refactorize the kept factorizations of :meth:`warm_state`."""
        self.jacobian.restore(state)
