"""Scene validation: every bad input is one line naming file, key, value and range."""

import copy
import math
import shutil
import subprocess
import sys
from pathlib import Path

import meshio
import numpy as np
import pytest

from fefric.cli import main
from fefric.errors import InputError
from fefric.io.scene import (
    DEFAULT_SCENE,
    default_scene,
    load_scene,
    scene_from_dict,
    scene_to_dict,
)
from fefric.io.toml_writer import dumps

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples" / "scenes").glob("*.toml"))

GOOD = {
    "mesh": {"box": [1.0, 1.0, 0.5], "cells": [4, 4, 2], "element": "hex1"},
    "material": {"E": 1.0, "nu": 0.3},
    "plane": {"point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]},
    "contact": {"method": "penalty", "penalty_normal": 100.0, "penalty_tangential": 100.0},
    "load": [
        {"steps": 2, "displacement": [0.0, 0.0, -0.01]},
        {"steps": 3, "displacement": [0.05, 0.02, -0.01]},
    ],
}


def _set(path, value):
    """A modifier of the GOOD dict: set the dotted ``path`` (``load.1.steps``)."""

    def modify(d):
        *parents, last = path.split(".")
        for p in parents:
            d = d[int(p)] if isinstance(d, list) else d.setdefault(p, {})
        if isinstance(d, list):
            d[int(last)] = value
        else:
            d[last] = value

    return modify


def _set_all(*changes):
    """A modifier that sets each (path, value) of ``changes`` in turn."""
    modifiers = [_set(path, value) for path, value in changes]

    def modify(d):
        for m in modifiers:
            m(d)

    return modify


def _delete(path):
    def modify(d):
        *parents, last = path.split(".")
        for p in parents:
            d = d[int(p)] if isinstance(d, list) else d[p]
        del d[last]

    return modify


def _both(*modifiers):
    def modify(d):
        for m in modifiers:
            m(d)

    return modify


# (id, modifier, substrings the one-line message must contain: key, value, allowed)
BAD = [
    ("E_zero", _set("material.E", 0.0), ["material.E = 0.0", "must be in [1e-30, 1e+30]"]),
    ("E_negative", _set("material.E", -2.0), ["material.E = -2.0", "must be in [1e-30, 1e+30]"]),
    ("nu_half", _set("material.nu", 0.5), ["material.nu = 0.5", "(-1, 0.5)"]),
    ("nu_minus_one", _set("material.nu", -1.0), ["material.nu = -1.0", "(-1, 0.5)"]),
    ("E_string", _set("material.E", "1.0"), ["material.E = '1.0'", "must be a number"]),
    ("E_bool", _set("material.E", True), ["material.E = true", "must be a number"]),
    (
        "normal_zero",
        _set("plane.normal", [0.0, 0.0, 0.0]),
        ["plane.normal = [0.0, 0.0, 0.0]", "non-zero"],
    ),
    ("normal_nan", _set("plane.normal", [math.nan, 0.0, 1.0]), ["plane.normal[0] = nan", "finite"]),
    ("normal_inf", _set("plane.normal", [0.0, math.inf, 1.0]), ["plane.normal[1] = inf", "finite"]),
    (
        "normal_length",
        _set("plane.normal", [0.0, 1.0]),
        ["plane.normal = [0.0, 1.0]", "list of 3 numbers"],
    ),
    (
        "velocity_normal",
        _set("plane.velocity", [0.1, 0.0, 0.2]),
        ["plane.velocity = [0.1, 0.0, 0.2]", "tangential", "must be 0"],
    ),
    (
        "penalty_normal_zero",
        _set("contact.penalty_normal", 0.0),
        ["contact.penalty_normal = 0.0", "must be in [1e-06, 1e+12]"],
    ),
    (
        "penalty_tangential_negative",
        _set("contact.penalty_tangential", -5.0),
        ["contact.penalty_tangential = -5.0", "must be in [1e-06, 1e+12]"],
    ),
    (
        "tolerance_zero",
        _set("contact.tolerance", 0.0),
        ["contact.tolerance = 0.0", "must be in [1e-12, 1]"],
    ),
    (
        "max_augmentations_zero",
        _set("contact.max_augmentations", 0),
        ["contact.max_augmentations = 0", "integer in [1, 500]"],
    ),
    (
        "method_lagrange",
        _set("contact.method", "lagrange"),
        ["contact.method = 'lagrange'", "'penalty', 'augmented'"],
    ),
    ("steps_zero", _set("load.0.steps", 0), ["load[0].steps = 0", "integer >= 1"]),
    ("steps_fraction", _set("load.1.steps", 1.5), ["load[1].steps = 1.5", "integer >= 1"]),
    ("steps_missing", _delete("load.1.steps"), ["load[1].steps = missing", "required"]),
    (
        "duration_zero",
        _set("load.0.duration", 0.0),
        ["load[0].duration = 0.0", "must be in [1e-30, 1e+30]"],
    ),
    ("cycles_zero", _set("cycles.count", 0), ["cycles.count = 0", "integer in [1, 1000000000000]"]),
    ("cycles_first", _set("cycles.first", 7), ["cycles.first = 7", "1..2"]),
    (
        "accelerate",
        _set("cycles.accelerate", 0.5),
        ["cycles.accelerate = 0.5", "must be in [1, 1e+06]"],
    ),
    (
        "displacement_length",
        _set("load.1.displacement", [0.05, -0.01]),
        ["load[1].displacement = [0.05, -0.01]", "list of 3 entries"],
    ),
    (
        "displacement_word",
        _set("load.1.displacement", [0.05, "fixed", -0.01]),
        ["load[1].displacement[1] = 'fixed'", "a number or 'free'"],
    ),
    (
        "component_twice",
        _set("load.1.force", ["free", "free", -0.1]),
        ["load[1].force[2] = -0.1", "at most one of displacement and force"],
    ),
    (
        "mode_change",
        _both(
            _set("load.1.displacement", [0.05, 0.0, "free"]),
            _set("load.1.force", ["free", "free", -0.1]),
        ),
        ["load[1].force[2] = -0.1", "mode must stay the same"],
    ),
    ("no_load", _delete("load"), ["load = missing", "at least one [[load]]"]),
    (
        "unknown_key",
        _set("contact.penalty_normall", 100.0),
        ["contact.penalty_normall = 100.0", "unknown key", "did you mean 'penalty_normal'?"],
    ),
    (
        "unknown_key_far",
        _set("material.colour", "red"),
        ["material.colour = 'red'", "unknown key", "allowed: E, nu"],
    ),
    (
        "unknown_table",
        _set("meshh", {"box": [1, 1]}),
        ["meshh = {...}", "unknown table", "did you mean 'mesh'?"],
    ),
    ("unknown_load_key", _set("load.0.step", 3), ["load[0].step = 3", "did you mean 'steps'?"]),
    (
        "element_for_dim",
        _set("mesh.element", "quad1"),
        ["mesh.element = 'quad1'", "'hex1', 'tet1'", "for a 3D box"],
    ),
    (
        "element_unknown",
        _set("mesh.element", "hex8"),
        ["mesh.element = 'hex8'", "must be one of", "did you mean 'hex1'?"],
    ),
    (
        "box_negative",
        _set("mesh.box", [1.0, -1.0, 0.5]),
        ["mesh.box[1] = -1.0", "must be in [1e-30, 1e+30]"],
    ),
    (
        "box_length",
        _set("mesh.box", [1.0]),
        ["mesh.box = [1.0]", "list of 2 or 3 positive numbers"],
    ),
    ("cells_length", _set("mesh.cells", [4, 4]), ["mesh.cells = [4, 4]", "list of 3"]),
    ("cells_zero", _set("mesh.cells", [4, 0, 2]), ["mesh.cells[1] = 0", "integer >= 1"]),
    ("box_and_file", _set("mesh.file", "block.msh"), ["mesh.file = 'block.msh'", "exactly one"]),
    (
        "contact_with_box",
        _set("mesh.contact", "bottom"),
        ["mesh.contact = 'bottom'", "only with mesh.file"],
    ),
    (
        "mesh_file_missing",
        _set("mesh", {"file": "nowhere.msh", "contact": "c", "loaded": "l"}),
        ["mesh.file = 'nowhere.msh'", "no such file"],
    ),
    ("every_zero", _set("output.every", 0), ["output.every = 0", "integer >= 1"]),
    ("face_every_half", _set("output.face_every", 0.5), ["output.face_every = 0.5", ">= 1"]),
    (
        "compression_unknown",
        _set("output.compression", "gzip"),
        ["output.compression = 'gzip'", "'zlib'", "'none'"],
    ),
    ("linear_unknown", _set("solver.linear", "lu"), ["solver.linear = 'lu'", "'auto'"]),
    (
        "solver_tolerance_one",
        _set("solver.tolerance", 1.0),
        ["solver.tolerance = 1.0", "must be in [1e-15, 1)"],
    ),
    (
        "max_cuts_negative",
        _set("solver.max_cuts", -1),
        ["solver.max_cuts = -1", "integer in [0, 30]"],
    ),
    ("table_as_value", _set("material", 3.0), ["material = 3.0", "must be a table"]),
    (
        "frictionless_segment_without_friction",
        _set("load.0.friction", False),
        ["load[0].friction = false", "no [friction] table"],
    ),
    (
        "frictionless_segment_not_a_flag",
        _set("load.0.friction", 0),
        ["load[0].friction = 0", "true or false"],
    ),
    (
        "frictionless_segment_with_wear",
        _set_all(
            ("friction", {"limit": "coulomb", "mu": 0.3}),
            ("wear", {"gamma": 1e-3}),
            ("load.0.friction", False),
        ),
        ["load[0].friction = false", "[wear]", "frictional dissipation"],
    ),
]


def _write(tmp_path, d, name="scene.toml"):
    path = tmp_path / name
    path.write_text(dumps(d), encoding="utf-8")
    return path


@pytest.mark.parametrize(("modify", "expected"), [c[1:] for c in BAD], ids=[c[0] for c in BAD])
def test_bad_scene_message(tmp_path, modify, expected):
    d = copy.deepcopy(GOOD)
    modify(d)
    path = _write(tmp_path, d)
    with pytest.raises(InputError) as info:
        load_scene(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path}: ")
    for text in expected:
        assert text in message


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("[material]\nE = 1.0\nnu 0.3\n", ["line 3, column 4", "'nu 0.3'"]),
        ("[material]\nE = 1.0.0\n", ["line 2", "TOML syntax error"]),
        ("[material\nE = 1.0\n", ["line 1", "TOML syntax error"]),
        (
            "[[load]]\nsteps = 2\ndisplacement = [0.0, 0.0\n",
            ["end of document", "TOML syntax error"],
        ),
    ],
)
def test_toml_syntax_error_has_line_and_column(tmp_path, text, expected):
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InputError) as info:
        load_scene(path)
    message = str(info.value)
    assert "\n" not in message and message.startswith(f"{path}: ")
    for part in expected:
        assert part in message


def test_missing_scene_file(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        load_scene(tmp_path / "absent.toml")


def test_defaults_filled():
    s = scene_from_dict({"load": [{"steps": 1, "displacement": [0, 0, -0.01]}]})
    assert s.mesh.box == (1.0, 1.0, 0.5) and s.mesh.cells == (16, 16, 8)
    assert s.mesh.element == "hex1" and s.dim == 3
    assert s.material.E == 1.0 and s.material.nu == 0.3
    assert s.plane.point == (0.0, 0.0, 0.0) and s.plane.normal == (0.0, 0.0, 1.0)
    assert s.plane.velocity == (0.0, 0.0, 0.0)
    assert s.contact.method == "penalty" and s.contact.penalty_normal == 100.0
    assert s.contact.tolerance == 1e-4 and s.contact.max_augmentations == 20
    assert s.solver.tolerance == 1e-10 and s.solver.max_iterations == 25
    assert s.solver.max_cuts == 6 and s.solver.linear == "auto"
    assert s.output.every == s.output.face_every == 1
    assert s.friction is None and s.law is None and s.wear_law is None
    segment = s.loads[0]
    assert segment.duration == 1.0 and segment.arc is None and s.cycles is None


def test_2d_defaults_and_modes():
    s = scene_from_dict(
        {
            "mesh": {"box": [2.0, 0.5], "cells": [8, 2]},
            "load": [{"steps": 2, "displacement": [0.1, "free"], "force": ["free", -0.2]}],
        }
    )
    assert s.dim == 2 and s.mesh.element == "quad1"
    assert s.plane.normal == (0.0, 1.0) and s.plane.point == (0.0, 0.0)
    assert s.loads[0].modes == ("displacement", "force")
    assert s.loads[0].values == (0.1, -0.2)


def test_missing_component_is_free_and_displacement_may_be_released():
    s = scene_from_dict(
        {
            "load": [
                {"steps": 1, "displacement": [0.0, 0.0, -0.01]},
                {"steps": 2, "displacement": [0.05, "free", -0.01]},
            ]
        }
    )
    assert s.loads[1].modes == ("displacement", "free", "displacement")
    assert s.loads[1].values == (0.05, None, -0.01)
    t = scene_from_dict({"load": [{"steps": 1}]})
    assert t.loads[0].modes == ("free",) * 3


def test_normal_is_normalised():
    s = scene_from_dict(
        {"plane": {"normal": [0.0, 3.0, 4.0]}, "load": [{"steps": 1, "force": [0, 0, -1]}]}
    )
    assert s.plane.normal == pytest.approx((0.0, 0.6, 0.8))


def test_default_scene():
    s = default_scene()
    assert s.mesh.box == (1.0, 1.0, 0.5) and s.mesh.cells == (12, 12, 6)
    assert s.mesh.element == "hex1" and s.material.E == 1.0 and s.material.nu == 0.3
    assert s.plane.normal == (0.0, 0.0, 1.0) and s.contact.method == "penalty"
    assert s.friction["c1"] == 0.4 and s.friction["p"] == 0.5
    assert [segment.steps for segment in s.loads] == [5, 20]
    assert s.loads[1].values == (0.05, 0.02, -0.01)
    assert s.total_steps == 25


def test_default_scene_is_not_mutated_by_use():
    before = copy.deepcopy(DEFAULT_SCENE)
    s = default_scene()
    s.friction["c1"] = 9.0
    assert DEFAULT_SCENE == before


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_scenes_round_trip(tmp_path, path):
    s = load_scene(path)
    again = load_scene(_write(tmp_path, scene_to_dict(s)))
    assert again == s
    assert scene_to_dict(again) == scene_to_dict(s)


def test_examples_exist():
    names = {p.name for p in EXAMPLES}
    assert {"block_sliding_3d.toml", "block_sliding_2d.toml", "dead_load_3d.toml"} <= names
    assert "force" in load_scene(ROOT / "examples/scenes/dead_load_3d.toml").loads[0].modes


def test_default_scene_round_trip_via_toml(tmp_path):
    s = default_scene()
    assert load_scene(_write(tmp_path, DEFAULT_SCENE)) == s
    assert load_scene(_write(tmp_path, scene_to_dict(s), "b.toml")) == s


MESHES = Path(__file__).resolve().parents[1] / "meshes"


def test_mesh_file_relative_to_scene(tmp_path):
    """A relative mesh.file is taken from the scene's folder, resolved once, and read
    into the scene (the block mesh the model uses)."""
    folder = tmp_path / "meshes"
    folder.mkdir()
    shutil.copy(MESHES / "block_tet_3d.msh", folder / "block.msh")
    d = copy.deepcopy(GOOD)
    d["mesh"] = {"file": "meshes/block.msh", "contact": "contact", "loaded": "loaded"}
    s = load_scene(_write(tmp_path, d))
    assert s.dim == 3 and s.mesh.element == "tet1"
    assert Path(s.mesh.file) == (folder / "block.msh").resolve()
    assert s.mesh.block.element == "tet1" and s.mesh.block.contact_nodes.size > 0
    del d["mesh"]["loaded"]
    with pytest.raises(InputError, match=r"mesh\.loaded = missing: required with mesh\.file"):
        load_scene(_write(tmp_path, d))


def _one_tet(path, bottom, top):
    """A Gmsh file of one tetrahedron with the named facet groups bottom and top."""
    points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    mesh = meshio.Mesh(
        points,
        [("tetra", np.array([[0, 1, 2, 3]])), ("triangle", np.array([bottom, top]))],
        cell_data={
            "gmsh:physical": [np.array([3]), np.array([1, 2])],
            "gmsh:geometrical": [np.array([1]), np.array([1, 2])],
        },
        field_data={"body": np.array([3, 3]), "bottom": np.array([1, 2]), "top": np.array([2, 2])},
    )
    meshio.write(path, mesh, file_format="gmsh22", binary=False)


def test_mesh_file_boundary_names_checked(tmp_path):
    shutil.copy(MESHES / "block_tet_3d.msh", tmp_path / "block.msh")
    d = copy.deepcopy(GOOD)
    d["mesh"] = {"file": "block.msh", "contact": "contact", "loaded": "loaded"}
    assert load_scene(_write(tmp_path, d)).mesh.contact == "contact"
    d["mesh"]["loaded"] = "lid"
    with pytest.raises(InputError, match=r"mesh\.loaded = 'lid': no such boundary.*'contact'"):
        load_scene(_write(tmp_path, d))
    (tmp_path / "garbage.msh").write_text("not a mesh")
    d["mesh"]["file"] = "garbage.msh"
    with pytest.raises(InputError, match=r"mesh\.file = 'garbage.msh': cannot be read"):
        load_scene(_write(tmp_path, d))


def test_mesh_file_geometry_checked_by_the_scene(tmp_path):
    """Boundaries sharing nodes, a contact face turned away from the plane and a mesh
    without named boundaries are rejected by the scene check, before a run starts."""
    _one_tet(tmp_path / "tet.msh", bottom=[0, 1, 2], top=[0, 1, 3])
    d = copy.deepcopy(GOOD)
    d["mesh"] = {"file": "tet.msh", "contact": "bottom", "loaded": "top"}
    with pytest.raises(InputError, match=r"mesh\.contact = .*share nodes"):
        load_scene(_write(tmp_path, d))
    shutil.copy(MESHES / "block_tet_3d.msh", tmp_path / "block.msh")
    d["mesh"] = {"file": "block.msh", "contact": "contact", "loaded": "loaded"}
    d["plane"] = {"normal": [0.0, 0.0, -1.0]}
    with pytest.raises(InputError, match=r"plane\.normal = \[0.0, 0.0, -1.0\]: the contact"):
        load_scene(_write(tmp_path, d))
    points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    meshio.write(tmp_path / "plain.vtu", meshio.Mesh(points, [("tetra", [[0, 1, 2, 3]])]))
    d["mesh"]["file"] = "plain.vtu"
    del d["plane"]
    with pytest.raises(InputError, match=r"mesh\.contact = 'contact': no such boundary.*none"):
        load_scene(_write(tmp_path, d))


def test_friction_table_validated_by_laws(tmp_path):
    pytest.importorskip("fefric.laws")
    d = copy.deepcopy(GOOD)
    d["friction"] = {"limit": "elliptic", "c1": 0.4, "c2": -0.2}
    with pytest.raises(InputError) as info:
        load_scene(_write(tmp_path, d))
    assert "friction.c2" in str(info.value) and str(info.value).startswith(str(tmp_path))
    d["friction"] = {"limit": "elliptic", "c1": 0.4, "c2": 0.2}
    assert load_scene(_write(tmp_path, d)).law is not None


# ----------------------------------------------------------------- through the CLI


@pytest.mark.parametrize("case", ["E_zero", "unknown_key", "normal_nan", "component_twice"])
def test_cli_bad_scene_exit_2_one_line(tmp_path, capsys, case):
    modify, expected = next(c[1:] for c in BAD if c[0] == case)
    d = copy.deepcopy(GOOD)
    modify(d)
    path = _write(tmp_path, d)
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"fefric: error: {path}: ")
    assert "Traceback" not in err
    for text in expected:
        assert text in err
    assert not (tmp_path / "out").exists()


def test_cli_subprocess_bad_scene_no_traceback(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[material]\nE = -1.0\n[[load]]\nsteps = 1\n", encoding="utf-8")
    proc = subprocess.run(
        [sys.executable, "-m", "fefric", "run", str(path), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert (
        proc.stderr.strip()
        == f"fefric: error: {path}: material.E = -1.0: must be in [1e-30, 1e+30]"
    )


def test_cli_subprocess_syntax_error_and_debug(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[material]\nE = = 1\n", encoding="utf-8")
    cmd = [sys.executable, "-m", "fefric.cli", "run", str(path)]
    proc = subprocess.run(
        cmd, capture_output=True, text=True, cwd=tmp_path, timeout=120, env=_env()
    )
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "line 2, column 5" in proc.stderr and proc.stderr.count("\n") == 1
    proc = subprocess.run(
        cmd[:3] + ["--debug"] + cmd[3:],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
        env=_env(),
    )
    assert proc.returncode == 2 and "Traceback" in proc.stderr


def _env():
    import os

    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    return env


def test_cli_missing_scene_file(tmp_path, capsys):
    assert main(["run", str(tmp_path / "absent.toml")]) == 2
    err = capsys.readouterr().err
    assert "absent.toml" in err and "no such file" in err and err.count("\n") == 1


def test_cli_print_default_is_a_valid_scene(tmp_path, capsys):
    assert main(["run", "--print-default"]) == 0
    path = tmp_path / "default.toml"
    path.write_text(capsys.readouterr().out, encoding="utf-8")
    assert load_scene(path) == default_scene()


def test_output_face_every_follows_every_unless_given(tmp_path):
    """``output.face_every`` is ``output.every`` when left out; given, it is kept, and
    both round-trip through the saved scene."""
    load = [{"steps": 1, "displacement": [0, 0, -0.01]}]
    implied = scene_from_dict({"load": load, "output": {"every": 4}})
    given = scene_from_dict({"load": load, "output": {"every": 4, "face_every": 2}})
    assert (implied.output.every, implied.output.face_every) == (4, 4)
    assert (given.output.every, given.output.face_every) == (4, 2)
    for s in (implied, given):
        assert load_scene(_write(tmp_path, scene_to_dict(s), "c.toml")) == s
