"""The iterative path: the sparse path's corrections by Krylov solves with pyamg.

For sizes where a direct factorisation of the elastic stiffness no longer fits in memory
or time (the ``[large]`` extra: ``pip install "fefric[large]"``).

The Jacobian J = K̄ + P K_c Pᵀ has, at each contact node i, the block
A_i = K̄_ii + K_i with K_i = −∂f_i/∂u_i the contact tangent: the penalties make it 10²–10⁸
times stiffer than K̄_ii, and at a slipping node it is far from symmetric (the friction
force μ p ŝ couples the tangential rows to the normal gap with μ k_n). An SPD
preconditioner of J cannot see that coupling. With the polar decomposition
A_i = U_i H_i (U_i a rotation, H_i = (A_iᵀ A_i)^{1/2} SPD) the rows of node i are
rotated by U_iᵀ: G = blockdiag(U_iᵀ) on the contact nodes, identity elsewhere, and

    G J = K̄ + P S Pᵀ + (G − I) K̄_off,   S_i = H_i − K̄_ii (clipped to its PSD part),

where K̄_off are the couplings of the contact rows to the other nodes, O(angle · K̄).
M = K̄ + P S Pᵀ is SPD: pyamg smoothed aggregation (rigid-body near-null modes) on it is
the right preconditioner of flexible GMRES on G J Δz = G R. G is orthogonal, so the
GMRES residual is the true one, ‖G (R − J Δz)‖ = ‖R − J Δz‖, and the stopping rule stays
the true-residual one. The hierarchy of M is kept across iterations and load steps and
rebuilt when more than ``rebuild_fraction`` of the contact nodes' M_ii = K̄_ii + S_i have
moved by more than a factor 4 in some direction (contact opens or closes, stick ↔ slip),
or when GMRES with the kept one needs more than ``reuse_iterations``: a stale M is still
a preconditioner of the current G J, only a worse one.

Inexact Newton (Eisenstat–Walker, choice 2): the linear solve at iteration k stops at
‖R_k − J_k Δz‖ ≤ η_k ‖R_k‖ with η_k = 0.9 (‖R_k‖/‖R_{k−1}‖)², safeguarded, at most
``eta_max`` and never tighter than the tolerance Newton asks for (which is loose near
the solution). The Newton stopping rule is unchanged (the true residual), so the
solutions agree with the other paths to the Newton tolerance; the iterates and their
number may differ. ``forcing="fixed"`` solves every system to Newton's tolerance (the
iterates of the full path to ~1e-10).
"""

import time as _time

import numpy as np
import scipy.sparse as sp

from .reduced import ReducedIterate
from .statistics import PathStatistics

__all__ = ["IterativePath", "RotatedAMG", "polar_rotation"]


def _pyamg():
    try:
        import pyamg
    except ImportError as err:  # pragma: no cover - depends on the environment
        raise ImportError(
            'solver.linear = "iterative" needs pyamg: pip install "fefric[large]"'
        ) from err
    return pyamg


def polar_rotation(blocks):
    """Rotations U and SPD factors H of the polar decompositions A = U H, batched.

    ``blocks`` (n, d, d). U = W Vᵀ from A = W Σ Vᵀ; where det U < 0 (A with a negative
    determinant, or a round-off sign at a nearly singular A) the singular pair of the
    smallest σ is flipped, so U is a proper rotation and A ≈ U H up to 2 σ_min.

    >>> a = np.array([[[2.0, 0.0], [0.6, 1.0]]])
    >>> u, h = polar_rotation(a)
    >>> bool(np.allclose(u @ h, a)), bool(np.allclose(h, h.transpose(0, 2, 1)))
    (True, True)
    """
    w, s, vt = np.linalg.svd(blocks)
    flip = np.linalg.det(w) * np.linalg.det(vt) < 0.0
    w[flip, :, -1] *= -1.0
    u = w @ vt
    h = np.einsum("nki,nk,nkj->nij", vt, s, vt)
    return u, h


class IterativePath(ReducedIterate):
    """The sparse path's iterate z (:class:`~fefric.solve.reduced.ReducedIterate`) with
    Krylov solves.

    * J Δz = R: flexible GMRES(``restart``) on the rotated system G J (module docstring),
      right-preconditioned by one V-cycle of the hierarchy of M = K̄ + P S Pᵀ (rebuilt as
      the module docstring says); tolerance η_k ‖R_k‖ (``forcing="eisenstat-walker"``)
      or the one Newton asks for (``"fixed"``).

    ``near_null`` (nz, k) are the rigid-body modes in reduced coordinates (better coarse
    spaces; pyamg's constant vector without). :meth:`statistics` counts the hierarchies
    built as factorizations, the FGMRES solves and their iterations.
    """

    def __init__(
        self,
        stiffness,
        contact_index,
        symmetric,
        backend="auto",
        near_null=None,
        rtol=1e-12,
        forcing="eisenstat-walker",
        eta_max=1e-3,
        rebuild_fraction=0.05,
        reuse_iterations=30,
        restart=60,
    ):
        if forcing not in ("eisenstat-walker", "fixed"):
            raise ValueError(f"forcing = {forcing!r}: must be 'eisenstat-walker' or 'fixed'")
        self.pyamg = _pyamg()
        super().__init__(stiffness, contact_index)
        self.name = "iterative"
        self.symmetric = symmetric
        self.backend = backend
        self.rtol = rtol
        self.forcing = forcing
        self.eta_max = eta_max
        self.reuse_iterations = reuse_iterations
        self.restart = restart
        self.near_null = None if near_null is None else np.asarray(near_null, dtype=float)
        self.timings = {"amg_setup": 0.0, "krylov": 0.0, "jacobian": 0.0}
        self._krylov_iterations = self._krylov_solves = 0
        self._cdofs = self.contact_index.ravel()
        nc, dim = self.contact_index.shape
        self._rows = np.broadcast_to(self.contact_index[:, :, None], (nc, dim, dim)).ravel()
        self._cols = np.broadcast_to(self.contact_index[:, None, :], (nc, dim, dim)).ravel()
        self.preconditioner = RotatedAMG(self, (self._rows, self._cols), rebuild_fraction)
        self._previous = None

    def _count(self, t, iterations):
        self.timings["krylov"] += _time.perf_counter() - t
        self._krylov_iterations += iterations
        self._krylov_solves += 1

    def _forcing_term(self, norm, requested):
        if self.forcing == "fixed":
            return requested
        eta = self.eta_max
        if self._previous is not None:
            norm_prev, eta_prev = self._previous
            eta = 0.9 * (norm / norm_prev) ** 2
            if 0.9 * eta_prev**2 > 0.1:  # safeguard against a too fast decrease of η
                eta = max(eta, 0.9 * eta_prev**2)
        eta = min(max(eta, requested, self.rtol), self.eta_max)
        self._previous = (norm, eta)
        return eta

    def begin(self, load, z0):
        """:meth:`ReducedIterate.begin`; a new Newton solve restarts the forcing terms."""
        self._previous = None
        return super().begin(load, z0)

    def correct(self, blocks, residual, rtol):
        """Solve J step = residual by FGMRES on the rotated system (module docstring)."""
        import scipy.sparse.linalg as spla

        norm = np.linalg.norm(residual)
        if norm == 0.0:
            return np.zeros_like(residual)
        t0 = _time.perf_counter()
        n = self.stiffness.shape[0]
        kc = sp.csr_matrix((blocks.ravel(), (self._rows, self._cols)), shape=(n, n))
        jac = (self.stiffness + kc).tocsr()
        eta = self._forcing_term(norm, rtol)
        kept = self.preconditioner
        u, m_nodes = kept.blocks(blocks)
        fresh = kept.stale(m_nodes)
        if fresh:
            kept.rebuild(m_nodes)
        idx = self.contact_index

        def rotate(v):  # G v: the contact rows of node i times U_iᵀ
            v = np.array(v, dtype=float, copy=True).ravel()
            v[self._cdofs] = np.einsum("nji,nj->ni", u, v[idx]).ravel()
            return v

        operator = spla.LinearOperator((n, n), matvec=lambda x: rotate(jac @ x), dtype=float)
        rhs = rotate(residual)
        t = _time.perf_counter()
        x, total, info = None, 0, 1
        for _attempt in range(2):
            budget = self.reuse_iterations if not fresh else 2000
            history = []
            x, info = self.pyamg.krylov.fgmres(
                operator,
                rhs,
                x0=x,
                tol=eta,
                restart=min(self.restart, budget),
                maxiter=max(budget // self.restart, 1),
                M=kept.v_cycle(),
                residuals=history,
            )
            total += max(len(history) - 1, 0)
            if info == 0 or fresh:
                break
            # the kept hierarchy no longer fits J (nodes changed stick/slip or contact):
            # rebuild it from the current Jacobian and go on from x
            self.timings["krylov"] += _time.perf_counter() - t
            kept.rebuild(m_nodes)
            t = _time.perf_counter()
            fresh = True
        self._count(t, total)
        self.timings["jacobian"] += _time.perf_counter() - t0
        true = np.linalg.norm(residual - jac @ x)
        if info != 0 and true > 10.0 * eta * norm:
            return None  # GMRES did not converge
        return x

    def statistics(self):
        """:class:`fefric.solve.paths.PathStatistics`: hierarchies built, Krylov solves."""
        return PathStatistics(
            dict(self.timings),
            self.preconditioner.rebuilds,
            self._krylov_solves,
            self._krylov_iterations,
        )

    def warm_state(self):
        """None: the hierarchy is rebuilt on resume (the iterates agree to the forcing)."""
        return {}

    def restore(self, state):
        """Nothing to restore (:meth:`warm_state`)."""


class RotatedAMG:
    """The preconditioner of an :class:`IterativePath`'s rotated Jacobian G J (module
    docstring): the contact nodes' rotations U_i and one V-cycle of pyamg's smoothed
    aggregation on M = K̄ + P S Pᵀ, its hierarchy kept until :meth:`stale`.
    ``path.timings["amg_setup"]`` counts its setups."""

    def __init__(self, path, pattern, rebuild_fraction):
        self.path, self.pattern = path, pattern  # (rows, cols) of the nodal blocks
        self.rebuild_fraction = rebuild_fraction
        self.rebuilds = 0
        idx, stiffness = path.contact_index, path.stiffness
        nc, dim = idx.shape
        self._k_nodes = np.empty((nc, dim, dim))  # the nodal diagonal blocks K̄_ii
        for a in range(dim):
            for b in range(dim):
                self._k_nodes[:, a, b] = np.asarray(stiffness[idx[:, a], idx[:, b]]).ravel()
        self._amg = None
        self._built = None  # the M_ii = K̄_ii + S_i of the hierarchy

    def blocks(self, stiffness):
        """Rotations U_i (nc, d, d) and the SPD M_ii = K̄_ii + S_i of the current J."""
        u, h = polar_rotation(self._k_nodes + stiffness)
        s = h - self._k_nodes
        s = 0.5 * (s + s.transpose(0, 2, 1))
        lam, vec = np.linalg.eigh(s)
        s = np.einsum("nik,nk,njk->nij", vec, np.clip(lam, 0.0, None), vec)
        return u, self._k_nodes + s

    def stale(self, m_nodes):
        """More than ``rebuild_fraction`` of the contact nodes have moved by more than a
        factor 4 in some direction (contact opened or closed, stick ↔ slip): the
        generalised eigenvalues of (M_ii, M_ii of the hierarchy) leave [1/4, 4]."""
        if self._built is None:
            return True
        chol = np.linalg.cholesky(self._built)
        x = np.linalg.solve(chol, m_nodes)
        x = np.linalg.solve(chol, x.transpose(0, 2, 1))
        lam = np.linalg.eigvalsh(0.5 * (x + x.transpose(0, 2, 1)))
        moved = np.any((lam > 4.0) | (lam < 0.25), axis=1)
        return bool(np.mean(moved) > self.rebuild_fraction)

    def rebuild(self, m_nodes):
        """The hierarchy of M with the nodal blocks ``m_nodes``."""
        path = self.path
        n = path.stiffness.shape[0]
        s = (m_nodes - self._k_nodes).ravel()
        matrix = (path.stiffness + sp.csr_matrix((s, self.pattern), shape=(n, n))).tocsr()
        t = _time.perf_counter()
        self._amg = path.pyamg.smoothed_aggregation_solver(
            matrix,
            B=path.near_null,
            symmetry="symmetric",
            max_coarse=1000,
            coarse_solver="splu",
        )
        path.timings["amg_setup"] += _time.perf_counter() - t
        self._built = m_nodes
        self.rebuilds += 1

    def v_cycle(self):
        """One V-cycle of the hierarchy, as FGMRES's preconditioner."""
        return self._amg.aspreconditioner(cycle="V")
