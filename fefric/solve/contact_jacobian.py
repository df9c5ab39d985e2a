"""Solves with the Newton Jacobian J = A + P K_c Pᵀ, reusing one factorization.

A is constant: the dense elastic Schur complement H on the contact DOFs (the condensed
path) or the sparse reduced stiffness K̄ (the sparse path). K_c, the contact tangent, is
block diagonal (one dim × dim block per contact node, on the rows P picks) and changes
from one Newton iteration to the next. A factorization costs many solves with it (a dense
LU (2/3) n³ flops against 2 n² per solve), so the factorization of a reference
J₀ = A + P K₀ Pᵀ is kept, across iterations and load steps, and J x = r is solved by
GMRES right-preconditioned with it:

    J M⁻¹ y = r,   x = M⁻¹ y,   M = J₀,   J M⁻¹ = I + P (K_c − K₀) Pᵀ J₀⁻¹,

one solve with the factorization and a product with the block-diagonal change per
Krylov iteration. In steady sliding the tangents barely change and GMRES needs one to
three iterations; when many nodes change status it would need many, and J is factored
anew at the current K_c instead (also when the kept factorization has paid for itself
in Krylov iterations). Both rules are in units of the solves a factorization costs
(``cost_ratio``), so they adapt to the size and kind of A. The tolerance is on
‖r − J x‖ ≤ rtol ‖r‖ with the factorization taken as exact.
"""

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from .factorization import Refactorization

__all__ = ["ContactJacobian", "DenseBase", "SparseBase"]


def _iterations_needed(start, now, done, goal):
    """Iterations to reach ``goal`` at the mean rate of the ``done`` so far."""
    if now <= 0.0:
        return done
    rate = np.log(now / start) / done
    return np.inf if rate >= 0.0 else np.log(goal / start) / rate


class _DenseFactor:
    """Cholesky of a symmetric positive definite J (frictionless: half the flops of an LU),
    else an LU with partial pivoting (also for a symmetric J that is only semidefinite,
    as a frictionless block whose tangential rigid motion nothing holds)."""

    def __init__(self, matrix, symmetric):
        self.cholesky = False
        if symmetric:
            try:
                self._f = sla.cho_factor(matrix, check_finite=False)
                self.cholesky = True
            except np.linalg.LinAlgError:
                pass
        if not self.cholesky:
            self._f = sla.lu_factor(matrix, overwrite_a=True, check_finite=False)
        if not np.all(np.isfinite(np.diagonal(self._f[0]))):
            raise sla.LinAlgError("non-finite pivot in the contact Jacobian")

    def solve(self, b):
        if self.cholesky:
            return sla.cho_solve(self._f, b, check_finite=False)
        return sla.lu_solve(self._f, b, check_finite=False)


class DenseBase:
    """A = H dense (n, n) on the contact DOFs, node-major (the condensed path)."""

    def __init__(self, schur, dim, symmetric=False):
        self.matrix = schur
        self.n = schur.shape[0]
        self.nc = self.n // dim
        self.dim = dim
        self.symmetric = symmetric
        self.index = np.arange(self.n).reshape(self.nc, dim)
        self.cost_ratio = self.n / 3.0  # (2/3) n³ against 2 n² flops

    def factor(self, blocks):
        jac = self.matrix.copy()
        view = jac.reshape(self.nc, self.dim, self.nc, self.dim)
        nodes = np.arange(self.nc)
        view[nodes, :, nodes, :] += blocks
        return _DenseFactor(jac, self.symmetric)


class SparseBase:
    """A = K̄ sparse (n, n), contact DOFs at ``index`` (nc, dim) (the sparse path).

    J keeps one pattern (K̄'s and the contact blocks'), so PARDISO analyses it once
    (:class:`fefric.solve.factorization.Refactorization`); a symmetric J is stored as
    PARDISO takes it, its upper triangle, and each factorization writes its values into
    the one copy of that pattern."""

    def __init__(self, stiffness, index, symmetric=False, backend="auto"):
        index = np.asarray(index)
        self.nc, self.dim = index.shape
        self.index = index
        self.n = stiffness.shape[0]
        self.symmetric = symmetric
        self.refactorization = Refactorization(symmetric, backend)
        rows = np.broadcast_to(index[:, :, None], (self.nc, self.dim, self.dim)).ravel()
        cols = np.broadcast_to(index[:, None, :], (self.nc, self.dim, self.dim)).ravel()
        stiffness = sp.coo_matrix(stiffness)
        keep_k = np.ones(stiffness.nnz, dtype=bool)
        self._keep = np.ones(rows.size, dtype=bool)  # the block entries that are stored
        if symmetric and self.refactorization.backend == "pardiso":
            keep_k = stiffness.col >= stiffness.row
            self._keep = cols >= rows
        k_rows, k_cols, k_values = (
            stiffness.row[keep_k],
            stiffness.col[keep_k],
            stiffness.data[keep_k],
        )
        rows, cols = rows[self._keep], cols[self._keep]
        # the union of K̄'s pattern and the blocks', with K̄'s values (sums of sparse
        # matrices would drop explicit zeros)
        pattern = sp.csr_matrix(
            (
                np.ones(k_values.size + rows.size),
                (np.concatenate([k_rows, rows]), np.concatenate([k_cols, cols])),
            ),
            shape=stiffness.shape,
        )
        pattern.sum_duplicates()
        pattern.sort_indices()
        self._indptr, self._indices = pattern.indptr, pattern.indices
        self._values = np.zeros(pattern.nnz)
        np.add.at(self._values, _positions(pattern, k_rows, k_cols), k_values)
        self._positions = _positions(pattern, rows, cols)
        self.cost_ratio = None  # set after the first factorization

    def factor(self, blocks):
        data = self._values.copy()
        np.add.at(data, self._positions, np.asarray(blocks).ravel()[self._keep])
        jac = sp.csr_matrix((data, self._indices, self._indptr), shape=(self.n, self.n))
        try:
            factor = self.refactorization.factor(jac)
        except RuntimeError as err:  # PARDISO: singular or not positive definite
            raise sla.LinAlgError(str(err)) from None
        self.cost_ratio = _cost_ratio(factor, self.n, self.symmetric)
        return factor


def _cost_ratio(factor, n, symmetric):
    """A factorization in solves: its flops against a solve's, 4 nnz(L) (Cholesky) or
    2 nnz(L + U), as PARDISO reports them; nnz / n without the flops (SuperLU)."""
    nonzeros = float(factor.factor_nonzeros)
    flops = getattr(factor, "factor_flops", 0.0)
    if flops > 0.0:
        return max(16.0, flops / ((4.0 if symmetric else 2.0) * nonzeros))
    return max(16.0, nonzeros / n)


def _positions(matrix, rows, cols):
    """Indices into ``matrix.data`` (CSR, sorted indices) of the entries (rows, cols),
    all of which are in its pattern."""
    keys = np.repeat(np.arange(matrix.shape[0], dtype=np.int64), np.diff(matrix.indptr))
    keys = keys * matrix.shape[1] + matrix.indices
    return np.searchsorted(keys, np.asarray(rows, np.int64) * matrix.shape[1] + cols)


class ContactJacobian:
    """``solve(blocks, r)``: J x = r with J = A + P blockdiag(blocks) Pᵀ, blocks (nc, dim, dim).

    Parameters
    ----------
    base : DenseBase or SparseBase (A, the contact rows and how to factor J)
    reuse : bool
        Keep the factorization of an earlier J as GMRES preconditioner (else factor every
        call: the reference of the full path).
    rtol : relative tolerance of the true residual of a preconditioned solve
    max_krylov, refresh : GMRES iterations before the factorization is refreshed at the
        current J, and Krylov iterations since the last factorization after which the
        next solve refreshes it (a factorization that has paid for itself: a slowly
        drifting Jacobian, as a long wear run's, keeps a fresh preconditioner). Default:
        from ``base.cost_ratio`` (a factorization in solves), clipped so that they are 32
        and n/16 at the 1,323 contact DOFs where they were measured (BENCHMARKS.md).

    ``stats`` counts ``factorizations``, ``solves`` and ``krylov`` iterations.
    """

    def __init__(self, base, reuse=True, rtol=1e-12, max_krylov=None, refresh=None):
        self.base = base
        self.reuse = reuse
        self.rtol = rtol
        self._max_krylov = max_krylov
        self._refresh = refresh
        self._factor_of = None
        self._blocks = None  # K₀, the contact blocks of the factorized J₀
        self._krylov_since = 0  # Krylov iterations with the current factorization
        self.stats = {"factorizations": 0, "solves": 0, "krylov": 0}

    @property
    def max_krylov(self):
        if self._max_krylov is not None:
            return self._max_krylov
        return int(np.clip((self.base.cost_ratio or 16.0) * 3.0 / 41.3, 32, 256))

    @property
    def refresh(self):
        if self._refresh is not None:
            return self._refresh
        return max(16, int((self.base.cost_ratio or 16.0) * 3.0 / 16.0))

    def reference(self):
        """The contact blocks K₀ of the factorized J₀ and the Krylov iterations done with
        it, or None before the first solve: with :meth:`restore` a resumed run takes the
        same preconditioners, hence the same iterates, as the uninterrupted one."""
        if self._blocks is None:
            return None
        return self._blocks.copy(), self._krylov_since

    def restore(self, blocks, krylov_since=0):
        """Factorize J₀ = A + P K₀ Pᵀ at the blocks of :meth:`reference`."""
        self._factor(np.asarray(blocks, dtype=float))
        self._krylov_since = int(krylov_since)

    def _factor(self, blocks):
        self._factor_of = None
        self._factor_of = self.base.factor(blocks)
        self._blocks = blocks.copy()
        self._krylov_since = 0
        self.stats["factorizations"] += 1

    def _precondition(self, x):
        return self._factor_of.solve(x)

    def solve(self, blocks, residual, rtol=None):
        """x with ‖residual − J x‖ ≤ rtol ‖residual‖ (default ``self.rtol``), or exact."""
        self.stats["solves"] += 1
        if not self.reuse or self._factor_of is None or self._krylov_since >= self.refresh:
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
        x₀ = M⁻¹ b, with J M⁻¹ v = v + P ΔK Pᵀ M⁻¹ v (ΔK = K_c − K₀, block diagonal);
        None if it needs more than ``max_krylov`` iterations."""
        norm_b = np.linalg.norm(b)
        if norm_b == 0.0:
            return np.zeros_like(b)
        change = blocks - self._blocks
        changed = np.flatnonzero(np.any(change != 0.0, axis=(1, 2)))
        change = change[changed]
        rows = self.base.index[changed]

        def delta(z):  # P ΔK Pᵀ z, on the nodes whose block changed
            out = np.zeros_like(z)
            out[rows] = np.einsum("nij,nj->ni", change, z[rows])
            return out

        goal = rtol * norm_b
        x0 = self._precondition(b)
        r0 = -delta(x0)  # b − J x₀ = b − M x₀ − P ΔK Pᵀ x₀, M x₀ = b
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
                return None  # converging too slowly: a new factorization is cheaper
        else:
            return None
        k = j + 1
        y = sla.solve_triangular(hess[:k, :k], g[:k], check_finite=False)
        return x0 + y @ preconditioned[:k]
