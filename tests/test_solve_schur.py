"""The Schur complement on the contact DOFs with a factor of the whole system
(fefric.solve.schur), against dense algebra."""

import numpy as np
import pytest
import scipy.sparse as sp
from test_solve_factorization import BACKEND_PARAMS, block_system, needs_pardiso

import fefric.solve.schur as schur
from fefric.solve.factorization import factorize
from fefric.solve.schur import (
    PardisoSchurFactor,
    SchurOrderError,
    SuperLUSchurFactor,
    schur_by_backsubstitution,
    schur_factorization,
)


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


def _sparse_spd(n, seed):
    M = sp.random(n, n, density=0.08, random_state=seed)
    return (M @ M.T + sp.identity(n)).tocsr()


@needs_pardiso
def test_pardiso_schur_factor_small_spd():
    """One session: C from dense algebra, and A x = b solved for the full system."""
    rng = np.random.default_rng(3)
    A = _sparse_spd(40, 4)
    idx = rng.permutation(40)[:7]  # unsorted
    f = PardisoSchurFactor(A, idx)
    assert f.n == 40 and f.backend == "pardiso" and f.factor_time >= 0
    C_ref = dense_schur(A, idx)
    assert np.abs(f.schur - C_ref).max() <= 1e-12 * np.abs(C_ref).max()
    assert np.array_equal(f.schur, f.schur.T)
    _assert_solves(f, A, rng)


@needs_pardiso
def test_pardiso_schur_factor_rejects_bad_input():
    A = sp.csr_matrix([[1.0, 2.0], [2.0, 1.0]])  # indefinite
    with pytest.raises(RuntimeError, match="error -4"):
        PardisoSchurFactor(A, [1])
    with pytest.raises(ValueError, match=r"idx must hold distinct DOFs in \[0, 2\)"):
        PardisoSchurFactor(A, [1, 1])
    with pytest.raises(ValueError, match="distinct DOFs"):
        PardisoSchurFactor(A, [2])


def test_superlu_schur_factor_small_spd():
    """C from dense algebra, and A x = b solved for the full system (1 and 3 RHS)."""
    rng = np.random.default_rng(8)
    n = 40
    A = _sparse_spd(n, 9)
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


@pytest.mark.parametrize("backend", BACKEND_PARAMS)
def test_schur_factorization_on_elasticity(backend):
    """3D elastic block + springs: C as by back-substitution and by dense algebra, and
    the factor solves the whole system."""
    A, contact = block_system(cells=(6, 5, 3), modes=("force", "free", "displacement"), springs=2.0)
    contact = np.random.default_rng(5).permutation(contact)
    factor, C, route = schur_factorization(A, contact, backend=backend)
    assert route == ("pardiso" if backend == "pardiso" else "superlu-ordered")
    assert factor.backend == backend and factor.n == A.shape[0]
    C_ref = dense_schur(A, contact)
    assert np.abs(C - C_ref).max() <= 1e-10 * np.abs(C_ref).max()
    C_back = schur_by_backsubstitution(A, contact, factorize(A, True, "superlu"))
    assert np.abs(C - C_back).max() <= 1e-12 * np.abs(C_back).max()
    b = np.random.default_rng(7).normal(size=(A.shape[0], 2))
    assert np.abs(A @ factor.solve(b) - b).max() <= 1e-10 * np.abs(b).max()
    with pytest.raises(ValueError, match="backend"):
        schur_factorization(A, contact, backend="mumps")


def test_node_groups_are_the_nodes():
    """3 DOFs per node on a path of 5 nodes: one group per node, also when an exact
    zero has been dropped from one component's row."""
    path = sp.diags([1.0, 1.0, 1.0], [-1, 0, 1], shape=(5, 5))
    A = sp.kron(path, np.ones((3, 3)), format="lil")
    nodes = np.repeat(np.arange(5), 3).tolist()
    assert schur.node_groups(A.tocsr()).tolist() == nodes
    A[4, 0] = A[0, 4] = 0.0  # a coupling that cancelled: dropped from A
    A = A.tocsr()
    assert np.diff(A.indptr)[:6].tolist() == [5, 6, 6, 9, 8, 9]  # A alone splits nodes
    assert schur.node_groups(A).tolist() == nodes


def test_superlu_schur_order_error_and_fallback(monkeypatch):
    """A row exchange in the Schur block is refused; schur_factorization falls back to
    back-substitution. (SuperLU with partial pivoting swaps the rows of this SPD matrix.)"""
    A = sp.csr_matrix([[1.0, 2.0], [2.0, 5.0]])
    splu = schur.spla.splu

    def partial_pivoting(*args, **kwargs):
        return splu(*args, **{**kwargs, "diag_pivot_thresh": 1.0})

    monkeypatch.setattr(schur.spla, "splu", partial_pivoting)
    with pytest.raises(SchurOrderError, match="off-diagonal pivot in the Schur block"):
        SuperLUSchurFactor(A, [1])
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


def _strip(cells=(60, 1)):
    """K̄ + springs of a 2D block one element thick (the top prescribed: every free DOF
    is on the contact face) and its contact DOFs."""
    from fefric.fem import ConstrainedSystem, box_mesh, stiffness_matrix

    block = box_mesh([2.0, 0.05], list(cells), "quad1")
    system = ConstrainedSystem(
        stiffness_matrix(block, 1.0, 0.3), 2, block.loaded_nodes, ["displacement"] * 2
    )
    contact = system.reduced_index((2 * block.contact_nodes[:, None] + np.arange(2)).ravel())
    A = system.reduced_stiffness
    springs = sp.csr_matrix((np.ones(contact.size), (contact, contact)), shape=A.shape)
    return (A + springs).tocsr(), contact


@needs_pardiso
@pytest.mark.parametrize("interior", [0, 1])
def test_an_interior_of_fewer_than_two_dofs_takes_no_pardiso_session(interior):
    """A block one element thick (the whole system on the contact face) or one more DOF:
    PARDISO's Schur session would segfault in about half the runs at 5,002 Schur DOFs;
    the Schur complement is then the dense algebra of the few interior DOFs, and the
    factor a plain one."""
    A, contact = _strip()
    idx = contact[interior:]
    factor, C, route = schur_factorization(A, idx, backend="pardiso")
    assert route == "small-interior" and A.shape[0] - idx.size == interior
    np.testing.assert_allclose(C, dense_schur(A, idx), rtol=0, atol=1e-12 * np.abs(C).max())
    _assert_solves(factor, A, np.random.default_rng(interior))


@pytest.mark.slow
def test_a_block_one_element_thick_runs_on_the_condensed_path(tmp_path):
    """The 2D box of 2,500 × 1 cells pressed in two steps on the condensed path, in its
    own process (a segfault is an exit status): it ends, and its forces are the sparse
    path's."""
    import subprocess
    import sys

    forces = {}
    for path in ("condensed", "sparse"):
        scene = tmp_path / f"{path}.toml"
        scene.write_text(
            '[mesh]\nbox = [2.0, 0.5]\ncells = [2500, 1]\nelement = "quad1"\n'
            "[plane]\npoint = [0.0, 0.0]\nnormal = [0.0, 1.0]\n"
            f'[solver]\nlinear = "{path}"\n'
            "[[load]]\nsteps = 2\ndisplacement = [0.0, -0.01]\n"
        )
        out = tmp_path / path
        proc = subprocess.run(
            [sys.executable, "-m", "fefric", "run", str(scene), "--out", str(out), "--quiet"],
            capture_output=True,
            text=True,
            timeout=600,
        )
        assert proc.returncode == 0, proc.stderr
        rows = np.genfromtxt(out / "history.csv", delimiter=",", names=True)
        forces[path] = np.array([rows["Fx"][-1], rows["Fy"][-1]])
    np.testing.assert_allclose(forces["condensed"], forces["sparse"], rtol=1e-8)
