"""What the input caps of fefric/validate.py cost at their edges, and what a resume keeps.

- ``schedule``: seconds and peak memory (tracemalloc) to build the schedule of a run of
  ``MAX_STEPS`` steps (it is built before the first step);
- ``refuse``: seconds to refuse an oversize mesh (the scene check and the preflight's
  memory floor), in the process and as ``fefric run`` in a new one (its imports);
- ``fit``: seconds of ``fit_limit`` with ``MAX_FIT_TERMS`` harmonics on 60 directions;
- ``resume``: an uninterrupted run against one stopped after step k and resumed (the
  wear scene of tests/test_run_resume.py, and the 2D Coulomb scene of
  tests/test_run_faults.py): Newton iterations per resumed step (equal or not), the
  largest difference of the (relative) residuals of the iterations, relative for those
  above 1e-8 and absolute for all, of the history's forces and of the last step's
  fields (the worst field named), each relative to its largest value.

Run: ``OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/input_caps.py`` (``--caps-only``:
the first table alone, seconds)
"""

import argparse
import copy
import subprocess
import sys
import tempfile
import time
import tomllib
import tracemalloc
from pathlib import Path

import meshio
import numpy as np
from _common import machine, table

from fefric.errors import InputError
from fefric.io.scene import scene_from_dict
from fefric.io.scene_loads import LoadSegment
from fefric.io.toml_writer import dumps
from fefric.laws.fitting import fit_limit
from fefric.preflight import preflight
from fefric.run import run_scene
from fefric.solve.schedule import schedule
from fefric.validate import MAX_FIT_TERMS, MAX_STEPS

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))


def schedule_cost():
    segment = LoadSegment(steps=MAX_STEPS, modes=("displacement",) * 3, values=(0.1, 0.0, -0.1))
    start = time.perf_counter()
    schedule([segment], 3)
    seconds = time.perf_counter() - start
    tracemalloc.start()
    schedule([segment], 3)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return {"what": f"schedule of {MAX_STEPS:,} steps", "seconds": seconds, "MB": peak / 1e6}


#: a scene whose mesh no machine of today assembles (the memory estimate's floor)
OVERSIZE = {
    "mesh": {"box": [1.0, 1.0, 0.5], "cells": [2000, 2000, 1000]},
    "load": [{"steps": 1, "displacement": [0.0, 0.0, -0.001]}],
}


def refuse_cost():
    """The scene check and the preflight (the memory estimate) refusing OVERSIZE."""
    start = time.perf_counter()
    try:
        preflight(scene_from_dict(OVERSIZE))
    except InputError:
        pass
    return {"what": "refuse a 2000x2000x1000 hex box", "seconds": time.perf_counter() - start}


def refuse_process_cost():
    """``fefric run`` of OVERSIZE in a new process: the imports, then exit 2."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "big.toml"
        path.write_text(dumps(OVERSIZE), encoding="utf-8")
        start = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-m", "fefric", "run", str(path), "--out", f"{tmp}/out"],
            capture_output=True,
        )
        seconds = time.perf_counter() - start
    assert proc.returncode == 2, proc.stderr
    return {"what": "fefric run of that box, a new process, exit 2", "seconds": seconds}


def fit_cost():
    beta = np.linspace(0.0, 0.5 * np.pi, 60)
    t_n = 0.3 + 0.1 * np.cos(2 * beta) + 0.01 * np.cos(8 * beta)
    start = time.perf_counter()
    fit_limit(beta, t_n, "fourier", MAX_FIT_TERMS)
    return {
        "what": f"fit_limit, {MAX_FIT_TERMS} terms, p fitted",
        "seconds": time.perf_counter() - start,
    }


def _forces(folder):
    h = np.genfromtxt(Path(folder) / "history.csv", delimiter=",", names=True)
    return np.column_stack([h["Fx"], h["Fy"], h["Fn"]])


def resume_differences(label, d, stop):
    from test_run_faults import _StopAfter  # a progress display that interrupts at step k

    scene = scene_from_dict(copy.deepcopy(d))
    with tempfile.TemporaryDirectory() as tmp:
        full = run_scene(scene, f"{tmp}/full")
        try:
            run_scene(scene, f"{tmp}/cut", progress=_StopAfter(stop))
        except KeyboardInterrupt:
            pass
        resumed = run_scene(scene, f"{tmp}/cut", resume=True)
        absolute, relative = 0.0, 0.0
        for a, b in zip(full.residual_histories[stop:], resumed.residual_histories, strict=True):
            a, b = np.asarray(a), np.asarray(b)
            absolute = max(absolute, float(np.max(np.abs(b - a))))
            big = a > 1e-8
            if big.any():
                relative = max(relative, float(np.max(np.abs(b - a)[big] / a[big])))
        fa, fb = _forces(f"{tmp}/full"), _forces(f"{tmp}/cut")
        drift = float(np.max(np.abs(fb - fa).max(axis=0) / np.abs(fa).max(axis=0)))
        last = sorted(Path(f"{tmp}/full").glob("step_*.vtu"))[-1].name
        ma, mb = meshio.read(f"{tmp}/full/{last}"), meshio.read(f"{tmp}/cut/{last}")
        fields = {
            k: float(np.abs(mb.point_data[k] - v).max() / max(np.abs(v).max(), 1e-300))
            for k, v in ma.point_data.items()
        }
        worst = max(fields, key=fields.get)
    return {
        "scene": label,
        "stopped after": stop,
        "iterations equal": resumed.newton_iterations == full.newton_iterations[stop:],
        "residuals > 1e-8 (relative)": relative,
        "residuals (absolute)": absolute,
        "forces": drift,
        "last fields": f"{fields[worst]:.3g} ({worst})",
    }


def main():
    from test_run_faults import SMALL
    from test_run_resume import SCENE

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--caps-only", action="store_true", help="the caps' table only")
    args = parser.parse_args()
    print(machine())
    caps = [schedule_cost(), refuse_cost(), refuse_process_cost(), fit_cost()]
    table(caps, ["what", "seconds", "MB"])
    if args.caps_only:
        return
    wear = tomllib.loads(SCENE)
    rows = [
        resume_differences("3D wear, 43 steps", wear, 12),
        resume_differences("3D wear, 43 steps", wear, 22),
        resume_differences("2D Coulomb, 12 steps", SMALL, 4),
    ]
    columns = ["scene", "stopped after", "iterations equal", "residuals > 1e-8 (relative)"]
    table(rows, columns + ["residuals (absolute)", "forces", "last fields"])


if __name__ == "__main__":
    main()
