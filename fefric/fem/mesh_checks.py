"""A mesh file checked before it becomes the block.

A file from Gmsh or another mesher can hold what the solver would take silently, or
fail on far from its cause: coordinates that are NaN or beyond the bounds, cells of two
types, a 2D mesh outside a plane z = const, elements twice, a flat or bow-tie element,
parts not joined to each other, a boundary whose lines (faces) are not facets of the
block, a physical group without a name. Each is one
:class:`~fefric.errors.InputError` naming the key (``mesh.file``, or ``mesh.contact`` /
``mesh.loaded`` for a boundary), the file and the defect. Nodes of no element (the
points of a Gmsh geometry, say) are dropped, as they are from a generated body.

:func:`checked_cells` checks meshio's mesh before scikit-fem builds its own from it,
:func:`check_elements` the elements of that mesh, :func:`check_boundary` a boundary
the scene names, :func:`named_boundaries` keeps the groups that have a name;
:func:`file_path` checks the file's path itself (a NUL, a symlink loop, a name too
long, a folder whose name is not UTF-8).
"""

from pathlib import Path

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from fefric.errors import InputError
from fefric.validate import MAGNITUDE

__all__ = ["checked_cells", "check_elements", "check_boundary", "named_boundaries", "file_path"]

#: meshio's cell types that scikit-fem reads as a body, by dimension
BODY_TYPES = {
    3: ("tetra", "hexahedron", "tetra10", "hexahedron27", "wedge", "pyramid"),
    2: ("triangle", "quad", "triangle6", "quad9"),
}
#: a boundary's cell types by dimension of the body, and what the message calls them
_FACET_TYPES = {2: ("line",), 3: ("triangle", "quad")}
_FACET_NAMES = {2: ("lines", "edges"), 3: ("faces", "faces")}
#: a 2D mesh's z spread allowed, relative to its size in x and y (rounding of a writer)
PLANAR_TOLERANCE = 1e-9
#: an element whose corner Jacobians are below this times its size^dim is flat
FLAT_TOLERANCE = 1e-12


def _dimension(m):
    return 3 if any(c.type in BODY_TYPES[3] for c in m.cells) else 2


def _point(x):
    return "(" + ", ".join(f"{v:.6g}" for v in x) + ")"


def checked_cells(m, path):
    """meshio's mesh ``m`` read from ``path``, checked, and a copy of it with the nodes
    of no body cell dropped (and the boundary cells on those nodes: :func:`check_boundary`
    names them). Returns ``(mesh, node)``: ``node[i]`` is the new index of the file's
    node ``i``, -1 for a dropped one."""
    import meshio

    dim = _dimension(m)
    body = [c for c in m.cells if c.type in BODY_TYPES[dim]]
    types = sorted({c.type for c in body})
    if len(types) > 1:
        raise InputError(
            "mesh.file", str(path), f"mixes {' and '.join(types)} cells: one element type a mesh"
        )
    if not body:
        return m, np.arange(len(m.points))  # scikit-fem says which cells it reads
    used = np.unique(np.concatenate([c.data.ravel() for c in body]))
    node = np.full(len(m.points), -1)
    node[used] = np.arange(len(used))
    points = np.asarray(m.points[used], dtype=float)
    _check_coordinates(points, dim, path)
    kept = [np.all(node[c.data] >= 0, axis=1) for c in m.cells]
    cells = [meshio.CellBlock(c.type, node[c.data[k]]) for c, k in zip(m.cells, kept, strict=True)]
    cell_data = {
        name: [np.asarray(v)[k] for v, k in zip(values, kept, strict=True)]
        for name, values in m.cell_data.items()
    }
    clean = meshio.Mesh(
        points, cells, cell_data=cell_data, field_data=m.field_data, cell_sets=_kept_sets(m, kept)
    )
    return clean, node


def _kept_sets(m, kept):
    """meshio's cell sets of ``m`` with the cells ``kept`` of each block: a set's indices
    are positions in its block, renumbered; meshio's own ``gmsh:`` sets hold the file's
    entity tags, not positions, and are kept only where no cell is dropped (scikit-fem
    reads no ``gmsh:`` set)."""
    if all(k.all() for k in kept):
        return m.cell_sets
    position = [np.cumsum(k) - 1 for k in kept]
    return {
        name: [
            None if ids is None else position[i][np.asarray(ids)[kept[i][np.asarray(ids)]]]
            for i, ids in enumerate(sets)
        ]
        for name, sets in m.cell_sets.items()
        if not name.startswith("gmsh:")
    }


def _check_coordinates(points, dim, path):
    bad = ~np.all(np.isfinite(points), axis=1)
    if bad.any():
        raise InputError(
            "mesh.file",
            str(path),
            f"has {bad.sum():,} nodes with NaN or infinite coordinates (the first: "
            f"{_point(points[np.argmax(bad)])})",
        )
    size = float(np.ptp(points[:, :dim], axis=0).max())
    largest = float(np.abs(points).max())
    if largest > MAGNITUDE or size < 1.0 / MAGNITUDE:
        raise InputError(
            "mesh.file",
            str(path),
            f"spans {size:.3g} with coordinates up to {largest:.3g}: a block's size and "
            f"coordinates must be in [{1 / MAGNITUDE:g}, {MAGNITUDE:g}] (scale its units)",
        )
    if dim == 2 and points.shape[1] > 2:
        z = points[:, 2]
        if np.ptp(z) > PLANAR_TOLERANCE * size:
            raise InputError(
                "mesh.file",
                str(path),
                f"is a 2D mesh with z from {z.min():.6g} to {z.max():.6g}: a 2D block lies "
                "in a plane z = const (its x and y are the plane strain section)",
            )


def check_elements(mesh, path):
    """InputError unless each element of the scikit-fem ``mesh`` is there once, has its
    corners in order around it (no flat or bow-tie element: the Jacobian keeps its sign
    over the element), and the elements make one body."""
    t = np.sort(mesh.t, axis=0)
    _, first, counts = np.unique(t, axis=1, return_index=True, return_counts=True)
    if (counts > 1).any():
        twice = first[np.argmax(counts > 1)]
        raise InputError(
            "mesh.file",
            str(path),
            f"has {int((counts - 1).sum()):,} elements more than once (the first on the "
            f"nodes at {', '.join(_point(x) for x in mesh.p[:, mesh.t[:, twice]].T)})",
        )
    with np.errstate(divide="ignore", invalid="ignore"):  # the mapping's inverse, unused
        det = mesh.mapping().detDF(mesh.init_refdom().p)  # at the corners (elements, corners)
    corners = mesh.p[:, mesh.t]  # (dim, corners, elements)
    size = np.ptp(corners, axis=1).max(axis=0) ** mesh.dim()
    bad = (det.min(axis=1) * det.max(axis=1) <= 0) | (
        np.abs(det).min(axis=1) <= FLAT_TOLERANCE * size
    )
    if bad.any():
        raise InputError(
            "mesh.file",
            str(path),
            f"has {bad.sum():,} elements flat or folded over themselves, as a bow-tie (the "
            f"first with the corners {', '.join(map(_point, corners[:, :, np.argmax(bad)].T))}"
            "): an element's corners go in order around it",
        )
    _check_one_body(mesh, path)


def _check_one_body(mesh, path):
    n_el = mesh.t.shape[1]
    incidence = sp.coo_matrix(
        (np.ones(mesh.t.size), (mesh.t.ravel(), np.tile(np.arange(n_el), mesh.t.shape[0]))),
        shape=(mesh.p.shape[1], n_el),
    ).tocsr()
    parts, label = connected_components(incidence.T @ incidence, directed=False)
    if parts > 1:
        sizes = ", ".join(f"{n:,}" for n in sorted(np.bincount(label), reverse=True)[:4])
        raise InputError(
            "mesh.file",
            str(path),
            f"has {parts} parts not joined to each other (of {sizes}{', ...' if parts > 4 else ''}"
            " elements): a block is one body (a part of its own would float)",
        )


def named_boundaries(mesh):
    """scikit-fem's boundaries of ``mesh`` that have a name (a physical group of a Gmsh
    file without one is read under None)."""
    return {k: v for k, v in (mesh.boundaries or {}).items() if isinstance(k, str)}


def _group_cells(m, name, dim):
    """The boundary cells (node indices of the file) of the physical group ``name``."""
    types = _FACET_TYPES[dim]
    if name in m.field_data and "gmsh:physical" in m.cell_data:
        tag = int(m.field_data[name][0])
        found = [
            c.data[np.asarray(tags) == tag]
            for c, tags in zip(m.cells, m.cell_data["gmsh:physical"], strict=True)
            if c.type in types
        ]
        return [f for f in found if len(f)]
    if name in m.cell_sets_dict:
        return [m.cells_dict[k][v] for k, v in m.cell_sets_dict[name].items() if k in types]
    return []


def check_boundary(m, node, mesh, name, key, path):
    """InputError (``key``) unless every cell of the boundary ``name`` of meshio's
    ``m`` (the file as read; ``node`` maps its nodes to ``mesh``'s) is a facet on the
    boundary of ``mesh`` (scikit-fem drops the others without a word)."""
    groups = _group_cells(m, name, mesh.dim())
    if not groups:
        return
    facets = np.sort(mesh.facets[:, mesh.boundary_facets()].T, axis=1)
    known = {tuple(f) for f in facets.tolist()}
    file_cells = np.vstack([g[:, : facets.shape[1]] for g in groups if g.shape[1] >= 2])
    mapped = np.sort(node[file_cells], axis=1)
    lost = np.array([tuple(f) not in known for f in mapped.tolist()])
    if lost.any():
        cells, facet = _FACET_NAMES[mesh.dim()]
        first = file_cells[np.argmax(lost)]
        raise InputError(
            key,
            name,
            f"{lost.sum():,} of the {len(lost):,} {cells} of this boundary in {path} are not "
            f"{facet} of an element on the block's boundary (the first at "
            f"{', '.join(_point(x) for x in m.points[first])})",
        )


def _shown(name, limit=80):
    return name if len(name) <= limit else f"{name[:limit]}... ({len(name):,} characters)"


def file_path(base_dir, name):
    """The absolute path of the mesh file ``name`` (relative to ``base_dir``), or one
    InputError naming ``mesh.file``: a NUL character, a symlink loop, a name too long, a
    path that is not UTF-8 (a run's scene file, UTF-8, records it)."""
    if "\x00" in name:
        raise InputError("mesh.file", name, "must not contain a NUL character")
    try:
        path = (Path(base_dir) / name).resolve()
        path.is_file()  # an error of the system (a name too long) shows here
    except RuntimeError:  # Python 3.11's resolve
        raise InputError("mesh.file", _shown(name), "is a symlink loop") from None
    except OSError as err:
        reason = err.strerror or type(err).__name__
        raise InputError("mesh.file", _shown(name), f"cannot be opened: {reason}") from None
    try:
        str(path).encode("utf-8")
    except UnicodeEncodeError:
        raise InputError(
            "mesh.file",
            _shown(name),
            f"is at {_shown(ascii(str(path)))}, a path that is not UTF-8: a run's scene file "
            "(UTF-8) could not record it; rename the folder",
        ) from None
    return path
