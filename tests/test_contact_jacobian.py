"""Solves with the Newton Jacobian J = A + P K_c Pᵀ: a kept factorization as GMRES
preconditioner, for a dense A (the condensed path's H) and a sparse one (K̄)."""

import numpy as np
import pytest
import scipy.sparse as sp
from test_solve_factorization import BACKEND_PARAMS, block_system

from fefric.solve.contact_jacobian import ContactJacobian, DenseBase, SparseBase

NC, DIM = 60, 3


def _system(seed=0):
    rng = np.random.default_rng(seed)
    n = NC * DIM
    a = rng.standard_normal((n, n))
    schur = a @ a.T + n * np.eye(n)  # SPD, as the elastic Schur complement
    blocks = rng.standard_normal((NC, DIM, DIM)) * 5.0  # nonsymmetric contact blocks
    return schur, blocks, rng


def _dense(schur, blocks):
    jac = schur.copy()
    for i in range(NC):
        jac[i * DIM : (i + 1) * DIM, i * DIM : (i + 1) * DIM] += blocks[i]
    return jac


@pytest.mark.parametrize("changed", [1, 2, NC])
def test_gmres_with_the_old_lu_solves_the_new_jacobian(changed):
    schur, blocks, rng = _system()
    solver = ContactJacobian(DenseBase(schur, DIM), max_krylov=3 * changed + 2)
    b = rng.standard_normal(NC * DIM)
    solver.solve(blocks, b)  # factorizes J₀
    new = blocks.copy()
    new[:changed] += 0.5 * rng.standard_normal((changed, DIM, DIM))
    x = solver.solve(new, b)
    jac = _dense(schur, new)
    assert np.linalg.norm(jac @ x - b) <= 1e-12 * np.linalg.norm(b)
    np.testing.assert_allclose(x, np.linalg.solve(jac, b), rtol=1e-10, atol=0)
    assert solver.stats["factorizations"] == 1  # no refactorization was needed
    if changed <= 2:  # J₀⁻¹J − I has rank 3·changed: GMRES is exact after as many steps
        assert solver.stats["krylov"] <= 3 * changed + 1


def test_far_jacobian_is_refactorized_and_exact():
    schur, blocks, rng = _system(1)
    solver = ContactJacobian(DenseBase(schur, DIM), max_krylov=2)
    b = rng.standard_normal(NC * DIM)
    solver.solve(blocks, b)
    new = blocks + 50.0 * rng.standard_normal(blocks.shape)  # every node, far
    x = solver.solve(new, b)
    assert solver.stats["factorizations"] == 2
    jac = _dense(schur, new)
    assert np.linalg.norm(jac @ x - b) <= 1e-12 * np.linalg.norm(b)
    # the same blocks again: the new LU, no Krylov iteration
    krylov = solver.stats["krylov"]
    np.testing.assert_allclose(solver.solve(new, 2.0 * b), 2.0 * x, rtol=1e-12)
    assert solver.stats["krylov"] == krylov


def test_without_reuse_every_solve_factorizes():
    schur, blocks, rng = _system(2)
    solver = ContactJacobian(DenseBase(schur, DIM), reuse=False)
    b = rng.standard_normal(NC * DIM)
    for k in range(3):
        x = solver.solve(blocks * (1.0 + k), b)
        np.testing.assert_allclose(_dense(schur, blocks * (1.0 + k)) @ x, b, rtol=1e-10, atol=1e-12)
    assert solver.stats == {"factorizations": 3, "solves": 3, "krylov": 0}


def test_lu_that_paid_for_itself_is_refreshed():
    """After ``refresh`` Krylov iterations with one LU the next solve refactorizes at its
    own J (exact, no Krylov iteration); a reference restored in a new solver gives the
    same solutions bit for bit."""
    schur, blocks, rng = _system(3)
    solver = ContactJacobian(DenseBase(schur, DIM), refresh=4)
    b = rng.standard_normal(NC * DIM)
    solver.solve(blocks, b)
    drift = [blocks + 0.05 * k * rng.standard_normal(blocks.shape) for k in range(1, 6)]
    for new in drift[:3]:
        x = solver.solve(new, b)
        assert np.linalg.norm(_dense(schur, new) @ x - b) <= 1e-11 * np.linalg.norm(b)
    assert solver.stats["factorizations"] >= 2  # 3 drifting solves need > 4 iterations
    reference = solver.reference()
    twin = ContactJacobian(DenseBase(schur, DIM), refresh=4)
    twin.restore(*reference)
    for new in drift[3:]:
        np.testing.assert_array_equal(twin.solve(new, b), solver.solve(new, b))
    # once the iterations with one LU reach ``refresh``, a solve factorizes and is exact
    solver._krylov_since = solver.refresh
    before = solver.stats["factorizations"], solver.stats["krylov"]
    x = solver.solve(drift[0], b)
    assert (solver.stats["factorizations"], solver.stats["krylov"]) == (before[0] + 1, before[1])
    np.testing.assert_allclose(_dense(schur, drift[0]) @ x, b, rtol=0, atol=1e-12 * np.abs(b).max())


def test_symmetric_positive_definite_jacobian_by_cholesky():
    """Frictionless blocks (symmetric, positive): the dense J is factored by Cholesky and
    solved exactly."""
    schur, _, rng = _system(4)
    blocks = np.abs(rng.standard_normal((NC, 1, 1))) * np.eye(DIM)
    solver = ContactJacobian(DenseBase(schur, DIM, symmetric=True))
    b = rng.standard_normal(NC * DIM)
    x = solver.solve(blocks, b)
    assert solver.base.factor(blocks).cholesky
    np.testing.assert_allclose(_dense(schur, blocks) @ x, b, rtol=0, atol=1e-12 * np.abs(b).max())


def test_default_rules_scale_with_the_cost_of_a_factorization():
    """At the 1,323 contact DOFs where they were measured: 32 Krylov iterations before a
    refactorization and n/16 = 82 to pay for one; larger systems afford more."""
    small = ContactJacobian(DenseBase(np.eye(1323), 3))
    assert (small.max_krylov, small.refresh) == (32, 82)
    large = ContactJacobian(DenseBase(np.eye(6000), 3))
    assert large.max_krylov > 32 and large.refresh == 6000 // 16


@pytest.mark.parametrize("backend", BACKEND_PARAMS)
@pytest.mark.parametrize("symmetric", [False, True])
def test_sparse_jacobian_with_a_kept_factorization(backend, symmetric):
    """J = K̄ + P K_c Pᵀ on the contact DOFs of an elastic block: exact with a fresh
    factorization, to the tolerance by GMRES after a few blocks changed, and the same
    solution as a sparse direct solve of the assembled J."""
    import scipy.sparse.linalg as spla

    A, contact = block_system(cells=(4, 4, 2))
    index = contact.reshape(-1, 3)
    nc = index.shape[0]
    rng = np.random.default_rng(9)
    blocks = rng.standard_normal((nc, 3, 3)) * 0.1
    blocks = blocks @ blocks.transpose(0, 2, 1) + np.eye(3) if symmetric else blocks + 2 * np.eye(3)
    solver = ContactJacobian(SparseBase(A, index, symmetric, backend))
    b = rng.standard_normal(A.shape[0])

    def assembled(k):
        rows = np.broadcast_to(index[:, :, None], k.shape).ravel()
        cols = np.broadcast_to(index[:, None, :], k.shape).ravel()
        return (A + sp.csr_matrix((k.ravel(), (rows, cols)), shape=A.shape)).tocsc()

    x = solver.solve(blocks, b)
    assert np.linalg.norm(assembled(blocks) @ x - b) <= 1e-10 * np.linalg.norm(b)
    new = blocks.copy()
    new[:2] *= 1.5  # two nodes change
    x = solver.solve(new, b)
    assert solver.stats["factorizations"] == 1 and solver.stats["krylov"] >= 1
    np.testing.assert_allclose(x, spla.spsolve(assembled(new), b), rtol=1e-9, atol=1e-14)
