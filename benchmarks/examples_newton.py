"""Newton iterations per step (all attempts and augmentations counted) on every example,
every shipped scene, the scenes of issue 11, the benchmark scenes, and stick penalties
from 1e1 to 1e4 E/h. Targets: at most 8 per step, at most 5 on average.

Jobs:

* each FE example script's ``main(size)`` (all the runs it makes) and each
  ``examples/scenes/*.toml``;
* issue 11's scenes: Cattaneo–Mindlin on the fine mesh with ``penalty_tangential = 1e4``
  and Q = 0.5 μP; a 3D 8×8×4 block pressed in 3 steps;
* the benchmark scenes: scaling.py's 3D block (1 press + 2 slides from stick to full
  slip; 16×16×8, at ``full`` also 24×24×12 and 32×32×16), its 1 press + 4 slides (each
  slide in a new direction, from stick), the friction series of scaling.py itself (1 press +
  4 slides back and forth, 3D and 2D), targets.py's 20×20×10 (1 + 10), and
  work_precision.py's Hertz (penalties 1e2–1e4, 1 and 4 steps), sliding block (4×4×2 to
  8×8×4, 5 to 20 slide steps, penalties 1e2 and 1e3) and 2D wear block;
* the sweep files of examples/sweeps/ (every variant, one by one);
* every shipped scene with friction at ``penalty_tangential`` 1e1, 1e2, 1e3, 1e4.

Run: ``.venv/bin/python benchmarks/examples_newton.py [--size small|full]``; writes
results/bench/examples_newton_<size>.csv.
"""

import argparse
import copy
import importlib.util
import io
import sys
import tempfile
import time
import tomllib
from contextlib import redirect_stdout
from pathlib import Path

import numpy as np
from _common import block_scene, machine, table, write_csv

import fefric.run
from fefric.io.scene import load_scene, scene_from_dict

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
#: the example scripts that run FE scenes (the others are single-point rules)
FE_EXAMPLES = tuple(
    sorted(p.stem for p in EXAMPLES.glob("*.py") if "import run_scene" in p.read_text())
)
PENALTIES = (1e1, 1e2, 1e3, 1e4)


class _Recorder:
    """Wraps ``run_scene`` of the example modules to keep every run's iterations."""

    def __init__(self):
        self.iterations = []
        self._run = fefric.run.run_scene

    def __call__(self, *args, **kwargs):
        summary = self._run(*args, **kwargs)
        self.iterations.extend(summary.newton_iterations)
        return summary


def _example(name, size, out, **kwargs):
    # an example's own imports first (fretting_3d imports examples/hertz_3d.py, which
    # benchmarks/hertz_3d.py would shadow: this script's folder is first on the path)
    sys.path.insert(0, str(EXAMPLES))
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    recorder = _Recorder()
    module.run_scene = recorder
    module.main(size=size, out_dir=out, **kwargs)
    return recorder.iterations


def _run(d):
    def job(out):
        return fefric.run.run_scene(scene_from_dict(copy.deepcopy(d)), out, write=False)

    return lambda out: job(out).newton_iterations


def _toml(path):
    with open(path, "rb") as f:
        d = tomllib.load(f)
    mesh = d.get("mesh", {})
    if "file" in mesh:  # relative to the scene file
        mesh["file"] = str((path.parent / mesh["file"]).resolve())
    return d


def _turning_slides(cells, slides=4):
    """1 press + ``slides`` slide steps, each in a new direction (a quarter turn from the
    last), so that each slide starts from stick and ends in full slip."""
    d = block_scene(cells, 1, 0)
    position = np.zeros(2)
    loads = [{"steps": 1, "displacement": [0.0, 0.0, -0.01]}]
    for k in range(slides):
        angle = np.arctan2(0.02, 0.05) + 0.5 * np.pi * k
        position = position + 0.05 * np.array([np.cos(angle), np.sin(angle)])
        loads.append({"steps": 1, "displacement": [*position.tolist(), -0.01]})
    d["load"] = loads
    return d


def _issue_scenes():
    sys.path.insert(0, str(EXAMPLES))
    cm = importlib.import_module("cattaneo_mindlin_2d")
    d = cm.scene_dict("full", penalty_tangential=1e4)
    d["load"][1]["force"][0] *= 0.5 / 0.8
    press = block_scene((8, 8, 4), 3, 0)
    press["load"] = press["load"][:1]
    return [
        ("issue: CM fine, stick penalty 1e4, Q = 0.5 μP", _run(d)),
        ("issue: press 8x8x4 in 3", _run(press)),
    ]


def _benchmark_scenes(size):
    jobs = []
    for cells in [(16, 16, 8)] + ([(24, 24, 12), (32, 32, 16)] if size == "full" else []):
        name = "x".join(map(str, cells))
        jobs.append((f"scaling {name} (1 + 2)", _run(block_scene(cells, 1, 2))))
        jobs.append((f"scaling {name} (1 + 4 turning)", _run(_turning_slides(cells))))
    sys.path.insert(0, str(ROOT / "benchmarks"))
    scaling = importlib.import_module("scaling")
    sizes = {"3d-friction": [(16, 16, 8)], "2d-friction": [(126, 32)]}
    if size == "full":
        sizes = {"3d-friction": [(16, 16, 8), (24, 24, 12)], "2d-friction": [(126, 32), (400, 100)]}
    for series, cells_list in sizes.items():
        for cells in cells_list:
            name = f"scaling.py {series} {'x'.join(map(str, cells))} (1 + 4 reversing)"
            jobs.append((name, _run(scaling.scene_dict(series, cells))))
    jobs.append(("targets 20x20x10 (1 + 10)", _run(block_scene((20, 20, 10), 1, 10))))
    meshes = ["half_cylinder_2d.msh"] + (["half_cylinder_2d_fine.msh"] if size == "full" else [])
    e_star = 1.0 / (1.0 - 0.3**2)
    force = 0.1**2 * np.pi * e_star / 4.0
    for mesh in meshes:
        for penalty in (1e2, 1e3, 1e4):
            for steps in (1, 4):
                d = {
                    "mesh": {
                        "file": str(ROOT / "meshes" / mesh),
                        "contact": "contact",
                        "loaded": "loaded",
                    },
                    "material": {"E": 1.0, "nu": 0.3},
                    "plane": {"point": [0.0, 0.0], "normal": [0.0, 1.0]},
                    "contact": {"method": "penalty", "penalty_normal": penalty},
                    "load": [
                        {"steps": steps, "displacement": [0.0, "free"], "force": ["free", -force]}
                    ],
                }
                jobs.append((f"work-precision hertz {mesh[:-4]} {penalty:g} {steps}", _run(d)))
    for cells in [(4, 4, 2), (6, 6, 3), (8, 8, 4)]:
        for slide in (5, 10, 20):
            for penalty in (1e2, 1e3):
                d = block_scene(cells, 1, slide)
                d["contact"] = dict(
                    d["contact"], penalty_normal=penalty, penalty_tangential=penalty
                )
                name = "x".join(map(str, cells))
                jobs.append((f"work-precision block {name} {slide} {penalty:g}", _run(d)))
    sys.path.insert(0, str(ROOT / "benchmarks"))
    wear = importlib.import_module("wear_error_vs_time")
    for steps in (4, 16):
        scene = wear.scene(steps, 1.0, 10.0)
        jobs.append(
            (
                f"work-precision wear {steps}",
                lambda out, s=scene: fefric.run.run_scene(s, out, write=False).newton_iterations,
            )
        )
    return jobs


def _sweep_files():
    """The variants of each sweep file in examples/sweeps/, run one by one (their steps
    together); examples/friction_map_3d.py and identify_law_3d.py run these sweeps."""
    from fefric.sweeps import read_sweep, variants

    def job(out, path):
        its = []
        for k, variant in enumerate(variants(read_sweep(path))):
            summary = fefric.run.run_scene(variant.scene, f"{out}/{k}", write=False)
            its += summary.newton_iterations
        return its

    return [
        (f"sweep {path.name} (every variant)", lambda out, p=path: job(out, p))
        for path in sorted((EXAMPLES / "sweeps").glob("*.toml"))
    ]


def _penalty_scenes():
    jobs = []
    for path in sorted((EXAMPLES / "scenes").glob("*.toml")):
        d = _toml(path)
        if "friction" not in d:
            continue
        for penalty in PENALTIES:
            e = copy.deepcopy(d)
            e.setdefault("contact", {})["penalty_tangential"] = penalty
            jobs.append((f"{path.stem} penalty_tangential {penalty:g}", _run(e)))
    return jobs


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="small", choices=("small", "full"))
    args = ap.parse_args(argv)
    print(machine())
    jobs = [(name, lambda out, n=name: _example(n, args.size, out)) for name in FE_EXAMPLES]
    for path in sorted((EXAMPLES / "scenes").glob("*.toml")):
        jobs.append(
            (
                path.name,
                lambda out, p=path: fefric.run.run_scene(load_scene(p), out).newton_iterations,
            )
        )
    jobs += _sweep_files() + _issue_scenes() + _benchmark_scenes(args.size) + _penalty_scenes()
    rows = []
    for name, job in jobs:
        with tempfile.TemporaryDirectory() as out, redirect_stdout(io.StringIO()):
            t = time.perf_counter()
            its = np.asarray(job(out))
            wall = time.perf_counter() - t
        rows.append(
            {
                "scene": name,
                "steps": its.size,
                "newton_mean": float(its.mean()),
                "newton_max": int(its.max()),
                "wall_s": wall,
            }
        )
        print(rows[-1], flush=True)
    columns = ["scene", "steps", "newton_mean", "newton_max", "wall_s"]
    table(rows, columns, f"Newton iterations per step, size {args.size!r}")
    worst_max = max(r["newton_max"] for r in rows)
    worst_mean = max(r["newton_mean"] for r in rows)
    print(
        f"{len(rows)} runs: largest max {worst_max} (target ≤ 8: "
        f"{'met' if worst_max <= 8 else 'not met'}), largest mean {worst_mean:.2f} "
        f"(target ≤ 5: {'met' if worst_mean <= 5 else 'not met'})"
    )
    write_csv(f"examples_newton_{args.size}.csv", rows, columns)


if __name__ == "__main__":
    main()
