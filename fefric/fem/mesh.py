"""The elastic block's mesh and its two named boundaries (contact, loaded).

A :class:`BlockMesh` is a scikit-fem mesh plus the facets that touch the rigid plane
(``contact``) and the facets where the load path acts (``loaded``). It comes from a
generated box (:func:`box_mesh`) or a Gmsh file with named physical groups
(:func:`file_mesh`).
"""

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import skfem as fem

from fefric.errors import InputError

__all__ = ["vtk_cells", "BlockMesh", "box_mesh", "file_mesh", "ELEMENTS"]

#: element name -> (skfem mesh class, dimension)
ELEMENTS = {
    "quad1": (fem.MeshQuad, 2),
    "tri1": (fem.MeshTri, 2),
    "hex1": (fem.MeshHex, 3),
    "tet1": (fem.MeshTet, 3),
}


@dataclass
class BlockMesh:
    """A mesh of the block with its contact and loaded boundaries.

    Attributes
    ----------
    mesh : skfem.Mesh
        The mesh (linear geometry); node ``i`` owns DOFs ``dim*i + c``.
    dim : int
        2 (plane strain) or 3.
    element : str
        One of :data:`ELEMENTS` (``quad1``, ``tri1``, ``hex1``, ``tet1``).
    contact_facets, loaded_facets : ndarray of int
        Facet indices (columns of ``mesh.facets``) of the two boundaries.
    contact_nodes, loaded_nodes : ndarray of int
        Sorted unique node indices of those facets.
    h_contact : float
        Mean edge length of the contact facets (2D: facet length); the contact
        penalties are given in units of E / h_contact.
    """

    mesh: fem.Mesh
    dim: int
    element: str
    contact_facets: np.ndarray
    loaded_facets: np.ndarray
    contact_nodes: np.ndarray
    loaded_nodes: np.ndarray
    h_contact: float

    @property
    def points(self):
        """Node coordinates, shape (nnodes, dim)."""
        return self.mesh.p.T

    @property
    def nnodes(self):
        """Number of nodes."""
        return self.mesh.p.shape[1]

    @property
    def ndof(self):
        """Number of displacement DOFs, ``dim * nnodes``."""
        return self.dim * self.nnodes


def _facet_nodes(mesh, facets):
    return np.unique(mesh.facets[:, facets])


def _mean_edge_length(mesh, facets):
    """Mean length of the edges of ``facets`` (2D: the facets themselves)."""
    if len(facets) == 0:
        return float("nan")
    if mesh.dim() == 2:
        ends = mesh.facets[:, facets]
    else:
        ends = mesh.edges[:, np.unique(mesh.f2e[:, facets])]
    d = mesh.p[:, ends[1]] - mesh.p[:, ends[0]]
    return float(np.mean(np.linalg.norm(d, axis=0)))


def _make(mesh, element, contact_facets, loaded_facets):
    contact_facets = np.asarray(contact_facets, dtype=np.int64)
    loaded_facets = np.asarray(loaded_facets, dtype=np.int64)
    mesh = mesh.with_boundaries({"contact": contact_facets, "loaded": loaded_facets})
    return BlockMesh(
        mesh=mesh,
        dim=mesh.dim(),
        element=element,
        contact_facets=contact_facets,
        loaded_facets=loaded_facets,
        contact_nodes=_facet_nodes(mesh, contact_facets),
        loaded_nodes=_facet_nodes(mesh, loaded_facets),
        h_contact=_mean_edge_length(mesh, contact_facets),
    )


def _check_box(size, cells, element):
    try:
        size = [float(s) for s in size]
    except (TypeError, ValueError):
        raise InputError("mesh.box", size, "must be 2 or 3 positive numbers") from None
    if len(size) not in (2, 3) or not all(np.isfinite(s) and s > 0 for s in size):
        raise InputError("mesh.box", size, "must be 2 or 3 positive numbers")
    dim = len(size)
    ok = (
        not isinstance(cells, str)
        and hasattr(cells, "__len__")
        and len(cells) == dim
        and all(isinstance(c, int | np.integer) and not isinstance(c, bool) for c in cells)
        and all(c > 0 for c in cells)
    )
    if not ok:
        raise InputError("mesh.cells", cells, f"must be {dim} positive integers (one per box side)")
    allowed = [name for name, (_, d) in ELEMENTS.items() if d == dim]
    if element not in allowed:
        raise InputError("mesh.element", element, f"must be one of {', '.join(allowed)}")
    return size, [int(c) for c in cells], dim


def box_mesh(size, cells, element=None, plane_normal=None):
    """Mesh the block ``[0, Lx] x [0, Ly] (x [0, Lz])``.

    Parameters
    ----------
    size : sequence of float
        ``(Lx, Ly)`` for 2D plane strain or ``(Lx, Ly, Lz)`` for 3D.
    cells : sequence of int
        Number of cells per side, same length as ``size``.
    element : str, optional
        ``quad1`` / ``tri1`` (2D), ``hex1`` / ``tet1`` (3D); default quad1 / hex1.
    plane_normal : sequence of float, optional
        Unit normal of the rigid plane, pointing into the block (default: +y in 2D,
        +z in 3D). The contact face is the box face whose outward normal is most
        anti-parallel to it; the loaded face is the opposite one.

    Returns
    -------
    BlockMesh

    Examples
    --------
    >>> bm = box_mesh([2.0, 1.0], [4, 2], "quad1")
    >>> bm.contact_nodes.tolist(), bm.h_contact
    ([0, 3, 6, 9, 12], 0.5)
    >>> box_mesh([1.0, 1.0], [2, 2], "hex1")
    Traceback (most recent call last):
    ...
    fefric.errors.InputError: mesh.element = 'hex1': must be one of quad1, tri1
    """
    dim = len(size) if hasattr(size, "__len__") else 0
    if element is None:
        element = "hex1" if dim == 3 else "quad1"
    size, cells, dim = _check_box(size, cells, element)
    if plane_normal is None:
        plane_normal = np.eye(dim)[-1]
    n = np.asarray(plane_normal, dtype=float)
    if n.shape != (dim,) or not np.all(np.isfinite(n)) or not np.any(n):
        raise InputError("plane.normal", list(plane_normal), f"must be {dim} numbers, not all 0")
    axes = [np.linspace(0.0, L, c + 1) for L, c in zip(size, cells, strict=True)]
    mesh = ELEMENTS[element][0].init_tensor(*axes)
    # outward normals of the faces are -e_i (x_i = 0) and +e_i (x_i = L_i);
    # the most anti-parallel to n: the largest |n_i|, on the side opposite to sign(n_i)
    axis = int(np.argmax(np.abs(n)))
    low = n[axis] > 0
    at_low = mesh.facets_satisfying(lambda x: np.isclose(x[axis], 0.0), boundaries_only=True)
    at_high = mesh.facets_satisfying(
        lambda x: np.isclose(x[axis], size[axis]), boundaries_only=True
    )
    contact, loaded = (at_low, at_high) if low else (at_high, at_low)
    return _make(mesh, element, contact, loaded)


_FROM_SKFEM = {
    fem.MeshQuad1: "quad1",
    fem.MeshTri1: "tri1",
    fem.MeshHex1: "hex1",
    fem.MeshTet1: "tet1",
}


def file_mesh(path, contact_name="contact", loaded_name="loaded"):
    """Read a Gmsh ``.msh`` (any format meshio reads) with named boundaries.

    The mesh is 2D (plane strain) when its cells are triangles or quadrilaterals
    (the z coordinates are then all equal and are dropped).

    Parameters
    ----------
    path : str or Path
        The mesh file.
    contact_name, loaded_name : str
        Names of the physical facet groups of the contact and loaded boundaries.

    Returns
    -------
    BlockMesh

    Raises
    ------
    InputError
        ``mesh.file`` if the file is missing or unreadable; ``mesh.contact`` /
        ``mesh.loaded`` if a boundary name is not in the file (lists those that are).
    """
    path = Path(path)
    if not path.is_file():
        raise InputError("mesh.file", str(path), "no such file")
    try:
        mesh = fem.Mesh.load(str(path))
    except (Exception, SystemExit) as exc:  # meshio raises many kinds, even SystemExit
        raise InputError("mesh.file", str(path), f"cannot be read as a mesh ({exc})") from None
    element = _FROM_SKFEM.get(type(mesh))
    if element is None:
        allowed = "triangles, quadrilaterals, tetrahedra or hexahedra (linear)"
        raise InputError("mesh.file", str(path), f"must contain {allowed}")
    boundaries = dict(mesh.boundaries or {})
    available = ", ".join(sorted(boundaries)) or "(none)"
    for key, name in (("mesh.contact", contact_name), ("mesh.loaded", loaded_name)):
        if name not in boundaries:
            raise InputError(key, name, f"must be a boundary of {path.name}: {available}")
    return _make(mesh, element, boundaries[contact_name], boundaries[loaded_name])


def vtk_cells(block_mesh):
    """(meshio cell type, connectivity) of the mesh in VTK's node order, for output.

    scikit-fem's own conversion reorders the hexahedra's nodes; tetrahedra of a
    generated box come in both orientations, and negative ones get two nodes swapped.
    """
    from skfem.io.meshio import to_meshio

    block = to_meshio(block_mesh.mesh).cells[0]
    cells = np.array(block.data, copy=True)
    if block.type == "tetra":
        x = block_mesh.mesh.p.T[cells]
        volume = np.einsum(
            "ij,ij->i", np.cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]), x[:, 3] - x[:, 0]
        )
        cells[volume < 0] = cells[volume < 0][:, [0, 2, 1, 3]]
    return block.type, cells
