"""The ``fefric`` command in hostile environments (issue 24): an ASCII locale, stderr
into a pipe that closes, a scene nested thousands of levels deep. Each ends in its result
or in one line, never a traceback, and a run keeps running when nobody reads it."""

import os
import subprocess
import sys

import pytest

from fefric.io.scene import scene_from_dict
from fefric.io.toml_writer import dumps
from fefric.run import run_scene

#: an ASCII locale without Python's UTF-8 mode or the coercion of the C locale, and
#: strict ASCII streams
ASCII = {
    **os.environ,
    "LC_ALL": "C",
    "LANG": "C",
    "PYTHONUTF8": "0",
    "PYTHONCOERCECLOCALE": "0",
    "PYTHONIOENCODING": "ascii",
}
SCENE = {
    "mesh": {"box": [1.0, 0.25], "cells": [8, 2]},
    "friction": {"limit": "coulomb", "mu": 0.3},
    "load": [
        {"steps": 3, "displacement": [0.0, -0.01]},
        {"steps": 12, "displacement": [0.05, -0.01]},
    ],
}


def _fefric(*args, env=None, **kw):
    command = [sys.executable, "-m", "fefric", *args]
    return subprocess.run(command, capture_output=True, env=env, timeout=300, **kw)


def test_help_in_an_ascii_locale():
    done = _fefric("--help", env=ASCII)
    assert done.returncode == 0, done.stderr
    assert b"Mr\\xf3z & Stupkiewicz" in done.stdout


def test_plot_into_a_folder_named_in_a_foreign_encoding(tmp_path):
    """The folder's name comes in as bytes the ASCII locale cannot decode; the command
    writes there and prints the name as it came (died after drawing)."""
    pytest.importorskip("pyvista")
    run_scene(scene_from_dict(SCENE), tmp_path / "run")
    folder = os.fsencode(tmp_path) + "/pictures_é".encode()
    command = [
        os.fsencode(sys.executable),
        b"-m",
        b"fefric",
        b"plot",
        os.fsencode(tmp_path / "run"),
    ]
    command += [b"--field", b"von_mises", b"--out", folder]
    done = subprocess.run(command, capture_output=True, env=ASCII, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(b"wrote " + folder + b"/von_mises_step_00015.png\n")
    assert os.path.isfile(folder + b"/von_mises_step_00015.png")


def _reading_one_line(command, folder):
    """Run ``command`` with stdout and stderr into one pipe that is closed after its
    first line (as ``... 2>&1 | head -1``); its exit status."""
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    first = process.stdout.readline()
    process.stdout.close()
    assert first, "no line before the pipe closed"
    return process.wait(timeout=600)


def test_a_run_goes_on_when_its_output_pipe_closes(tmp_path):
    """It stopped after its first step with exit 1 (a BrokenPipeError)."""
    scene = tmp_path / "scene.toml"
    scene.write_text(dumps(SCENE), encoding="utf-8")
    out = tmp_path / "run"
    status = _reading_one_line(
        [sys.executable, "-m", "fefric", "run", str(scene), "--out", str(out)], out
    )
    assert status == 0
    rows = (out / "history.csv").read_text().splitlines()
    assert len(rows) == 1 + 15  # the header and every step


@pytest.mark.slow
def test_a_sweep_goes_on_when_its_output_pipe_closes(tmp_path):
    """It stopped after its first variant."""
    pytest.importorskip("distributed")
    sweep = tmp_path / "sweep.toml"
    text = dumps({"scene": SCENE, "parameters": {"friction": {"mu": [0.2, 0.3, 0.4]}}})
    sweep.write_text(text, encoding="utf-8")
    out = tmp_path / "study"
    command = [sys.executable, "-m", "fefric", "sweep", str(sweep), "--out", str(out)]
    assert _reading_one_line(command + ["--workers", "1"], out) == 0
    rows = (out / "summary.csv").read_text().splitlines()
    assert len(rows) == 1 + 3 and all(",ok," in row for row in rows[1:])


@pytest.mark.parametrize("depth", [3000, 5000])
def test_a_scene_nested_thousands_of_levels_deep_is_one_line(tmp_path, depth):
    """It was a RecursionError of 3000 lines."""
    scene = tmp_path / "deep.toml"
    scene.write_text("[mesh]\nbox = " + "[" * depth + "1.0" + "]" * depth + "\n")
    done = _fefric("run", str(scene), "--out", str(tmp_path / "run"))
    assert done.returncode == 2
    assert done.stderr.count(b"\n") == 1 and b"Traceback" not in done.stderr
    assert b"nests arrays or tables too deeply to be read" in done.stderr
    assert not (tmp_path / "run").exists()
