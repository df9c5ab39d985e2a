"""Sparse factorizations behind one interface (fefric.solve.factorization)."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from fefric.fem import ConstrainedSystem, box_mesh, stiffness_matrix
from fefric.solve.factorization import (
    BACKENDS,
    Refactorization,
    factorize,
    pardiso_available,
    resolve_backend,
)

needs_pardiso = pytest.mark.skipif(not pardiso_available(), reason="MKL not installed")
BACKEND_PARAMS = ["superlu", pytest.param("pardiso", marks=needs_pardiso)]


def block_system(cells=(4, 4, 3), modes=("displacement",) * 3, springs=0.0):
    """Reduced stiffness of a hex block and its contact (bottom) DOFs; ``springs`` > 0
    adds springs on the contact DOFs (they hold a block whose top is not prescribed)."""
    bm = box_mesh([1.0, 1.0, 0.5], list(cells), "hex1")
    K = stiffness_matrix(bm, 1.0, 0.3)
    cs = ConstrainedSystem(K, 3, bm.loaded_nodes, modes)
    contact = cs.reduced_index((3 * bm.contact_nodes[:, None] + np.arange(3)).ravel())
    n = cs.nz
    P = sp.csr_matrix((np.full(len(contact), springs), (contact, contact)), shape=(n, n))
    return (cs.reduced_stiffness + P).tocsr(), contact


def nonsymmetric(A, seed=1):
    """A plus a small nonsymmetric perturbation, like a friction tangent."""
    n = A.shape[0]
    return (A + sp.random(n, n, density=1e-3, random_state=seed) * 0.01).tocsr()


@pytest.mark.parametrize("backend", BACKEND_PARAMS)
@pytest.mark.parametrize("symmetric", [False, True])
def test_factorize_solves_like_spsolve(backend, symmetric):
    A, _ = block_system(modes=("force", "free", "displacement"), springs=2.0)
    if not symmetric:
        A = nonsymmetric(A)
    f = factorize(A, symmetric=symmetric, backend=backend)
    assert f.n == A.shape[0] and f.backend == backend and f.factor_nonzeros > A.nnz / 2
    rng = np.random.default_rng(0)
    b = rng.normal(size=A.shape[0])
    ref = spla.spsolve(A.tocsc(), b)
    assert np.allclose(f.solve(b), ref, rtol=1e-9, atol=1e-12 * np.abs(ref).max())
    B = rng.normal(size=(A.shape[0], 3))
    X = f.solve(B)
    assert X.shape == B.shape
    assert np.abs(A @ X - B).max() <= 1e-9 * np.abs(B).max()


def test_auto_and_bad_backend():
    A = sp.csr_matrix(np.array([[2.0, 1.0], [1.0, 2.0]]))
    f = factorize(A, symmetric=True)
    assert f.backend == ("pardiso" if pardiso_available() else "superlu")
    assert resolve_backend("auto") == f.backend
    assert np.allclose(f.solve(np.array([3.0, 3.0])), [1.0, 1.0])
    assert BACKENDS == ("auto", "pardiso", "superlu")
    with pytest.raises(ValueError, match="backend must be one of"):
        factorize(A, backend="mumps")


@pytest.mark.parametrize("backend", BACKEND_PARAMS)
@pytest.mark.parametrize("symmetric", [False, True])
def test_refactorization_of_one_pattern(backend, symmetric):
    """Matrices of one pattern, factored in turn: each solve is that of its own matrix
    (PARDISO analyses the pattern once and refactors numerically)."""
    A, contact = block_system(cells=(3, 3, 2), springs=1.0)
    if not symmetric:
        A = nonsymmetric(A)
    r = Refactorization(symmetric=symmetric, backend=backend)
    rng = np.random.default_rng(4)
    b = rng.normal(size=A.shape[0])
    for scale in (1.0, 3.0, 0.5):
        M = A.copy()
        M.data = M.data * scale
        M.setdiag(M.diagonal() + scale)  # a change of the values, not of the pattern
        x = r.factor(M).solve(b)
        assert np.abs(M @ x - b).max() <= 1e-10 * np.abs(b).max()
    assert r.factorizations == 3


@needs_pardiso
def test_refactorization_refuses_another_pattern():
    A, _ = block_system(cells=(2, 2, 2), springs=1.0)
    r = Refactorization(symmetric=True, backend="pardiso")
    r.factor(A)
    B = A.tolil()
    B[0, A.shape[0] - 1] = B[A.shape[0] - 1, 0] = 1e-3  # a new entry
    with pytest.raises(ValueError, match="pattern changed"):
        r.factor(B.tocsr())
