r"""Curved bodies meshed with Gmsh: a spherical cap, a half cylinder (a half disc in 2D)
and a pin with a rounded edge, standing on the plane z = 0 (2D: y = 0).

Each body touches the plane first at the origin (the sphere, the 2D half disc), along
the y axis (the 3D half cylinder) or with its flat end (the pin). Its boundaries are
the physical groups ``contact`` (the surface that can touch the plane: the curved
surface within ``fine_radius`` of the first contact, or the pin's flat end and rounded
edge), ``loaded`` (the flat top) and ``side`` (the rest, free). The element size is ``size`` within
``fine_radius`` of the first contact, and grows from there by ``grading`` per unit
distance up to ``size_far``:

.. math::
    h(d) = \min\big(h_{far}, \max(h, h + g\,(d - r_{fine}))\big).

The same keys give the same mesh (one thread, Gmsh's fixed seeds): a resumed run meshes
the body again and gets the nodes its checkpoint was written for.
"""

import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fefric.errors import InputError

__all__ = [
    "Shape",
    "SHAPES",
    "GMSH_PACKAGES",
    "estimated_cells",
    "load_gmsh",
    "shape_msh",
    "shape_block",
]

#: The bodies, by their ``mesh.shape`` name.
SHAPES = ("sphere", "cylinder", "pin")

#: The Debian packages of the libraries the ``gmsh`` wheel's libgmsh loads that a
#: minimal Debian lacks (``ldd`` of libgmsh, README).
GMSH_PACKAGES = "libgl1 libglu1-mesa libxcursor1 libxft2 libxinerama1 libgomp1"

#: Gmsh's elements per unit measure where its size field is h, times h^dim, by dimension
#: and whether they are subdivided (hexahedra from tetrahedra, quadrilaterals from
#: triangles), measured on the graded bodies of the tests (to within a factor of 2.5).
_CELLS_PER_SIZE = {(2, False): 2.5, (2, True): 2.5, (3, False): 5.5, (3, True): 7.0}


@dataclass(frozen=True)
class Shape:
    """A generated body: its kind, dimension, element and the lengths of the
    ``[mesh]`` table (validated by :mod:`fefric.io.scene_mesh`)."""

    kind: str
    dim: int
    element: str
    radius: float
    height: float
    size: float
    size_far: float
    fine_radius: float
    grading: float
    length: float | None = None
    edge_radius: float = 0.0

    @property
    def split(self):
        """The height below which the curved surface is ``contact``: the part within
        ``fine_radius`` of the first contact (a chord d from the lowest point of a
        circle rises d²/2R), at most half of min(height, radius); the pin's flat end and
        rounded edge. Only there is the mesh fine enough for contact, and a smaller
        contact boundary keeps the contact problem small."""
        if self.kind == "pin":
            return self.edge_radius
        within = self.fine_radius**2 / (2.0 * self.radius)
        return min(within, 0.5 * min(self.height, self.radius))

    @property
    def subdivided(self):
        """Quadrilaterals and hexahedra come from Gmsh's subdivision of triangles and
        tetrahedra, which halves the size."""
        return self.element[:3] in ("qua", "hex")

    @property
    def order(self):
        return 2 if self.element.endswith("2") else 1


def size_at(shape, d):
    """The element size h(d) at distance d from the first contact (module docstring)."""
    grown = shape.size + shape.grading * (np.asarray(d, dtype=float) - shape.fine_radius)
    return np.minimum(shape.size_far, np.maximum(shape.size, grown))


def _distance(shape, x):
    """Distance from the first contact point (line, flat end) of points x (n, dim)."""
    if shape.kind == "pin":
        flat = shape.radius - shape.edge_radius
        return np.hypot(np.maximum(0.0, np.hypot(x[:, 0], x[:, 1]) - flat), x[:, 2])
    if shape.dim == 3 and shape.kind == "cylinder":
        return np.hypot(x[:, 0], x[:, 2])
    return np.linalg.norm(x, axis=1)


def _distance_formula(shape):
    """:func:`_distance` in Gmsh's MathEval syntax."""
    if shape.kind == "pin":
        flat = shape.radius - shape.edge_radius
        return f"Sqrt(Max(0, Sqrt(x^2 + y^2) - {flat!r})^2 + z^2)"
    if shape.dim == 3 and shape.kind == "cylinder":
        return "Sqrt(x^2 + z^2)"
    return "Sqrt(x^2 + y^2 + z^2)"


def _inside(shape, x):
    """Which points x (n, dim) lie in the body."""
    R, H, up = shape.radius, shape.height, x[:, -1]
    below = (up >= 0.0) & (up <= H)
    if shape.kind == "pin":
        r = np.hypot(x[:, 0], x[:, 1])
        e = shape.edge_radius
        edge = (r <= R - e) | (up >= e) | (np.hypot(r - (R - e), e - up) <= e)
        return below & (r <= R) & edge
    if shape.dim == 3 and shape.kind == "cylinder":
        return below & (np.hypot(x[:, 0], up - R) <= R) & (np.abs(x[:, 1]) <= 0.5 * shape.length)
    centre = np.zeros(shape.dim)
    centre[-1] = R
    return below & (np.linalg.norm(x - centre, axis=1) <= R)


def _near_box(shape, d):
    """(low, high) corners of a box that holds every point of the body within d of the
    first contact."""
    R, H, dim = shape.radius, shape.height, shape.dim
    reach = d + (shape.radius - shape.edge_radius if shape.kind == "pin" else 0.0)
    low, high = np.full(dim, -min(reach, R)), np.full(dim, min(reach, R))
    low[-1], high[-1] = 0.0, min(d, H)
    if dim == 3 and shape.kind == "cylinder":
        low[1], high[1] = -0.5 * shape.length, 0.5 * shape.length
    return low, high


def _volume_within(shape, d, points=24):
    """Measure of the body within distance d of the first contact (a grid's count)."""
    low, high = _near_box(shape, d)
    middle = (np.arange(points) + 0.5) / points
    axes = [lo + middle * (hi - lo) for lo, hi in zip(low, high, strict=True)]
    x = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(low))
    inside = _inside(shape, x) & (_distance(shape, x) <= d)
    return np.prod(high - low) * np.count_nonzero(inside) / len(x)


def estimated_cells(shape):
    """The number of elements Gmsh makes of ``shape``, to within a factor of 2.5,
    without meshing: the element density c h(d)^-dim integrated over shells of distance
    from the first contact (their measures counted on grids), so that a mesh too large
    for the memory is refused in a fraction of a second.
    """
    diameter = 2.0 * max(shape.radius, shape.height, shape.length or 0.0)
    d = np.geomspace(shape.size / 4.0, 2.0 * diameter, 48)
    within = np.array([_volume_within(shape, x) for x in d])
    shells = np.diff(within, prepend=0.0)
    middle = np.sqrt(d * np.concatenate([[d[0]], d[:-1]]))
    density = _CELLS_PER_SIZE[shape.dim, shape.subdivided] / size_at(shape, middle) ** shape.dim
    return int(np.sum(shells * density))


def load_gmsh():
    """The gmsh module, or the one-line error naming it and how to install it."""
    try:
        import gmsh
    except (ImportError, OSError) as err:  # not installed, or its libraries missing
        raise InputError(
            "mesh.shape",
            "gmsh",
            f"needs Gmsh, which cannot be loaded ({err}): pip install gmsh (on Debian or "
            f"Ubuntu also: apt-get install {GMSH_PACKAGES})",
        ) from None
    return gmsh


def _whole(shape, occ):
    """The sphere or cylinder (2D: the disc) touching the plane at the origin."""
    R = shape.radius
    if shape.dim == 2:
        return (2, occ.addDisk(0.0, R, 0.0, R, R))
    if shape.kind == "sphere":
        return (3, occ.addSphere(0.0, 0.0, R, R))
    return (3, occ.addCylinder(0.0, -shape.length / 2, R, 0.0, shape.length, 0.0, R))


def _slab(shape, occ, x0, x1, z0, z1):
    """The box (2D: rectangle) x0 < x < x1, z0 < z < z1, across the body in y."""
    if shape.dim == 2:
        return (2, occ.addRectangle(x0, z0, 0.0, x1 - x0, z1 - z0))
    w = shape.radius + (shape.length or 0.0)
    return (3, occ.addBox(x0, -w, z0, x1 - x0, 2 * w, z1 - z0))


def _pin(shape, occ):
    R = shape.radius
    body = occ.addCylinder(0.0, 0.0, 0.0, 0.0, 0.0, shape.height, R)
    if shape.edge_radius == 0.0:
        return [(3, body)]
    occ.synchronize()
    tol = 1e-6 * R
    bottom = occ.getEntitiesInBoundingBox(-2 * R, -2 * R, -tol, 2 * R, 2 * R, tol, 1)
    return occ.fillet([body], [t for _, t in bottom], [shape.edge_radius])


def _solids(shape, occ):
    """The body as OCC entities (dim, tag). The sphere and the cylinder are cut at
    ``shape.split`` (so that the contact surface is one part of the boundary) and at
    x = 0 (a node at the first contact point, a mesh symmetric about it)."""
    if shape.kind == "pin":
        return _pin(shape, occ)
    R, w = shape.radius, 2.0 * shape.radius
    parts = []
    for x0, x1 in ((-w, 0.0), (0.0, w)):
        for z0, z1 in ((-R, shape.split), (shape.split, shape.height)):
            piece, _ = occ.intersect([_whole(shape, occ)], [_slab(shape, occ, x0, x1, z0, z1)])
            parts += piece
    parts, _ = occ.fragment(parts[:1], parts[1:])
    return parts


def _boundaries(shape, gmsh, parts):
    """Physical groups ``contact``, ``loaded``, ``side`` and the body's."""
    dim = shape.dim
    occ = gmsh.model.occ
    outer = gmsh.model.getBoundary(parts, combined=True, oriented=False)
    tol = 1e-9 * shape.radius
    groups = {"contact": [], "loaded": [], "side": []}
    for _, tag in outer:
        up = occ.getCenterOfMass(dim - 1, tag)[dim - 1]
        if gmsh.model.getType(dim - 1, tag) in ("Plane", "Line"):  # flat: top, end, side
            name = "loaded" if abs(up - shape.height) <= tol else "side"
            name = "contact" if abs(up) <= tol else name  # the pin's flat end
        else:
            name = "contact" if up < shape.split else "side"
        groups[name].append(tag)
    for name, tags in groups.items():
        if tags:
            gmsh.model.addPhysicalGroup(dim - 1, tags, name=name)
    gmsh.model.addPhysicalGroup(dim, [t for _, t in parts], name="body")


def _mesh_options(shape, gmsh):
    option = gmsh.option.setNumber
    factor = 2.0 if shape.subdivided else 1.0
    s, far = factor * shape.size, factor * shape.size_far
    field = gmsh.model.mesh.field
    tag = field.add("MathEval")
    d = _distance_formula(shape)
    g, rf = shape.grading, shape.fine_radius
    field.setString(tag, "F", f"Min({far!r}, Max({s!r}, {s!r} + {g!r} * ({d} - {rf!r})))")
    field.setAsBackgroundMesh(tag)
    for name in ("MeshSizeExtendFromBoundary", "MeshSizeFromPoints", "MeshSizeFromCurvature"):
        option(f"Mesh.{name}", 0)
    option("Mesh.SubdivisionAlgorithm", (1 if shape.dim == 2 else 2) if shape.subdivided else 0)
    option("Mesh.SecondOrderIncomplete", 0)  # 9-node quads, 27-node hexahedra
    option("Mesh.MshFileVersion", 4.1)
    option("Mesh.Binary", 0)


def shape_msh(shape):
    """Mesh ``shape`` with Gmsh; the ``.msh`` file (format 4.1) as bytes.

    Raises :class:`~fefric.errors.InputError` (``mesh.shape``) when Gmsh cannot be
    loaded or fails.
    """
    gmsh = load_gmsh()
    gmsh.initialize(readConfigFiles=False, interruptible=False)  # no signal handler
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.NumThreads", 1)
        gmsh.model.add(shape.kind)
        parts = _solids(shape, gmsh.model.occ)
        gmsh.model.occ.synchronize()
        _boundaries(shape, gmsh, parts)
        _mesh_options(shape, gmsh)
        gmsh.model.mesh.generate(shape.dim)
        if shape.order == 2:
            gmsh.model.mesh.setOrder(2)
        with tempfile.TemporaryDirectory() as folder:
            path = Path(folder) / "generated.msh"  # Gmsh writes a file, by its suffix
            gmsh.write(str(path))
            return path.read_bytes()
    except Exception as err:  # Gmsh raises Exception with its last error
        raise InputError("mesh.shape", shape.kind, f"Gmsh failed: {err}") from None
    finally:
        gmsh.finalize()


def shape_block(shape):
    """The :class:`~fefric.fem.mesh.BlockMesh` of ``shape`` (its Gmsh file kept as
    ``source``)."""
    from fefric.fem.mesh import msh_block

    return msh_block(shape_msh(shape), shape.element)
