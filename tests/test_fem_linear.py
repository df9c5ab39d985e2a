"""Linear solvers behind one interface and the contact flexibility S."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

import fefric.solve.linear as linear
from fefric.fem import ConstrainedSystem, box_mesh, stiffness_matrix
from fefric.solve.linear import (
    PardisoSchurFactor,
    SchurOrderError,
    SuperLUSchurFactor,
    contact_flexibility,
    factorize,
    pardiso_available,
    pardiso_schur_complement,
    pardiso_schur_flexibility,
    schur_complement,
    schur_factorization,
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


needs_pardiso = pytest.mark.skipif(not pardiso_available(), reason="pypardiso not installed")


def dense_schur(A, idx):
    """C = A_cc - A_ci A_ii^-1 A_ic by dense algebra."""
    A = A.toarray()
    rest = np.setdiff1d(np.arange(A.shape[0]), idx)
    return A[np.ix_(idx, idx)] - A[np.ix_(idx, rest)] @ np.linalg.solve(
        A[np.ix_(rest, rest)], A[np.ix_(rest, idx)]
    )


def _assert_solves(f, A, rng):
    """``f`` solves A x = b for one and for three right-hand sides to 1e-12, leaves b
    untouched and repeats itself."""
    n = A.shape[0]
    b = rng.normal(size=n)
    x = f.solve(b)
    assert x.shape == (n,)
    assert np.abs(A @ x - b).max() <= 1e-12 * np.abs(b).max()
    B = rng.normal(size=(n, 3))
    X = f.solve(B)
    assert X.shape == (n, 3)
    assert np.abs(A @ X - B).max() <= 1e-12 * np.abs(B).max()
    assert np.array_equal(f.solve(b), x)  # b untouched, repeatable


@needs_pardiso
def test_pardiso_schur_factor_small_spd():
    """One session: C from dense algebra, and A x = b solved for the full system."""
    rng = np.random.default_rng(3)
    n = 40
    M = sp.random(n, n, density=0.08, random_state=4)
    A = (M @ M.T + sp.identity(n)).tocsr()  # sparse SPD
    idx = rng.permutation(n)[:7]  # unsorted
    f = PardisoSchurFactor(A, idx)
    assert f.n == n and f.backend == "pardiso" and f.factor_time >= 0
    C_ref = dense_schur(A, idx)
    assert np.abs(f.schur - C_ref).max() <= 1e-12 * np.abs(C_ref).max()
    _assert_solves(f, A, rng)
    B = rng.normal(size=(n, 3))
    X = f.solve(B)
    assert np.abs(f._solve_split(B) - X).max() <= 1e-12 * np.abs(X).max()


@needs_pardiso
def test_pardiso_schur_factor_equals_separate_route_on_elasticity():
    """3D elastic block + springs: same C as iparm[35]=1, same solves as a plain factor."""
    A, contact = block_system(
        cells=(10, 10, 5), modes=("force", "free", "displacement"), springs=2.0
    )
    contact = np.random.default_rng(5).permutation(contact)
    f = PardisoSchurFactor(A, contact)
    C_old = pardiso_schur_complement(A, contact)
    assert np.abs(f.schur - C_old).max() <= 1e-12 * np.abs(C_old).max()
    assert np.array_equal(f.schur, f.schur.T)
    b = np.random.default_rng(6).normal(size=(A.shape[0], 2))
    x_old = factorize(A, symmetric=True, backend="pardiso").solve(b)
    x = f.solve(b)
    assert np.abs(x - x_old).max() <= 1e-12 * np.abs(x_old).max()
    assert np.abs(A @ x - b).max() <= 1e-12 * np.abs(b).max()


@needs_pardiso
def test_pardiso_schur_factor_rejects_bad_input():
    A = sp.csr_matrix([[1.0, 2.0], [2.0, 1.0]])  # indefinite
    with pytest.raises(RuntimeError, match="error -4"):
        PardisoSchurFactor(A, [1])
    with pytest.raises(ValueError, match=r"idx must hold distinct DOFs in \[0, 2\)"):
        PardisoSchurFactor(A, [1, 1])
    with pytest.raises(ValueError, match="distinct DOFs"):
        PardisoSchurFactor(A, [2])


@pytest.mark.parametrize("backend", BACKENDS)
def test_schur_factorization_routes_agree(backend):
    A, contact = block_system(cells=(5, 4, 3), modes=("force", "free", "displacement"), springs=2.0)
    contact = contact[::-1]
    factor, C, route = schur_factorization(A, contact, backend=backend)
    assert route == ("pardiso" if backend == "pardiso" else "superlu-ordered")
    assert factor.backend == backend and factor.n == A.shape[0]
    C_ref = dense_schur(A, contact)
    assert np.abs(C - C_ref).max() <= 1e-10 * np.abs(C_ref).max()
    b = np.random.default_rng(7).normal(size=A.shape[0])
    assert np.abs(A @ factor.solve(b) - b).max() <= 1e-10 * np.abs(b).max()
    with pytest.raises(ValueError, match="backend"):
        schur_factorization(A, contact, backend="mumps")


def test_superlu_schur_factor_small_spd():
    """C from dense algebra, and A x = b solved for the full system (1 and 3 RHS)."""
    rng = np.random.default_rng(8)
    n = 40
    M = sp.random(n, n, density=0.08, random_state=9)
    A = (M @ M.T + sp.identity(n)).tocsr()  # sparse SPD
    for k in (1, 7, n):  # one DOF, some, all (no interior)
        idx = rng.permutation(n)[:k]  # unsorted
        f = SuperLUSchurFactor(A, idx)
        assert f.n == n and f.backend == "superlu" and f.factor_time >= 0
        assert np.array_equal(np.sort(f.order), np.arange(n))
        assert np.array_equal(f.order[n - k :], idx)
        C_ref = dense_schur(A, idx) if k < n else A.toarray()[np.ix_(idx, idx)]
        assert np.abs(f.schur - C_ref).max() <= 1e-12 * np.abs(C_ref).max()
        assert np.array_equal(f.schur, f.schur.T)
        _assert_solves(f, A, rng)


def test_superlu_schur_factor_equals_backsubstitution_on_elasticity():
    """3D elastic block + springs: same C as back-substitution, same solves as splu."""
    A, contact = block_system(
        cells=(10, 10, 5), modes=("force", "free", "displacement"), springs=2.0
    )
    contact = np.random.default_rng(10).permutation(contact)
    f = SuperLUSchurFactor(A, contact)
    plain = factorize(A, symmetric=True, backend="superlu")
    C_old, _ = schur_complement(A, contact, plain, "backsubstitution")
    assert np.abs(f.schur - C_old).max() <= 1e-12 * np.abs(C_old).max()
    b = np.random.default_rng(11).normal(size=(A.shape[0], 2))
    x_old = plain.solve(b)
    x = f.solve(b)
    assert np.abs(x - x_old).max() <= 1e-12 * np.abs(x_old).max()
    assert np.abs(A @ x - b).max() <= 1e-12 * np.abs(b).max()


def test_node_groups_are_the_nodes():
    """3 DOFs per node on a path of 5 nodes: one group per node, also when an exact
    zero has been dropped from one component's row."""
    path = sp.diags([1.0, 1.0, 1.0], [-1, 0, 1], shape=(5, 5))
    A = sp.kron(path, np.ones((3, 3)), format="lil")
    nodes = np.repeat(np.arange(5), 3).tolist()
    assert linear._node_groups(A.tocsr()).tolist() == nodes
    A[4, 0] = A[0, 4] = 0.0  # a coupling that cancelled: dropped from A
    A = A.tocsr()
    assert np.diff(A.indptr)[:6].tolist() == [5, 6, 6, 9, 8, 9]  # A alone splits nodes
    assert linear._node_groups(A).tolist() == nodes


def test_superlu_schur_order_error_and_fallback(monkeypatch):
    """A row exchange in the Schur block is refused; schur_factorization falls back."""
    A = sp.csr_matrix([[1.0, 2.0], [2.0, 5.0]])  # SPD; partial pivoting swaps the rows
    with pytest.raises(SchurOrderError, match="off-diagonal pivot in the Schur block"):
        SuperLUSchurFactor(A, [1], pivot_threshold=1.0)
    forced = lambda A, idx: SuperLUSchurFactor(A, idx, pivot_threshold=1.0)  # noqa: E731
    monkeypatch.setattr(linear, "SuperLUSchurFactor", forced)
    factor, C, route = schur_factorization(A, [1], backend="superlu")
    assert route == "backsubstitution" and factor.backend == "superlu"
    assert np.allclose(C, [[1.0]], rtol=1e-12)  # 5 - 2 * 2 / 1
    assert np.allclose(A @ factor.solve([1.0, 1.0]), [1.0, 1.0], rtol=1e-12)


def test_superlu_schur_factor_rejects_bad_input():
    A = sp.csr_matrix([[2.0, 1.0], [1.0, 2.0]])
    with pytest.raises(ValueError, match=r"idx must hold distinct DOFs in \[0, 2\)"):
        SuperLUSchurFactor(A, [1, 1])
    with pytest.raises(ValueError, match="distinct DOFs"):
        SuperLUSchurFactor(A, [])
