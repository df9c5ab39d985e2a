"""Block meshes: box faces picked from the plane normal, file meshes, validation."""

from pathlib import Path

import meshio
import numpy as np
import pytest
import skfem as fem
from skfem.io.meshio import HEX_MAPPING

from fefric.errors import InputError
from fefric.fem import box_mesh, element_names, file_mesh
from fefric.io.scene import scene_from_dict

MESHES = Path(__file__).resolve().parents[1] / "meshes"
SIZE3 = [1.0, 2.0, 0.5]


def _on_face(bm, nodes, axis, value):
    return np.allclose(bm.points[nodes, axis], value)


@pytest.mark.parametrize("element", ["hex1", "tet1"])
@pytest.mark.parametrize(
    ("normal", "axis", "contact_at", "loaded_at"),
    [
        ([0, 0, 1], 2, 0.0, 0.5),
        ([0, 0, -1], 2, 0.5, 0.0),
        ([1, 0, 0], 0, 0.0, 1.0),
        ([-1, 0, 0], 0, 1.0, 0.0),
        ([0.3, -0.2, 0.9], 2, 0.0, 0.5),  # inclined, mostly +z
        ([0.2, -0.9, 0.3], 1, 2.0, 0.0),  # inclined, mostly -y
    ],
)
def test_box_faces_3d(element, normal, axis, contact_at, loaded_at):
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    bm = box_mesh(SIZE3, [2, 3, 2], element, n)
    assert bm.dim == 3 and bm.element == element
    assert _on_face(bm, bm.contact_nodes, axis, contact_at)
    assert _on_face(bm, bm.loaded_nodes, axis, loaded_at)
    cells = [2, 3, 2]
    others = [c + 1 for i, c in enumerate(cells) if i != axis]
    assert len(bm.contact_nodes) == len(bm.loaded_nodes) == others[0] * others[1]
    # the facets really are the whole face: their measure is the face area
    face_area = np.prod([s for i, s in enumerate(SIZE3) if i != axis])
    fb = fem.FacetBasis(
        bm.mesh,
        fem.ElementHex1() if element == "hex1" else fem.ElementTetP1(),
        facets=bm.contact_facets,
    )
    assert np.isclose(fb.dx.sum(), face_area)


@pytest.mark.parametrize("element", ["quad1", "tri1"])
@pytest.mark.parametrize(
    ("normal", "axis", "contact_at", "loaded_at"),
    [
        ([0, 1], 1, 0.0, 1.0),
        ([0, -1], 1, 1.0, 0.0),
        ([1, 0], 0, 0.0, 2.0),
        ([0.6, -0.8], 1, 1.0, 0.0),
    ],
)
def test_box_faces_2d(element, normal, axis, contact_at, loaded_at):
    bm = box_mesh([2.0, 1.0], [4, 2], element, normal)
    assert bm.dim == 2 and bm.points.shape == (15, 2)
    assert _on_face(bm, bm.contact_nodes, axis, contact_at)
    assert _on_face(bm, bm.loaded_nodes, axis, loaded_at)
    assert np.all(np.diff(bm.contact_nodes) > 0)


def test_default_normal_and_h():
    bm = box_mesh([1.0, 1.0, 0.5], [4, 2, 2], "hex1")
    assert _on_face(bm, bm.contact_nodes, 2, 0.0)
    assert np.isclose(bm.h_contact, (4 * 3 * 0.25 + 5 * 2 * 0.5) / (12 + 10))
    assert np.isclose(box_mesh([2.0, 1.0], [8, 1], "quad1").h_contact, 0.25)


@pytest.mark.parametrize(
    ("size", "cells", "element", "key"),
    [
        ([1.0], [1], "quad1", "mesh.box"),
        ([1.0, -1.0], [1, 1], "quad1", "mesh.box[1]"),
        ([1.0, 1.0], [1, 1, 1], "quad1", "mesh.cells"),
        ([1.0, 1.0], [1, 0], "quad1", "mesh.cells[1]"),
        ([1.0, 1.0], [1, 1.5], "quad1", "mesh.cells[1]"),
        ([1.0, 1.0], [1, 1], "hex1", "mesh.element"),
        ([1.0, 1.0, 1.0], [1, 1, 1], "hex8", "mesh.element"),
    ],
)
def test_box_validation(size, cells, element, key):
    """A box is checked once, by the scene schema (box_mesh takes it as given)."""
    load = {"steps": 1, "displacement": [0.0] * len(size)}
    with pytest.raises(InputError) as err:
        scene_from_dict({"mesh": {"box": size, "cells": cells, "element": element}, "load": [load]})
    assert err.value.key == key


def test_box_element_message():
    with pytest.raises(
        InputError, match=r"mesh.element = 'hex8': must be one of 'hex1', 'tet1', 'hex2'"
    ):
        scene_from_dict(
            {
                "mesh": {"box": [1.0, 1.0, 1.0], "cells": [1, 1, 1], "element": "hex8"},
                "load": [{"steps": 1, "displacement": [0.0, 0.0, 0.0]}],
            }
        )
    assert element_names(2) == ("quad1", "tri1", "quad2", "tri2")
    assert element_names(3) == ("hex1", "tet1", "hex2")


def test_half_cylinder_file():
    bm = file_mesh(MESHES / "half_cylinder_2d.msh")
    assert bm.dim == 2 and bm.element == "tri1" and bm.nnodes < 6000
    p = bm.points
    # contact = the arc of the circle about (0, 1), loaded = the flat top
    assert np.allclose(np.linalg.norm(p[bm.contact_nodes] - [0.0, 1.0], axis=1), 1.0)
    assert np.allclose(p[bm.loaded_nodes, 1], 1.0)
    assert np.isclose(p[:, 1].min(), 0.0)
    # the element size near the contact point is about R/100
    c = bm.mesh.facets[:, bm.contact_facets]
    near = np.abs(p[c].mean(axis=0)[:, 0]) < 0.2
    lengths = np.linalg.norm(p[c[0]] - p[c[1]], axis=1)
    assert 0.005 < lengths[near].max() < 0.015
    assert lengths.max() > 4 * lengths[near].max()


def test_file_mesh_3d_and_errors(tmp_path):
    bm = file_mesh(MESHES / "block_tet_3d.msh")
    assert bm.dim == 3 and bm.element == "tet1"
    assert np.allclose(bm.points[bm.contact_nodes, 2], 0.0)
    assert np.allclose(bm.points[bm.loaded_nodes, 2], 0.5)
    with pytest.raises(InputError) as err:
        file_mesh(MESHES / "block_tet_3d.msh", contact_name="bottom")
    assert err.value.key == "mesh.contact" and "'contact', 'loaded'" in str(err.value)
    with pytest.raises(InputError) as err:
        file_mesh(MESHES / "block_tet_3d.msh", loaded_name="top")
    assert err.value.key == "mesh.loaded"
    with pytest.raises(InputError) as err:
        file_mesh(tmp_path / "nope.msh")
    assert err.value.key == "mesh.file"
    bad = tmp_path / "bad.msh"
    bad.write_text("not a mesh")
    with pytest.raises(InputError) as err:
        file_mesh(bad)
    assert err.value.key == "mesh.file"


def test_file_mesh_hex_roundtrip(tmp_path):
    """A hex box written with meshio (Gmsh 4.1) reads back with the same faces."""
    box = box_mesh([1.0, 1.0, 0.5], [3, 2, 2], "hex1")
    m = box.mesh
    cells = [
        meshio.CellBlock("quad", m.facets[:, box.contact_facets].T),
        meshio.CellBlock("quad", m.facets[:, box.loaded_facets].T),
        meshio.CellBlock("hexahedron", m.t[HEX_MAPPING[:8]].T),  # skfem -> meshio order
    ]
    tags = [np.full(len(c.data), i + 1) for i, c in enumerate(cells)]
    out = tmp_path / "box.msh"
    meshio.write(
        out,
        meshio.Mesh(
            m.p.T,
            cells,
            cell_data={"gmsh:physical": tags, "gmsh:geometrical": tags},
            field_data={
                "floor": np.array([1, 2]),
                "lid": np.array([2, 2]),
                "body": np.array([3, 3]),
            },
        ),
        file_format="gmsh22",
        binary=False,
    )
    bm = file_mesh(out, "floor", "lid")
    assert bm.element == "hex1"
    assert np.array_equal(bm.contact_nodes, box.contact_nodes)
    assert np.array_equal(bm.loaded_nodes, box.loaded_nodes)
    assert np.isclose(bm.h_contact, box.h_contact)
