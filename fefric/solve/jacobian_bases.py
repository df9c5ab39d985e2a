"""The constant part A of the Newton Jacobian J = A + P K_c Pᵀ, and how J is factored.

* :class:`DenseBase`: A = H, the dense elastic Schur complement on the contact DOFs
  (the condensed path); J is factored by a dense LU (Cholesky when it is symmetric
  positive definite);
* :class:`SparseBase`: A = K̄, the sparse reduced stiffness (the sparse and full paths);
  J keeps K̄'s pattern with the contact blocks', which PARDISO analyses once.

Both give what :class:`fefric.solve.contact_jacobian.ContactJacobian` needs to decide
between updating a kept factorization and factoring afresh: the contact rows
(``index``), the diagonal blocks of A at the contact nodes, J x, and the flops of a
factorization and of a solve.
"""

import functools
from contextlib import nullcontext

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from threadpoolctl import ThreadpoolController

from ..machine import available_memory
from .factorization import PardisoError, Refactorization, factor_threads

__all__ = [
    "DENSE_KEPT_BYTES",
    "DENSE_KEPT_SHARE",
    "THREADED_ORDER",
    "DenseBase",
    "SparseBase",
    "dense_capacity",
]

#: the memory the kept dense factorizations of J may take together: 4 at 3·10⁵ DOFs in
#: 3D, whose reversing slides return to earlier slip patterns (BENCHMARKS.md) ...
DENSE_KEPT_BYTES = 4.0 * 2**30
#: ... and at most this share of the memory available when the path is made
DENSE_KEPT_SHARE = 0.25
#: a dense J of this order or more is factored (and solved for many right-hand sides)
#: on :func:`~fefric.solve.factorization.factor_threads` OpenBLAS threads, a smaller one
#: on the run's (one by default): BENCHMARKS.md, the contact Jacobian's threads
THREADED_ORDER = 1800


@functools.cache
def _openblas():
    return ThreadpoolController().select(internal_api="openblas")


def dense_threads(n):
    """OpenBLAS's threads within the block for dense work of order ``n`` on J: the
    factorizations' from :data:`THREADED_ORDER` on, else unchanged."""
    if n < THREADED_ORDER:  # the common case: no environment read, no system call
        return nullcontext()
    threads = factor_threads()
    return nullcontext() if threads == 1 else _openblas().limit(limits=threads)


def dense_capacity(n, memory=None):
    """How many dense n × n factorizations of J may be kept: as many as fit in
    :data:`DENSE_KEPT_BYTES` and in :data:`DENSE_KEPT_SHARE` of ``memory`` (bytes;
    default the memory available now, :func:`fefric.machine.available_memory`), at least
    one."""
    memory = available_memory() if memory is None else memory
    budget = (
        DENSE_KEPT_BYTES if memory is None else min(DENSE_KEPT_BYTES, DENSE_KEPT_SHARE * memory)
    )
    return max(1, int(budget // (8.0 * n * n)))


class _DenseFactor:
    """Cholesky of a symmetric positive definite J (frictionless: half the flops of an LU),
    else an LU with partial pivoting (also for a symmetric J that is only semidefinite,
    as a frictionless block whose tangential rigid motion nothing holds)."""

    def __init__(self, matrix, symmetric):
        self.cholesky = False
        self.n = matrix.shape[0]
        with dense_threads(self.n):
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
        # one right-hand side is memory-bound: more threads do not pay for their start
        many = np.ndim(b) == 2 and b.shape[1] > 1
        with dense_threads(self.n) if many else nullcontext():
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
        self.capacity = dense_capacity(self.n)  # factorizations that can be kept at once
        nodes = np.arange(self.nc)
        self.diagonal = schur.reshape(self.nc, dim, self.nc, dim)[nodes, :, nodes, :].copy()
        self.row_sums = np.abs(schur).sum(axis=1)
        self.product_flops = 2.0 * self.n**2

    def factor(self, blocks):
        jac = self.matrix.copy()
        view = jac.reshape(self.nc, self.dim, self.nc, self.dim)
        nodes = np.arange(self.nc)
        view[nodes, :, nodes, :] += blocks
        return _DenseFactor(jac, self.symmetric)

    def product(self, blocks, x):
        """J x = H x + P blockdiag(blocks) Pᵀ x."""
        return (
            self.matrix @ x + np.einsum("nij,nj->ni", blocks, x.reshape(self.nc, self.dim)).ravel()
        )

    def flops(self, factor):
        """(a factorization's flops, a solve's): (1/3) n³ (Cholesky) or (2/3) n³, 2 n²."""
        return (1.0 if factor.cholesky else 2.0) * self.n**3 / 3.0, 2.0 * self.n**2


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
        self.capacity = 1  # one PARDISO session (and at 10⁶ DOFs one factor fits)
        csr = sp.csr_matrix(stiffness)
        self.matrix = csr
        self.row_sums = np.asarray(abs(csr).sum(axis=1)).ravel()
        self.product_flops = 2.0 * csr.nnz
        self.diagonal = np.stack(
            [
                np.stack(
                    [np.asarray(csr[index[:, a], index[:, b]]).ravel() for b in range(self.dim)], -1
                )
                for a in range(self.dim)
            ],
            1,
        )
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

    def matrix_at(self, blocks):
        """J = K̄ + P blockdiag(blocks) Pᵀ in the stored pattern (the upper triangle of a
        symmetric J that PARDISO factors)."""
        data = self._values.copy()
        np.add.at(data, self._positions, np.asarray(blocks).ravel()[self._keep])
        return sp.csr_matrix((data, self._indices, self._indptr), shape=(self.n, self.n))

    def factor(self, blocks):
        jac = self.matrix_at(blocks)
        try:
            factor = self.refactorization.factor(jac)
        except PardisoError as err:  # singular or not positive definite
            raise sla.LinAlgError(str(err)) from None
        return factor

    def product(self, blocks, x):
        """J x = K̄ x + P blockdiag(blocks) Pᵀ x."""
        out = self.matrix @ x
        out[self.index] += np.einsum("nij,nj->ni", blocks, x[self.index])
        return out

    def flops(self, factor):
        """(a factorization's flops, a solve's): PARDISO's count of the first, and
        4 nnz(L) (Cholesky) or 2 nnz(L + U) for the second; without a count (SuperLU)
        a factorization is taken as nnz / n solves (at least 16)."""
        nonzeros = float(factor.factor_nonzeros)
        solve = (4.0 if getattr(factor, "mtype", 11) == 2 else 2.0) * nonzeros
        counted = getattr(factor, "factor_flops", 0.0)
        return (counted if counted > 0.0 else max(16.0, nonzeros / self.n) * solve), solve


def _positions(matrix, rows, cols):
    """Indices into ``matrix.data`` (CSR, sorted indices) of the entries (rows, cols),
    all of which are in its pattern."""
    keys = np.repeat(np.arange(matrix.shape[0], dtype=np.int64), np.diff(matrix.indptr))
    keys = keys * matrix.shape[1] + matrix.indices
    return np.searchsorted(keys, np.asarray(rows, np.int64) * matrix.shape[1] + cols)
