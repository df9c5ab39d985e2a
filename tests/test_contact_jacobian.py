"""Solves with the Newton Jacobian J = A + P K_c Pᵀ: a kept factorization updated by the
rows that changed (Woodbury), GMRES for the rows that moved a little, for a dense A (the
condensed path's H, here the Schur complement of an elastic block on its bottom face)
and a sparse one (K̄).

The contact blocks are those of the laws (``fefric.contact.nodes``): open 0, stick
A (ε_N n nᵀ + ε_T R_Tᵀ R_T), slip A (ε_N n nᵀ + R_Tᵀ (c e⊥ e⊥ᵀ R_T − μ ε_N ê nᵀ)) with
ê the slip direction in the plane, e⊥ its normal and c ∈ (0, ε_T)."""

import zlib

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from test_solve_factorization import BACKEND_PARAMS, block_system

from fefric.solve.contact_jacobian import ContactJacobian
from fefric.solve.jacobian_bases import DenseBase, SparseBase
from fefric.solve.schur import schur_factorization

DIM = 3
NORMAL = np.array([0.0, 0.0, 1.0])
TANGENTS = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
MU = 0.3


def _elastic(cells=(6, 6, 3)):
    """(K̄ + springs, contact DOFs (nc, 3), dense Schur complement H on them)."""
    A, contact = block_system(cells=cells, springs=1.0)
    _, schur, _ = schur_factorization(A, contact, backend="superlu")
    return A, contact.reshape(-1, DIM), schur


def _stick(penalty):
    return penalty * (np.outer(NORMAL, NORMAL) + TANGENTS.T @ TANGENTS)


def _slip(penalty, angle, share=0.4, tangents=TANGENTS, normal=NORMAL):
    """A slipping node's block: slip direction at ``angle`` in the plane, transverse
    stiffness ``share`` of the stick one."""
    e = np.array([np.cos(angle), np.sin(angle)])
    transverse = np.array([-e[1], e[0]])
    dtraction = share * penalty * np.outer(transverse, transverse) @ tangents
    dtraction -= MU * penalty * np.outer(e, normal)
    return penalty * np.outer(normal, normal) + tangents.T @ dtraction


def _blocks(states, penalty, rng, area=None):
    """Blocks of nodes in ``states`` ("open", "stick", "slip"), nodal areas ``area``
    (default: the node number's own in [0.5, 1]), slip directions at random."""
    area = _areas(len(states)) if area is None else area
    out = np.zeros((len(states), DIM, DIM))
    for i, state in enumerate(states):
        if state == "stick":
            out[i] = area[i] * _stick(penalty)
        elif state == "slip":
            out[i] = area[i] * _slip(penalty, rng.uniform(0, 2 * np.pi))
    return out


def _areas(nc):
    return 0.5 + 0.5 * np.cos(np.arange(nc)) ** 2


def _dense(schur, blocks):
    jac = schur.copy()
    for i, block in enumerate(blocks):
        jac[i * DIM : (i + 1) * DIM, i * DIM : (i + 1) * DIM] += block
    return jac


def _start(schur, rng, penalty=100.0):
    """A mixed contact state (a quarter open, the rest stick or slip) and its solver,
    factored at it."""
    nc = schur.shape[0] // DIM
    states = rng.choice(["open", "stick", "slip"], nc, p=[0.25, 0.35, 0.4])
    blocks = _blocks(states, penalty, rng)
    return states, blocks


#: (from, to, rows changed per node): the normal row changes only when a node opens or
#: closes
TRANSITIONS = [
    ("open", "stick", 3),
    ("stick", "open", 3),
    ("open", "slip", 3),
    ("slip", "open", 3),
    ("stick", "slip", 2),
    ("slip", "stick", 2),
    ("slip", "slip", 2),  # the slip direction turns
]


@pytest.mark.parametrize(("old", "new", "rows"), TRANSITIONS)
def test_updated_factorization_matches_a_fresh_one(old, new, rows):
    """Nodes that change status: the update by their rows solves J exactly (1e-10 of a
    fresh factorization's solution), with the rows the laws change and no new
    factorization or Krylov iteration."""
    rng = np.random.default_rng(zlib.crc32(f"{old}-{new}".encode()))  # not hash(): salted
    _, _, schur = _elastic()
    states, blocks = _start(schur, rng)
    solver = ContactJacobian(DenseBase(schur, DIM), row_change=0.0)
    b = rng.standard_normal(schur.shape[0])
    solver.solve(blocks, b)
    moved = np.flatnonzero(states == old)[:5]
    states[moved] = new
    changed = blocks.copy()
    changed[moved] = _blocks(states[moved], 100.0, rng, _areas(len(states))[moved])
    x = solver.solve(changed, b)
    np.testing.assert_allclose(x, np.linalg.solve(_dense(schur, changed), b), rtol=1e-10, atol=0)
    assert moved.size == 5
    assert solver.stats == {"factorizations": 1, "solves": 2, "krylov": 0, "rows": rows * 5}


@pytest.mark.parametrize("penalty", [1e2, 1e8])
def test_many_changes_with_gmres_for_the_small_ones(penalty):
    """Two nodes of every kind of change, and every other slipping node's block moved by
    1 %: the large changes go into the update, GMRES takes the small ones, and the
    solution is that of J: to 1e-10 at the default penalty (100 E/h), and at a stiff one
    (1e8: cond(J) ≈ 1e8), where taking ε out of J₀ for a node that opens or slips
    cancels all but 1e-8 of a row, as good as a fresh factorization's (which it is)."""
    rng = np.random.default_rng(7)
    _, _, schur = _elastic(cells=(10, 10, 4))  # 14 nodes of 121 change: an update
    states, blocks = _start(schur, rng, penalty)
    solver = ContactJacobian(DenseBase(schur, DIM))
    b = rng.standard_normal(schur.shape[0])
    solver.solve(blocks, b)
    changed = blocks * np.where(states == "slip", 1.01, 1.0)[:, None, None]
    untouched = np.ones(len(states), dtype=bool)
    for old, new, _ in TRANSITIONS:
        moved = np.flatnonzero((states == old) & untouched)[:2]
        untouched[moved] = False
        states[moved] = new
        changed[moved] = _blocks(states[moved], penalty, rng, _areas(len(states))[moved])
    x = solver.solve(changed, b)
    reference = np.linalg.solve(_dense(schur, changed), b)
    error = np.linalg.norm(x - reference) / np.linalg.norm(reference)
    if penalty == 1e2:
        assert error <= 1e-10
        assert solver.stats["factorizations"] == 1 and solver.stats["krylov"] >= 1
        assert 2 * 14 <= solver.stats["rows"] <= 3 * 14  # the 14 nodes that changed status
    else:
        assert error <= 1e-7
        assert solver.stats["factorizations"] == 2  # the update was not accurate


def test_a_far_jacobian_is_factored_afresh():
    """Every node changes status: updating would cost more than a factorization, so J is
    factored at its own blocks (exact, no rows, no Krylov iteration)."""
    rng = np.random.default_rng(3)
    _, _, schur = _elastic()
    _, blocks = _start(schur, rng)
    solver = ContactJacobian(DenseBase(schur, DIM))
    b = rng.standard_normal(schur.shape[0])
    solver.solve(blocks, b)
    nc = blocks.shape[0]
    far = _blocks(np.full(nc, "slip"), 100.0, rng)
    x = solver.solve(far, b)
    assert solver.stats == {"factorizations": 2, "solves": 2, "krylov": 0, "rows": 0}
    np.testing.assert_allclose(_dense(schur, far) @ x, b, rtol=0, atol=1e-12 * np.abs(b).max())


def test_a_state_seen_before_takes_its_kept_factorization():
    """Back to the blocks of an earlier factorization (the all-stick start of every load
    step): no new factorization, the kept one solves exactly."""
    rng = np.random.default_rng(4)
    _, _, schur = _elastic()
    nc = schur.shape[0] // DIM
    stick = _blocks(np.full(nc, "stick"), 100.0, rng)
    slip = _blocks(np.full(nc, "slip"), 100.0, rng)
    solver = ContactJacobian(DenseBase(schur, DIM))
    b = rng.standard_normal(schur.shape[0])
    for blocks in (stick, slip, stick, slip):
        x = solver.solve(blocks, b)
        np.testing.assert_allclose(x, np.linalg.solve(_dense(schur, blocks), b), rtol=1e-12)
    assert solver.stats["factorizations"] == 2 and solver.stats["krylov"] == 0


def test_without_reuse_every_solve_factorizes():
    rng = np.random.default_rng(2)
    _, _, schur = _elastic()
    _, blocks = _start(schur, rng)
    solver = ContactJacobian(DenseBase(schur, DIM), reuse=False)
    b = rng.standard_normal(schur.shape[0])
    for k in range(3):
        x = solver.solve(blocks * (1.0 + k), b)
        jac = _dense(schur, blocks * (1.0 + k))
        np.testing.assert_allclose(jac @ x, b, rtol=0, atol=1e-11 * np.abs(b).max())
    assert solver.stats == {"factorizations": 3, "solves": 3, "krylov": 0, "rows": 0}
    assert solver.warm_state() == {}


def test_a_restored_solver_repeats_the_corrections_bit_for_bit():
    """The warm state (the kept factorizations' blocks, update rows, costs and uses)
    restored in a new solver gives the same solutions as the original, bit for bit."""
    rng = np.random.default_rng(5)
    _, _, schur = _elastic()
    states, blocks = _start(schur, rng)
    solver = ContactJacobian(DenseBase(schur, DIM))
    b = rng.standard_normal(schur.shape[0])
    sequence = []
    for _ in range(6):  # drifting slip blocks, a few status changes per solve
        blocks = blocks * np.where(states == "slip", 1.03, 1.0)[:, None, None]
        moved = rng.choice(blocks.shape[0], 2, replace=False)
        states[moved] = "stick"
        blocks[moved] = _blocks(states[moved], 100.0, rng, _areas(len(states))[moved])
        sequence.append(blocks.copy())
    for blocks in sequence[:3]:
        solver.solve(blocks, b)
    assert solver.stats["rows"] > 0
    twin = ContactJacobian(DenseBase(schur, DIM))
    twin.restore(solver.warm_state())
    for blocks in sequence[3:]:
        np.testing.assert_array_equal(twin.solve(blocks, b), solver.solve(blocks, b))


def test_a_checkpoint_of_one_kept_factorization_is_restored():
    """A checkpoint of an earlier version (``jacobian_blocks`` of one J₀, no rows): the
    solver factors J₀ at them, and a solve at the same blocks needs nothing else."""
    rng = np.random.default_rng(10)
    _, _, schur = _elastic()
    _, blocks = _start(schur, rng)
    solver = ContactJacobian(DenseBase(schur, DIM))
    solver.restore({"jacobian_blocks": blocks, "jacobian_krylov": np.array(3)})
    b = rng.standard_normal(schur.shape[0])
    np.testing.assert_allclose(solver.solve(blocks, b), np.linalg.solve(_dense(schur, blocks), b))
    assert solver.stats["factorizations"] == 1 and solver.stats["krylov"] == 0


def test_symmetric_positive_definite_jacobian_by_cholesky():
    """Frictionless blocks (symmetric, positive): the dense J is factored by Cholesky and
    solved exactly; a node that opens is an update of its rows."""
    rng = np.random.default_rng(6)
    _, _, schur = _elastic()
    nc = schur.shape[0] // DIM
    blocks = 100.0 * rng.uniform(0.5, 1.0, nc)[:, None, None] * np.outer(NORMAL, NORMAL)
    solver = ContactJacobian(DenseBase(schur, DIM, symmetric=True), row_change=0.0)
    b = rng.standard_normal(schur.shape[0])
    x = solver.solve(blocks, b)
    assert solver.base.factor(blocks).cholesky
    np.testing.assert_allclose(_dense(schur, blocks) @ x, b, rtol=0, atol=1e-12 * np.abs(b).max())
    blocks[:4] = 0.0
    x = solver.solve(blocks, b)
    np.testing.assert_allclose(x, np.linalg.solve(_dense(schur, blocks), b), rtol=1e-10)
    assert solver.stats["factorizations"] == 1 and solver.stats["rows"] == 4  # normal rows


def test_a_tilted_plane_changes_every_row_of_a_slipping_node():
    """With a plane normal to no axis the tangential rows of a node are combinations of
    all three global rows: a turn of the slip direction is then a 3-row update, still
    exact."""
    rng = np.random.default_rng(8)
    _, _, schur = _elastic()
    nc = schur.shape[0] // DIM
    normal = np.array([0.3, -0.2, 1.0]) / np.linalg.norm([0.3, -0.2, 1.0])
    t1 = np.array([1.0, 0.0, 0.0]) - normal[0] * normal
    t1 /= np.linalg.norm(t1)
    tangents = np.array([t1, np.cross(normal, t1)])
    blocks = np.stack([_slip(100.0, a, 0.4, tangents, normal) for a in rng.uniform(0, 6, nc)])
    solver = ContactJacobian(DenseBase(schur, DIM), row_change=0.0)
    b = rng.standard_normal(schur.shape[0])
    solver.solve(blocks, b)
    blocks[:3] = [_slip(100.0, a, 0.4, tangents, normal) for a in (0.1, 1.0, 2.0)]
    x = solver.solve(blocks, b)
    np.testing.assert_allclose(x, np.linalg.solve(_dense(schur, blocks), b), rtol=1e-10)
    assert solver.stats["rows"] == 9


@pytest.mark.parametrize("backend", BACKEND_PARAMS)
@pytest.mark.parametrize("symmetric", [False, True])
def test_sparse_jacobian_with_an_updated_factorization(backend, symmetric):
    """J = K̄ + P K_c Pᵀ on the contact DOFs of an elastic block: a fresh factorization,
    then an update by the rows of nodes that changed status, each the solution of a
    sparse direct solve of the assembled J."""
    A, index, _ = _elastic(cells=(4, 4, 2))
    nc = index.shape[0]
    rng = np.random.default_rng(9)
    states = np.array(["stick"] * nc) if symmetric else rng.choice(["stick", "slip"], nc)
    blocks = _blocks(states, 100.0, rng)
    if symmetric:
        blocks = 100.0 * np.ones((nc, 1, 1)) * np.outer(NORMAL, NORMAL)
    solver = ContactJacobian(SparseBase(A, index, symmetric, backend), row_change=0.0)
    b = rng.standard_normal(A.shape[0])

    def assembled(k):
        rows = np.broadcast_to(index[:, :, None], k.shape).ravel()
        cols = np.broadcast_to(index[:, None, :], k.shape).ravel()
        return (A + sp.csr_matrix((k.ravel(), (rows, cols)), shape=A.shape)).tocsc()

    x = solver.solve(blocks, b)
    np.testing.assert_allclose(x, spla.spsolve(assembled(blocks), b), rtol=1e-9, atol=1e-14)
    new = blocks.copy()
    new[:2] = 0.0  # two nodes open
    x = solver.solve(new, b)
    assert solver.stats["factorizations"] == 1 and solver.stats["rows"] == (2 if symmetric else 6)
    np.testing.assert_allclose(x, spla.spsolve(assembled(new), b), rtol=1e-9, atol=1e-14)
