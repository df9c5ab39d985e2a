"""``fefric paraview DIR``: the script it writes opens the run in ParaView's own Python
(pvpython, under xvfb-run), at the last step, with the contact face coloured in the
face's range; skipped where ParaView is not installed."""

import os
import shutil
import subprocess

import meshio
import numpy as np
import pytest

from fefric.cli import main
from fefric.io.folder import CONTACT_FACE_FOLDER, step_file
from fefric.io.output import read_pvd
from fefric.io.scene import scene_from_dict
from fefric.run import run_scene

PVPYTHON, XVFB = shutil.which("pvpython"), shutil.which("xvfb-run")
needs_paraview = pytest.mark.skipif(
    PVPYTHON is None or XVFB is None,
    reason="pvpython or xvfb-run not installed (Debian: apt-get install paraview "
    "python3-paraview xvfb)",
)

FRICTION = {"limit": "elliptic", "c1": 0.4, "c2": 0.2, "theta": 0.5}
SCENES = {
    "3d wear, counterface": (
        {
            "mesh": {"box": [1.0, 1.0, 0.5], "cells": [4, 4, 2]},
            "friction": FRICTION,
            "wear": {"gamma": 0.1, "counterface_fraction": 0.5},
            "load": [
                {"steps": 1, "displacement": [0.0, 0.0, -0.01]},
                {"steps": 2, "displacement": [0.05, 0.02, -0.01]},
            ],
        },
        "wear_depth",
    ),
    "2d frictionless": (
        {
            "mesh": {"box": [1.0, 0.5], "cells": [6, 3]},
            "load": [{"steps": 2, "displacement": [0.0, -0.01]}],
        },
        "contact_pressure",
    ),
}


@needs_paraview
def test_the_script_opens_the_run_at_its_last_step_in_the_faces_range(tmp_path, capsys):
    """Each scene in turn (one display at a time)."""
    for name in SCENES:
        _open_in_pvpython(tmp_path / name.replace(" ", "_"), capsys, name)


def _pvpython(args, attempts=3):
    """pvpython ARGS on a display of its own (xvfb-run -a). A display that took no client
    is asked again: on this busy machine 3 of 8 runs of this file had one of their calls
    abort with 'bad X server connection' before the script ran, whatever the display
    number (xvfb-run ends without waiting for its Xvfb, and other sessions start
    displays at the same moments); that is the machine's, not the script's."""
    for attempt in range(attempts):
        shown = subprocess.run(
            # -n: from a number of this process, so that two xvfb-run started at once
            # (other tests' workers) do not search from the same display
            [XVFB, "-a", "-n", str(200 + 8 * (os.getpid() % 100) + attempt), PVPYTHON, *args],
            capture_output=True,
            text=True,
            timeout=300,
        )
        if "bad X server connection" not in shown.stderr:
            break
    return shown


def _open_in_pvpython(tmp_path, capsys, name):
    tmp_path.mkdir()
    table, field = SCENES[name]
    scene = scene_from_dict(table)
    out = tmp_path / "run"
    run_scene(scene, out)
    assert main(["paraview", str(out)]) == 0
    script = out / "open_in_paraview.py"
    assert f"paraview --script={script}" in capsys.readouterr().err
    picture = tmp_path / "view.png"
    shown = _pvpython([str(script), "--screenshot", str(picture)])
    assert shown.returncode == 0, shown.stderr
    line = next(x for x in shown.stdout.splitlines() if "colour range" in x)
    words = line.split()  # FIELD colour range LOW HIGH at t = TIME
    low, high, time = float(words[3]), float(words[4]), float(words[-1])
    face = meshio.read(out / CONTACT_FACE_FOLDER / step_file(scene.total_steps))
    values = face.point_data[field]
    assert line.startswith(f"{field} colour range")
    assert (low, high) == pytest.approx((values.min(), values.max()), rel=1e-12, abs=0)
    assert values.min() > 0.0 or field == "contact_pressure"
    assert time == read_pvd(out)[-1][0]  # the last written step
    import matplotlib.image

    image = matplotlib.image.imread(picture)[..., :3]
    assert image.shape[:2] == (900, 1200)
    assert len(np.unique((image * 255).astype(np.uint8).reshape(-1, 3), axis=0)) > 50


def test_a_folder_without_a_run_or_a_contact_face_is_named(tmp_path, capsys):
    assert main(["paraview", str(tmp_path / "none")]) == 2
    assert "DIR = " in capsys.readouterr().err
    run_scene(scene_from_dict(SCENES["2d frictionless"][0]), tmp_path / "run")
    shutil.rmtree(tmp_path / "run" / CONTACT_FACE_FOLDER)
    assert main(["paraview", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"has no {CONTACT_FACE_FOLDER}/results.pvd" in err
