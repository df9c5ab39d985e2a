"""A pure scene schema and a separate preflight: a scene validates to the same Scene
whatever the machine has; what the machine must have (PARDISO, pyamg, memory) is checked
by the preflight, named in one line before any file is touched, in a run and in a sweep's
worker."""

import pytest

import fefric.machine as machine
import fefric.solve.factorization as factorization
from fefric.cli import main
from fefric.errors import InputError
from fefric.io.scene import scene_from_dict, scene_to_dict
from fefric.io.toml_writer import dumps
from fefric.preflight import preflight
from fefric.sweeps.task import SCRATCH_NAME, TOKEN_NAME, VariantJob, run_variant

PARDISO = (
    "solver.backend = 'pardiso': needs MKL PARDISO, which is not installed (pip install mkl); "
    "use 'auto' or 'superlu'"
)
PYAMG = (
    "solver.linear = 'iterative': needs pyamg, which is not installed "
    "(pip install 'fefric[large]'); use 'auto'"
)
MEMORY = "mesh.cells = [4, 4, 2]: 32 hex1 elements need at least"


def _scene(solver=None):
    d = {
        "mesh": {"box": [1.0, 1.0, 0.5], "cells": [4, 4, 2]},
        "friction": {"limit": "coulomb", "mu": 0.3},
        "load": [{"steps": 2, "displacement": [0.0, 0.0, -0.01]}],
    }
    if solver:
        d["solver"] = solver
    return d


def _hide(monkeypatch, what, calls):
    """Make this machine lack ``what``; count the probes' calls."""

    def counted(name, value):
        def probe():
            calls.append(name)
            return value

        return probe

    if what == "pardiso":
        monkeypatch.setattr(factorization, "pardiso_available", counted(what, False))
    elif what == "pyamg":
        monkeypatch.setattr(machine, "pyamg_installed", counted(what, False))
    else:
        monkeypatch.setattr(machine, "available_memory", counted(what, 1000))


CASES = [
    ("pardiso", {"backend": "pardiso"}, PARDISO),
    ("pyamg", {"linear": "iterative"}, PYAMG),
    ("memory", None, MEMORY),
]


@pytest.mark.parametrize(("what", "solver", "message"), CASES, ids=[c[0] for c in CASES])
def test_the_schema_asks_the_machine_nothing(monkeypatch, what, solver, message):
    reference = scene_from_dict(_scene(solver))
    calls = []
    _hide(monkeypatch, what, calls)
    assert scene_from_dict(_scene(solver)) == reference
    assert calls == []  # the schema did not ask
    with pytest.raises(InputError) as info:
        preflight(reference)
    assert str(info.value).startswith(message) and "\n" not in str(info.value)
    assert calls == [what]


@pytest.mark.parametrize(("what", "solver", "message"), CASES, ids=[c[0] for c in CASES])
def test_a_run_names_what_is_missing_before_any_file(
    tmp_path, capsys, monkeypatch, what, solver, message
):
    scene = tmp_path / "scene.toml"
    scene.write_text(dumps(_scene(solver)), encoding="utf-8")
    _hide(monkeypatch, what, [])
    out = tmp_path / "out"
    assert main(["run", str(scene), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"fefric: error: {scene}: {message}") and err.count("\n") == 1
    assert not out.exists()


@pytest.mark.parametrize(("what", "solver", "message"), CASES, ids=[c[0] for c in CASES])
def test_a_sweep_worker_names_what_is_missing_before_its_scratch_folder(
    tmp_path, monkeypatch, what, solver, message
):
    """The variant's scene validates on the client; its worker refuses it with the
    preflight's line, and makes no scratch folder."""
    (tmp_path / TOKEN_NAME).write_text("token", encoding="utf-8")
    scene = scene_to_dict(scene_from_dict(_scene(solver)))
    _hide(monkeypatch, what, [])
    result = run_variant(VariantJob("v1", scene, str(tmp_path), "token"))
    assert result.status == "failed" and result.message.startswith(message)
    assert "\n" not in result.message
    assert not (tmp_path / SCRATCH_NAME).exists() and result.scratch is None
    assert not result.files
