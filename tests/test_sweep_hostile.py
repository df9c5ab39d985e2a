"""``fefric sweep`` on hostile folders and options (issue 24): two sweeps into one folder,
another sweep's folder resumed, a damaged sweep.json, a history row cut short, a
scheduler that is not one, an interrupt before anything is written, a sweep of a million
variants. Each ends in its result or one line (exit 2), nothing lost."""

import subprocess
import sys

import pytest

from fefric.cli import main
from fefric.errors import InputError
from fefric.io.folder import folder_lock
from fefric.io.toml_writer import dumps

distributed = pytest.importorskip("distributed")

SCENE = {
    "mesh": {"box": [1.0, 0.25], "cells": [4, 1]},
    "friction": {"limit": "coulomb", "mu": 0.3},
    "load": [
        {"steps": 1, "displacement": [0.0, -0.01]},
        {"steps": 2, "displacement": [0.05, -0.01]},
    ],
}


def _sweep_file(folder, mus=(0.2, 0.3), name="sweep.toml"):
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(dumps({"scene": SCENE, "parameters": {"friction": {"mu": list(mus)}}}))
    return path


@pytest.fixture(scope="module")
def client():
    """Workers in threads of this process: the folder's logic, cheaply."""
    with distributed.Client(processes=False, n_workers=1, threads_per_worker=1) as c:
        yield c


def _rows(folder):
    return (folder / "summary.csv").read_text().splitlines()[1:]


def test_a_second_sweep_into_a_held_folder_stops_at_once(tmp_path, client):
    """Two sweeps into one --out both ran and mixed their results."""
    import fefric

    out = tmp_path / "study"
    out.mkdir()
    with folder_lock(out, "--out"), pytest.raises(InputError) as err:
        fefric.sweep(SCENE, {"friction.mu": [0.2]}, client=client, out=out)
    assert "is in use by another fefric run" in str(err.value)
    assert list(out.iterdir()) == []


def test_resuming_another_sweeps_folder_is_refused(tmp_path, client):
    """sweep B --resume into A's finished folder replaced A's results."""
    import fefric

    out = tmp_path / "study"
    rows = fefric.sweep(SCENE, {"friction.mu": [0.2, 0.3]}, client=client, out=out)
    assert [r["status"] for r in rows] == ["ok", "ok"]
    before = (out / "summary.csv").read_bytes()
    with pytest.raises(InputError) as err:
        fefric.sweep(SCENE, {"friction.mu": [0.4, 0.5]}, client=client, out=out, resume=True)
    assert "holds another sweep" in str(err.value)
    assert (out / "summary.csv").read_bytes() == before
    # the same sweep resumes: nothing to run
    again = fefric.sweep(SCENE, {"friction.mu": [0.2, 0.3]}, client=client, out=out, resume=True)
    assert [r["status"] for r in again] == ["ok", "ok"]


@pytest.mark.parametrize("text", ["[]", '{"row": []}', '"ok"', '{"row": {"status": "ok"}'])
def test_a_damaged_sweep_json_reruns_its_variant(tmp_path, client, text):
    """A sweep.json of another shape was a traceback on --resume."""
    import fefric

    out = tmp_path / "study"
    fefric.sweep(SCENE, {"friction.mu": [0.2, 0.3]}, client=client, out=out)
    (out / "v000" / "sweep.json").write_text(text)
    rows = fefric.sweep(SCENE, {"friction.mu": [0.2, 0.3]}, client=client, out=out, resume=True)
    assert [r["status"] for r in rows] == ["ok", "ok"]
    assert rows[0]["steps"] == 3


def test_a_history_row_cut_short_is_not_a_step(tmp_path):
    """A full disk or a file size limit cut a variant's last row: the summary's row
    crashed the sweep with a TypeError (int(None))."""
    from fefric.io.scene import scene_from_dict
    from fefric.run import run_scene
    from fefric.sweeps.spec import Variant
    from fefric.sweeps.summary import run_row
    from fefric.sweeps.task import VariantResult

    folder = tmp_path / "v000"
    scene = scene_from_dict(SCENE)
    run_scene(scene, folder)
    text = (folder / "history.csv").read_text()
    (folder / "history.csv").write_text(text[: text.rindex("\n", 0, -1) + 12])  # mid-row
    variant = Variant(0, "v000", (("friction.mu", 0.3),), scene)
    row = run_row(variant, folder, VariantResult("v000", "failed", "no space", 1.0, "w"))
    assert row["steps"] == 2 and row["newton_total"] > 0


SCHEDULERS = {
    "ucx": lambda t: "ucx://127.0.0.1:8786",
    "tls": lambda t: "tls://127.0.0.1:8786",
    "no protocol": lambda t: "127.0.0.1:8786",
    "missing file": lambda t: str(t / "none.json"),
    "garbage file": lambda t: _written(t / "garbage.json", "not json"),
    "a list": lambda t: _written(t / "list.json", '["tcp://127.0.0.1:8786"]'),
}


def _written(path, text):
    path.write_text(text)
    return str(path)


@pytest.mark.parametrize("scheduler", list(SCHEDULERS.values()), ids=list(SCHEDULERS))
def test_a_scheduler_that_is_not_one_is_one_line(tmp_path, capsys, scheduler):
    """Tracebacks, and for a missing scheduler file a wait without end."""
    address = scheduler(tmp_path)
    sweep = _sweep_file(tmp_path / "input")
    args = ["sweep", str(sweep), "--out", str(tmp_path / "out"), "--scheduler", address]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"fefric: error: --scheduler = '{address}'")
    assert not (tmp_path / "out").exists()


def test_an_interrupt_before_the_folder_exists_says_nothing_was_written(
    tmp_path, capsys, monkeypatch
):
    """It named the folder and its summary.csv, neither of which existed."""
    import fefric.sweeps.execute as execute

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(execute, "local_client", interrupted)
    out = tmp_path / "out"
    assert main(["sweep", str(_sweep_file(tmp_path / "input")), "--out", str(out)]) == 130
    assert capsys.readouterr().err == (
        "fefric: interrupted before the sweep started; nothing written\n"
    )
    assert not out.exists()


@pytest.mark.parametrize(
    "parameters, shown",
    [
        ({"friction": {"mu": {"start": 0.1, "stop": 0.5, "num": 2**63 - 1}}}, "num"),
        (
            {
                "friction": {"mu": {"start": 0.1, "stop": 0.5, "num": 1000}},
                "material": {"nu": {"start": 0.1, "stop": 0.4, "num": 1000}},
            },
            "1000 x 1000 = 1,000,000 variants",
        ),
    ],
    ids=["num 2^63 - 1", "a million variants"],
)
def test_the_variant_count_is_bounded(tmp_path, capsys, parameters, shown):
    """A million variants were validated silently for 200 s; num = 2^63 - 1 was a
    traceback."""
    sweep = tmp_path / "big.toml"
    sweep.write_text(dumps({"scene": SCENE, "parameters": parameters}))
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and shown in err and "100,000" in err


def test_the_sweep_command_is_one_line_in_a_subprocess_too(tmp_path):
    """The missing scheduler file, through the real command (it waited forever)."""
    sweep = _sweep_file(tmp_path / "input")
    args = [sys.executable, "-m", "fefric", "sweep", str(sweep), "--out", str(tmp_path / "o")]
    done = subprocess.run(
        [*args, "--scheduler", str(tmp_path / "none.json")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2 and done.stderr.count("\n") == 1, done.stderr
