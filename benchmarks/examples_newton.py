"""Newton iterations per step of every example and scene file (issue 5: ≤ 6 on average).

Runs each example script's ``main(size)`` and each ``examples/scenes/*.toml`` scene, and
records the iterations of every run they make (an example may run several scenes).

Run: ``.venv/bin/python benchmarks/examples_newton.py [--size small|full]``; writes
results/bench/examples_newton.csv.
"""

import argparse
import importlib.util
import tempfile
import time
from pathlib import Path

import numpy as np
from _common import machine, table, write_csv

import fefric.run
from fefric.io.scene import load_scene

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
#: the example scripts that run FE scenes (the others are single-point rules)
FE_EXAMPLES = tuple(
    sorted(p.stem for p in EXAMPLES.glob("*.py") if "import run_scene" in p.read_text())
)


class _Recorder:
    """Wraps ``run_scene`` of the example modules to keep every run's iterations."""

    def __init__(self):
        self.iterations = []
        self._run = fefric.run.run_scene

    def __call__(self, *args, **kwargs):
        summary = self._run(*args, **kwargs)
        self.iterations.extend(summary.newton_iterations)
        return summary


def _example(name, size, out):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    recorder = _Recorder()
    module.run_scene = recorder
    module.main(size=size, out_dir=out)
    return recorder.iterations


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="small", choices=("small", "full"))
    args = ap.parse_args(argv)
    print(machine())
    rows = []
    jobs = [(name, lambda out, n=name: _example(n, args.size, out)) for name in FE_EXAMPLES]
    for path in sorted((EXAMPLES / "scenes").glob("*.toml")):
        jobs.append(
            (
                path.name,
                lambda out, p=path: fefric.run.run_scene(load_scene(p), out).newton_iterations,
            )
        )
    for name, job in jobs:
        with tempfile.TemporaryDirectory() as out:
            t = time.perf_counter()
            its = np.asarray(job(out))
            wall = time.perf_counter() - t
        rows.append(
            {
                "example": name,
                "steps": its.size,
                "newton_mean": float(its.mean()),
                "newton_max": int(its.max()),
                "wall_s": wall,
            }
        )
        print(rows[-1], flush=True)
    columns = ["example", "steps", "newton_mean", "newton_max", "wall_s"]
    table(rows, columns, f"Newton iterations per step, examples at size {args.size!r}")
    worst = max(r["newton_mean"] for r in rows)
    print(f"largest mean: {worst:.2f} (target ≤ 6: {'met' if worst <= 6 else 'not met'})")
    write_csv(f"examples_newton_{args.size}.csv", rows, columns)


if __name__ == "__main__":
    main()
