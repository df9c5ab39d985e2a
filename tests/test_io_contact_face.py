"""The contact face series (``contact_face/``): the face's geometry, and the block's
fields at its nodes.

A frictionless uniform press is the patch test's state (test_fe_patch): the pressure
is uniform, so its integral over the face's cells is the resultant Fn of history.csv
exactly, which holds only if the cells tile the face (quadrilaterals in cyclic order,
no facet missing or twice).
"""

import meshio
import numpy as np
import pytest
from test_fe_support import read_history, run

from fefric.io.folder import CONTACT_FACE_FOLDER as FACE_FOLDER
from fefric.io.output import read_pvd, step_file

pyvista = pytest.importorskip("pyvista")

BOXES = {2: [1.0, 0.4], 3: [1.0, 0.8, 0.4]}
CELLS = {2: [5, 2], 3: [4, 3, 2]}


def _press(dim, element):
    return {
        "mesh": {"box": BOXES[dim], "cells": CELLS[dim], "element": element},
        "material": {"E": 2.0, "nu": 0.0},
        "load": [{"steps": 2, "displacement": [0.0] * (dim - 1) + [-0.01]}],
    }


@pytest.mark.parametrize("dim, element", [(3, "hex1"), (3, "tet1"), (2, "quad1"), (2, "tri1")])
def test_the_face_tiles_the_contact_side_and_carries_the_blocks_fields(out_dir, dim, element):
    run(_press(dim, element), out_dir)
    history = read_history(out_dir)
    assert read_pvd(out_dir / FACE_FOLDER) == read_pvd(out_dir)  # the same steps, times
    block = meshio.read(out_dir / step_file(2))
    face = pyvista.read(out_dir / FACE_FOLDER / step_file(2))
    nodes = np.asarray(face.point_data["block_node"])
    on_plane = np.flatnonzero(np.isclose(block.points[:, dim - 1], 0.0))
    np.testing.assert_array_equal(nodes, on_plane)
    np.testing.assert_array_equal(face.points, block.points[nodes])
    for name, values in block.point_data.items():
        np.testing.assert_array_equal(face.point_data[name], values[nodes], err_msg=name)
    # the cells cover the face once: its area (2D: its length per unit thickness)
    sizes = face.compute_cell_sizes(length=True, area=True, volume=False)
    measure = sizes.cell_data["Area" if dim == 3 else "Length"]
    assert np.all(measure > 0)
    assert measure.sum() == pytest.approx(np.prod(BOXES[dim][:-1]), rel=1e-12)
    # the uniform pressure integrates to the resultant
    p = face.point_data["contact_pressure"]
    assert np.ptp(p) <= 1e-10 * p.max()
    integral = face.integrate_data().point_data["contact_pressure"][0]
    assert integral == pytest.approx(history["Fn"][-1], rel=1e-10)


def test_a_file_meshs_face_is_its_named_contact_boundary(out_dir):
    """The half cylinder's arc: the face's points are the nodes on the circle."""
    from pathlib import Path

    mesh_file = Path(__file__).resolve().parents[1] / "meshes" / "half_cylinder_2d.msh"
    scene = {
        "mesh": {"file": str(mesh_file), "contact": "contact", "loaded": "loaded"},
        "load": [{"steps": 1, "displacement": [0.0, -0.002]}],
    }
    run(scene, out_dir)
    face = pyvista.read(out_dir / FACE_FOLDER / step_file(1))
    x, y = face.points[:, 0], face.points[:, 1]
    np.testing.assert_allclose(np.hypot(x, y - 1.0), 1.0, atol=1e-9)
    assert face.n_cells == face.n_points - 1  # an open arc of lines
    assert face.point_data["contact_pressure"].max() > 0.0


def test_a_run_without_fields_writes_no_face(out_dir):
    from fefric.io.scene import scene_from_dict
    from fefric.run import run_scene

    run_scene(scene_from_dict(_press(2, "quad1")), out_dir, write=False)
    assert not (out_dir / FACE_FOLDER).exists()
