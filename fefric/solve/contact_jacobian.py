"""Solves with the condensed contact Jacobian J = H + K_c, reusing one dense LU.

H (the elastic Schur complement on the contact DOFs) is dense and constant; K_c (the
contact tangent) is block diagonal, one dim × dim block per contact node, and changes
from one Newton iteration to the next. A dense LU of J costs (2/3) n³ flops (0.045 s at
n = 1,323 contact DOFs, one BLAS thread), a solve with an existing LU 2 n² and a product
with J n². So the LU of a reference J₀ = H + K₀ is kept, across iterations and load
steps, and J x = r is solved by GMRES right-preconditioned with it:

    J M⁻¹ y = r,   x = M⁻¹ y,   M = J₀,

where J M⁻¹ = I + (K_c − K₀) J₀⁻¹ differs from I by the change of the contact blocks
only. GMRES applies it in that form: one triangular solve with the LU and a product
with the block-diagonal change per Krylov iteration, never a product with the dense H
(which would double the cost of an iteration). In steady sliding the tangents barely
change and GMRES needs one to three iterations; when many nodes change status it is
refactorized at the current J (also when GMRES would take more than ``max_krylov``
iterations). The tolerance is on the residual ‖r − J x‖ ≤ rtol ‖r‖ of the system with
the LU taken as exact; a direct solve with the LU has the same rounding floor.
"""

import numpy as np
import scipy.linalg as sla

__all__ = ["ContactJacobian"]


def _iterations_needed(start, now, done, goal):
    """Iterations to reach ``goal`` at the mean rate of the ``done`` so far."""
    if now <= 0.0:
        return done
    rate = np.log(now / start) / done
    return np.inf if rate >= 0.0 else np.log(goal / start) / rate


class ContactJacobian:
    """``solve(blocks, r)``: J x = r with J = H + blockdiag(blocks), blocks (nc, dim, dim).

    Parameters
    ----------
    schur : (n, n) ndarray, H, n = nc · dim
    reuse : bool
        Keep the LU of an earlier J as GMRES preconditioner (else factor every call).
    rtol : relative tolerance of the true residual of a preconditioned solve
    max_krylov : GMRES iterations before the LU is refreshed at the current J
    refresh : Krylov iterations since the last LU after which the next solve refreshes
        it (default n / 16: a dense LU costs about as much as that many iterations at
        n = 1,323, measured; the ratio grows with n). An LU that has paid for itself in
        Krylov iterations is replaced, so a slowly drifting Jacobian (a long wear run)
        keeps a fresh preconditioner, at most twice the cost of the best refresh times.

    ``stats`` counts ``factorizations``, ``solves`` and ``krylov`` iterations.
    """

    def __init__(self, schur, dim, reuse=True, rtol=1e-12, max_krylov=32, refresh=None):
        self.schur = schur
        self.dim = dim
        self.nc = schur.shape[0] // dim
        self.reuse = reuse
        self.rtol = rtol
        self.max_krylov = max_krylov
        self._lu = None
        self.refresh = max(16, schur.shape[0] // 16) if refresh is None else refresh
        self._blocks = None  # K₀, the contact blocks of the factorized J₀
        self._krylov_since = 0  # Krylov iterations with the current LU
        self.stats = {"factorizations": 0, "solves": 0, "krylov": 0}

    def reference(self):
        """The contact blocks K₀ of the factorized J₀ and the Krylov iterations done
        with it, or None before the first solve: with :meth:`restore` a resumed run takes
        the same preconditioners, hence the same iterates, as the uninterrupted one."""
        if self._blocks is None:
            return None
        return self._blocks.copy(), self._krylov_since

    def restore(self, blocks, krylov_since=0):
        """Factorize J₀ = H + K₀ at the blocks of :meth:`reference`."""
        self._factor(np.asarray(blocks, dtype=float))
        self._krylov_since = int(krylov_since)

    def _factor(self, blocks):
        jac = self.schur.copy()
        view = jac.reshape(self.nc, self.dim, self.nc, self.dim)
        nodes = np.arange(self.nc)
        view[nodes, :, nodes, :] += blocks
        self._lu = sla.lu_factor(jac, overwrite_a=True, check_finite=False)
        if not np.all(np.isfinite(self._lu[0].diagonal())):
            self._lu = None
            raise sla.LinAlgError("non-finite pivot in the contact Jacobian")
        self._blocks = blocks.copy()
        self._krylov_since = 0
        self.stats["factorizations"] += 1

    def _precondition(self, x):
        return sla.lu_solve(self._lu, x, check_finite=False)

    def solve(self, blocks, residual, rtol=None):
        """x with ‖residual − J x‖ ≤ rtol ‖residual‖ (default ``self.rtol``), or exact."""
        self.stats["solves"] += 1
        if not self.reuse or self._lu is None or self._krylov_since >= self.refresh:
            self._factor(blocks)
            return self._precondition(residual)
        if np.array_equal(blocks, self._blocks):
            return self._precondition(residual)
        x = self._gmres(blocks, residual, self.rtol if rtol is None else rtol)
        if x is None:  # too far from J₀: refactor at the current J
            self._factor(blocks)
            x = self._precondition(residual)
        return x

    def _gmres(self, blocks, b, rtol):
        """Right-preconditioned GMRES (modified Gram–Schmidt, Givens rotations) from
        x₀ = M⁻¹ b, with J M⁻¹ v = v + ΔK M⁻¹ v (ΔK = K_c − K₀, block diagonal); None if
        it needs more than ``max_krylov`` iterations."""
        norm_b = np.linalg.norm(b)
        if norm_b == 0.0:
            return np.zeros_like(b)
        change = blocks - self._blocks
        changed = np.flatnonzero(np.any(change != 0.0, axis=(1, 2)))
        change = change[changed]
        dim = self.dim

        def delta(z):  # ΔK z, on the nodes whose block changed
            out = np.zeros_like(z)
            view = out.reshape(self.nc, dim)
            view[changed] = np.einsum("nij,nj->ni", change, z.reshape(self.nc, dim)[changed])
            return out

        goal = rtol * norm_b
        x0 = self._precondition(b)
        r0 = -delta(x0)  # b − J x₀ = b − M x₀ − ΔK x₀, M x₀ = b
        beta = np.linalg.norm(r0)
        if beta <= goal:
            return x0
        m = self.max_krylov
        basis = np.empty((m + 1, b.size))
        preconditioned = np.empty((m, b.size))  # M⁻¹ v_j: x = x₀ + Σ y_j M⁻¹ v_j
        hess = np.zeros((m + 1, m))
        cs, sn = np.zeros(m), np.zeros(m)
        g = np.zeros(m + 1)
        g[0] = beta
        basis[0] = r0 / beta
        for j in range(m):
            self.stats["krylov"] += 1
            self._krylov_since += 1
            preconditioned[j] = self._precondition(basis[j])
            w = basis[j] + delta(preconditioned[j])
            for i in range(j + 1):
                hess[i, j] = basis[i] @ w
                w -= hess[i, j] * basis[i]
            hess[j + 1, j] = np.linalg.norm(w)
            if hess[j + 1, j] > 0.0:
                basis[j + 1] = w / hess[j + 1, j]
            for i in range(j):  # earlier rotations on the new column
                a, c = hess[i, j], hess[i + 1, j]
                hess[i, j], hess[i + 1, j] = cs[i] * a + sn[i] * c, -sn[i] * a + cs[i] * c
            rho = np.hypot(hess[j, j], hess[j + 1, j])
            if rho == 0.0:
                return None
            cs[j], sn[j] = hess[j, j] / rho, hess[j + 1, j] / rho
            hess[j, j], hess[j + 1, j] = rho, 0.0
            g[j + 1] = -sn[j] * g[j]
            g[j] *= cs[j]
            if abs(g[j + 1]) <= 0.5 * goal:
                break
            if j >= 2 and _iterations_needed(beta, abs(g[j + 1]), j + 1, 0.5 * goal) > m:
                return None  # converging too slowly: a new LU is cheaper
        else:
            return None
        k = j + 1
        y = sla.solve_triangular(hess[:k, :k], g[:k], check_finite=False)
        return x0 + y @ preconditioned[:k]
