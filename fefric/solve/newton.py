"""Newton's method for the block on the plane, on two equivalent paths.

The reduced equilibrium is R(z) = K̄ z − F̄ − P f_c(u_c) = 0 with u_c = Pᵀ z the
displacements of the contact nodes, f_c their contact forces (nodal, local to each
node) and K_c = −∂f_c/∂u_c block diagonal (``fefric.contact.nodes``).

* :class:`FullNewton` — the reference path: J = K̄ + P K_c Pᵀ, factorised every iteration
  (sparse, nonsymmetric with friction, symmetric without).
* :class:`CondensedNewton` — factor K̄ once per scene; with H the elastic Schur
  complement on the contact DOFs (H = S⁻¹, S = (K̄⁻¹)_cc) and y = (K̄⁻¹ F̄)_c, the
  interior equations are solved exactly for any u_c and the residual on the contact
  DOFs is R_c = H (u_c − y) − f_c(u_c), Jacobian H + K_c (small and dense). The
  residual is the full residual, so both paths stop at the same criterion.

Both stop when ‖R‖ ≤ tol · max(‖F̄‖, ‖f_c‖) and report the residual history.
"""

import time as _time
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from .linear import contact_flexibility, factorize

__all__ = ["NewtonResult", "FullNewton", "CondensedNewton", "make_solver"]


@dataclass
class NewtonResult:
    """Outcome of one Newton solve."""

    converged: bool
    z: np.ndarray
    iterations: int
    residuals: list = field(default_factory=list)  # relative residual per iteration
    forces: np.ndarray | None = None  # contact forces (nc, dim) at the solution
    response: object = None  # contact response at the solution
    message: str = ""


def _relative(residual, load, forces):
    ref = max(np.linalg.norm(load), np.linalg.norm(forces))
    norm = np.linalg.norm(residual)
    if not np.isfinite(norm):
        return np.inf
    return 0.0 if norm == 0.0 else norm / max(ref, 1e-300)


def _line_search(norm_at, x, step, norm0, max_halvings=10):
    """Step length: 1 if it decreases the residual norm, else halved until it does.

    Friction makes the residual only piecewise smooth; a full Newton step from far away
    can flip many nodes between stick and slip and diverge. Near the solution the full
    step is always accepted, so quadratic convergence is kept.
    """
    length = 1.0
    if max_halvings == 0:
        return length
    for _ in range(max_halvings):
        if norm_at(x - length * step) < norm0:
            return length
        length *= 0.5
    return 1.0


class FullNewton:
    """Reference path: the full reduced system J = K̄ + P K_c Pᵀ solved every iteration.

    Each step starts by equilibrating the interior DOFs for the contact DOFs where they
    are (one solve with the interior stiffness K̄_oo, factorised once). Interior
    equilibrium is linear, so every Newton update, damped or not, keeps it; the iterates
    are then those of :class:`CondensedNewton`, computed the plain way.
    """

    name = "full"

    def __init__(self, stiffness, contact_index, symmetric, backend="auto"):
        self.stiffness = sp.csr_matrix(stiffness)
        self.contact_index = np.asarray(contact_index)  # (nc, dim) z-indices
        self.symmetric = symmetric
        self.backend = backend
        interior = np.ones(self.stiffness.shape[0], dtype=bool)
        interior[self.contact_index.ravel()] = False
        self.interior = np.flatnonzero(interior)
        k_oo = self.stiffness[self.interior][:, self.interior]
        self.interior_factor = factorize(k_oo, symmetric=True, backend=backend)
        nc, dim = self.contact_index.shape
        self._rows = np.broadcast_to(self.contact_index[:, :, None], (nc, dim, dim)).ravel()
        self._cols = np.broadcast_to(self.contact_index[:, None, :], (nc, dim, dim)).ravel()

    def solve(self, load, contact, z0, tol, max_iter):
        z = np.array(z0, dtype=float, copy=True)
        idx = self.contact_index
        interior_residual = (self.stiffness @ z - load)[self.interior]
        z[self.interior] -= self.interior_factor.solve(interior_residual)
        result = NewtonResult(False, z, 0)
        for it in range(max_iter + 1):
            forces, stiffness, resp = contact(z[idx])
            residual = self.stiffness @ z - load
            np.subtract.at(residual, idx.ravel(), forces.ravel())
            rel = _relative(residual, load, forces)
            result.residuals.append(rel)
            result.iterations, result.forces, result.response = it, forces, resp
            if rel <= tol:
                result.converged = True
                break
            if not np.isfinite(rel) or it == max_iter:
                break
            n = self.stiffness.shape[0]
            kc = sp.csr_matrix((stiffness.ravel(), (self._rows, self._cols)), shape=(n, n))
            jac = (self.stiffness + kc).tocsc()
            try:
                factor = factorize(jac, symmetric=self.symmetric, backend=self.backend)
                step = factor.solve(residual)
            except RuntimeError as err:  # SuperLU: singular matrix
                result.message = f"singular Jacobian ({err})"
                break
            if not np.all(np.isfinite(step)):
                result.message = "singular Jacobian (non-finite correction)"
                break

            def norm_at(trial_z):
                f_trial = contact(trial_z[idx])[0]
                r = self.stiffness @ trial_z - load
                np.subtract.at(r, idx.ravel(), f_trial.ravel())
                return np.linalg.norm(r)

            z = z - _line_search(norm_at, z, step, np.linalg.norm(residual)) * step
        result.z = z
        return result


class CondensedNewton:
    """Fast path: factor once; Newton on the contact DOFs with the Schur complement.

    K̄ may be singular on its own (a dead-loaded or tangentially free block is held by
    its contact only), so the factorised matrix is K_reg = K̄ + P k I Pᵀ, springs k on
    the contact DOFs; its Schur complement on them is H + k I, so H = H_reg − k I, and
    with w = K_reg⁻¹ F̄ the residual on the contact DOFs is
    R_c = H_reg (u_c − w_c) − k u_c − f_c(u_c).
    """

    name = "condensed"

    def __init__(self, stiffness, contact_index, symmetric, backend="auto"):
        self.contact_index = np.asarray(contact_index)
        self.symmetric = symmetric
        start = _time.perf_counter()
        stiffness = sp.csr_matrix(stiffness)
        idx = self.contact_index.ravel()
        self.spring = float(np.mean(stiffness.diagonal()[idx]))
        springs = sp.csr_matrix((np.full(idx.size, self.spring), (idx, idx)), shape=stiffness.shape)
        self.factor = factorize(stiffness + springs, symmetric=True, backend=backend)
        self.factor_seconds = _time.perf_counter() - start
        schur = np.linalg.inv(contact_flexibility(self.factor, idx))
        self.schur = 0.5 * (schur + schur.T)  # H_reg
        self.setup_seconds = _time.perf_counter() - start

    def solve(self, load, contact, z0, tol, max_iter):
        idx = self.contact_index
        nc, dim = idx.shape
        w = self.factor.solve(load)[idx.ravel()]
        uc = np.array(z0, dtype=float)[idx.ravel()]
        result = NewtonResult(False, None, 0)
        h, k = self.schur, self.spring
        for it in range(max_iter + 1):
            forces, stiffness, resp = contact(uc.reshape(nc, dim))
            residual = h @ (uc - w) - k * uc - forces.ravel()
            rel = _relative(residual, load, forces)
            result.residuals.append(rel)
            result.iterations, result.forces, result.response = it, forces, resp
            if rel <= tol:
                result.converged = True
                break
            if not np.isfinite(rel) or it == max_iter:
                break
            jac = h - k * np.eye(h.shape[0])
            blocks = jac.reshape(nc, dim, nc, dim)
            blocks[np.arange(nc), :, np.arange(nc), :] += stiffness
            try:
                if self.symmetric:
                    step = sla.solve(jac, residual, assume_a="sym", check_finite=False)
                else:
                    step = sla.lu_solve(sla.lu_factor(jac, check_finite=False), residual)
            except (sla.LinAlgError, ValueError) as err:
                result.message = f"singular contact Jacobian ({err})"
                break

            def norm_at(trial_uc):
                f_trial = contact(trial_uc.reshape(nc, dim))[0]
                return np.linalg.norm(h @ (trial_uc - w) - k * trial_uc - f_trial.ravel())

            uc = uc - _line_search(norm_at, uc, step, np.linalg.norm(residual)) * step
        # interior: K_reg z = F̄ + P (f_c + k u_c), one back-substitution
        rhs = np.array(load, dtype=float, copy=True)
        np.add.at(rhs, idx.ravel(), result.forces.ravel() + k * uc)
        result.z = self.factor.solve(rhs)
        # the contact DOFs equal u_c up to the residual; keep them exactly, so that the
        # committed state and the response belong to the same displacement
        result.z[idx.ravel()] = uc
        return result


def make_solver(kind, stiffness, contact_index, symmetric, backend="auto"):
    """'condensed', 'full' or 'auto' (condensed up to 6,000 contact DOFs)."""
    if kind == "auto":
        kind = "condensed" if np.size(contact_index) <= 6000 else "full"
    cls = {"condensed": CondensedNewton, "full": FullNewton}[kind]
    return cls(stiffness, contact_index, symmetric, backend)
