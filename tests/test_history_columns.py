"""The history columns of curved bodies and fretting loops against their definitions:
``contact_area`` (Σ lumped areas of the nodes carrying pressure), ``approach``,
``delta1``, ``delta2`` (the loaded face's mean displacement along −n, t1, t2) and
``dissipated_energy`` (the frictional work: in steady Coulomb sliding μ Fn times the
distance slid)."""

import meshio
import numpy as np
import pytest

from fefric.fem import box_mesh, lumped_nodal_areas
from fefric.io.folder import step_file
from fefric.io.history import read_history
from fefric.io.scene import scene_from_dict
from fefric.run import run_scene

MU = 0.3


def _block(load, friction=True, every=1):
    d = {
        "mesh": {"box": [1.0, 0.8, 0.4], "cells": [5, 4, 2]},
        "material": {"E": 1.0, "nu": 0.3},
        "load": load,
        "output": {"every": every},
    }
    if friction:
        d["friction"] = {"limit": "coulomb", "mu": MU}
    return scene_from_dict(d)


def test_prescribed_displacement_is_the_mean_and_the_whole_face_carries():
    press = {"steps": 2, "displacement": [0.0, 0.0, -0.01]}
    slide = {"steps": 4, "displacement": [0.05, -0.02, -0.01]}
    h = _run(_block([press, slide]))
    np.testing.assert_allclose(h["approach"], [0.005] + [0.01] * 5, rtol=1e-12)
    np.testing.assert_allclose(h["delta1"][-1], 0.05, rtol=1e-12)
    np.testing.assert_allclose(h["delta2"][-1], -0.02, rtol=1e-12)
    np.testing.assert_allclose(h["contact_area"], 1.0 * 0.8, rtol=1e-12)  # the whole face


def _run(scene, folder=None):
    import tempfile

    folder = folder or tempfile.mkdtemp()
    run_scene(scene, folder)
    return read_history(folder)


def test_dead_load_mean_displacement_every_step(tmp_path):
    """Under a dead load (x, z forces, y free) the columns are the area-weighted mean of
    the written displacement, also at the steps between outputs (output.every = 3 gives
    the same history as every step)."""
    load = [
        {"steps": 2, "displacement": ["free", "free", "free"], "force": [0.0, 0.0, -0.02]},
        {"steps": 4, "displacement": ["free", "free", "free"], "force": [0.004, 0.0, -0.02]},
    ]
    h = _run(_block(load), tmp_path / "every1")
    h3 = _run(_block(load, every=3), tmp_path / "every3")
    block = box_mesh([1.0, 0.8, 0.4], [5, 4, 2], "hex1")
    areas = lumped_nodal_areas(block, block.loaded_facets, block.loaded_nodes)
    for step in range(1, 7):
        u = meshio.read(tmp_path / "every1" / step_file(step)).point_data["displacement"]
        mean = areas @ u[block.loaded_nodes] / areas.sum()
        row = step - 1
        assert h["approach"][row] == pytest.approx(-mean[2], rel=1e-10)
        assert h["delta1"][row] == pytest.approx(mean[0], rel=1e-10, abs=1e-15)
        assert h["delta2"][row] == pytest.approx(mean[1], abs=1e-12)
    for name in ("approach", "delta1", "delta2", "contact_area", "dissipated_energy"):
        np.testing.assert_allclose(h3[name], h[name], rtol=1e-10, atol=1e-15)
    assert h["delta1"][-1] > 0.0 and h["approach"][-1] > 0.0


def test_dissipated_energy_is_mu_fn_times_the_distance_slid():
    """Steady Coulomb sliding: every node slides with the top, so each step dissipates
    μ Fn Δx; a frictionless scene has no such column."""
    press = {"steps": 2, "displacement": [0.0, 0.0, -0.01]}
    start = {"steps": 2, "displacement": [0.02, 0.0, -0.01]}  # from stick to full slip
    slide = {"steps": 4, "displacement": [0.06, 0.0, -0.01]}
    h = _run(_block([press, start, slide]))
    steps = slice(4, 8)  # steady sliding: all nodes slip
    assert np.all(h["n_slip"][steps] == h["n_contact"][steps])
    dx = np.diff(h["delta1"])[3:]
    # to the settling of the elastic tangential displacement after full slip (1e-3 at
    # the first steady step, 5e-5 at the last)
    np.testing.assert_allclose(
        np.diff(h["dissipated_energy"])[3:], MU * h["Fn"][steps] * dx, rtol=2e-3
    )
    frictionless = _run(_block([press], friction=False))
    assert "dissipated_energy" not in frictionless
