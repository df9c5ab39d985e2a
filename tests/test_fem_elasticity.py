"""Vectorised elastic assembly against scikit-fem's generic assembly, rigid modes,
patch test, stress recovery and lumped nodal areas."""

from pathlib import Path

import numpy as np
import pytest
import scipy.sparse.linalg as spla
import skfem as fem
from skfem.models.elasticity import linear_elasticity

from fefric.fem import box_mesh, file_mesh, lumped_nodal_areas, nodal_stress, stiffness_matrix
from fefric.fem.elasticity import lame, scalar_basis, von_mises
from fefric.fem.mesh import BlockMesh

E, NU = 2.5, 0.3
CASES = [
    ("quad1", [2.0, 1.0], [4, 3]),
    ("tri1", [2.0, 1.0], [4, 3]),
    ("hex1", [1.0, 0.8, 0.5], [3, 2, 2]),
    ("tet1", [1.0, 0.8, 0.5], [3, 2, 2]),
]


def distorted(bm, amount=0.15, seed=0):
    """The same block with interior nodes moved randomly (non-affine elements)."""
    rng = np.random.default_rng(seed)
    p = bm.mesh.p.copy()
    inner = bm.mesh.interior_nodes()
    h = bm.h_contact
    p[:, inner] += amount * h * rng.uniform(-1, 1, (p.shape[0], len(inner)))
    mesh = type(bm.mesh)(p, bm.mesh.t)
    return BlockMesh(
        mesh,
        bm.dim,
        bm.element,
        bm.contact_facets,
        bm.loaded_facets,
        bm.contact_nodes,
        bm.loaded_nodes,
        bm.h_contact,
    )


def skfem_reference(bm):
    """skfem's generic assembly with the same quadrature, in fefric's DOF order."""
    sb = scalar_basis(bm)
    vb = fem.Basis(bm.mesh, fem.ElementVector(sb.elem), quadrature=sb.quadrature)
    K = linear_elasticity(*lame(E, NU)).assemble(vb)
    perm = vb.nodal_dofs.T.ravel()  # fefric dof dim*i + c  <-  skfem nodal_dofs[c, i]
    return K[perm][:, perm]


@pytest.mark.parametrize(("element", "size", "cells"), CASES)
@pytest.mark.parametrize("distort", [False, True])
def test_fast_assembly_equals_skfem(element, size, cells, distort):
    bm = box_mesh(size, cells, element)
    bm = distorted(bm) if distort else bm
    K = stiffness_matrix(bm, E, NU)
    R = skfem_reference(bm)
    assert K.shape == (bm.ndof, bm.ndof)
    assert abs(K - R).max() <= 1e-12 * abs(R).max()
    assert abs(K - K.T).max() <= 1e-14 * abs(K).max()


@pytest.mark.parametrize(("element", "size", "cells"), CASES)
def test_assembly_in_canonical_csr_form(element, size, cells):
    """Block assembly flags the CSR as canonical: check it is (sorted, no duplicates)
    and equals summing the scalar entries (COO) of the same element matrices."""
    bm = distorted(box_mesh(size, [c + 1 for c in cells], element))
    K = stiffness_matrix(bm, E, NU)
    assert K.has_canonical_format
    C = K.copy()
    C.has_canonical_format = False
    C.has_sorted_indices = False
    C.sum_duplicates()  # sorts and sums for real
    assert np.array_equal(C.indptr, K.indptr) and np.array_equal(C.indices, K.indices)
    R = skfem_reference(bm)
    assert abs(K - R).max() <= 1e-13 * abs(R).max()


def rigid_modes(points):
    """Translations and infinitesimal rotations, as columns (ndof, nmodes)."""
    n, dim = points.shape
    modes = [np.tile(np.eye(dim)[c], n) for c in range(dim)]
    x = points - points.mean(axis=0)
    if dim == 2:
        modes.append(np.column_stack([-x[:, 1], x[:, 0]]).ravel())
    else:
        for a in range(3):
            w = np.eye(3)[a]
            modes.append(np.cross(w, x).ravel())
    return np.column_stack(modes)


@pytest.mark.parametrize(("element", "size", "cells"), CASES)
def test_rigid_modes_in_null_space(element, size, cells):
    bm = distorted(box_mesh(size, cells, element))
    K = stiffness_matrix(bm, E, NU)
    r = rigid_modes(bm.points)
    assert np.abs(K @ r).max() <= 1e-10 * abs(K).max()
    # and nothing else: exactly dim*(dim+1)/2 zero eigenvalues
    w = np.linalg.eigvalsh(K.toarray())
    assert np.sum(w < 1e-10 * w.max()) == r.shape[1]


def uniform_strain(dim):
    rng = np.random.default_rng(3)
    g = rng.normal(size=(dim, dim)) * 1e-2  # displacement gradient (with rotation)
    return g


@pytest.mark.parametrize(("element", "size", "cells"), CASES)
def test_patch_test_uniform_strain(element, size, cells):
    """Boundary displacements of a uniform strain: interior exact, stress uniform."""
    bm = distorted(box_mesh(size, cells, element), amount=0.3)
    dim = bm.dim
    g = uniform_strain(dim)
    exact = (bm.points @ g.T).ravel()
    K = stiffness_matrix(bm, E, NU)
    bnd = bm.mesh.boundary_nodes()
    fixed = (dim * bnd[:, None] + np.arange(dim)).ravel()
    free = np.setdiff1d(np.arange(bm.ndof), fixed)
    u = exact.copy()
    u[free] = spla.spsolve(K[free][:, free].tocsc(), -K[free][:, fixed] @ exact[fixed])
    assert np.abs(u - exact).max() <= 1e-12
    lam, mu = lame(E, NU)
    eps = np.zeros((3, 3))
    eps[:dim, :dim] = 0.5 * (g + g.T)
    sigma = lam * np.trace(eps) * np.eye(3) + 2 * mu * eps
    s = nodal_stress(bm, u, E, NU)
    assert s.shape == (bm.nnodes, 3, 3)
    assert np.abs(s - sigma).max() <= 1e-10 * np.abs(sigma).max()
    if dim == 2:
        assert np.allclose(s[:, 2, 2], NU * (s[:, 0, 0] + s[:, 1, 1]))
        assert np.all(s[:, 2, :2] == 0) and np.all(s[:, :2, 2] == 0)


def test_von_mises():
    tau = 2.0
    shear = np.array([[0, tau, 0], [tau, 0, 0], [0, 0, 0]])
    assert np.isclose(von_mises(shear), np.sqrt(3) * tau)
    assert np.isclose(von_mises(5.0 * np.eye(3)), 0.0)
    assert von_mises(np.zeros((4, 2, 3, 3))).shape == (4, 2)


@pytest.mark.parametrize(("element", "size", "cells"), CASES)
def test_nodal_areas_sum_to_face(element, size, cells):
    bm = box_mesh(size, cells, element)
    face = np.prod(size[:-1])  # default normal: the face x_last = 0
    a = lumped_nodal_areas(bm, bm.contact_facets, bm.contact_nodes)
    assert a.shape == bm.contact_nodes.shape and np.all(a > 0)
    assert np.isclose(a.sum(), face)
    b = lumped_nodal_areas(bm, bm.loaded_facets, bm.loaded_nodes[::-1])
    assert np.allclose(b, a[::-1]) if element != "tet1" else np.isclose(b.sum(), face)


def test_nodal_areas_values():
    bm = box_mesh([1.0, 1.0, 1.0], [2, 2, 1], "hex1")
    a = lumped_nodal_areas(bm, bm.contact_facets, bm.contact_nodes)
    corner, edge, middle = 1 / 16, 2 / 16, 4 / 16
    assert np.allclose(np.sort(a), np.sort([corner] * 4 + [edge] * 4 + [middle]))
    bm = file_mesh(Path(__file__).resolve().parents[1] / "meshes" / "half_cylinder_2d.msh")
    a = lumped_nodal_areas(bm, bm.contact_facets, bm.contact_nodes)
    c = bm.mesh.facets[:, bm.contact_facets]
    polygon = np.linalg.norm(bm.points[c[0]] - bm.points[c[1]], axis=1).sum()
    # the contact arc (radius 1 about (0, 1)) spans the angle between its end nodes
    ends = bm.points[bm.contact_nodes] - [0.0, 1.0]
    angles = np.arctan2(ends[:, 0], -ends[:, 1])
    arc = angles.max() - angles.min()
    assert np.isclose(a.sum(), polygon) and abs(polygon - arc) < 1e-3 * arc


def test_assembly_past_int32_node_pair_keys():
    """Node-pair keys a·n + b exceed 2³¹ past 46,341 nodes (skfem's connectivity is
    int32): a 250×250 quad mesh (63,001 nodes) still assembles, with the rigid
    translations in its null space."""
    block = box_mesh([1.0, 1.0], [250, 250], "quad1", [0.0, 1.0])
    assert block.points.shape[0] ** 2 > 2**31
    K = stiffness_matrix(block, 1.0, 0.3)
    for c in range(2):
        translation = np.zeros(K.shape[0])
        translation[c::2] = 1.0
        assert np.abs(K @ translation).max() < 1e-10 * np.abs(K).max()
    assert abs(K - K.T).max() < 1e-12 * np.abs(K).max()


@pytest.mark.parametrize(("element", "size", "cells"), CASES)
def test_a_box_mesh_has_a_few_element_shapes(element, size, cells):
    """The element matrix is computed once per shape: a box mesh of quadrilaterals or
    hexahedra has one, of triangles two, of tetrahedra six (the cube's split); one with
    its interior nodes moved more."""
    from fefric.fem.elasticity import element_shapes

    bm = box_mesh(size, cells, element)
    first, shape_of = element_shapes(bm)
    assert len(first) == {"quad1": 1, "hex1": 1, "tri1": 2, "tet1": 6}[element]
    assert np.array_equal(shape_of[first], np.arange(len(first)))
    assert len(element_shapes(distorted(bm))[0]) > len(first)
