"""The written series is a valid mesh: cells in VTK's node order, positive measures."""

import numpy as np
import pytest
import pyvista

from fefric.io.scene import scene_from_dict
from fefric.run import run_scene


@pytest.mark.parametrize(
    "box, cells, element",
    [
        ([1.0, 0.8, 0.5], [3, 2, 2], "hex1"),
        ([1.0, 0.8, 0.5], [2, 2, 1], "tet1"),
        ([1.0, 0.5], [3, 2], "quad1"),
        ([1.0, 0.5], [3, 2], "tri1"),
    ],
)
def test_cells_have_positive_measure_and_fill_the_block(tmp_path, box, cells, element):
    scene = scene_from_dict(
        {
            "mesh": {"box": box, "cells": cells, "element": element},
            "load": [{"steps": 1, "displacement": [0.0] * (len(box) - 1) + [-0.001]}],
        }
    )
    run_scene(scene, tmp_path)
    grid = pyvista.read(tmp_path / "step_00001.vtu")
    kind = "Volume" if len(box) == 3 else "Area"
    sizes = grid.compute_cell_sizes(length=False, area=kind == "Area", volume=kind == "Volume")
    measure = np.asarray(sizes.cell_data[kind])
    assert np.all(measure > 0.0)  # a wrong node order gives twisted cells
    np.testing.assert_allclose(measure.sum(), np.prod(box), rtol=1e-12)
