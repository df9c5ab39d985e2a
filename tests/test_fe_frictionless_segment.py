"""``[[load]] friction = false``: a load segment of a frictional scene without friction.

A press of a Poisson block (ν = 0.3) on the plane spreads its contact face, and the
friction locks in a radial traction. With ``friction = false`` the same press must give
the frictionless scene's answer (the same displacements, no tangential traction, no
dissipation, the pressed nodes sliding freely), and the friction is back in the next
segment: the block then slides with the Coulomb force μ Fn. Hertz's and Mindlin's
closed forms assume such a press (examples/mindlin_3d.py, benchmarks/mindlin_energy.py).
"""

import numpy as np
import pytest
from test_fe_support import point_data, run

MU = 0.3
FORCE = ["free", "free", -0.02]


def _scene(friction, press_friction=True, slide=False):
    press = {"steps": 2, "displacement": [0.0, 0.0, "free"], "force": FORCE}
    if not press_friction:
        press["friction"] = False
    loads = [press]
    if slide:  # far past the onset of sliding: every node slips
        loads.append({"steps": 4, "displacement": [0.05, 0.0, "free"], "force": FORCE})
    d = {
        "mesh": {"box": [1.0, 1.0, 0.25], "cells": [4, 4, 2], "element": "hex1"},
        "material": {"E": 1.0, "nu": 0.3},
        "contact": {"penalty_normal": 100.0, "penalty_tangential": 100.0},
        "load": loads,
    }
    if friction:
        d["friction"] = {"limit": "coulomb", "mu": MU}
    return d


def test_a_frictionless_press_is_the_frictionless_scenes_press(tmp_path):
    _, _, plain = run(_scene(False), tmp_path / "frictionless")
    _, _, off = run(_scene(True, press_friction=False), tmp_path / "off")
    _, _, on = run(_scene(True), tmp_path / "on")
    _, u_plain = point_data(tmp_path / "frictionless", 2)
    _, u_off = point_data(tmp_path / "off", 2)
    _, u_on = point_data(tmp_path / "on", 2)
    scale = np.abs(u_plain["displacement"]).max()
    assert np.abs(u_off["displacement"] - u_plain["displacement"]).max() <= 1e-10 * scale
    pressure = u_off["contact_pressure"].max()
    assert pressure > 0.0
    assert np.abs(u_off["contact_traction"][:, :2]).max() <= 1e-12 * pressure
    assert np.all(off["dissipated_energy"] == 0.0)
    # the pressed nodes slide freely: status slip, and their slip is their whole
    # tangential displacement (the plane is fixed; every node of the face is pressed
    # from the first step)
    pressed = u_off["contact_pressure"] > 0.0
    assert pressed.sum() == 25 and np.all(u_off["contact_status"][pressed] == 2)
    sliding = u_off["displacement"][pressed, :2]
    assert np.abs(sliding).max() > 1e-3 * scale
    assert np.abs(u_off["slip"][pressed, :2] - sliding).max() <= 1e-12 * scale
    # the friction on in the press locks in a traction that changes the answer
    assert np.abs(u_on["contact_traction"][:, :2]).max() > 1e-2 * pressure
    assert np.abs(u_on["displacement"] - u_plain["displacement"]).max() > 1e-4 * scale
    assert off["Fn"][-1] == pytest.approx(plain["Fn"][-1], rel=1e-12)


def test_the_friction_is_back_after_a_frictionless_segment(tmp_path):
    _, _, h = run(_scene(True, press_friction=False, slide=True), tmp_path, write=False)
    last = h[-1]
    assert last["n_slip"] == last["n_contact"] > 0  # every contact node slides
    assert -last["Ft1"] / last["Fn"] == pytest.approx(MU, rel=1e-9)
    assert abs(last["Ft2"]) <= 1e-9 * last["Fn"]
    assert h["dissipated_energy"][1] == 0.0  # the press dissipated nothing
    assert h["dissipated_energy"][-1] > 0.0


def test_a_frictionless_segment_round_trips_through_toml():
    """The run folder's scene.toml (and a resume) keep the key."""
    import tomllib

    from fefric.io.scene import scene_from_dict, scene_to_dict
    from fefric.io.toml_writer import dumps

    scene = scene_from_dict(_scene(True, press_friction=False, slide=True))
    assert [segment.friction for segment in scene.loads] == [False, True]
    assert scene_from_dict(tomllib.loads(dumps(scene_to_dict(scene)))) == scene
