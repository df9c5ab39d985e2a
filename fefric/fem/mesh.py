"""The elastic block's mesh and its two named boundaries (contact, loaded).

A :class:`BlockMesh` is a scikit-fem mesh plus the facets that touch the rigid plane
(``contact``) and the facets where the load path acts (``loaded``). It comes from a
generated box (:func:`box_mesh`) or a Gmsh file with named physical groups
(:func:`file_mesh`).
"""

import contextlib
import io
import math
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
import skfem as fem

from fefric.errors import InputError
from fefric.fem import mesh_checks

__all__ = [
    "vtk_cells",
    "facet_nodes",
    "msh_block",
    "BlockMesh",
    "box_mesh",
    "file_mesh",
    "check_facing",
    "ELEMENTS",
    "ElementType",
    "ELEMENT_ALIASES",
    "UNSUPPORTED_ELEMENTS",
    "element_names",
    "box_cell_count",
]


class ElementType(NamedTuple):
    """An element: its skfem mesh class, dimension, scalar skfem element, the integration
    order of the stiffness and its polynomial degree.

    Linear quads and hexes take 2x2(x2) Gauss points, the constant-strain triangles and
    tetrahedra one point; the quadratic quads and hexes 3x3(x3) points, the quadratic
    triangles six (exact on straight sides, close on curved ones)."""

    mesh: type
    dim: int
    scalar: type
    intorder: int
    degree: int = 1


#: The elements fefric assembles, by name. The first of each dimension is a generated
#: box's default. This table is the one list of elements: the scene schema, the
#: assembly, the contact areas and the output ask it. Every node of a quadratic element
#: here gets a positive lumped area on its faces (a three-node edge 1/6, 2/3, 1/6 of its
#: length; a nine-node face the products of those), so that every contact node carries
#: force.
ELEMENTS = {
    "quad1": ElementType(fem.MeshQuad1, 2, fem.ElementQuad1, 3),
    "tri1": ElementType(fem.MeshTri1, 2, fem.ElementTriP1, 1),
    "quad2": ElementType(fem.MeshQuad2, 2, fem.ElementQuad2, 5, 2),
    "tri2": ElementType(fem.MeshTri2, 2, fem.ElementTriP2, 4, 2),
    "hex1": ElementType(fem.MeshHex1, 3, fem.ElementHex1, 3),
    "tet1": ElementType(fem.MeshTet1, 3, fem.ElementTetP1, 1),
    "hex2": ElementType(fem.MeshHex2, 3, fem.ElementHex2, 5, 2),
}

#: Other names of the elements (node counts, meshio names), for "did you mean" hints.
ELEMENT_ALIASES = {
    "quad4": "quad1",
    "quad": "quad1",
    "tri3": "tri1",
    "triangle": "tri1",
    "hex8": "hex1",
    "hexahedron": "hex1",
    "tet4": "tet1",
    "tetra": "tet1",
    "quad9": "quad2",
    "tri6": "tri2",
    "triangle6": "tri2",
    "hex27": "hex2",
    "hexahedron27": "hex2",
}

#: Elements that are refused, by their names, with the reason. The ten-node tetrahedron's
#: lumped face areas are zero at the face corners (int N_i over a six-node triangle is 0
#: at its vertices, 1/3 of the area at its mid-edge nodes): a corner node would carry no
#: contact force and have no contact pressure. The serendipity elements have negative
#: corner areas.
UNSUPPORTED_ELEMENTS = {
    **dict.fromkeys(
        ("tet2", "tet10", "tetra10"),
        "the ten-node tetrahedron's face corners have zero contact area (int N_i dA = 0): "
        "use tet1 or hex2",
    ),
    **dict.fromkeys(
        ("quad8", "hex20"),
        "serendipity elements have negative corner contact areas: use quad2 or hex2",
    ),
}
_QUADRATIC_MESHES = (fem.MeshQuad2, fem.MeshTri2, fem.MeshHex2, fem.MeshTet2)


#: Elements per cell of a generated box (scikit-fem's ``init_tensor`` splits a square in
#: two triangles and a cube in six tetrahedra).
_ELEMENTS_PER_BOX_CELL = {
    "quad1": 1,
    "tri1": 2,
    "hex1": 1,
    "tet1": 6,
    "quad2": 1,
    "tri2": 2,
    "hex2": 1,
}


def box_cell_count(cells, element):
    """The number of elements of a generated box with ``cells`` per side (exact integers,
    also for sizes that could never be meshed).

    >>> box_cell_count([200, 200, 100], "tet1")
    24000000
    """
    return _ELEMENTS_PER_BOX_CELL[element] * math.prod(int(c) for c in cells)


def element_names(dim):
    """The element names of a dimension, the default first.

    >>> element_names(3)
    ('hex1', 'tet1', 'hex2')
    """
    return tuple(name for name, element in ELEMENTS.items() if element.dim == dim)


@dataclass
class BlockMesh:
    """A mesh of the block with its contact and loaded boundaries.

    Attributes
    ----------
    mesh : skfem.Mesh
        The mesh; node ``i`` (column ``i`` of ``mesh.p``: the vertices, and for a
        quadratic mesh its other nodes too, curved boundaries on the geometry) owns DOFs
        ``dim*i + c``.
    dim : int
        2 (plane strain) or 3.
    element : str
        A name of :data:`ELEMENTS`.
    contact_facets, loaded_facets : ndarray of int
        Facet indices (columns of ``mesh.facets``) of the two boundaries.
    contact_nodes, loaded_nodes : ndarray of int
        Sorted unique node indices of those facets.
    h_contact : float
        Mean edge length of the contact facets (2D: facet length; between vertices for
        quadratic elements); the contact penalties are given in units of E / h_contact.
    source : bytes or None
        The Gmsh file a generated body was meshed into (kept in the run folder).
    """

    mesh: fem.Mesh
    dim: int
    element: str
    contact_facets: np.ndarray
    loaded_facets: np.ndarray
    contact_nodes: np.ndarray
    loaded_nodes: np.ndarray
    h_contact: float
    source: bytes | None = None

    @property
    def cells(self):
        """Element connectivity (nloc, nel): the nodes of each element, in the order of
        the scalar skfem element's local functions."""
        return self.mesh.t if ELEMENTS[self.element].degree == 1 else self.mesh.dofs.element_dofs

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


def facet_nodes(mesh, facets):
    """Sorted unique nodes of ``facets`` (of a quadratic mesh: its mid-edge and face
    nodes too)."""
    if isinstance(mesh, _QUADRATIC_MESHES):
        return np.unique(mesh.dofs.get_facet_dofs(np.asarray(facets)).flatten())
    return np.unique(mesh.facets[:, facets])


def _mean_edge_length(mesh, facets):
    """Mean length of the edges of ``facets`` (2D: the facets themselves); in 3D the
    sides of each facet, its vertices taken in their cyclic order (scikit-fem's), each
    edge once (without the mesh's edge tables, which scikit-fem builds on first use, at
    a cost of the order of the mesh's own construction)."""
    if len(facets) == 0:
        return float("nan")
    if mesh.dim() == 2:
        ends = mesh.facets[:, facets]
    else:
        vertices = mesh.facets[:, facets]
        sides = np.stack([vertices, np.roll(vertices, -1, axis=0)]).reshape(2, -1)
        ends = np.unique(np.sort(sides, axis=0), axis=1)
    d = mesh.p[:, ends[1]] - mesh.p[:, ends[0]]
    return float(np.mean(np.linalg.norm(d, axis=0)))


def _make(mesh, element, contact_facets, loaded_facets, source=None):
    contact_facets = np.asarray(contact_facets, dtype=np.int64)
    loaded_facets = np.asarray(loaded_facets, dtype=np.int64)
    mesh = mesh.with_boundaries({"contact": contact_facets, "loaded": loaded_facets})
    return BlockMesh(
        mesh=mesh,
        dim=mesh.dim(),
        element=element,
        contact_facets=contact_facets,
        loaded_facets=loaded_facets,
        contact_nodes=facet_nodes(mesh, contact_facets),
        loaded_nodes=facet_nodes(mesh, loaded_facets),
        h_contact=_mean_edge_length(mesh, contact_facets),
        source=source,
    )


def box_mesh(size, cells, element=None, plane_normal=None):
    """Mesh the block ``[0, Lx] x [0, Ly] (x [0, Lz])``.

    The arguments are those of a validated scene (:mod:`fefric.io.scene` checks them);
    they are not checked again here.

    Parameters
    ----------
    size : sequence of float
        ``(Lx, Ly)`` for 2D plane strain or ``(Lx, Ly, Lz)`` for 3D, positive.
    cells : sequence of int
        Number of cells per side (>= 1), same length as ``size``.
    element : str, optional
        One of :func:`element_names` of the dimension; default its first.
    plane_normal : sequence of float, optional
        Normal of the rigid plane, pointing into the block (default: +y in 2D,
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
    """
    dim = len(size)
    element = element_names(dim)[0] if element is None else element
    n = np.eye(dim)[-1] if plane_normal is None else np.asarray(plane_normal, dtype=float)
    axes = [np.linspace(0.0, L, c + 1) for L, c in zip(size, cells, strict=True)]
    kind = ELEMENTS[element]
    if kind.degree == 1:
        mesh = kind.mesh.init_tensor(*axes)
    else:  # skfem's quadratic init_tensor is broken: the linear box, refined
        mesh = kind.mesh.from_mesh(_LINEAR_MESH[kind.mesh].init_tensor(*axes))
    # outward normals of the faces are -e_i (x_i = 0) and +e_i (x_i = L_i);
    # the most anti-parallel to n: the largest |n_i|, on the side opposite to sign(n_i)
    axis = int(np.argmax(np.abs(n)))
    low = n[axis] > 0
    # the faces to a tolerance relative to the box (np.isclose's absolute 1e-8 would take
    # every node of a box smaller than that for a node of the face)
    tol = 1e-9 * size[axis]
    at_low = mesh.facets_satisfying(lambda x: np.abs(x[axis]) <= tol, boundaries_only=True)
    at_high = mesh.facets_satisfying(
        lambda x: np.abs(x[axis] - size[axis]) <= tol, boundaries_only=True
    )
    contact, loaded = (at_low, at_high) if low else (at_high, at_low)
    return _make(mesh, element, contact, loaded)


_LINEAR_MESH = {
    fem.MeshQuad2: fem.MeshQuad1,
    fem.MeshTri2: fem.MeshTri1,
    fem.MeshHex2: fem.MeshHex1,
}
_FROM_SKFEM = {element.mesh: name for name, element in ELEMENTS.items() if element.degree == 1}


def file_mesh(path, contact_name="contact", loaded_name="loaded"):
    """Read a Gmsh ``.msh`` (any format meshio reads) with named boundaries.

    The mesh is 2D (plane strain) when its cells are triangles or quadrilaterals
    (the z coordinates are then all equal and are dropped). The scene schema reads a
    scene's mesh file with this, once, into the :class:`BlockMesh` the model uses.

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
    read, mesh, node = _load(path)
    element = _FROM_SKFEM.get(type(mesh))
    if element is None:
        allowed = "triangles, quadrilaterals, tetrahedra or hexahedra"
        if isinstance(mesh, _QUADRATIC_MESHES):
            allowed = (
                f"linear {allowed} (quadratic cells are not read from a file: skfem reads "
                "no quadratic boundaries; mesh.shape generates quadratic bodies)"
            )
        raise InputError("mesh.file", str(path), f"must contain {allowed}")
    mesh_checks.check_elements(mesh, path)
    boundaries = mesh_checks.named_boundaries(mesh)
    available = ", ".join(repr(n) for n in sorted(boundaries)) or "none"
    for key, name in (("mesh.contact", contact_name), ("mesh.loaded", loaded_name)):
        mesh_checks.check_boundary(read, node, mesh, name, key, path)
        if name not in boundaries:
            raise InputError(key, name, f"no such boundary in {path.name}; it has {available}")
    return _make(mesh, element, boundaries[contact_name], boundaries[loaded_name])


#: meshio's cell types of a generated body, by element name; and the corner count of a
#: boundary cell (its first nodes, for the quadratic ones too).
_MESHIO_ELEMENTS = {
    "triangle": "tri1",
    "quad": "quad1",
    "tetra": "tet1",
    "hexahedron": "hex1",
    "triangle6": "tri2",
    "quad9": "quad2",
    "hexahedron27": "hex2",
}
_FACET_CORNERS = {"tri": 2, "qua": 2, "tet": 3, "hex": 4}


def msh_block(data, element):
    """The :class:`BlockMesh` of a Gmsh file's bytes (a generated body: physical groups
    ``contact`` and ``loaded``, the body's cells of ``element``), linear or quadratic.

    skfem reads no boundaries of quadratic cells, so the boundary cells are matched to
    the mesh's facets here, by their corner nodes; nodes of no cell are dropped.
    """
    import meshio
    from skfem.io.meshio import INV_HEX_MAPPING

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "read.msh"  # meshio reads a file, by its suffix
        path.write_bytes(data)
        with contextlib.redirect_stdout(io.StringIO()):  # meshio prints a blank line
            m = meshio.read(path)
    kind = ELEMENTS[element]
    t = np.vstack([c.data for c in m.cells if _MESHIO_ELEMENTS.get(c.type) == element]).T
    if kind.dim == 3 and element.startswith("hex"):
        t = t[INV_HEX_MAPPING[: t.shape[0]]]
    used, inverse = np.unique(t, return_inverse=True)
    t = inverse.reshape(t.shape)
    # skfem numbers a quadratic mesh's vertices first, in the order of their indices
    corners = kind.mesh.elem.refdom.nnodes
    vertices = np.unique(t[:corners])
    vertex = np.full(len(m.points), -1)
    vertex[used[vertices]] = np.arange(len(vertices))
    mesh = kind.mesh(np.ascontiguousarray(m.points[used, : kind.dim].T), np.ascontiguousarray(t))
    facets = _boundary_facets(mesh, m, vertex, _FACET_CORNERS[element[:3]])
    return _make(mesh, element, facets["contact"], facets["loaded"], source=data)


def _boundary_facets(mesh, m, vertex, corners):
    """Facet indices of each named physical group of the meshio mesh ``m`` (``vertex``:
    the mesh's vertex of each of its nodes)."""
    key = lambda nodes: [tuple(row) for row in np.sort(nodes, axis=1).tolist()]  # noqa: E731
    index = {k: i for i, k in enumerate(key(mesh.facets.T))}
    tags = {int(v[0]): name for name, v in m.field_data.items() if v[1] == mesh.dim() - 1}
    found = {name: [] for name in tags.values()}
    for cells, physical in zip(m.cells, m.cell_data["gmsh:physical"], strict=True):
        if cells.dim != mesh.dim() - 1:
            continue
        for tag, nodes in zip(physical, key(vertex[cells.data[:, :corners]]), strict=True):
            if int(tag) in tags:
                found[tags[int(tag)]].append(index[nodes])
    return {name: np.array(sorted(f), dtype=np.int64) for name, f in found.items()}


def _load(path):
    """meshio's mesh of a file, checked (:mod:`fefric.fem.mesh_checks`), scikit-fem's
    mesh of it and the map of the file's nodes to its (``(file, mesh, node)``); meshio's
    messages on stdout and stderr are kept for the error (it prints some, and raises many
    kinds of exceptions, even SystemExit)."""
    import meshio
    from skfem.io.meshio import from_meshio

    read = _quietly(path, meshio.read, str(path))
    checked, node = mesh_checks.checked_cells(read, path)
    return read, _quietly(path, from_meshio, checked), node


def _quietly(path, function, *args):
    chatter = io.StringIO()
    try:
        with contextlib.redirect_stdout(chatter), contextlib.redirect_stderr(chatter):
            return function(*args)
    except (Exception, SystemExit) as err:
        reason = chatter.getvalue() if isinstance(err, SystemExit) else str(err)
        reason = " ".join(reason.split()) or type(err).__name__
        raise InputError("mesh.file", str(path), f"cannot be read as a mesh: {reason}") from None


def check_facing(block, normal):
    """Raise InputError unless the block is a valid body for the plane of ``normal``:
    the contact and loaded boundaries share no node, and the contact boundary faces the
    plane (its outward normal against ``normal``, which points into the block)."""
    if np.intersect1d(block.contact_nodes, block.loaded_nodes).size:
        raise InputError(
            "mesh.contact", "contact/loaded", "the contact and loaded boundaries share nodes"
        )
    centre = block.points.mean(axis=0)
    contact_centre = block.points[block.contact_nodes].mean(axis=0)
    if (contact_centre - centre) @ np.asarray(normal) >= 0.0:
        raise InputError(
            "plane.normal",
            [float(x) for x in normal],
            "the contact boundary faces away from the plane (the normal must point into the "
            "block, from the contact boundary towards the block's interior)",
        )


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
