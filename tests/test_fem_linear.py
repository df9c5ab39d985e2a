"""Linear solvers behind one interface and the contact flexibility S."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from fefric.fem import ConstrainedSystem, box_mesh, stiffness_matrix
from fefric.solve.linear import (
    contact_flexibility,
    factorize,
    pardiso_available,
    pardiso_schur_flexibility,
)

BACKENDS = [
    "superlu",
    pytest.param(
        "pardiso",
        marks=pytest.mark.skipif(not pardiso_available(), reason="pypardiso not installed"),
    ),
]


def block_system(cells=(4, 4, 3), modes=("displacement",) * 3, springs=0.0):
    """Reduced stiffness of a hex block and its contact (bottom) DOFs.

    ``springs`` > 0 adds penalty springs on the contact DOFs (they hold the block when
    the top has "force" or "free" components).
    """
    bm = box_mesh([1.0, 1.0, 0.5], list(cells), "hex1")
    K = stiffness_matrix(bm, 1.0, 0.3)
    cs = ConstrainedSystem(K, 3, bm.loaded_nodes, modes)
    contact = cs.reduced_index((3 * bm.contact_nodes[:, None] + np.arange(3)).ravel())
    n = cs.nz
    P = sp.csr_matrix((np.full(len(contact), springs), (contact, contact)), shape=(n, n))
    return (cs.reduced_stiffness + P).tocsr(), contact


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("symmetric", [False, True])
def test_factorize_solves_like_spsolve(backend, symmetric):
    A, _ = block_system(modes=("force", "free", "displacement"), springs=2.0)
    rng = np.random.default_rng(0)
    if not symmetric:  # a nonsymmetric perturbation, like a contact tangent
        A = (A + sp.random(A.shape[0], A.shape[0], density=1e-3, random_state=1) * 0.01).tocsr()
    f = factorize(A, symmetric=symmetric, backend=backend)
    assert f.n == A.shape[0] and f.backend == backend and f.factor_time >= 0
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
    assert np.allclose(f.solve(np.array([3.0, 3.0])), [1.0, 1.0])
    with pytest.raises(ValueError, match="backend"):
        factorize(A, backend="mumps")


@pytest.mark.parametrize("backend", BACKENDS)
def test_contact_flexibility_is_inverse_block(backend):
    A, contact = block_system(cells=(3, 3, 2))
    S = contact_flexibility(factorize(A, symmetric=True, backend=backend), contact)
    ref = np.linalg.inv(A.toarray())[np.ix_(contact, contact)]
    assert np.abs(S - ref).max() <= 1e-10 * np.abs(ref).max()
    assert np.allclose(S, S.T, rtol=0, atol=1e-12 * np.abs(S).max())
    assert np.linalg.eigvalsh(0.5 * (S + S.T)).min() > 0


@pytest.mark.skipif(not pardiso_available(), reason="pypardiso not installed")
@pytest.mark.parametrize("symmetric", [True, False])
def test_pardiso_schur_equals_back_substitution(symmetric):
    A, contact = block_system(cells=(6, 5, 3), modes=("force", "free", "displacement"), springs=2.0)
    rng = np.random.default_rng(2)
    contact = rng.permutation(contact)  # any order of the contact DOFs
    S_ref = contact_flexibility(factorize(A, symmetric=True, backend="superlu"), contact)
    S = pardiso_schur_flexibility(A, contact, symmetric=symmetric)
    assert np.abs(S - S_ref).max() <= 1e-10 * np.abs(S_ref).max()


def test_condensed_contact_solve_equals_full():
    """u_c = u_c0 + S f_c with a linear contact spring f_c = -k u_c: same as full solve."""
    A, contact = block_system(cells=(3, 3, 2), modes=("force", "free", "force"), springs=0.1)
    n = A.shape[0]
    b = np.zeros(n)
    b[-2:] = [0.3, -1.0]  # dead loads on the masters
    k = 50.0
    full = sp.csr_matrix((np.full(len(contact), k), (contact, contact)), shape=(n, n))
    z_ref = spla.spsolve((A + full).tocsc(), b)
    fac = factorize(A, symmetric=True, backend="superlu")
    S = contact_flexibility(fac, contact)
    z0 = fac.solve(b)
    uc = np.linalg.solve(np.eye(len(contact)) + k * S, z0[contact])  # (I - S df/du) uc = uc0
    fc = np.zeros(n)
    fc[contact] = -k * uc
    z = fac.solve(b + fc)
    assert np.abs(z - z_ref).max() <= 1e-10 * np.abs(z_ref).max()
