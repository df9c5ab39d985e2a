"""The bounds of fefric/validate.py are not arbitrary: inside them a run is exact where
it should be (the solution scales with E and the lengths, a normal is only a direction)
and the edges of what the contact solver is said to converge on do converge."""

import copy

import numpy as np
import pytest

from fefric.errors import InputError
from fefric.io.scene import scene_from_dict
from fefric.run import run_scene
from fefric.validate import CONTACT_ANISOTROPY_MIN, CONTACT_SUPERELLIPSE_N_MIN, MAGNITUDE

PRESS_SLIDE = {
    "mesh": {"box": [1.0, 0.5], "cells": [8, 4]},
    "friction": {"limit": "coulomb", "mu": 0.3},
    "load": [
        {"steps": 2, "displacement": [0.0, -0.002]},
        {"steps": 3, "displacement": [0.01, -0.002]},
    ],
}


def _forces(d, out):
    """(Fx, Fy) of every step of the scene ``d`` (history.csv)."""
    run_scene(scene_from_dict(d), out, write=False)
    history = np.genfromtxt(out / "history.csv", delimiter=",", names=True)
    return np.column_stack([history["Fx"], history["Fy"]])


def _scaled(length=1.0, E=1.0):
    d = copy.deepcopy(PRESS_SLIDE)
    d["mesh"]["box"] = [length * x for x in d["mesh"]["box"]]
    d["material"] = {"E": E}
    for segment in d["load"]:
        segment["displacement"] = [length * x for x in segment["displacement"]]
    return d


@pytest.mark.parametrize("E", [1.0 / MAGNITUDE, MAGNITUDE])
def test_forces_scale_with_E_at_the_bounds(tmp_path, E):
    reference = _forces(_scaled(), tmp_path / "one")
    np.testing.assert_allclose(
        _forces(_scaled(E=E), tmp_path / "E") / E, reference, rtol=1e-9, atol=1e-12
    )


@pytest.mark.parametrize("length", [2.0 / MAGNITUDE, MAGNITUDE])
def test_forces_scale_with_the_lengths_at_the_bounds(tmp_path, length):
    """Plane strain: a force per unit thickness is E times a length; the same strains
    give forces in proportion to the lengths (the box faces found at any size; the
    box's short side 0.5 is then at the lower bound)."""
    reference = _forces(_scaled(), tmp_path / "one")
    np.testing.assert_allclose(
        _forces(_scaled(length=length), tmp_path / "L") / length, reference, rtol=1e-9, atol=1e-12
    )


@pytest.mark.parametrize("size", [1e200, 1e-200, 5e-324])
def test_a_normal_is_a_direction_of_any_size(tmp_path, size):
    reference = _forces(PRESS_SLIDE, tmp_path / "one")
    d = copy.deepcopy(PRESS_SLIDE)
    d["plane"] = {"normal": [0.0, size]}
    assert scene_from_dict(d).plane.normal == (0.0, 1.0)
    np.testing.assert_array_equal(_forces(d, tmp_path / "n"), reference)


def _sliding_3d(friction):
    return {
        "mesh": {"box": [1.0, 1.0, 0.5], "cells": [4, 4, 2]},
        "friction": friction,
        "load": [
            {"steps": 3, "displacement": [0.0, 0.0, -0.01]},
            {"steps": 6, "displacement": [0.05, 0.02, -0.01]},
        ],
    }


def test_thinnest_ellipse_allowed_converges(tmp_path):
    """m = c2/c1 = CONTACT_ANISOTROPY_MIN runs to the end (a ten times thinner ellipse
    fails in its first step after all cuts); a thinner one is refused."""
    c1 = 0.4
    friction = {"limit": "elliptic", "c1": c1, "c2": c1 * CONTACT_ANISOTROPY_MIN, "theta": 0.5}
    summary = run_scene(scene_from_dict(_sliding_3d(friction)), tmp_path, write=False)
    assert summary.steps == 9
    thinner = dict(friction, c2=0.99 * friction["c2"])
    with pytest.raises(InputError) as info:
        scene_from_dict(_sliding_3d(thinner))
    assert info.value.key == "friction.c2"


def test_sharpest_superellipse_allowed_converges(tmp_path):
    """With the associated potential (the slip direction the normal of f) n is bounded;
    with the elliptic potential any n ≥ 1 runs, the rhombus n = 1 too."""
    friction = {"limit": "superelliptic", "c1": 0.4, "c2": 0.2, "n": CONTACT_SUPERELLIPSE_N_MIN}
    assert run_scene(scene_from_dict(_sliding_3d(friction)), tmp_path, write=False).steps == 9
    with pytest.raises(InputError) as info:
        scene_from_dict(_sliding_3d(dict(friction, n=1.04)))
    assert info.value.key == "friction.n"
    rhombus = dict(friction, n=1.0, potential="elliptic", p=0.5)
    summary = run_scene(scene_from_dict(_sliding_3d(rhombus)), tmp_path / "rhombus", write=False)
    assert summary.steps == 9 and max(summary.newton_iterations) <= 8


def test_largest_step_count_is_scheduled_at_once():
    """The cap on steps: a run of 100,000 steps is accepted and scheduled whole; one more
    is not (the seconds and memory of that schedule: ``benchmarks/input_caps.py``)."""
    from fefric.solve.schedule import schedule
    from fefric.validate import MAX_STEPS

    d = copy.deepcopy(PRESS_SLIDE)
    d["load"] = [{"steps": MAX_STEPS, "displacement": [0.0, -0.001]}]
    scene = scene_from_dict(d)
    assert len(schedule(scene.loads, 2)) == MAX_STEPS
    d["load"][0]["steps"] = MAX_STEPS + 1
    with pytest.raises(InputError):
        scene_from_dict(d)
