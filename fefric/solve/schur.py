r"""The elastic Schur complement on the contact DOFs, with a factor of the whole system.

The condensed Newton path (``fefric.solve.condensed``) needs, once per scene, the dense
Schur complement C = A_cc − A_ci A_ii⁻¹ A_ic of the (regularised) elastic stiffness A on
the contact DOFs c, and solves with A itself. :func:`schur_factorization` gives both from
one factorization: a PARDISO Cholesky session (:class:`PardisoSchurFactor`) or one SuperLU
factorization with the contact DOFs ordered last (:class:`SuperLUSchurFactor`).
"""

import time

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .factorization import PardisoSession, factorize, resolve_backend

__all__ = [
    "PardisoSchurFactor",
    "SchurOrderError",
    "SuperLUSchurFactor",
    "schur_factorization",
    "schur_by_backsubstitution",
    "node_groups",
]


def symmetrize(C, block=512):
    """C ← (C + Cᵀ)/2 in place, a block of rows at a time (no second n × n array)."""
    n = C.shape[0]
    for start in range(0, n, block):
        stop = min(start + block, n)
        mean = 0.5 * (C[start:stop, start:] + C[start:, start:stop].T)
        C[start:stop, start:] = mean
        C[start:, start:stop] = mean.T


def _schur_dofs(idx, n):
    """``idx`` as int64, checked: distinct DOFs in [0, n), at least one."""
    idx = np.asarray(idx, dtype=np.int64)
    if idx.size == 0 or np.unique(idx).size != idx.size or idx.min() < 0 or idx.max() >= n:
        raise ValueError(f"idx must hold distinct DOFs in [0, {n}), at least one")
    return idx


class PardisoSchurFactor:
    r"""One PARDISO Cholesky session of a symmetric positive definite ``A``: the dense
    Schur complement on the DOFs ``idx`` and solves of the full system.

    With ``iparm[35] = 2`` (Schur complement with the partial factorization kept)
    PARDISO orders ``idx`` last, factorizes the interior,
    :math:`A_{ii} = L_{ii} L_{ii}^T`, :math:`L_{ci} = A_{ci} L_{ii}^{-T}`, and returns

    .. math::
        C = A_{cc} - L_{ci} L_{ci}^T = A_{cc} - A_{ci} A_{ii}^{-1} A_{ic},

    then factors :math:`C` itself, so phase 33 solves :math:`A x = b` (checked to
    round-off in the tests against a separate factorization). (With ``iparm[35] = 1``
    phase 33 returns a wrong solution and can crash MKL: the partial factorization must be
    kept.)

    Parameters
    ----------
    A : sparse matrix (n, n), symmetric positive definite
    idx : array of int
        The DOFs of the Schur complement (distinct, any order).

    Attributes
    ----------
    schur : ndarray (k, k)
        :math:`C`, rows and columns in the order of ``idx`` (symmetrised).
    n, backend, factor_time : int, "pardiso", float (seconds, C included)

    Examples
    --------
    >>> A = sp.csr_matrix([[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 2.0]])
    >>> f = PardisoSchurFactor(A, [0, 2])  # doctest: +SKIP
    >>> f.schur.round(6).tolist(), f.solve([1.0, 0.0, 1.0]).round(6).tolist()  # doctest: +SKIP
    ([[1.5, -0.5], [-0.5, 1.5]], [1.0, 1.0, 1.0])
    """

    backend = "pardiso"

    def __init__(self, A, idx):
        idx = _schur_dofs(idx, A.shape[0])
        t = time.perf_counter()
        p = PardisoSession(A, 2)
        k = idx.size
        p.iparm[7] = 0  # no refinement (Cholesky, as PardisoFactor)
        p.perm[idx] = 1  # rows/columns of the Schur complement
        p.iparm[35] = 2  # Schur complement and the partial factorization, kept to solve
        x = np.zeros(k * k)
        p.call(12, np.zeros(p.n), x)  # RuntimeError PardisoError (-4) if A is not positive definite
        # dense, rows/columns in increasing order of idx
        C = x.reshape(k, k)
        if np.any(np.diff(idx) < 0):
            order = np.argsort(np.argsort(idx))
            C = C[np.ix_(order, order)]
        symmetrize(C)
        self._p = p
        self.schur = C
        self.idx = idx
        self.n = p.n
        self.factor_time = time.perf_counter() - t

    def solve(self, b):
        """Solve the full system ``A x = b``; ``b`` of shape (n,) or (n, k)."""
        return self._p.solve(b)


class SchurOrderError(RuntimeError):
    """SuperLU did not keep the Schur DOFs last with diagonal pivots."""


def node_groups(A):
    """Group number of each row of ``A``: consecutive rows with equal sparsity pattern
    in :math:`A^2` share one, so the ``dim`` DOFs of a node (numbered node-major) do.

    The pattern of :math:`A` itself does not do: the reduced stiffness drops exact
    zeros (couplings that cancel), and one component of a node then misses columns the
    others have (at 20x20x10 hex: 9,714 groups of 11,907 interior DOFs on ``A``, the
    3,969 nodes on :math:`A^2`, 0.3 s). Deterministic; a node that lost a component to
    a constraint keeps the others together. The groups only shrink the graph the
    ordering is computed on: any grouping gives a correct factor.
    """
    P = sp.csr_matrix((np.ones(A.nnz), A.indices, A.indptr), shape=A.shape)
    P = P @ P
    P.sort_indices()
    length = np.diff(P.indptr)
    row = np.repeat(np.arange(P.shape[0]), length)
    same = np.zeros(P.shape[0], dtype=bool)
    same[1:] = length[1:] == length[:-1]
    # entry p of row i against entry p - length[i] (row i - 1, of equal length)
    q = np.flatnonzero(same[row])
    differs = P.indices[q] != P.indices[q - length[row[q]]]
    same[np.unique(row[q[differs]])] = False
    return np.cumsum(~same) - 1


def _interior_order(A, idx):
    """Fill-reducing order of the DOFs not in ``idx`` when ``idx`` is eliminated last.

    SuperLU's minimum degree (MMD on :math:`A^T + A`) runs on a surrogate of the
    compressed graph: one vertex per node (:func:`node_groups`, 3x fewer vertices for
    3D elasticity, so a far cheaper ordering: TRIED.md, linear solves) and one vertex for
    all of ``idx``,
    which stands for the dense block they become at the end. Only the pattern
    matters; the values make the surrogate diagonally dominant (SPD).

    Returns
    -------
    ndarray of int : the interior DOFs, in elimination order
    """
    n = A.shape[0]
    inner = np.setdiff1d(np.arange(n), idx)
    if inner.size == 0:
        return inner
    A = sp.csr_matrix(A)
    group = np.empty(n, dtype=np.int64)
    group[inner] = node_groups(A[inner][:, inner])
    ng = group[inner].max() + 1
    group[idx] = ng
    G = sp.csr_matrix((np.ones(n), (np.arange(n), group)), shape=(n, ng + 1))
    pattern = sp.csr_matrix((np.ones(A.nnz), A.indices, A.indptr), shape=A.shape)
    Q = (G.T @ pattern @ G).tocsr()
    Q.data[:] = -1.0
    Q = Q + sp.diags(np.asarray(abs(Q).sum(axis=1)).ravel() + 1.0)
    position = spla.splu(
        Q.tocsc(),
        permc_spec="MMD_AT_PLUS_A",
        diag_pivot_thresh=0.0,
        options=dict(SymmetricMode=True),
    ).perm_c  # new position of each vertex
    return inner[np.argsort(position[group[inner]], kind="stable")]


class SuperLUSchurFactor:
    r"""One SuperLU factorization of a symmetric positive definite ``A`` with the DOFs
    ``idx`` ordered last: the dense Schur complement on ``idx`` and solves of the full
    system.

    The interior is ordered by :func:`_interior_order`, ``idx`` follows (in its own
    order), and SuperLU factors :math:`\Pi A \Pi^T = L U` keeping that order
    (``permc_spec="NATURAL"``) with diagonal pivots (symmetric mode,
    ``diag_pivot_thresh=0``). The trailing block of the factors is then the LU of the
    Schur complement, :math:`L_{cc} U_{cc} = A_{cc} - A_{ci} A_{ii}^{-1} A_{ic}`, and for
    symmetric ``A`` with diagonal pivots :math:`U = D L^T`, so

    .. math::
        C = U_{cc}^T D_{cc}^{-1} U_{cc}, \qquad D_{cc} = \operatorname{diag} U_{cc}.

    No back-substitutions and no dense inverse; the factor holds more fill than a free
    ordering (``idx`` last), yet is solved as fast (TRIED.md, linear solves).

    Parameters
    ----------
    A : sparse matrix (n, n), symmetric positive definite
    idx : array of int
        The DOFs of the Schur complement (distinct, any order).

    Attributes
    ----------
    schur : ndarray (k, k)
        :math:`C`, rows and columns in the order of ``idx`` (symmetrised).
    order : ndarray (n,) of int
        The elimination order :math:`\Pi`: interior DOFs, then ``idx``.
    n, backend, factor_time : int, "superlu", float (seconds, C included)

    Raises
    ------
    SchurOrderError
        If SuperLU moved a row or column into or out of the trailing block (a
        column permutation of its own or an off-diagonal pivot there): :math:`C` could
        not be read from :math:`U`. :func:`schur_factorization` then falls back to
        back-substitution.

    Examples
    --------
    >>> A = sp.csr_matrix([[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 2.0]])
    >>> f = SuperLUSchurFactor(A, [2, 0])
    >>> f.schur.round(6).tolist(), f.solve([1.0, 0.0, 1.0]).round(6).tolist()
    ([[1.5, -0.5], [-0.5, 1.5]], [1.0, 1.0, 1.0])
    """

    backend = "superlu"

    def __init__(self, A, idx):
        n = A.shape[0]
        idx = _schur_dofs(idx, n)
        t = time.perf_counter()
        A = sp.csr_matrix(A, dtype=float)
        order = np.concatenate([_interior_order(A, idx), idx])
        lu = spla.splu(
            A[order][:, order].tocsc(),
            permc_spec="NATURAL",
            diag_pivot_thresh=0.0,
            options=dict(SymmetricMode=True),
        )
        k = idx.size
        tail = np.arange(n - k, n)
        # SuperLU may still post-order columns or pivot off the diagonal; the trailing
        # block is the Schur complement's LU only if both left it in place
        if not np.array_equal(lu.perm_c[tail], tail):
            raise SchurOrderError("SuperLU reordered the columns of the Schur DOFs")
        if not np.array_equal(lu.perm_r[tail], tail):
            raise SchurOrderError("SuperLU took an off-diagonal pivot in the Schur block")
        U = lu.U.tocsc()[:, n - k :][n - k :, :].toarray()
        C = U.T @ (U / np.diag(U)[:, None])
        symmetrize(C)
        self._lu = lu
        self.schur = C
        self.order = order
        self.idx = idx
        self.n = n
        self.factor_time = time.perf_counter() - t

    def solve(self, b):
        """Solve the full system ``A x = b``; ``b`` of shape (n,) or (n, k)."""
        b = np.asarray(b, dtype=float)
        x = np.empty_like(b)
        x[self.order] = self._lu.solve(b[self.order])
        return x


def schur_by_backsubstitution(A, idx, factor):
    """C = ((A⁻¹)_cc)⁻¹ from len(idx) back-substitutions with ``factor`` and a dense
    Cholesky inverse (the route when SuperLU does not keep ``idx`` last)."""
    E = np.zeros((factor.n, len(idx)), order="F")
    E[idx, np.arange(len(idx))] = 1.0
    S = np.ascontiguousarray(factor.solve(E)[idx])
    symmetrize(S)
    C = sla.cho_solve(sla.cho_factor(S, overwrite_a=True, check_finite=False), np.eye(len(idx)))
    symmetrize(C)
    return C


#: PARDISO's Schur session needs at least this many interior DOFs: with 0 or 1 (a block
#: one element thick, every free DOF on the contact face) it segfaults in about half the
#: runs at 5,002 Schur DOFs (BENCHMARKS.md)
_PARDISO_INTERIOR = 2


def schur_of_small_interior(A, idx):
    """C = A_cc − A_ci A_ii⁻¹ A_ic with the interior (the DOFs not in ``idx``) factored
    dense: for an interior of a few DOFs (none: C = A_cc).

    >>> A = sp.csr_matrix([[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 2.0]])
    >>> schur_of_small_interior(A, [0, 2]).round(6).tolist()
    [[1.5, -0.5], [-0.5, 1.5]]
    """
    A = sp.csr_matrix(A)
    idx = _schur_dofs(idx, A.shape[0])
    inner = np.setdiff1d(np.arange(A.shape[0]), idx)
    C = A[idx][:, idx].toarray()
    if inner.size:
        coupling = A[inner][:, idx].toarray()
        interior = sla.cho_factor(A[inner][:, inner].toarray(), check_finite=False)
        C -= coupling.T @ sla.cho_solve(interior, coupling, check_finite=False)
    symmetrize(C)
    return C


def schur_factorization(A, idx, backend="auto"):
    r"""Factor of a symmetric positive definite ``A`` and its Schur complement on ``idx``.

    What the condensed Newton needs at setup: with PARDISO one Cholesky session,
    :class:`PardisoSchurFactor` (or, for an interior of fewer than two DOFs, a
    factorization and :func:`schur_of_small_interior`); with SuperLU one factorization
    with ``idx`` ordered last, :class:`SuperLUSchurFactor` (about one factorization
    either way). Should SuperLU not
    keep ``idx`` last (:class:`SchurOrderError`), a factor and
    :func:`schur_by_backsubstitution` (route "backsubstitution", several times slower).

    Parameters
    ----------
    A : sparse matrix (n, n), symmetric positive definite
    idx : array of int
    backend : {"auto", "pardiso", "superlu"}

    Returns
    -------
    factor : factor with ``.solve(b)`` of the full system, ``.n``, ``.backend``
    C : ndarray (k, k), symmetric, rows/columns in the order of ``idx``
    route : str, "pardiso" (one session), "small-interior", "superlu-ordered" (one
        factor) or "backsubstitution" (the fallback)

    Examples
    --------
    >>> A = sp.csr_matrix([[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 2.0]])
    >>> f, C, route = schur_factorization(A, [0, 2], backend="superlu")
    >>> route, C.round(6).tolist(), f.solve([1.0, 0.0, 1.0]).round(6).tolist()
    ('superlu-ordered', [[1.5, -0.5], [-0.5, 1.5]], [1.0, 1.0, 1.0])
    """
    if resolve_backend(backend) == "pardiso":
        if A.shape[0] - len(idx) < _PARDISO_INTERIOR:
            factor = factorize(A, symmetric=True, backend="pardiso")
            return factor, schur_of_small_interior(A, idx), "small-interior"
        factor = PardisoSchurFactor(A, idx)
        return factor, factor.schur, "pardiso"
    try:
        factor = SuperLUSchurFactor(A, idx)
        return factor, factor.schur, "superlu-ordered"
    except SchurOrderError:
        pass
    factor = factorize(A, symmetric=True, backend="superlu")
    return factor, schur_by_backsubstitution(A, idx, factor), "backsubstitution"
