r"""The assembled FE residual's Jacobian (elasticity + contact) against finite differences.

With the reduced unknowns z of the load modes (``ConstrainedSystem``: u = T z + u_p) and
P the map of contact-node forces into z (Pᵀ z: the contact nodes' displacements),

    R(z) = K̄ z − F̄ − P f_c(Pᵀ z + u_p,c),      J = K̄ + P K_c Pᵀ,

f_c the plane's forces on the contact nodes and K_c = −∂f_c/∂u their tangent blocks
(``NodeToPlane.evaluate``). J is checked against central differences of R, at stick,
slip and opening, in 2D and 3D, with Coulomb friction and with an anisotropic,
non-associated law (elliptic limit and potential, axes rotated).
"""

import numpy as np
import pytest
import scipy.sparse as sp
from law_tables import LAW_TABLES

from fefric.contact.nodes import ContactState, NodeToPlane
from fefric.contact.plane import RigidPlane
from fefric.contact.return_map import OPEN, SLIP, STICK
from fefric.fem import ConstrainedSystem, box_mesh, lumped_nodal_areas, stiffness_matrix
from fefric.laws import law_from_table

E, NU = 1.0, 0.3
LAWS = {
    "coulomb": LAW_TABLES["coulomb"],
    "elliptic-nonassociated": {**LAW_TABLES["elliptic-p0.5"], "theta": 0.5},
}
#: (normal approach, tangential displacement) of the contact nodes, relative to h, and
#: the status the case is about
CASES = {"stick": (0.01, 1e-4, STICK), "slip": (0.01, 0.05, SLIP), "opening": (0.01, 0.0, OPEN)}


class Assembled:
    """R(z) and J(z) of a block pressed onto the plane z = 0 (y = 0 in 2D)."""

    def __init__(self, dim, law):
        size, cells = ([1.0, 0.5], [4, 2]) if dim == 2 else ([1.0, 1.0, 0.5], [2, 2, 1])
        block = box_mesh(size, cells, "quad1" if dim == 2 else "hex1")
        self.block = block
        h = block.h_contact
        plane = RigidPlane.from_arrays(np.zeros(dim), np.eye(dim)[-1])
        nodes = block.contact_nodes
        self.contact = NodeToPlane(
            plane,
            block.points[nodes],
            lumped_nodal_areas(block, block.contact_facets, nodes),
            law,
            100.0 * E / h,
            100.0 * E / h,
        )
        # the loaded face: held in z (y), a dead load in x: a master unknown in z
        modes = ("force",) + ("displacement",) * (dim - 1)
        self.system = ConstrainedSystem(
            stiffness_matrix(block, E, NU), dim, block.loaded_nodes, modes
        )
        dofs = dim * nodes[:, None] + np.arange(dim)
        self.dofs = dofs
        index = self.system.reduced_index(dofs.ravel())  # the contact DOFs are unknowns
        self.index = index
        self.P = sp.csr_matrix(
            (np.ones(index.size), (index, np.arange(index.size))),
            shape=(self.system.nz, index.size),
        )
        self.values = np.zeros(dim)
        self.values[-1] = -0.01 * h
        self.forces = np.array([0.002] + [0.0] * (dim - 1))
        self.load = self.system.reduced_load(self.values, self.forces)
        self.up = self.system.prescribed_displacement(self.values)[dofs.ravel()]
        self.state = ContactState.initial(plane.tangential_position(block.points[nodes], 0.0))

    def contact_displacement(self, z):
        return (self.P.T @ z + self.up).reshape(self.dofs.shape)

    def residual(self, z):
        uc = self.contact_displacement(z)
        forces, _, _ = self.contact.return_map_tangent(uc, 0.0, self.state)
        return self.system.reduced_stiffness @ z - self.load - self.P @ forces.ravel()

    def jacobian(self, z):
        uc = self.contact_displacement(z)
        _, blocks, resp = self.contact.return_map_tangent(uc, 0.0, self.state)
        return self.system.reduced_stiffness + self.P @ sp.block_diag(blocks) @ self.P.T, resp

    def point(self, approach, tangential, opening, rng):
        """z with the contact nodes pressed by ``approach`` h (varied from node to node)
        and moved along the plane by ``tangential`` h; with ``opening`` half the nodes
        lifted off by 0.01 h."""
        h, dim, nc = self.block.h_contact, self.block.dim, len(self.block.contact_nodes)
        z = 1e-3 * h * rng.standard_normal(self.system.nz)
        u = np.zeros((nc, dim))
        u[:, -1] = -approach * h * rng.uniform(0.5, 1.5, nc)
        if opening:
            u[::2, -1] = 0.01 * h
        direction = rng.standard_normal((nc, dim - 1))
        u[:, :-1] = tangential * h * direction * rng.uniform(0.5, 1.5, (nc, 1))
        z[self.index] = u.ravel() - self.up
        return z


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("law_name", list(LAWS))
@pytest.mark.parametrize("case", list(CASES))
def test_assembled_jacobian_matches_finite_differences(dim, law_name, case):
    law = law_from_table(LAWS[law_name])
    model = Assembled(dim, law)
    rng = np.random.default_rng(7 + dim)
    approach, tangential, status = CASES[case]
    z = model.point(approach, tangential, case == "opening", rng)
    J, resp = model.jacobian(z)
    assert np.any(resp.status == status), resp.status  # the case is what it says
    if case == "opening":
        assert np.any(resp.status != OPEN)  # and the rest of the face is pressed
    eps = 1e-7 * model.block.h_contact
    J = J.toarray()
    for _ in range(4):
        v = rng.standard_normal(z.size)
        fd = (model.residual(z + eps * v) - model.residual(z - eps * v)) / (2.0 * eps)
        np.testing.assert_allclose(J @ v, fd, rtol=1e-6, atol=1e-7 * np.abs(J @ v).max())
    # the contact part is there: J differs from the elastic K̄ where the face is pressed
    assert np.abs(J - model.system.reduced_stiffness.toarray()).max() > 1.0
