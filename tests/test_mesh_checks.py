"""Mesh files are not trusted (issue 24): each defect of a file is one line naming the
key, the file and what is wrong, through the scene as a user meets it; nodes of no
element are dropped. Each case was a traceback, or a run on a wrong body, before."""

import os

import meshio
import numpy as np
import pytest

from fefric.errors import InputError
from fefric.fem import box_mesh, file_mesh
from fefric.io.scene import scene_from_dict

BODY_TAG, CONTACT_TAG, LOADED_TAG = 3, 1, 2


def _parts(element="quad1", size=(1.0, 0.5), cells=(4, 2)):
    """points, [(meshio type, connectivity, tag)] of a box with its two boundaries."""
    box = box_mesh(list(size), list(cells), element)
    m = box.mesh
    facet = "line" if box.dim == 2 else {"hex1": "quad", "tet1": "triangle"}[element]
    body = {"quad1": "quad", "tri1": "triangle", "tet1": "tetra", "hex1": "hexahedron"}[element]
    t = m.t if element != "hex1" else m.t[[0, 3, 6, 2, 1, 5, 7, 4]]  # skfem -> meshio order
    points = np.hstack([m.p.T, np.zeros((m.p.shape[1], 1))]) if box.dim == 2 else m.p.T
    cells = [
        [facet, m.facets[:, box.contact_facets].T, CONTACT_TAG],
        [facet, m.facets[:, box.loaded_facets].T, LOADED_TAG],
        [body, t.T, BODY_TAG],
    ]
    return points, cells


def _write(path, points, cells):
    blocks = [meshio.CellBlock(kind, np.asarray(data, dtype=int)) for kind, data, _ in cells]
    tags = [np.full(len(data), tag) for _, data, tag in cells]
    dim = 3 if cells[-1][0] in ("tetra", "hexahedron") else 2
    field_data = {
        "contact": np.array([CONTACT_TAG, dim - 1]),
        "loaded": np.array([LOADED_TAG, dim - 1]),
        "body": np.array([BODY_TAG, dim]),
    }
    meshio.write(
        path,
        meshio.Mesh(
            points,
            blocks,
            cell_data={"gmsh:physical": tags, "gmsh:geometrical": tags},
            field_data=field_data,
        ),
        file_format="gmsh22",
        binary=False,
    )
    return path


def _error(path, contact="contact", loaded="loaded"):
    """The scene's one line for a mesh file (the scene schema reads it)."""
    with pytest.raises(InputError) as err:
        scene_from_dict(
            {
                "mesh": {"file": str(path), "contact": contact, "loaded": loaded},
                "load": [{"steps": 1, "displacement": [0.0, -0.01]}],
            }
        )
    text = str(err.value)
    assert "\n" not in text
    return err.value


def test_the_box_written_and_read_is_the_box(tmp_path):
    """The writer of these tests makes a file the reader takes whole (so that each defect
    below is the one thing wrong)."""
    for element in ("quad1", "tri1"):
        bm = file_mesh(_write(tmp_path / f"{element}.msh", *_parts(element)))
        box = box_mesh([1.0, 0.5], [4, 2], element)
        assert bm.element == element and bm.nnodes == box.nnodes
        assert np.array_equal(bm.contact_nodes, box.contact_nodes)


@pytest.mark.parametrize("value", [np.nan, np.inf])
def test_a_nan_coordinate(tmp_path, value):
    points, cells = _parts()
    points[4, 1] = value
    err = _error(_write(tmp_path / "m.msh", points, cells))
    assert err.key == "mesh.file" and "1 nodes with NaN or infinite coordinates" in str(err)


@pytest.mark.parametrize("factor", [1e200, 1e-200])
def test_a_block_scaled_beyond_the_bounds(tmp_path, factor):
    points, cells = _parts()
    err = _error(_write(tmp_path / "m.msh", points * factor, cells))
    assert err.key == "mesh.file" and "must be in [1e-30, 1e+30]" in str(err)


def test_a_node_of_no_element_is_dropped(tmp_path):
    """It was a traceback (a singular stiffness); now the block is the box."""
    points, cells = _parts()
    points = np.vstack([points, [[5.0, 5.0, 0.0]]])
    bm = file_mesh(_write(tmp_path / "m.msh", points, cells))
    box = box_mesh([1.0, 0.5], [4, 2], "quad1")
    assert bm.nnodes == box.nnodes and np.allclose(bm.points, box.points)


def test_a_floating_part(tmp_path):
    """A second square apart from the block: exit 0 with a part that floats, before."""
    points, cells = _parts()
    n = len(points)
    points = np.vstack([points, [[2, 0, 0], [3, 0, 0], [3, 1, 0], [2, 1, 0]]])
    cells[2][1] = np.vstack([cells[2][1], [[n, n + 1, n + 2, n + 3]]])
    err = _error(_write(tmp_path / "m.msh", points, cells))
    assert err.key == "mesh.file" and "has 2 parts not joined to each other (of 8, 1" in str(err)


def test_triangles_and_quadrilaterals_mixed(tmp_path):
    points, cells = _parts()
    quads = cells[2][1]
    split = np.vstack([quads[:2, [0, 1, 2]], quads[:2, [0, 2, 3]]])
    cells[2][1] = quads[2:]
    cells.append(["triangle", split, BODY_TAG])
    cells[2], cells[3] = cells[3], cells[2]
    err = _error(_write(tmp_path / "m.msh", points, cells))
    assert "mixes quad and triangle cells" in str(err)


def test_a_group_without_a_name(tmp_path):
    """A TypeError in file_mesh (None among the names) even with both names there."""
    points, cells = _parts()
    box = box_mesh([1.0, 0.5], [4, 2], "quad1")
    side = np.setdiff1d(box.mesh.boundary_facets(), [*box.contact_facets, *box.loaded_facets])
    cells.append(["line", box.mesh.facets[:, side].T, 7])  # tag 7 has no name
    bm = file_mesh(_write(tmp_path / "m.msh", points, cells))
    assert len(bm.contact_facets) == 4


def test_a_2d_mesh_not_at_constant_z(tmp_path):
    """z was dropped: an x-z section was blamed on the plane."""
    points, cells = _parts()
    xz = points[:, [0, 2, 1]]  # the block in the x-z plane
    err = _error(_write(tmp_path / "m.msh", xz, cells))
    assert "is a 2D mesh with z from 0 to 0.5" in str(err)


def test_a_bow_tie_quadrilateral(tmp_path):
    """Accepted before, and the forces 6 % off."""
    points, cells = _parts()
    q = cells[2][1][3]
    cells[2][1][3] = [q[0], q[1], q[3], q[2]]
    err = _error(_write(tmp_path / "m.msh", points, cells))
    assert "has 1 elements flat or folded over themselves, as a bow-tie" in str(err)


def test_a_flat_triangle(tmp_path):
    points, cells = _parts("tri1")
    tri = cells[2][1][0]
    points[tri[2]] = (points[tri[0]] + points[tri[1]]) / 2  # on the opposite edge
    err = _error(_write(tmp_path / "m.msh", points, cells))
    assert "flat or folded over themselves" in str(err)


def test_an_element_twice(tmp_path):
    """Accepted before, with the block 1 % too stiff."""
    points, cells = _parts()
    cells[2][1] = np.vstack([cells[2][1], cells[2][1][5][[1, 2, 3, 0]]])  # the same, turned
    err = _error(_write(tmp_path / "m.msh", points, cells))
    assert "has 1 elements more than once" in str(err)


def test_a_boundary_line_that_is_no_element_edge(tmp_path):
    """The line was dropped from the contact boundary without a word."""
    points, cells = _parts()
    a, b = cells[0][1][0]
    cells[0][1][0] = [a, cells[0][1][1][1]]  # from the first node to the third: two edges
    err = _error(_write(tmp_path / "m.msh", points, cells))
    assert err.key == "mesh.contact"
    assert "1 of the 4 lines of this boundary in" in str(err) and "are not edges" in str(err)


def test_an_interior_line_in_a_boundary(tmp_path):
    points, cells = _parts()
    cells[1][1] = np.vstack([cells[1][1], [[5, 6]]])  # an edge inside the block
    err = _error(_write(tmp_path / "m.msh", points, cells))
    assert err.key == "mesh.loaded" and "1 of the 5 lines" in str(err)


def test_a_3d_hexahedron_mesh_checked_too(tmp_path):
    points, cells = _parts("hex1", (1.0, 1.0, 0.5), (2, 2, 1))
    bm = file_mesh(_write(tmp_path / "ok.msh", points, cells))
    assert bm.element == "hex1"
    h = cells[2][1][0]
    cells[2][1][0] = h[[1, 0, 2, 3, 4, 5, 6, 7]]  # two corners swapped: folded
    err = _error(_write(tmp_path / "m.msh", points, cells))
    assert "folded over themselves" in str(err)


def _file_error(tmp_path, name):
    with pytest.raises(InputError) as err:
        scene_from_dict(
            {
                "mesh": {"file": name, "contact": "contact", "loaded": "loaded"},
                "load": [{"steps": 1, "displacement": [0.0, -0.01]}],
            },
            base_dir=tmp_path,
        )
    assert err.value.key == "mesh.file" and "\n" not in str(err.value)
    return str(err.value)


def test_odd_paths_are_one_line(tmp_path):
    """A symlink loop (RuntimeError), a NUL (ValueError), a name of 5000 characters
    (OSError, and its 5000 characters shown)."""
    (tmp_path / "a.msh").symlink_to(tmp_path / "b.msh")
    (tmp_path / "b.msh").symlink_to(tmp_path / "a.msh")
    assert "is a symlink loop" in _file_error(tmp_path, "a.msh")
    assert "must not contain a NUL character" in _file_error(tmp_path, "m\x00.msh")
    long = _file_error(tmp_path, "x" * 5000 + ".msh")
    assert "(5,004 characters)" in long and len(long) < 400


def test_a_folder_whose_name_is_not_utf8(tmp_path):
    """The scene validated, and writing its scene.toml failed (UnicodeEncodeError)."""
    folder = tmp_path / os.fsdecode(b"caf\xe9")
    folder.mkdir()
    _write(folder / "m.msh", *_parts())
    assert "a path that is not UTF-8" in _file_error(folder, "m.msh")
