"""The condensed path: Newton on the contact DOFs with the elastic Schur complement.

K̄ may be singular on its own (a dead-loaded or tangentially free block is held by its
contact only), so the factorised matrix is K_reg = K̄ + P k I Pᵀ, springs k on the contact
DOFs; its Schur complement on them is H_reg = H + k I, so H = H_reg − k I, and with
w = K_reg⁻¹ F̄ the residual on the contact DOFs, the interior solved exactly for any u_c, is

    R_c = H_reg (u_c − w_c) − k u_c − f_c(u_c) = H u_c − H_reg w_c − f_c(u_c),

with the Jacobian H + K_c (dense, n_c × n_c). H_reg and the factor of K_reg come from one
factorization (``fefric.solve.schur.schur_factorization``); corrections are solved by
``fefric.solve.contact_jacobian.ContactJacobian`` (a kept dense factorization
preconditioning GMRES). The factor of K_reg does at most two back-substitutions per
solve: w (none when the load is a combination of earlier ones) and the interior at the
end (none with ``interior=False``). ``timings`` accumulates seconds: ``factor``,
``schur``, ``backsubstitution`` and ``jacobian``.
"""

import time as _time

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from .contact_jacobian import ContactJacobian
from .jacobian_bases import DenseBase
from .schur import schur_factorization
from .statistics import PathStatistics

__all__ = ["CondensedPath"]


class CondensedPath:
    """Corrections on the contact DOFs (see the module docstring); the iterate is u_c."""

    name = "condensed"

    def __init__(self, stiffness, contact_index, symmetric, backend="auto", reuse=True):
        self.contact_index = np.asarray(contact_index)
        start = _time.perf_counter()
        stiffness = sp.csr_matrix(stiffness)
        idx = self.contact_index.ravel()
        self.spring = float(np.mean(stiffness.diagonal()[idx]))
        springs = sp.csr_matrix((np.full(idx.size, self.spring), (idx, idx)), shape=stiffness.shape)
        regularised = (stiffness + springs).tocsr()
        self.factor, schur, self.schur_route = schur_factorization(regularised, idx, backend)
        factor_seconds = getattr(self.factor, "factor_time", _time.perf_counter() - start)
        schur.flat[:: idx.size + 1] -= self.spring  # H = H_reg − k I, in place
        self.schur = schur
        dim = self.contact_index.shape[1]
        self.jacobian = ContactJacobian(DenseBase(self.schur, dim, symmetric), reuse=reuse)
        setup_seconds = _time.perf_counter() - start
        self._loads, self._responses = [], []  # solved loads F̄, their (w_c, H_reg w_c)
        self.timings = {
            "factor": factor_seconds,
            "schur": setup_seconds - factor_seconds,
            "backsubstitution": 0.0,
            "jacobian": 0.0,
        }
        self._load = self._load_c = None

    def _load_response(self, load):
        """(w_c, H_reg w_c), w_c = (K_reg⁻¹ F̄)_c. The load of a segment is linear in the
        loaded boundary's dim values (displacements or forces), so the loads of a run span
        a small space: a load in the span of the ones solved before takes both as the
        same linear combination (a back-substitution and a dense product saved per step;
        equal to rounding). A load solved before takes its own responses, bit for bit:
        the same step from the same state gives the same state, whatever was solved
        between."""
        for solved, response in zip(self._loads, self._responses, strict=True):
            if np.array_equal(solved, load):
                return response
        if self._loads:
            q, r, responses, products = self._fit  # QR of the solved loads: O(n k) per fit
            coef = sla.solve_triangular(r, q.T @ load, check_finite=False)
            if np.linalg.norm(q @ (r @ coef) - load) <= 1e-14 * np.linalg.norm(load):
                return responses @ coef, products @ coef
        if len(self._loads) >= 2 * self.contact_index.shape[1]:
            self._loads, self._responses = [], []
        w = self._backsubstitute(load)[self.contact_index.ravel()]
        product = self.schur @ w + self.spring * w  # H_reg w
        if np.linalg.norm(load) > 0.0:
            self._loads.append(np.array(load, dtype=float))
            self._responses.append((w, product))
            q, r = np.linalg.qr(np.stack(self._loads, axis=1))
            responses = np.stack([w_k for w_k, _ in self._responses], axis=1)
            products = np.stack([p_k for _, p_k in self._responses], axis=1)
            self._fit = (q, r, responses, products)
        return w, product

    def _backsubstitute(self, rhs):
        t = _time.perf_counter()
        x = self.factor.solve(rhs)
        self.timings["backsubstitution"] += _time.perf_counter() - t
        return x

    # --- the path interface of fefric.solve.newton.newton ---------------------------
    def begin(self, load, z0):
        """The iterate u_c of the start ``z0``, for the load ``load``."""
        self._load = np.asarray(load, dtype=float)
        self._load_c = self._load_response(self._load)[1]  # H_reg w_c
        return np.array(z0, dtype=float)[self.contact_index.ravel()]

    def contact_displacement(self, x):
        return x.reshape(self.contact_index.shape)

    def elastic_residual(self, x):
        return self.schur @ x - self._load_c

    @staticmethod
    def subtract_forces(elastic, forces):
        return elastic - forces.ravel()

    def correct(self, blocks, residual, rtol):
        """Solve (H + K_c) step = residual to ``rtol``; None if J is singular."""
        t = _time.perf_counter()
        try:
            return self.jacobian.solve(blocks, residual, rtol)
        except (sla.LinAlgError, ValueError):
            return None
        finally:
            self.timings["jacobian"] += _time.perf_counter() - t

    def finish(self, x, forces, z0, interior=True):
        """z of the iterate: K_reg z = F̄ + P (f_c + k u_c), or ``z0`` off the contact
        DOFs when ``interior`` is False."""
        idx = self.contact_index.ravel()
        if interior:
            rhs = self._load.copy()
            np.add.at(rhs, idx, forces.ravel() + self.spring * x)
            z = self._backsubstitute(rhs)
        else:
            z = np.array(z0, dtype=float, copy=True)
        # the contact DOFs equal u_c up to the residual; keep them exactly, so that the
        # committed state and the response belong to the same displacement
        z[idx] = x
        return z

    def contact_compliance(self, blocks, forces):
        """(nc, dim, m): (H + K_c)⁻¹ f for m sets of contact forces ``forces`` (nc, dim, m),
        with a factorization of J of its own (the kept ones stay as they are)."""
        factor = self.jacobian.base.factor(blocks)
        return factor.solve(forces.reshape(-1, forces.shape[-1])).reshape(forces.shape)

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
