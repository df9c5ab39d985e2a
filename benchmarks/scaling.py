"""Scaling: wall time and peak memory against the number of DOFs, 2D and 3D, with and
without friction, and the whole run against one PARDISO factorization of its stiffness.

Series (``--series``, each size in its own process; peak RSS from ``resource``):

* ``3d-friction``: the 3D block (hex1, the default anisotropic law), 1 press step and 4
  slide steps back and forth along (0.05, 0.02): each slide reverses the last, so it
  goes from stick to full slip in one step (issue 11's target scene);
* ``3d-frictionless``: the 3D block pressed in 2 steps, no friction;
* ``2d-friction``: the 2D block (quad1, the elliptic law of block_sliding_2d.toml),
  1 press + 4 reversing slides;
* ``2d-frictionless``: the 2D block pressed in 2 steps.

Per size: the path "auto" took (or ``--path``), the whole run's wall time (assembly,
factorizations, Newton; no VTU output), its setup (``setup_s``: the model, the
constrained system and the path's first factorization with its Schur complement;
``setup_without_path_s`` without the path), its peak memory, the Newton iterations, the
factorizations and Krylov iterations of the kept-factorization GMRES (the iterative
path: AMG hierarchies built for J and FGMRES iterations), and, measured
after the run in the same process (so that it does not raise the run's peak), one
PARDISO Cholesky factorization of K_reg = K̄ + contact springs (the matrix the condensed
path factors), the unit of ``run_over_factor``, with PARDISO's estimate of its memory
(``factor_mb``; a factorization that would not fit in 0.8 of the available memory is
not attempted). The growth exponents are the slopes of
log(time) and log(memory) against log(DOFs) over the largest three sizes.

Run: ``.venv/bin/python benchmarks/scaling.py --series 3d-friction [--budget 600]
[--max-dofs 3.5e5] [--path auto]``; writes results/bench/scaling_<series>.csv.
"""

import argparse
import json
import resource
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
SIZES = {
    "3d-friction": [
        (8, 8, 4),
        (16, 16, 8),
        (24, 24, 12),
        (32, 32, 16),
        (40, 40, 20),
        (48, 48, 24),
        (58, 58, 29),
        (87, 87, 44),
    ],
    "3d-frictionless": [
        (16, 16, 8),
        (32, 32, 16),
        (48, 48, 24),
        (58, 58, 29),
        (70, 70, 35),
        (87, 87, 44),
    ],
    "2d-friction": [(40, 10), (126, 32), (400, 100), (632, 158), (1000, 250)],
    "2d-frictionless": [(22, 11), (70, 35), (224, 112), (500, 250), (707, 354), (1000, 500)],
}


def scene_dict(series, cells):
    from _common import block_scene

    if series.startswith("2d"):
        d = {
            "mesh": {"box": [2.0, 0.5], "cells": list(cells), "element": "quad1"},
            "material": {"E": 1.0, "nu": 0.3},
            "plane": {"point": [0.0, 0.0], "normal": [0.0, 1.0]},
            "load": [{"steps": 2, "displacement": [0.0, -0.01]}],
        }
        if series == "2d-friction":
            d["friction"] = {"limit": "elliptic", "c1": 0.3, "c2": 0.2, "theta": 0.3}
            d["load"] = [{"steps": 1, "displacement": [0.0, -0.01]}]
            for k in range(4):
                d["load"].append({"steps": 1, "displacement": [0.05 * (1 - k % 2), -0.01]})
        return d
    if series == "3d-frictionless":
        d = block_scene(cells, 2, 1, friction=False)
        d["load"] = d["load"][:1]
        return d
    d = block_scene(cells, 1, 1)
    d["load"] = [{"steps": 1, "displacement": [0.0, 0.0, -0.01]}]
    for k in range(4):
        d["load"].append(
            {"steps": 1, "displacement": [0.05 * (1 - k % 2), 0.02 * (1 - k % 2), -0.01]}
        )
    return d


def child(series, cells, path):
    import copy
    import tempfile

    from _common import SolverSpy, condensed_matrix, scene

    from fefric.machine import available_memory
    from fefric.run import run_scene
    from fefric.solve.factorization import factor_memory, factorize

    d = scene_dict(series, cells)
    if path != "auto":
        d["solver"] = {"linear": path}
    t = time.perf_counter()
    with tempfile.TemporaryDirectory() as out, SolverSpy() as spy:
        s = run_scene(scene(copy.deepcopy(d)), out, write=False)
        h = np.atleast_1d(np.genfromtxt(f"{out}/history.csv", delimiter=",", names=True))
    wall = time.perf_counter() - t
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    stats = {"factorizations": 0, "krylov": 0}
    for p in spy.solvers:  # the iterative path counts its AMG hierarchies as factorizations
        stats["factorizations"] += p.statistics().factorizations
        stats["krylov"] += p.statistics().krylov_iterations
    paths = sorted({p.name for p in spy.solvers})
    # setup_seconds runs to the start of the march, so it holds the first path's own
    # setup (the condensed path's factor and Schur complement, the sparse path's
    # analysis), made before step 1 (``fefric.run._begin``)
    path_setup = sum(
        spy.solvers[0].statistics().seconds.get(k, 0.0) for k in ("factor", "schur", "setup")
    )
    setup = s.setup_seconds
    del spy
    A, idx, _ = condensed_matrix(d)
    factor_mb = factor_memory(A, symmetric=True) / 2**20
    factor = None  # a factorization that does not fit in memory is not attempted
    if factor_mb * 2**20 < 0.8 * available_memory():
        t = time.perf_counter()
        factorize(A, symmetric=True, backend="pardiso")
        factor = time.perf_counter() - t
    dim = len(cells)
    its = h["newton_iterations"]
    print(
        json.dumps(
            dict(
                series=series,
                cells="x".join(map(str, cells)),
                dofs=int(A.shape[0]),
                contact_dofs=int(idx.size),
                path="+".join(paths),
                wall_s=wall,
                factor_s=factor,
                factor_mb=factor_mb,
                run_over_factor=None if factor is None else wall / factor,
                setup_s=setup,
                setup_over_factor=None if factor is None else setup / factor,
                setup_without_path_s=setup - path_setup,
                newton_total=int(its.sum()),
                newton_max=int(its.max()),
                newton_mean=float(its.mean()),
                jacobian_factorizations=stats["factorizations"],
                krylov=stats["krylov"],
                peak_mb=peak,
                dim=dim,
            )
        )
    )


def main(argv=None):
    from _common import add_growth_exponents, machine, run_sizes, table, write_csv

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--series", required=True, choices=tuple(SIZES))
    ap.add_argument("--path", default="auto", help="solver.linear for every size")
    ap.add_argument("--budget", type=float, default=600.0, help="stop after a run this long")
    ap.add_argument("--max-dofs", type=float, default=1.1e6)
    args = ap.parse_args(argv)
    print(machine())
    extra = (args.series, args.path)
    rows = run_sizes(
        __file__, SIZES[args.series], args.max_dofs, 4 * args.budget, args.budget, extra
    )
    add_growth_exponents(rows, last=3, keys=("wall_s", "peak_mb", "factor_s"))
    cols = [
        "cells",
        "dofs",
        "contact_dofs",
        "path",
        "wall_s",
        "factor_s",
        "run_over_factor",
        "setup_s",
        "setup_over_factor",
        "setup_without_path_s",
        "factor_mb",
        "newton_total",
        "newton_max",
        "jacobian_factorizations",
        "krylov",
        "peak_mb",
        "exponent_wall_s",
        "exponent_peak_mb",
        "exponent_factor_s",
    ]
    table(rows, cols, f"scaling, {args.series}, path {args.path} (exponents: largest 3 sizes)")
    write_csv(f"scaling_{args.series}_{args.path}.csv", rows, cols)


if __name__ == "__main__":
    if len(sys.argv) > 2 and sys.argv[1] == "--child":
        sys.path.insert(0, str(HERE))
        child(sys.argv[3], tuple(int(c) for c in sys.argv[2].split(",")), sys.argv[4])
    else:
        main()
