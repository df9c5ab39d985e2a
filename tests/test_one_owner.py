"""One owner per concept: the plane's basis, the load modes, the memory probe."""

import subprocess
import sys

import numpy as np
import pytest

from fefric.contact.plane import RigidPlane
from fefric.errors import InputError
from fefric.fem import LoadMode
from fefric.io.plot_folder import plane_basis
from fefric.io.scene import scene_from_dict, scene_to_dict
from fefric.io.toml_writer import dumps


def _scene(normal):
    return scene_from_dict(
        {
            "mesh": {"box": [1.0, 1.0, 0.5], "cells": [2, 2, 1]},
            "plane": {"point": [0.0, 0.0, 0.0], "normal": list(normal)},
            "load": [{"steps": 1, "displacement": [0.0, 0.0, -0.01]}],
        }
    )


@pytest.mark.parametrize("angle", [1e-9, 1e-7, 1e-6, 1e-5, 0.3])
def test_the_plot_takes_the_solvers_plane_basis_near_the_x_axis(tmp_path, angle):
    """A normal within ~1e-6 rad of x: the solver's t1 (x projected, y below 1e-8 of
    x's projection) is the plot's t1 (a copy with its own near-axis test had the
    opposite sign there)."""
    normal = [np.cos(angle), np.sin(angle) * np.cos(0.3), np.sin(angle) * np.sin(0.3)]
    scene = _scene(normal)
    (tmp_path / "scene.toml").write_text(dumps(scene_to_dict(scene)), encoding="utf-8")
    n, t1 = plane_basis(tmp_path, 3)
    plane = RigidPlane(np.array(scene.plane.point), np.array(scene.plane.normal), np.zeros(3))
    np.testing.assert_allclose(n, plane.normal, rtol=0, atol=1e-15)
    np.testing.assert_allclose(t1, plane.tangents[0], rtol=0, atol=1e-12)
    assert abs(t1 @ n) < 1e-12 and abs(np.linalg.norm(t1) - 1.0) < 1e-12


def test_load_modes_are_one_enum_written_as_their_names():
    d = {
        "mesh": {"box": [1.0, 0.5], "cells": [2, 1]},
        "load": [
            {"steps": 1, "displacement": [0.0, "free"], "force": ["free", -0.01]},
            {"steps": 1, "displacement": [0.1, "free"], "force": ["free", -0.01]},
        ],
    }
    scene = scene_from_dict(d)
    assert scene.loads[0].modes == (LoadMode.DISPLACEMENT, LoadMode.FORCE)
    assert all(type(m) is LoadMode for s in scene.loads for m in s.modes)
    written = scene_to_dict(scene)["load"][0]
    assert written["displacement"] == [0.0, "free"] and type(written["force"][0]) is str
    assert scene_from_dict(scene_to_dict(scene)) == scene
    d["load"][1]["force"] = ["free", "free"]  # a dead load released: not allowed
    with pytest.raises(InputError) as info:
        scene_from_dict(d)
    assert str(info.value).startswith(
        "load[1].force[1] = 'free': component 1 is in force mode in load[0]; a component's "
        "mode must stay the same"
    )


def test_the_memory_probe_takes_the_address_space_limit():
    """Under ``ulimit -v`` the memory a process can use is at most its limit."""
    code = (
        "import resource; resource.setrlimit(resource.RLIMIT_AS, (3 * 2**30, 3 * 2**30)); "
        "from fefric.machine import available_memory; print(available_memory())"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert 0 < int(out.stdout) <= 3 * 2**30
