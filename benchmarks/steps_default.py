"""Time per step, Newton iterations per step and setup time of the default scene.

The built-in scene (``default_scene()``: a 3D block pressed and slid at an angle to the
axes of an elliptic non-associated law, 25 steps) at three mesh sizes, on the condensed
and full Newton paths. Printed as a table and written to results/bench/steps_default.csv.
Run ``python benchmarks/steps_default.py [--quick]`` (quick: the smallest mesh only).
"""

import copy
import csv
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from fefric.io.scene import DEFAULT_SCENE, scene_from_dict
from fefric.run import run_scene

OUT = Path(__file__).resolve().parents[1] / "results" / "bench" / "steps_default.csv"
MESHES = ([8, 8, 4], [12, 12, 6], [20, 20, 10])
COLUMNS = (
    "cells", "solver", "steps", "setup_s", "wall_s", "step_mean_s", "step_max_s",
    "newton_mean", "newton_max",
)  # fmt: skip


def bench(cells, solver):
    d = copy.deepcopy(DEFAULT_SCENE)
    d["mesh"]["cells"] = list(cells)
    scene = scene_from_dict(d)
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        summary = run_scene(scene, tmp, solver=solver, write=False)
        wall = time.perf_counter() - start
        h = np.genfromtxt(Path(tmp) / "history.csv", delimiter=",", names=True)
    its = np.asarray(summary.newton_iterations)
    return {
        "cells": "x".join(map(str, cells)),
        "solver": solver,
        "steps": len(its),
        "setup_s": round(summary.setup_seconds, 4),
        "wall_s": round(wall, 3),
        "step_mean_s": round(float(np.mean(h["wall_s"])), 4),
        "step_max_s": round(float(np.max(h["wall_s"])), 4),
        "newton_mean": round(float(its.mean()), 2),
        "newton_max": int(its.max()),
    }


def main(meshes=MESHES, out=OUT):
    rows = [bench(cells, solver) for cells in meshes for solver in ("condensed", "full")]
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out, "w", newline="") as fh:
        writer = csv.DictWriter(fh, COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    return rows


if __name__ == "__main__":
    meshes = MESHES[:1] if "--quick" in sys.argv else MESHES
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs")
    rows = main(meshes)
    print(" ".join(f"{c:>12}" for c in COLUMNS))
    for row in rows:
        print(" ".join(f"{row[c]!s:>12}" for c in COLUMNS))
    print(f"written to {OUT}")
