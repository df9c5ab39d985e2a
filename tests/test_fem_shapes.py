"""Generated bodies (``mesh.shape``): each shape at a coarse size has its named
boundaries on the right surfaces, the exact volume and contact area (quadratic elements
follow the curved surface; the flat facets of linear ones lie inside the convex body, so
they fall short, by O(h²/R)), the same mesh for the same keys, and a size estimate
within a factor of 2.5 of what Gmsh makes."""

import math
import subprocess
import sys

import numpy as np
import pytest
import skfem as fem

from fefric.fem.areas import lumped_nodal_areas
from fefric.fem.mesh import ELEMENTS
from fefric.fem.shapes import Shape, estimated_cells, shape_block, shape_msh


def _segment(R, H):
    """Area of the part of a disc of radius R below the height H over its lowest point."""
    return R**2 * math.acos(1.0 - H / R) - (R - H) * math.sqrt(H * (2.0 * R - H))


def _arc(R, z):
    """Length of the circle of radius R below the height z over its lowest point."""
    return 2.0 * R * math.acos(1.0 - z / R)


def _pin(R, H, e):
    """Volume and flat end + rounded edge area of a pin (Pappus for the edge ring)."""
    corner = e**2 * (1.0 - math.pi / 4.0)  # the square corner less the quarter disc
    centroid = R - e + 2.0 * e / (3.0 * (4.0 - math.pi))  # its distance from the axis
    volume = math.pi * R**2 * H - 2.0 * math.pi * centroid * corner
    edge = 2.0 * math.pi * e * ((R - e) * math.pi / 2.0 + e)
    return volume, math.pi * (R - e) ** 2 + edge


def _exact(s):
    """(volume, contact area) of a shape."""
    R, H, z = s.radius, s.height, s.split
    if s.kind == "sphere":
        return math.pi * H**2 * (3.0 * R - H) / 3.0, 2.0 * math.pi * R * z
    if s.kind == "pin":
        return _pin(R, H, s.edge_radius)
    length = 1.0 if s.length is None else s.length
    return _segment(R, H) * length, _arc(R, z) * length


SHAPES = [
    (Shape("sphere", 3, "tet1", 1.0, 1.0, 0.1, 0.3, 0.6, 0.3), 0.04),
    (Shape("sphere", 3, "hex1", 1.0, 0.6, 0.1, 0.3, 0.6, 0.3), 0.015),
    (Shape("sphere", 3, "hex2", 1.0, 0.6, 0.15, 0.3, 0.6, 0.3), 1e-3),
    (Shape("cylinder", 2, "tri1", 1.0, 1.0, 0.05, 0.2, 0.25, 0.15), 0.005),
    (Shape("cylinder", 2, "quad1", 2.0, 1.5, 0.1, 0.4, 0.5, 0.15), 0.005),
    (Shape("cylinder", 2, "tri2", 1.0, 1.0, 0.05, 0.2, 0.25, 0.15), 1e-5),
    (Shape("cylinder", 2, "quad2", 1.0, 1.0, 0.05, 0.2, 0.25, 0.15), 1e-5),
    (Shape("cylinder", 3, "tet1", 1.0, 1.0, 0.1, 0.3, 0.6, 0.3, length=1.5), 0.015),
    (Shape("pin", 3, "tet1", 0.5, 0.8, 0.05, 0.2, 0.1, 0.3, edge_radius=0.1), 0.015),
    (Shape("pin", 3, "hex1", 0.5, 0.8, 0.06, 0.2, 0.1, 0.3, edge_radius=0.0), 0.015),
]


def _id(case):
    s = case[0] if isinstance(case, tuple) else case
    return f"{s.kind}{s.dim}d-{s.element}"


@pytest.mark.parametrize("shape, rtol", SHAPES, ids=[_id(c) for c in SHAPES])
def test_shape_boundaries_volume_and_contact_area(shape, rtol):
    block = shape_block(shape)
    kind = ELEMENTS[shape.element]
    assert block.element == shape.element and block.dim == shape.dim
    x = block.points
    up = x[:, -1]
    # the loaded face is the flat top; the contact surface lies below the split height,
    # on the curved surface (or the pin's flat end); they share no node
    assert np.allclose(up[block.loaded_nodes], shape.height)
    assert up[block.contact_nodes].max() <= shape.split * (1 + 1e-9) + 1e-12
    assert np.intersect1d(block.contact_nodes, block.loaded_nodes).size == 0
    assert up.min() == pytest.approx(0.0, abs=1e-12)
    if shape.kind == "sphere" or (shape.kind == "cylinder" and shape.dim == 2):
        centre = np.zeros(shape.dim)
        centre[-1] = shape.radius
        r = np.linalg.norm(x[block.contact_nodes] - centre, axis=1)
        np.testing.assert_allclose(r, shape.radius, rtol=1e-6)
    volume_exact, area_exact = _exact(shape)
    volume = fem.Basis(block.mesh, kind.scalar(), intorder=kind.intorder).dx.sum()
    areas = lumped_nodal_areas(block, block.contact_facets, block.contact_nodes)
    errors = np.array([volume / volume_exact, areas.sum() / area_exact]) - 1.0
    assert np.all(np.abs(errors) < rtol)
    if kind.degree == 1:
        assert np.all(errors < 0.0)  # inscribed facets
    assert areas.min() > 0.0  # every contact node carries force, quadratic ones too
    # the elements Gmsh made, against the estimate that refuses a mesh too large
    assert 1 / 2.5 < estimated_cells(shape) / block.mesh.t.shape[1] < 2.5


def test_size_grades_from_the_first_contact():
    """Edges near the contact point have about ``size``, far ones about ``size_far``."""
    shape = Shape("cylinder", 2, "tri1", 1.0, 1.0, 0.02, 0.2, 0.2, 0.3)
    block = shape_block(shape)
    m = block.mesh
    ends = m.p[:, m.facets]
    middle = ends.mean(axis=1)
    length = np.linalg.norm(ends[:, 1] - ends[:, 0], axis=0)
    near = np.linalg.norm(middle, axis=0) < 0.15
    far = np.linalg.norm(middle, axis=0) > 1.0
    assert 0.6 * shape.size < np.median(length[near]) < 1.6 * shape.size
    assert 0.6 * shape.size_far < np.median(length[far]) < 1.6 * shape.size_far


def test_same_keys_same_mesh_in_another_process():
    shape = Shape("sphere", 3, "tet1", 1.0, 1.0, 0.15, 0.4, 0.2, 0.3)
    data = shape_msh(shape)
    assert shape_msh(shape) == data
    code = (
        "import sys; from fefric.fem.shapes import Shape, shape_msh; "
        "sys.stdout.buffer.write(shape_msh(Shape('sphere', 3, 'tet1', 1.0, 1.0, 0.15, 0.4, "
        "0.2, 0.3)))"
    )
    other = subprocess.run([sys.executable, "-c", code], capture_output=True, check=True)
    assert other.stdout == data
