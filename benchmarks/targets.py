"""Issue 5 and 23 targets on the 3D block at 20x20x10 hex, 1 + 10 load steps, in one run.

Ratios to one factorization of the elastic stiffness (same sparse solver, same matrix
the condensed path factorizes: K̄ + contact springs):

* whole run (assembly, factor + Schur complement, Newton, VTU output) ≤ 4
* the contact Jacobian's factorizations and solves (``newton_jacobian_s``) ≤ 1
* the setup (the model, the folder, the path's factor with its Schur complement) ≤ 1
* Newton iterations per step ≤ 6 on average
* a wear step (a step of steady sliding with wear on, in a longer run) ≤ 0.05, with VTU
  output every step (zlib, and ``output.compression = "none"``), on a step without
  output (``output.every = 10``) and on a step that writes its contact face only
  (``output.every = 10``, ``output.face_every = 1``); a step's time
  runs from the end of the step before to its own end (solve, files, history row)

Run: ``.venv/bin/python benchmarks/targets.py [--cells 20,20,10] [--backend auto|superlu]``
Writes results/bench/targets.csv.
"""

import argparse
import tempfile
import time as _time

import numpy as np
from _common import (
    SolverSpy,
    block_scene,
    condensed_matrix,
    machine,
    scene,
    table,
    timed,
    write_csv,
)

from fefric.run import run_scene
from fefric.solve.factorization import factorize, resolve_backend


class StepClock:
    """A quiet progress display that only records when each step was done."""

    def __init__(self):
        self.stamps = []

    def message(self, text):
        pass

    def update(self, step, time, iterations, residual=None):
        self.stamps.append(_time.perf_counter())


def factor_seconds(d, backend, repeat=3):
    """Best of ``repeat`` factorizations of K̄ + springs (the condensed path's matrix)."""
    A, idx, _ = condensed_matrix(d)
    times = [timed(factorize, A, True, backend)[0] for _ in range(repeat)]
    return min(times), A.shape[0], idx.size


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", default="20,20,10")
    ap.add_argument("--backend", default="auto", choices=("auto", "superlu", "pardiso"))
    ap.add_argument("--extra-steps", type=int, default=20, help="wear steps timed after the run")
    args = ap.parse_args(argv)
    cells = [int(c) for c in args.cells.split(",")]
    backend = resolve_backend(args.backend)
    print(machine())
    d = block_scene(cells, 1, 10)
    d["solver"] = {"backend": backend}
    # the wear-step scene: the same with wear on and more steps of steady sliding at the
    # same rate; the wear step is the median of the last ``extra`` steps, once with VTU
    # output every step and once with output.every = 10 (a long run's usual setting)
    extra = args.extra_steps
    d_long = block_scene(cells, 1, 10 + extra)
    d_long["load"][1]["displacement"] = [0.05 * (10 + extra) / 10, 0.02 * (10 + extra) / 10, -0.01]
    d_long["wear"] = {"gamma": 1e-3, "q": 1.0}
    d_long["solver"] = {"backend": backend}
    t_factor, ndof, ncdof = factor_seconds(d, backend)
    with SolverSpy() as spy, tempfile.TemporaryDirectory() as out:
        t_run, summary = timed(run_scene, scene(d), out, write=True)
        newton_timings = spy.solvers[0].statistics().seconds
    wear = {}
    for every, compression, face_every in (
        (1, "zlib", 1),
        (1, "none", 1),
        (10, "zlib", 10),
        (10, "zlib", 1),
    ):
        d_long["output"] = {"every": every, "compression": compression, "face_every": face_every}
        clock = StepClock()
        with tempfile.TemporaryDirectory() as out:
            run_scene(scene(d_long), out, write=True, progress=clock)
            rows = np.genfromtxt(f"{out}/history.csv", delimiter=",", names=True)
        # a step's time is the wall time from the end of the step before: the solve, its
        # VTU file and checkpoint (at output steps) and its history row
        seconds = np.diff(clock.stamps)[-extra:]
        last = rows[-extra:]
        if every > 1:  # the steps between outputs (the last step always writes)
            keep = (last["step"] % every != 0) & (last["step"] != rows["step"][-1])
            seconds, last = seconds[keep], last[keep]
        wear[every, compression, face_every] = (
            float(np.median(seconds)),
            float(np.mean(last["newton_iterations"])),
        )
    its = np.array(summary.newton_iterations)
    # the summary's setup_seconds runs to the start of the march: the model, the folder
    # and the first path, whose factor and Schur complement are made before step 1
    # (``fefric.run._begin``); path_setup is that path's part of it
    path_setup = sum(newton_timings.get(k, 0.0) for k in ("factor", "schur", "setup"))
    setup = summary.setup_seconds
    result = {
        "backend": backend,
        "dofs": ndof,
        "contact_dofs": ncdof,
        "factor_s": t_factor,
        "run_s": t_run,
        "setup_s": setup,
        "setup_over_factor": setup / t_factor,
        "setup_path_s": path_setup,
        "setup_without_path_s": setup - path_setup,
        "jacobian_s": newton_timings.get("jacobian", float("nan")),
        "jacobian_over_factor": newton_timings.get("jacobian", float("nan")) / t_factor,
        "run_over_factor": t_run / t_factor,
        "newton_per_step": float(its.mean()),
        "newton_max": int(its.max()),
        "wear_step_s": wear[1, "zlib", 1][0],
        "wear_step_iterations": wear[1, "zlib", 1][1],
        "wear_over_factor": wear[1, "zlib", 1][0] / t_factor,
        "wear_step_raw_vtu_s": wear[1, "none", 1][0],
        "wear_raw_vtu_over_factor": wear[1, "none", 1][0] / t_factor,
        "wear_step_no_output_s": wear[10, "zlib", 10][0],
        "wear_no_output_over_factor": wear[10, "zlib", 10][0] / t_factor,
        "wear_step_face_only_s": wear[10, "zlib", 1][0],
        "wear_face_only_over_factor": wear[10, "zlib", 1][0] / t_factor,
        **{f"newton_{k}_s": v for k, v in newton_timings.items()},
    }
    columns = list(result)
    table(
        [{"quantity": k, "value": v} for k, v in result.items()],
        ["quantity", "value"],
        f"targets, {cells} hex, 11 steps",
    )
    bounds = [  # (target, the ratio measuring it, its bound)
        ("run / factorization ≤ 4", "run_over_factor", 4.0),
        ("contact Jacobian / factorization ≤ 1", "jacobian_over_factor", 1.0),
        ("setup / factorization ≤ 1", "setup_over_factor", 1.0),
        ("Newton iterations per step ≤ 6", "newton_per_step", 6.0),
        ("wear step / factorization ≤ 0.05 (VTU every step)", "wear_over_factor", 0.05),
        (
            "wear step / factorization ≤ 0.05 (VTU every step, compression none)",
            "wear_raw_vtu_over_factor",
            0.05,
        ),
        (
            "wear step / factorization ≤ 0.05 (a step without VTU, every = 10)",
            "wear_no_output_over_factor",
            0.05,
        ),
        (
            "wear step / factorization ≤ 0.05 (its contact face's VTU, face_every = 1)",
            "wear_face_only_over_factor",
            0.05,
        ),
    ]
    target = [
        {"target": name, "measured": result[key], "met": result[key] <= bound}
        for name, key, bound in bounds
    ]
    table(target, ["target", "measured", "met"])
    print("iterations per step:", its.tolist())
    write_csv(f"targets_{backend}.csv", [result], columns)
    return result


if __name__ == "__main__":
    main()
