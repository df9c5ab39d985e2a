"""Load modes of the loaded boundary: prescribed, dead load (rigid master), free."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from fefric.fem import ConstrainedSystem, box_mesh, stiffness_matrix

E = 3.0
SIZE = [1.0, 0.8, 0.5]


def bottom_fixed(bm):
    return (3 * bm.contact_nodes[:, None] + np.arange(3)).ravel()


def solve(cs, prescribed, forces):
    z = spla.spsolve(cs.reduced_stiffness.tocsc(), cs.reduced_load(prescribed, forces))
    return z, cs.expand(z, prescribed)


@pytest.mark.parametrize("element", ["hex1", "tet1"])
def test_dead_load_moves_top_rigidly(element):
    """nu = 0, bottom fixed, total force F on the top in z: u_z = F L / (E A)."""
    bm = box_mesh(SIZE, [3, 2, 4], element)
    K = stiffness_matrix(bm, E, 0.0)
    cs = ConstrainedSystem(K, 3, bm.loaded_nodes, ["free", "free", "force"], bottom_fixed(bm))
    F = -0.3
    z, u = solve(cs, [0, 0, 0], [0, 0, F])
    A, L = SIZE[0] * SIZE[1], SIZE[2]
    exact = F * L / (E * A)
    assert np.isclose(cs.master_displacement(z)[2], exact, rtol=1e-10)
    assert np.isnan(cs.master_displacement(z)[:2]).all()
    uz = u.reshape(-1, 3)
    assert np.allclose(uz[bm.loaded_nodes, 2], exact, rtol=1e-10)
    # uniaxial stress, nu = 0: linear in z, no lateral motion
    assert np.allclose(uz[:, 2], exact * bm.points[:, 2] / L, atol=1e-12)
    assert np.allclose(uz[:, :2], 0.0, atol=1e-12)
    assert np.allclose(cs.loaded_reaction(u), [0, 0, F], atol=1e-12)


def test_prescribed_displacement_and_reaction():
    bm = box_mesh(SIZE, [2, 2, 3], "hex1")
    K = stiffness_matrix(bm, E, 0.0)
    modes = ["displacement", "free", "displacement"]
    cs = ConstrainedSystem(K, 3, bm.loaded_nodes, modes, bottom_fixed(bm))
    U = [0.0, 0.0, -0.01]
    z, u = solve(cs, U, None)
    uz = u.reshape(-1, 3)
    assert np.allclose(uz[bm.loaded_nodes, 2], -0.01) and np.allclose(uz[bm.loaded_nodes, 0], 0)
    A, L = SIZE[0] * SIZE[1], SIZE[2]
    assert np.allclose(cs.loaded_reaction(u), [0, 0, E * A * U[2] / L], atol=1e-12)
    assert cs.nz == bm.ndof - 2 * len(bm.loaded_nodes) - 3 * len(bm.contact_nodes)


def test_reduced_system_structure():
    bm = box_mesh(SIZE, [2, 2, 2], "hex1")
    K = stiffness_matrix(bm, E, 0.3)
    cs = ConstrainedSystem(K, 3, bm.loaded_nodes, ["force", "displacement", "force"])
    Kr = cs.reduced_stiffness
    assert Kr.format == "csr" and Kr.shape == (cs.nz, cs.nz)
    assert abs(Kr - Kr.T).max() <= 1e-14 * abs(Kr).max()
    # masters last, one per force component
    assert cs.master_index == {0: cs.nz - 2, 2: cs.nz - 1}
    loaded_x = 3 * bm.loaded_nodes
    assert np.all(cs.reduced_index(loaded_x) == cs.nz - 2)
    contact = (3 * bm.contact_nodes[:, None] + np.arange(3)).ravel()
    assert len(np.unique(cs.reduced_index(contact))) == len(contact)
    with pytest.raises(ValueError, match="prescribed"):
        cs.reduced_index(3 * bm.loaded_nodes + 1)
    # expand works column-wise too and T z reproduces the tie
    Z = np.random.default_rng(0).normal(size=(cs.nz, 2))
    U = cs.expand(Z, [0, 0.5, 0])
    assert U.shape == (bm.ndof, 2)
    assert np.allclose(U[3 * bm.loaded_nodes + 1], 0.5)
    assert np.allclose(U[3 * bm.loaded_nodes], Z[cs.nz - 2])
    # the reduced load is the work-conjugate of z: F_bar . z = f . (T z)
    f = np.random.default_rng(1).normal(size=bm.ndof)
    assert np.isclose(cs.reduced_load([0, 0, 0], None, f) @ Z[:, 0], f @ (cs.T @ Z[:, 0]))


def test_bad_modes():
    K = stiffness_matrix(box_mesh([1.0, 1.0], [1, 1], "quad1"), 1.0, 0.3)
    with pytest.raises(ValueError, match="modes"):
        ConstrainedSystem(K, 2, [2, 3], ["force", "pushed"])
    with pytest.raises(ValueError, match="overlap"):
        ConstrainedSystem(K, 2, [2, 3], ["force", "free"], fixed_dofs=[4])


@pytest.mark.parametrize(
    "modes",
    [
        ("displacement",) * 3,
        ("force", "free", "displacement"),
        ("force", "force", "force"),
        ("free", "free", "free"),
    ],
)
def test_reduce_is_the_product_with_the_constraint_matrix(modes):
    """The rows and columns taken (and summed over a master's tied DOFs) are T^T A T,
    for the stiffness and for a nonsymmetric matrix."""
    block = box_mesh([1.0, 1.0, 0.5], [3, 2, 2], "hex1")
    K = stiffness_matrix(block, 1.0, 0.3)
    cs = ConstrainedSystem(K, 3, block.loaded_nodes, modes, fixed_dofs=[0, 1, 2])
    rng = np.random.default_rng(0)
    A = K + sp.random(*K.shape, density=0.01, random_state=1) * rng.uniform(0.5, 1.5)
    for M in (K, A):
        expected = (cs.T.T @ M @ cs.T).toarray()
        np.testing.assert_allclose(cs.reduce(M).toarray(), expected, rtol=0, atol=1e-14)
