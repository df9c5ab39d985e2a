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
import scipy.sparse as sp

from .contact_jacobian import ContactJacobian
from .jacobian_bases import SparseBase

__all__ = ["SparsePath"]


class SparsePath:
    """Corrections with the sparse J (see the module docstring); the iterate is z."""

    def __init__(self, stiffness, contact_index, symmetric, backend="auto", reuse=True):
        start = _time.perf_counter()
        self.stiffness = sp.csr_matrix(stiffness)
        self.contact_index = np.asarray(contact_index)
        self.name = "sparse" if reuse else "full"
        base = SparseBase(self.stiffness, self.contact_index, symmetric, backend)
        self.jacobian = ContactJacobian(base, reuse=reuse)
        self.setup_seconds = _time.perf_counter() - start
        self.timings = {"jacobian": 0.0}
        self._load = None

    # --- the path interface of fefric.solve.newton.newton ---------------------------
    def begin(self, load, z0):
        """The start ``z0`` itself (see the module docstring)."""
        self._load = np.asarray(load, dtype=float)
        return np.array(z0, dtype=float, copy=True)

    def contact_displacement(self, x):
        return x[self.contact_index]

    def elastic_residual(self, x):
        return self.stiffness @ x - self._load

    def subtract_forces(self, elastic, forces):
        residual = elastic.copy()
        np.subtract.at(residual, self.contact_index.ravel(), forces.ravel())
        return residual

    def correct(self, blocks, residual, rtol):
        """Solve J step = residual to ``rtol``; None if J is singular."""
        t = _time.perf_counter()
        try:
            return self.jacobian.solve(blocks, residual, rtol)
        except (sla.LinAlgError, RuntimeError, ValueError):
            return None
        finally:
            self.timings["jacobian"] += _time.perf_counter() - t

    @staticmethod
    def finish(x, forces, z0, interior=True):
        """The iterate is z itself."""
        return x

    # --- the warm state of a resumed run -----------------------------------------------
    def warm_state(self):
        """The kept factorizations of the corrections (``ContactJacobian.warm_state``)."""
        return self.jacobian.warm_state()

    def restore(self, state):
        """Refactorize the kept factorizations of :meth:`warm_state`."""
        self.jacobian.restore(state)
