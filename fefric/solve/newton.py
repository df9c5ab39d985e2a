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
* :class:`fefric.solve.iterative.IterativeNewton` — the full path with every linear
  solve by a Krylov method preconditioned with pyamg smoothed aggregation (the
  ``[large]`` extra), for sizes where a direct factorisation no longer fits.

All stop when ‖R‖ ≤ tol · max(‖F̄‖, ‖f_c‖), or when the residual has stalled at
rounding below 100 tol (stiff penalties), and report the residual history. Both
take the same line search, so their iterates agree to the 1e-12 of the condensed GMRES.
"""

import time as _time
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from .contact_jacobian import ContactJacobian
from .linear import factorize, schur_complement, schur_factorization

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


def _linear_rtol(relative, tol, floor=1e-12, ceiling=1e-2):
    """Relative tolerance of an inexact correction of a residual whose relative size
    (:func:`_relative`, as recorded) is ``relative``: its linear residual stays below
    1e-4 of Newton's tolerance on the same scale, so the converged solution is that of
    exact corrections to far below ``tol``; never looser than ``ceiling``, never tighter
    than ``floor``. Far from the solution this is the floor; the correction of a
    residual already near the tolerance needs a few digits only (a steady wear step:
    3 Krylov iterations instead of 12)."""
    if relative == 0.0:
        return ceiling
    return float(np.clip(1e-4 * tol / relative, floor, ceiling))


def _at_rounding(residuals, tol, factor=100.0):
    """The residual has stalled within ``factor`` × tol: the last three agree to a factor
    of 2. With a stiff penalty (1e8 E/h) rounding in the contact forces sets a floor
    near 1e-10 that Newton cannot go below; such a solve is converged."""
    if len(residuals) < 3:
        return False
    a, b, c = residuals[-3:]
    return max(a, b, c) <= factor * tol and min(a, b, c) >= 0.5 * max(a, b, c)


def _line_search(norm_at, x, step, norm0, max_halvings=10, history=(), memory=1):
    """Step length: 1 if it decreases the residual norm, else halved until it does.

    Friction makes the residual only piecewise smooth; a full Newton step from far away
    can flip many nodes between stick and slip and diverge. Near the solution the full
    step is always accepted, so quadratic convergence is kept.

    ``memory`` > 1 makes the search non-monotone, once per solve: a full step is also
    taken when it only stays below the largest of the last ``memory`` residual norms
    (``history``, ending with ``norm0``). When a row of edge nodes lifts off and
    recloses, the residual rises for one iteration on the way to the solution, and a
    monotone search then crawls with short steps (measured: 31 iterations instead of 8
    on the first full-slip step of the 20×20×10 block).
    """
    length = 1.0
    if max_halvings == 0:
        return length
    trial = norm_at(x - step)
    if trial < norm0:
        return length
    if memory > 1 and not _rises(history) and trial < max(history[-memory:]):
        return length
    length = 0.5
    for _ in range(max_halvings - 1):
        if norm_at(x - length * step) < norm0:
            return length
        length *= 0.5
    return 1.0


def _rises(history):
    """True if the residual norms already rose once (the non-monotone step is taken)."""
    return bool(np.any(np.diff(history) >= 0.0))


_START_MARGIN = 1e-2


def _record(result, it, residual, load, forces, response, tol, max_iter):
    """Record iteration ``it`` in ``result``; True when Newton stops here (converged,
    non-finite, or at the cap). The stopping rule both paths share.

    The start itself (``it == 0``) is accepted only within ``_START_MARGIN`` × tol: a
    step started from the extrapolation of the last ones would otherwise pass on the
    errors it was accepted with, and a run of such steps (a block in stick, a steady
    wear patch) adds them up to the tolerance itself."""
    rel = _relative(residual, load, forces)
    result.residuals.append(rel)
    result.iterations, result.forces, result.response = it, forces, response
    if rel <= (tol if it else _START_MARGIN * tol) or _at_rounding(result.residuals, tol):
        result.converged = True
        return True
    return not np.isfinite(rel) or it == max_iter


class _LastTrial:
    """The contact response at the last line-search trial point.

    The contact response is a pure function of the displacements, so the evaluation at
    the accepted trial point is the one the next Newton iteration needs: reusing it
    saves one return map per iteration without changing any iterate.
    """

    def __init__(self, contact):
        self.contact = contact
        self.point = None
        self.value = None

    def __call__(self, uc):
        if self.point is not None and np.array_equal(uc, self.point):
            return self.value
        self.point, self.value = uc.copy(), self.contact(uc)
        return self.value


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

    def _interior_solve(self, rhs):
        return self.interior_factor.solve(rhs)

    def _jacobian_solve(self, jac, stiffness, residual):
        """J step = residual; ``stiffness`` the (nc, dim, dim) contact blocks of J."""
        factor = factorize(jac.tocsc(), symmetric=self.symmetric, backend=self.backend)
        return factor.solve(residual)

    def warm_state(self):
        """Arrays a resumed run needs to take the same iterates (none: every iteration
        factorizes afresh)."""
        return {}

    def restore(self, state):
        """Take :meth:`warm_state` of an earlier run."""

    def solve(self, load, contact, z0, tol, max_iter, memory=1, interior=True):
        """Newton from ``z0`` to the relative residual ``tol``. ``interior`` is
        accepted for :meth:`CondensedNewton.solve`'s signature: this path solves every
        DOF anyway."""
        z = np.array(z0, dtype=float, copy=True)
        idx = self.contact_index
        contact = _LastTrial(contact)
        interior_residual = (self.stiffness @ z - load)[self.interior]
        z[self.interior] -= self._interior_solve(interior_residual)
        result = NewtonResult(False, z, 0)
        norms = []
        for it in range(max_iter + 1):
            forces, stiffness, resp = contact(z[idx])
            residual = self.stiffness @ z - load
            np.subtract.at(residual, idx.ravel(), forces.ravel())
            if _record(result, it, residual, load, forces, resp, tol, max_iter):
                break
            n = self.stiffness.shape[0]
            kc = sp.csr_matrix((stiffness.ravel(), (self._rows, self._cols)), shape=(n, n))
            jac = self.stiffness + kc
            try:
                step = self._jacobian_solve(jac, stiffness, residual)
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

            norms.append(np.linalg.norm(residual))
            z = z - _line_search(norm_at, z, step, norms[-1], history=norms, memory=memory) * step
        result.z = z
        return result


class CondensedNewton:
    """Fast path: factor once; Newton on the contact DOFs with the Schur complement.

    K̄ may be singular on its own (a dead-loaded or tangentially free block is held by
    its contact only), so the factorised matrix is K_reg = K̄ + P k I Pᵀ, springs k on
    the contact DOFs; its Schur complement on them is H_reg = H + k I, so H = H_reg − k I,
    and with w = K_reg⁻¹ F̄ the residual on the contact DOFs is
    R_c = H_reg (u_c − w_c) − k u_c − f_c(u_c) = H u_c − H_reg w_c − f_c(u_c),
    Jacobian H + K_c.

    H_reg and the factor of K_reg come from :func:`fefric.solve.linear.schur_factorization`
    (``schur_route="auto"``): one PARDISO session when pypardiso is importable, else one
    SuperLU factorization with the contact DOFs ordered last; ``schur_route``
    "pardiso" or "backsubstitution" takes a separate factor and
    :func:`fefric.solve.linear.schur_complement` (the reference). The factor of K_reg does
    at most two back-substitutions per call of :meth:`solve`: w (none when the load is a
    combination of earlier ones) and the interior (none with ``interior=False``).
    Each correction solves with H + K_c by
    :class:`fefric.solve.contact_jacobian.ContactJacobian`: the dense LU of an earlier
    Jacobian preconditions GMRES (``reuse=True``), to 1e-12 or, near convergence, to
    1e-4 of Newton's tolerance (:func:`_linear_rtol`), and is refactorized when GMRES is
    slow or the LU has paid for itself; ``reuse=False`` factors every iteration.
    ``timings`` accumulates seconds: ``factor``, ``schur``, ``backsubstitution``,
    ``jacobian`` (dense LU, GMRES) and ``contact`` (return maps).
    """

    name = "condensed"

    def __init__(
        self, stiffness, contact_index, symmetric, backend="auto", schur_route="auto", reuse=True
    ):
        self.contact_index = np.asarray(contact_index)
        self.symmetric = symmetric
        start = _time.perf_counter()
        stiffness = sp.csr_matrix(stiffness)
        idx = self.contact_index.ravel()
        self.spring = float(np.mean(stiffness.diagonal()[idx]))
        springs = sp.csr_matrix((np.full(idx.size, self.spring), (idx, idx)), shape=stiffness.shape)
        regularised = (stiffness + springs).tocsr()
        if schur_route == "auto":  # one factorization gives both (PARDISO: one session)
            self.factor, self.schur_reg, self.schur_route = schur_factorization(
                regularised, idx, backend
            )  # H_reg
            self.factor_seconds = _time.perf_counter() - start
        else:
            self.factor = factorize(regularised, symmetric=True, backend=backend)
            self.factor_seconds = _time.perf_counter() - start
            self.schur_reg, self.schur_route = schur_complement(
                regularised, idx, self.factor, schur_route
            )
        self.schur = self.schur_reg - self.spring * np.eye(idx.size)  # H
        self.jacobian = ContactJacobian(self.schur, self.contact_index.shape[1], reuse=reuse)
        self.setup_seconds = _time.perf_counter() - start
        self._loads, self._responses = [], []  # solved loads F̄, their (w_c, H_reg w_c)
        self.timings = {
            "factor": self.factor_seconds,
            "schur": self.setup_seconds - self.factor_seconds,
            "backsubstitution": 0.0,
            "jacobian": 0.0,
            "contact": 0.0,
        }

    def _load_response(self, load):
        """(w_c, H_reg w_c), w_c = (K_reg⁻¹ F̄)_c. The load of a segment is linear in the
        loaded boundary's dim values (displacements or forces), so the loads of a run span
        a small space: a load in the span of the ones solved before takes both as the
        same linear combination (a back-substitution and a dense product saved per step;
        equal to rounding)."""
        if self._loads:
            q, r, responses, products = self._fit  # QR of the solved loads: O(n k) per fit
            coef = sla.solve_triangular(r, q.T @ load, check_finite=False)
            if np.linalg.norm(q @ (r @ coef) - load) <= 1e-14 * np.linalg.norm(load):
                return responses @ coef, products @ coef
        if len(self._loads) >= 2 * self.contact_index.shape[1]:
            self._loads, self._responses = [], []
        w = self._backsubstitute(load)[self.contact_index.ravel()]
        product = self.schur_reg @ w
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

    def warm_state(self):
        """The contact blocks of the LU that preconditions the next corrections."""
        reference = self.jacobian.reference()
        if reference is None:
            return {}
        blocks, krylov_since = reference
        return {"jacobian_blocks": blocks, "jacobian_krylov": np.array(krylov_since)}

    def restore(self, state):
        """Refactorize the preconditioner of :meth:`warm_state` (one dense LU)."""
        if "jacobian_blocks" in state:
            self.jacobian.restore(state["jacobian_blocks"], state.get("jacobian_krylov", 0))

    def _jacobian_step(self, stiffness, residual, rtol=None):
        """Solve (H + K_c) step = residual to ``rtol``; K_c block diagonal (nc, dim, dim)."""
        return self.jacobian.solve(stiffness, residual, rtol)

    def solve(self, load, contact, z0, tol, max_iter, memory=1, interior=True):
        """Newton on the contact DOFs from ``z0[contact]``. With ``interior=False`` the
        interior DOFs are not back-substituted: ``result.z`` keeps ``z0`` there (the
        contact DOFs, forces and response are exact). A step whose displacement field is
        not written needs only those, which saves one back-substitution per step."""
        idx = self.contact_index
        nc, dim = idx.shape
        timed_contact = _LastTrial(contact)
        _, load_c = self._load_response(load)  # H_reg w_c
        h = self.schur
        last = {}  # the residual at the line search's accepted trial: the next iterate
        uc = np.array(z0, dtype=float)[idx.ravel()]
        result = NewtonResult(False, None, 0)
        norms = []

        def evaluate(trial_uc):
            t = _time.perf_counter()
            value = timed_contact(trial_uc.reshape(nc, dim))
            self.timings["contact"] += _time.perf_counter() - t
            return value

        def residual_at(trial_uc, forces):
            if "uc" in last and np.array_equal(last["uc"], trial_uc):
                return last["residual"]
            last["uc"], last["residual"] = trial_uc, h @ trial_uc - load_c - forces.ravel()
            return last["residual"]

        def norm_at(trial_uc):
            return np.linalg.norm(residual_at(trial_uc, evaluate(trial_uc)[0]))

        for it in range(max_iter + 1):
            forces, stiffness, resp = evaluate(uc)
            residual = residual_at(uc, forces)
            if _record(result, it, residual, load, forces, resp, tol, max_iter):
                break
            t = _time.perf_counter()
            try:
                rtol = _linear_rtol(result.residuals[-1], tol, self.jacobian.rtol)
                step = self._jacobian_step(stiffness, residual, rtol)
            except (sla.LinAlgError, ValueError) as err:
                result.message = f"singular contact Jacobian ({err})"
                break
            finally:
                self.timings["jacobian"] += _time.perf_counter() - t
            norms.append(np.linalg.norm(residual))
            length = _line_search(norm_at, uc, step, norms[-1], history=norms, memory=memory)
            uc = uc - length * step
        if interior:  # K_reg z = F̄ + P (f_c + k u_c), one back-substitution
            rhs = np.array(load, dtype=float, copy=True)
            np.add.at(rhs, idx.ravel(), result.forces.ravel() + self.spring * uc)
            result.z = self._backsubstitute(rhs)
        else:
            result.z = np.array(z0, dtype=float, copy=True)
        # the contact DOFs equal u_c up to the residual; keep them exactly, so that the
        # committed state and the response belong to the same displacement
        result.z[idx.ravel()] = uc
        return result


def make_solver(kind, stiffness, contact_index, symmetric, backend="auto", near_null=None):
    """'condensed', 'full', 'iterative' or 'auto' (condensed up to 6,000 contact DOFs)."""
    if kind == "auto":
        kind = "condensed" if np.size(contact_index) <= 6000 else "full"
    if kind == "iterative":
        from .iterative import IterativeNewton

        return IterativeNewton(stiffness, contact_index, symmetric, backend, near_null)
    cls = {"condensed": CondensedNewton, "full": FullNewton}[kind]
    return cls(stiffness, contact_index, symmetric, backend)
