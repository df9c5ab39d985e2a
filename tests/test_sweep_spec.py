"""Sweep files: keys, ranges, grid and zip, the derived direction key, and every bad
input as one line with exit status 2 before anything is started."""

import math
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from fefric.cli import main
from fefric.errors import InputError
from fefric.io.scene import load_scene
from fefric.sweeps import read_sweep, spec_from_python, sweep_from_dict, variants
from fefric.sweeps.keys import parse_key, set_key

ROOT = Path(__file__).resolve().parents[1]
SCENE = {
    "mesh": {"box": [1.0, 1.0, 0.5], "cells": [2, 2, 1]},
    "friction": {"limit": "coulomb", "mu": 0.3},
    "load": [
        {"steps": 1, "displacement": [0.0, 0.0, -0.01]},
        {"steps": 4, "displacement": [0.05, 0.0, -0.01]},
    ],
}


def _variants(parameters, mode="grid", scene=SCENE):
    return variants(sweep_from_dict({"scene": scene, "mode": mode, "parameters": parameters}))


def _write(tmp_path, text, name="sweep.toml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_grid_is_all_combinations_last_key_fastest():
    vs = _variants({"friction": {"mu": [0.1, 0.2, 0.3]}, "material.nu": [0.2, 0.4]})
    assert [v.id for v in vs] == [f"v{i:03d}" for i in range(6)]
    got = [(v.scene.friction["mu"], v.scene.material.nu) for v in vs]
    assert got == [(mu, nu) for mu in (0.1, 0.2, 0.3) for nu in (0.2, 0.4)]


def test_zip_takes_the_ith_values_together():
    vs = _variants({"friction.mu": [0.1, 0.2], "load.1.steps": [3, 7]}, mode="zip")
    assert [(v.scene.friction["mu"], v.scene.loads[1].steps) for v in vs] == [(0.1, 3), (0.2, 7)]


def test_range_is_linspace_with_endpoint_option():
    (p,) = sweep_from_dict(
        {"scene": SCENE, "parameters": {"friction.mu": {"start": 0.1, "stop": 0.5, "num": 5}}}
    ).parameters
    assert np.allclose(p.values, [0.1, 0.2, 0.3, 0.4, 0.5], atol=1e-15)
    table = {"start": 0.0, "stop": 2 * math.pi, "num": 4, "endpoint": False}
    (p,) = sweep_from_dict({"scene": SCENE, "parameters": {"load.1.direction": table}}).parameters
    assert np.allclose(p.values, [0.0, math.pi / 2, math.pi, 1.5 * math.pi])
    # integer ends with integer spacing stay integers (steps must be integers)
    (p,) = sweep_from_dict(
        {"scene": SCENE, "parameters": {"load.1.steps": {"start": 2, "stop": 8, "num": 4}}}
    ).parameters
    assert p.values == (2, 4, 6, 8) and all(type(v) is int for v in p.values)


def test_key_spellings_give_the_same_key():
    for spelling in ("load.1.displacement.0", "load[1].displacement[0]"):
        assert parse_key(spelling) == ("load", 1, "displacement", 0)
    vs = _variants({"load": {"1": {"displacement": {"0": [0.02, 0.04]}}}})
    assert [v.scene.loads[1].values[0] for v in vs] == [0.02, 0.04]
    assert vs[0].values == (("load.1.displacement.0", 0.02),)


def test_missing_tables_are_created():
    (v,) = _variants({"wear.gamma": [0.01]})
    assert v.scene.wear == {"gamma": 0.01} and v.scene.wear_law is not None


def test_direction_turns_the_segment_move_keeping_its_length():
    scene = {**SCENE, "load": [dict(s) for s in SCENE["load"]]}
    scene["load"][0] = {"steps": 1, "displacement": [0.01, 0.02, -0.01]}
    vs = _variants({"load.1.direction": [0.0, math.pi / 3]}, scene=scene)
    r = math.hypot(0.05 - 0.01, 0.0 - 0.02)  # the base scene's in-plane move of load[1]
    for v, beta in zip(vs, (0.0, math.pi / 3), strict=True):
        end = v.scene.loads[1].values
        move = (end[0] - 0.01, end[1] - 0.02)
        assert math.hypot(*move) == pytest.approx(r, rel=1e-14)
        assert math.atan2(move[1], move[0]) == pytest.approx(beta, abs=1e-14)
        assert end[2] == -0.01


def test_sweep_file_with_scene_path_relative_to_it(tmp_path):
    (tmp_path / "scenes").mkdir()
    scene = ROOT / "examples" / "scenes" / "block_sliding_3d.toml"
    (tmp_path / "scenes" / "block.toml").write_text(scene.read_text())
    path = _write(
        tmp_path,
        """
        scene = "scenes/block.toml"
        [parameters]
        friction.theta = [0.0, 0.25]
        """,
    )
    vs = variants(read_sweep(path))
    base = load_scene(scene)
    assert vs[1].scene.friction == {**base.friction, "theta": 0.25}
    assert vs[1].scene.loads == base.loads and vs[1].scene.mesh == base.mesh


def test_mesh_file_of_a_scene_table_is_relative_to_the_sweep_file(tmp_path):
    mesh = ROOT / "meshes" / "half_cylinder_2d.msh"
    (tmp_path / "m.msh").write_bytes(mesh.read_bytes())
    path = _write(
        tmp_path,
        """
        [scene.mesh]
        file = "m.msh"
        contact = "contact"
        loaded = "loaded"
        [[scene.load]]
        steps = 2
        displacement = [0.0, -0.01]
        [parameters]
        material.E = [1.0, 2.0]
        """,
    )
    vs = variants(read_sweep(path))
    assert [v.scene.mesh.file for v in vs] == [str((tmp_path / "m.msh").resolve())] * 2


def test_python_list_of_variants_is_zipped():
    spec = spec_from_python(
        SCENE, [{"friction.mu": 0.1, "material.E": 2.0}, {"friction.mu": 0.2, "material.E": 3.0}]
    )
    vs = variants(spec)
    assert [(v.scene.friction["mu"], v.scene.material.E) for v in vs] == [(0.1, 2.0), (0.2, 3.0)]


BAD = [
    # (sweep file text, the exact line of the error)
    (
        'scene = "block.toml"\nmode = "cross"\n[parameters]\nfriction.mu = [0.1]\n',
        "sweep.toml: mode = 'cross': must be 'grid' (all combinations) or 'zip'",
    ),
    (
        'scene = "block.toml"\n',
        "sweep.toml: parameters = missing: a [parameters] table of scene keys to vary",
    ),
    (
        'scene = "block.toml"\n[parameters]\nfriction.mu = []\n',
        "sweep.toml: parameters.friction.mu = []: must be a non-empty list of values or "
        "{start, stop, num} (num evenly spaced values from start to stop)",
    ),
    (
        'scene = "block.toml"\n[parameters]\nfriction.mu = 0.3\n',
        "sweep.toml: parameters.friction.mu = 0.3: must be a non-empty list of values or "
        "{start, stop, num} (num evenly spaced values from start to stop)",
    ),
    (
        'scene = "block.toml"\n[parameters]\nfriction.mu = {start = 0.1, stop = 0.3}\n',
        "sweep.toml: parameters.friction.mu.num = missing: a range needs start, stop, num",
    ),
    (
        'scene = "block.toml"\n[parameters]\nfriction.mu = {start = 0.1, stop = 0.3, num = 0}\n',
        "sweep.toml: parameters.friction.mu.num = 0: must be an integer from 1 to 100,000",
    ),
    (
        'scene = "block.toml"\nmode = "zip"\n[parameters]\nfriction.mu = [0.1, 0.2]\n'
        "material.E = [1.0]\n",
        "sweep.toml: parameters.material.E = 1 values: mode 'zip' needs the same number of "
        "values for every key (friction.mu has 2)",
    ),
    (
        'scene = "block.toml"\n[parameters]\n"load.4.steps" = [2]\n',
        "sweep.toml: variant v000: parameters.load.4.steps = ...: index 4 is out of range: "
        "load has 2 items (0..1) in the base scene",
    ),
    (
        'scene = "block.toml"\n[parameters]\n"material.E.x" = [2]\n',
        "sweep.toml: variant v000: parameters.material.E.x = ...: material.E is the value "
        "1.0 in the base scene, not a table",
    ),
    (
        'scene = "block.toml"\n[parameters]\n"load.0.direction" = [0.5]\n',
        "sweep.toml: variant v000: parameters.load.0.direction = ...: load[0] does not move "
        "components 0 and 1 in the base scene; give it an in-plane displacement whose "
        "direction the sweep sets",
    ),
    (
        'scene = "block.toml"\n[parameters]\nfriction.mu = [0.2, 0.3]\n"friction.mu" = [0.1]\n',
        "sweep.toml: parameters.friction.mu = ...: is given twice",
    ),
    (
        'scene = "block.toml"\nscen = 1\n',
        "sweep.toml: scen = 1: unknown key; did you mean 'scene'?",
    ),
    (
        "[parameters]\nfriction.mu = [0.1]\n",
        "sweep.toml: scene = missing: the base scene: a scene file's path or a [scene] table",
    ),
]


@pytest.mark.parametrize(("text", "line"), BAD)
def test_bad_sweep_file_one_line_exit_2_nothing_started(tmp_path, capsys, text, line):
    (tmp_path / "block.toml").write_text(
        "[mesh]\nbox = [1.0, 1.0, 0.5]\ncells = [2, 2, 1]\n[material]\nE = 1.0\n"
        "[[load]]\nsteps = 1\ndisplacement = [0.0, 0.0, -0.01]\n"
        "[[load]]\nsteps = 2\ndisplacement = [0.0, 0.0, -0.02]\n"
    )
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(text)
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err == f"fefric: error: {tmp_path}/{line}\n"
    assert not out.exists()


def test_bad_value_of_one_variant_names_the_variant_and_key(tmp_path, capsys):
    path = _write(
        tmp_path,
        """
        mode = "zip"
        [scene]
        load = [{steps = 1, displacement = [0.0, 0.0, -0.01]}]
        [scene.friction]
        limit = "elliptic"
        c1 = 0.4
        c2 = 0.2
        potential = "elliptic"
        p = 0.5
        [parameters]
        friction.p = [0.2, 0.5, 1.4]
        friction.theta = [0.0, 0.1, 0.2]
        """,
    )
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out)]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith(f"fefric: error: {path}: variant v002: friction.p = 1.4: ")
    assert not out.exists()
    # a misspelt scene key is the scene's own unknown-key message
    with pytest.raises(InputError, match=r"^variant v000: friction\.thta = 0\.0: unknown key"):
        _variants({"friction.thta": [0.0]})


def test_bad_base_scene_names_its_file(tmp_path, capsys):
    (tmp_path / "block.toml").write_text(
        "[material]\nE = -1.0\n[[load]]\nsteps = 1\ndisplacement = [0.0, 0.0, -0.01]\n"
    )
    path = _write(tmp_path, 'scene = "block.toml"\n[parameters]\nmaterial.nu = [0.2]\n')
    assert main(["sweep", str(path), "--out", str(tmp_path / "o")]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith(f"fefric: error: {tmp_path}/block.toml: material.E = -1.0: ")


def test_bad_options_exit_2(tmp_path, capsys):
    path = _write(
        tmp_path, "[scene]\n[[scene.load]]\nsteps = 1\n[parameters]\nmaterial.nu = [0.2]\n"
    )
    assert main(["sweep", str(path), "--out", str(tmp_path / "o"), "--workers", "0"]) == 2
    assert capsys.readouterr().err == "fefric: error: --workers = 0: must be an integer >= 1\n"
    assert main(["sweep", str(path), "--out", str(tmp_path / "o"), "--workers", "two"]) == 2
    assert capsys.readouterr().err == "fefric: error: --workers = 'two': must be an integer >= 1\n"
    args = ["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"]
    assert main(["sweep", str(path), "--out", str(tmp_path / "o"), *args]) == 2
    assert capsys.readouterr().err == (
        "fefric: error: --workers = 2: only for the local cluster: a cluster's workers are "
        "those started on it\n"
    )
    assert not (tmp_path / "o").exists()


def test_set_key_through_an_array_needs_an_index():
    doc = {"load": [{"steps": 1}]}
    with pytest.raises(InputError, match="load is an array of 1 in the base scene, not a table"):
        set_key(doc, ("load", "steps"), 2)


def test_without_dask_the_sweep_says_how_to_install_it(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed fails
    path = _write(
        tmp_path, "[scene]\n[[scene.load]]\nsteps = 1\n[parameters]\nmaterial.nu = [0.2]\n"
    )
    assert main(["sweep", str(path), "--out", str(tmp_path / "o")]) == 1
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith(
        "fefric: error: fefric sweep needs dask.distributed: pip install 'fefric[cluster]'"
    )
    assert not (tmp_path / "o").exists()


def test_progress_on_a_terminal_is_one_bar_with_done_failed_running_and_eta():
    import io

    from fefric.sweeps.progress import SweepProgress

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    out = Terminal()
    ticks = iter([0.0, 5.0, 10.0])
    p = SweepProgress(4, skipped=1, stream=out, clock=ticks.__next__)
    p.tick(running=2)  # before any variant of this session: no ETA yet
    p.finished({"variant": "v001", "status": "ok", "wall_s": 4.0, "worker": "w"}, running=2)
    p.finished(
        {"variant": "v002", "status": "failed", "message": "step 2: no", "wall_s": 1.0,
         "worker": "w"},
        running=1,
    )  # fmt: skip
    p.close()
    screens = out.getvalue().split("\r")
    assert screens[1] == "[######..................] 1/4 done, 0 failed, 2 running, ETA ?\x1b[K"
    # 1 done in this session in 5 s: 5 s each for the 2 left
    assert (
        screens[2] == "[############............] 2/4 done, 0 failed, 2 running, ETA 0:00:10\x1b[K"
    )
    # a failure gets a line of its own above the bar; 2 done in 10 s, 1 left
    assert screens[3] == "\x1b[Kv002 failed: step 2: no\n"
    assert (
        screens[4]
        == "[##################......] 3/4 done, 1 failed, 1 running, ETA 0:00:05\x1b[K\n"
    )
