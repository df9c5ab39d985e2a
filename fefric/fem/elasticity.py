r"""Linear elastic stiffness (vectorised over all elements) and stress recovery.

Small strain, isotropic: :math:`\sigma = \lambda\,\mathrm{tr}(\varepsilon) I + 2\mu\varepsilon`,
with plane strain in 2D (:math:`\varepsilon_{zz} = 0`,
:math:`\sigma_{zz} = \nu(\sigma_{xx} + \sigma_{yy})`). DOFs are node-major interleaved,
``dof = dim * node + component``.

The element matrices are

.. math::
    K^e_{ai,bj} = \sum_q w_q \left[\lambda\, N_{a,i} N_{b,j}
        + \mu\,(\delta_{ij}\, N_{a,k} N_{b,k} + N_{a,j} N_{b,i})\right]

evaluated with one ``einsum`` for all elements (quad 2x2, hex 2x2x2 Gauss points, tri
and tet one point) in node blocks :math:`(a, b)` and summed per node pair (a block
sparse matrix converted to CSR); scikit-fem supplies the mapped shape-function
gradients.
"""

import numpy as np
import scipy.sparse as sp
import skfem as fem

from fefric.fem.mesh import ELEMENTS

__all__ = [
    "lame",
    "scalar_basis",
    "stiffness_matrix",
    "element_shapes",
    "assembly_bytes",
    "StressRecovery",
    "nodal_stress",
    "averaged_nodal_stress",
    "von_mises",
]


def lame(E, nu):
    """Lamé constants ``(lambda, mu)`` of Young's modulus E and Poisson's ratio nu.

    >>> lame(1.0, 0.25)
    (0.4, 0.4)
    """
    return E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)), E / (2.0 * (1.0 + nu))


def scalar_basis(block_mesh, intorder=None, elements=None):
    """The scalar (one component) skfem basis of the block's element (on ``elements``
    only, if given).

    Its local function ``a`` on element ``e`` belongs to node ``block_mesh.cells[a, e]``.
    """
    element = ELEMENTS[block_mesh.element]
    order = element.intorder if intorder is None else intorder
    return fem.Basis(block_mesh.mesh, element.scalar(), intorder=order, elements=elements)


def _gradients(basis):
    """Mapped gradients (nloc, dim, nel, nqp) and weights dx (nel, nqp)."""
    grads = np.stack([phi[0].grad for phi in basis.basis])
    return grads, basis.dx


def _dofs(t, dim):
    """Global DOFs (nel, nloc*dim) of each element, node-major interleaved."""
    return (dim * t.T[:, :, None] + np.arange(dim)).reshape(t.shape[1], -1)


def stiffness_matrix(block_mesh, E, nu, basis=None):
    """Global stiffness matrix of the block (plane strain in 2D).

    The element matrix depends on the element's shape only (its nodes relative to its
    first one): it is computed once per shape (:func:`element_shapes`; a box mesh of
    quadrilaterals or hexahedra has one, of triangles or tetrahedra a few), then summed
    into the matrix by node blocks.

    Parameters
    ----------
    block_mesh : BlockMesh
    E, nu : float
        Young's modulus and Poisson's ratio.
    basis : skfem.CellBasis, optional
        Scalar basis to integrate with, over all elements (default: :func:`scalar_basis`
        over one element of each shape).

    Returns
    -------
    scipy.sparse.csr_matrix
        Symmetric, shape (ndof, ndof), ``dof = dim * node + component``.

    Examples
    --------
    >>> from fefric.fem.mesh import box_mesh
    >>> K = stiffness_matrix(box_mesh([1.0, 1.0], [1, 1], "quad1"), 1.0, 0.0)
    >>> K.shape, bool(abs(K @ np.tile([1.0, 0.0], 4)).max() < 1e-14)
    ((8, 8), True)
    """
    if basis is None:
        first, shape_of = element_shapes(block_mesh)
        basis = scalar_basis(block_mesh, elements=first)
    else:
        shape_of = np.arange(basis.nelems)
    lam, mu = lame(E, nu)
    G, dx = _gradients(basis)
    nloc, dim, nel, _ = G.shape
    # X[e, a, b, i, j] = sum_q w_q N_a,i N_b,j; the element matrix in node blocks (a, b):
    # K^e_ab,ij = lambda X_ij + mu (X_ji + delta_ij X_kk)
    X = np.einsum("aieq,bjeq->eabij", G * dx, G, optimize=True)
    ke = lam * X
    ke += mu * X.transpose(0, 1, 2, 4, 3)
    trace = sum(X[..., k, k] for k in range(dim)) * mu  # the diagonal sum, without a copy
    for i in range(dim):
        ke[..., i, i] += trace
    return _assemble_blocks(block_mesh.cells, block_mesh.nnodes, ke, shape_of)


def element_shapes(block_mesh, tolerance=1e-12):
    """(the first element of each shape, each element's shape number): elements whose
    nodes lie at the same offsets from their first node, to ``tolerance`` of the mesh's
    size, have one shape (and one element matrix).

    >>> from fefric.fem.mesh import box_mesh
    >>> first, shape_of = element_shapes(box_mesh([2.0, 1.0], [4, 2], "quad1"))
    >>> first.tolist(), int(shape_of.max())
    ([0], 0)
    """
    cells = block_mesh.cells  # (nloc, nel)
    points = block_mesh.points
    offsets = points[cells] - points[cells[:1]]  # (nloc, nel, dim)
    size = max(float(np.ptp(points, axis=0).max()), np.finfo(float).tiny)
    keys = np.round(offsets.transpose(1, 0, 2).reshape(cells.shape[1], -1) / (tolerance * size))
    _, first, shape_of = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    return first, shape_of.ravel()


def assembly_bytes(element, n_cells):
    """A lower bound of the memory :func:`stiffness_matrix` takes for ``n_cells`` elements
    of type ``element`` (a name of :data:`fefric.fem.mesh.ELEMENTS`): six 8-byte numbers
    per node pair of each element, held at once (the pair keys, their sort, the slots of
    the pairs and the weights of one component). The element
    matrices (one per shape, :func:`element_shapes`; as many as elements in a mesh
    file), the basis and the sparse matrix come on top.

    >>> assembly_bytes("hex1", 1)  # 6 x 8² x 8
    3072
    """
    nloc = ELEMENTS[element].scalar().doflocs.shape[0]
    return int(n_cells) * 6 * nloc**2 * 8


def _assemble_blocks(t, nnodes, ke, shape_of):
    """Sum node blocks ``ke[shape_of[e]]`` (ke: (shapes, nloc, nloc, dim, dim)) of the
    elements ``e`` into a CSR matrix.

    The node pairs (a, b) of all elements are reduced to the block pattern once
    (``np.unique``), the blocks summed per pair and the block matrix (BSR) converted to
    CSR: dim² times fewer keys than summing the scalar entries in COO form.
    """
    _, nloc, _, dim, _ = ke.shape
    t = t.astype(np.int64)  # node-pair keys reach nnodes²: past 46,341 nodes in int32
    key = (t.T[:, :, None] * nnodes + t.T[:, None, :]).ravel()  # (e, a, b), row-major
    pairs, slot = np.unique(key, return_inverse=True)
    del key
    flat = ke.reshape(ke.shape[0], nloc * nloc, dim * dim)
    blocks = np.empty((pairs.size, dim * dim))
    for c in range(dim * dim):
        weights = flat[shape_of, :, c].ravel()
        blocks[:, c] = np.bincount(slot, weights=weights, minlength=pairs.size)
    indptr = np.searchsorted(pairs, np.arange(nnodes + 1) * nnodes)
    n = dim * nnodes
    K = sp.bsr_matrix((blocks.reshape(-1, dim, dim), pairs % nnodes, indptr), shape=(n, n)).tocsr()
    K.has_canonical_format = True  # block columns sorted and unique, blocks dense
    return K


def _quadrature_stress(block_mesh, u, E, nu, basis):
    """Stress (3, 3, nel, nqp) at the quadrature points."""
    lam, mu = lame(E, nu)
    G, _ = _gradients(basis)
    dim = block_mesh.dim
    ue = np.asarray(u, dtype=float).reshape(-1, dim)[block_mesh.cells]  # (nloc, nel, dim)
    grad_u = np.einsum("aec,aieq->cieq", ue, G)  # du_c/dx_i
    eps = np.zeros((3, 3) + grad_u.shape[2:])
    eps[:dim, :dim] = 0.5 * (grad_u + grad_u.transpose(1, 0, 2, 3))
    tr = np.trace(eps)
    sigma = 2.0 * mu * eps
    for i in range(3):
        sigma[i, i] += lam * tr
    return sigma


def _gradient_recovery(block_mesh):
    r"""Sparse operators ``M[i]`` (nnodes, nnodes): nodal average of ``du/dx_i``.

    ``(M[i] @ U)[n, c]`` is the volume-weighted average of ``du_c/dx_i`` over the
    quadrature points around node ``n`` (weights :math:`\int N_a\,dV`).
    """
    if ELEMENTS[block_mesh.element].degree > 1:
        return _nodal_gradient_average(block_mesh)
    basis = scalar_basis(block_mesh)
    G, _ = _gradients(basis)  # (nloc, dim, nel, nqp)
    phi = np.stack([np.asarray(b[0]) for b in basis.basis])  # (nloc, nel, nqp)
    w = phi * basis.dx
    t = block_mesh.cells
    nn = block_mesh.nnodes
    weight = np.bincount(t.ravel(), w.sum(axis=2).ravel(), minlength=nn)
    coeff = np.einsum("aeq,bieq->ieab", w, G, optimize=True)  # (dim, nel, nloc, nloc)
    coeff /= weight[t.T][None, :, :, None]
    rows = np.broadcast_to(t.T[:, :, None], coeff.shape[1:]).ravel()
    cols = np.broadcast_to(t.T[:, None, :], coeff.shape[1:]).ravel()
    return [sp.csr_matrix((c.ravel(), (rows, cols)), shape=(nn, nn)) for c in coeff]


def _nodal_gradient_average(block_mesh):
    r"""Sparse operators ``M[i]`` (nnodes, nnodes) of quadratic elements: ``du/dx_i`` of
    each element evaluated at its own nodes, averaged over the elements around a node
    with the weights of their volumes.

    The lumped projection of the linear elements cannot be used: :math:`\int N_a\,dV`
    is zero at the vertices of a quadratic triangle (and negative for other elements).
    """
    kind = ELEMENTS[block_mesh.element]
    element = kind.scalar()
    volume = scalar_basis(block_mesh).dx.sum(axis=1)  # (nel,)
    nodes = element.doflocs.T  # reference coordinates of the local nodes (dim, nloc)
    at_nodes = fem.Basis(block_mesh.mesh, element, quadrature=(nodes, np.ones(nodes.shape[1])))
    G, _ = _gradients(at_nodes)  # (nloc b, dim, nel, node a): dN_b/dx_i at node a
    t = block_mesh.cells
    nn = block_mesh.nnodes
    weight = np.bincount(t.ravel(), np.broadcast_to(volume, t.shape).ravel(), minlength=nn)
    coeff = np.einsum("bieq,e->ieqb", G, volume) / weight[t.T][None, :, :, None]
    rows = np.broadcast_to(t.T[:, :, None], coeff.shape[1:]).ravel()
    cols = np.broadcast_to(t.T[:, None, :], coeff.shape[1:]).ravel()
    return [sp.csr_matrix((c.ravel(), (rows, cols)), shape=(nn, nn)) for c in coeff]


class StressRecovery:
    r"""Cauchy stress at the nodes of one mesh and material, shape (nnodes, 3, 3).

    Quadrature-point stresses are averaged to the nodes with the weights
    :math:`\int N_a\,dV` (a lumped L2 projection, i.e. volume weighted); quadratic
    elements average each element's stress at its own nodes (volume weighted); a
    uniform stress is recovered exactly either way. The stress is linear in the
    displacement gradient, so the gradient is averaged (one sparse product per axis,
    with operators built once here) and the stress taken from it. In 2D (plane strain)
    :math:`\sigma_{zz} = \nu(\sigma_{xx} + \sigma_{yy})` and the out-of-plane shears
    are zero.
    """

    def __init__(self, block_mesh, E, nu):
        self.dim = block_mesh.dim
        self.lam, self.mu = lame(E, nu)
        self.operators = _gradient_recovery(block_mesh)

    def __call__(self, u):
        """The nodal stress of the displacement ``u`` (ndof,)."""
        dim = self.dim
        U = np.asarray(u, dtype=float).reshape(-1, dim)
        grad_u = np.stack([op @ U for op in self.operators], axis=2)  # (nn, c, i) = du_c/dx_i
        nn = U.shape[0]
        eps = np.zeros((nn, 3, 3))
        eps[:, :dim, :dim] = 0.5 * (grad_u + grad_u.transpose(0, 2, 1))
        tr = np.trace(eps, axis1=1, axis2=2)
        sigma = 2.0 * self.mu * eps
        for i in range(3):
            sigma[:, i, i] += self.lam * tr
        return sigma


def nodal_stress(block_mesh, u, E, nu):
    """:class:`StressRecovery` of one displacement (a run keeps one recovery instead,
    so that its operators are built once)."""
    return StressRecovery(block_mesh, E, nu)(u)


def averaged_nodal_stress(block_mesh, u, E, nu):
    r""":func:`nodal_stress` the direct way: the quadrature stresses averaged over each
    node's elements with the weights of its basis function (a reference for the cached
    operators of :func:`nodal_stress`)."""
    basis = scalar_basis(block_mesh)
    sigma = _quadrature_stress(block_mesh, u, E, nu, basis)
    phi = np.stack([np.asarray(b[0]) for b in basis.basis])  # (nloc, nel, nqp)
    w = phi * basis.dx  # (nloc, nel, nqp)
    t = block_mesh.cells
    nn = block_mesh.nnodes
    weight = np.bincount(t.ravel(), w.sum(axis=2).ravel(), minlength=nn)
    contrib = np.einsum("ijeq,aeq->aeij", sigma, w).reshape(-1, 9)
    out = np.zeros((nn, 9))
    np.add.at(out, t.ravel(), contrib)
    return (out / weight[:, None]).reshape(nn, 3, 3)


def von_mises(stress):
    """Von Mises equivalent stress of (..., 3, 3) stresses.

    >>> float(von_mises(np.diag([1.0, 0.0, 0.0])))
    1.0
    """
    stress = np.asarray(stress, dtype=float)
    tr = np.trace(stress, axis1=-2, axis2=-1)
    s = stress - tr[..., None, None] / 3.0 * np.eye(3)
    return np.sqrt(1.5 * np.einsum("...ij,...ij->...", s, s))
