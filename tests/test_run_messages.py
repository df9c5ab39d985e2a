"""A run that starts penetrating the plane, or never touches it, says so."""

from fefric.io.scene import scene_from_dict
from fefric.run import run_scene


def _scene(point, lift=-0.01):
    return scene_from_dict(
        {
            "mesh": {"box": [1.0, 1.0], "cells": [4, 2], "element": "quad1"},
            "plane": {"point": [0.0, point]},
            "load": [{"steps": 2, "displacement": [0.0, lift]}],
        }
    )


def test_initial_penetration_is_reported(tmp_path):
    messages = []

    class Progress:
        message = staticmethod(messages.append)

        def update(self, *args):
            pass

    run_scene(_scene(0.002), tmp_path, progress=Progress(), write=False)
    assert any("starts penetrating the plane by 0.002" in m for m in messages), messages


def test_never_touching_is_reported(tmp_path, capsys):
    summary = run_scene(_scene(-0.5), tmp_path, write=False)
    err = capsys.readouterr().err
    assert "starts 0.5 away from the plane" in err
    assert "never touched the plane" in err
    assert not summary.ever_touched


def test_resting_block_says_nothing(tmp_path, capsys):
    summary = run_scene(_scene(0.0), tmp_path, write=False)
    assert capsys.readouterr().err == ""
    assert summary.ever_touched
