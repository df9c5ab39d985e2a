"""Wear past the model's validity (issue 24): a block 0.1 high worn 1.56 deep ended with
exit 0 without a word. The march now says when the wear passes the elements at the
contact face, and when it is deeper than the block."""

import numpy as np
import pytest

from fefric.cli import main
from fefric.fem import box_mesh
from fefric.io.history import read_history
from fefric.io.toml_writer import dumps
from fefric.solve.wear_depth import wear_limits

FORCE = 0.02  # a dead load on a face of length 2: mean pressure 0.01


def _scene(path, gamma, cells=(8, 2)):
    """A 2D block 0.1 high pressed by a dead load, then strokes back and forth, each
    computed cycle's wear counting 8 times."""
    load = [
        {"steps": 2, "displacement": [0.0, "free"], "force": ["free", -FORCE]},
        {"steps": 4, "displacement": [0.1, "free"], "force": ["free", -FORCE]},
        {"steps": 4, "displacement": [0.0, "free"], "force": ["free", -FORCE]},
    ]
    scene = {
        "mesh": {"box": [2.0, 0.1], "cells": list(cells)},
        "material": {"E": 1.0, "nu": 0.0},
        "contact": {"penalty_normal": 10.0, "penalty_tangential": 100.0},
        "friction": {"limit": "coulomb", "mu": 0.4},
        "wear": {"gamma": gamma, "q": 1.0},
        "load": load,
        "cycles": {"count": 80, "first": 2, "accelerate": 8.0},
    }
    path.write_text(dumps(scene), encoding="utf-8")
    return path


def test_the_limits_are_the_heights_along_the_normal():
    """The elements at the face of a 4 x 2 box 0.1 high are 0.05 high; a plane tilted by
    90 degrees presses the box's side: the heights are then its width and columns."""
    assert wear_limits(box_mesh([1.0, 0.1], [4, 2]), [0.0, 1.0]) == (0.05, 0.1)
    side = box_mesh([1.0, 0.1], [4, 2], plane_normal=[1.0, 0.0])
    assert wear_limits(side, [1.0, 0.0]) == pytest.approx((0.25, 1.0))


def test_wear_past_the_elements_and_the_block_is_said(tmp_path, capsys):
    """Each once, at the step the deepest wear passes it (the history's max_wear_depth),
    the run going on to its end."""
    out = tmp_path / "run"
    assert main(["run", str(_scene(tmp_path / "s.toml", gamma=10.0)), "--out", str(out)]) == 0
    err = capsys.readouterr().err.splitlines()
    past = [line for line in err if "past the elements at its contact face" in line]
    block = "deeper than the block (0.1 along the plane's normal)"
    deeper = [line for line in err if block in line]
    assert len(past) == 1 and len(deeper) == 1
    assert "0.05 high at the contact face" in past[0] and "describe no body" in deeper[0]
    depth = np.asarray(read_history(out)["max_wear_depth"], dtype=float)
    for line, limit in ((past[0], 0.05), (deeper[0], 0.1)):
        step = int(line.split("step ")[1].split(":")[0])
        assert depth[step - 2] < limit <= depth[step - 1]  # history rows from step 1


def test_a_run_from_python_says_it_too(tmp_path, capsys):
    from fefric.io.scene import load_scene
    from fefric.run import run_scene

    run_scene(load_scene(_scene(tmp_path / "s.toml", gamma=10.0)), tmp_path / "run")
    assert "fefric: warning: step" in capsys.readouterr().err


def test_wear_within_the_elements_says_nothing(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", str(_scene(tmp_path / "s.toml", gamma=0.1)), "--out", str(out)]) == 0
    assert "worn" not in capsys.readouterr().err
