"""The dense contact Jacobian's LU on one thread or on the factorization threads.

Two tables: the LU of a dense n × n matrix alone (OpenBLAS at 1 thread and at
``factor_threads()``, best of 3), and whole runs of ``targets.py``'s block (1 press + 10
slides, no files) at several sizes with ``jacobian_bases.THREADED_ORDER`` set above
every n (one thread) and to 0 (the factorization threads for every n): the LUs' seconds
in the run (``newton_jacobian_s``' dense factorizations) and the run's, ``--repeat``
runs each, alternated. What ``THREADED_ORDER`` is chosen from (BENCHMARKS.md).

Run: ``OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/dense_threads.py
[--orders 1323 1875 3267 5043] [--cells 20,20,10 24,24,12 32,32,16] [--repeat 2]``
Writes results/bench/dense_threads_alone.csv and dense_threads_runs.csv.
"""

import argparse
import tempfile
import time

import numpy as np
import scipy.linalg as sla
from _common import block_scene, machine, scene, table, write_csv
from threadpoolctl import ThreadpoolController

import fefric.solve.jacobian_bases as jacobian_bases
from fefric.run import run_scene
from fefric.solve.factorization import factor_threads


def lu_alone(n, threads, repeat=3):
    rng = np.random.default_rng(0)
    a = rng.random((n, n)) + n * np.eye(n)
    with ThreadpoolController().select(internal_api="openblas").limit(limits=threads):
        times = []
        for _ in range(repeat):
            b = a.copy(order="F")
            t = time.perf_counter()
            sla.lu_factor(b, overwrite_a=True, check_finite=False)
            times.append(time.perf_counter() - t)
    return min(times)


def run_seconds(cells, threaded):
    """(the run's seconds, its dense LUs' seconds) with every dense J on the
    factorization threads (``threaded``) or on the run's one."""
    jacobian_bases.THREADED_ORDER = 0 if threaded else 10**9
    factor = jacobian_bases._DenseFactor.__init__
    spent = [0.0]

    def timed_factor(self, matrix, symmetric):
        t = time.perf_counter()
        factor(self, matrix, symmetric)
        spent[0] += time.perf_counter() - t

    jacobian_bases._DenseFactor.__init__ = timed_factor
    try:
        with tempfile.TemporaryDirectory() as out:
            t = time.perf_counter()
            run_scene(scene(block_scene(cells, 1, 10)), out, write=False)
            return time.perf_counter() - t, spent[0]
    finally:
        jacobian_bases._DenseFactor.__init__ = factor


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--orders", type=int, nargs="*", default=[1323, 1875, 3267, 5043])
    ap.add_argument("--cells", nargs="*", default=["20,20,10", "24,24,12", "32,32,16"])
    ap.add_argument("--repeat", type=int, default=2)
    args = ap.parse_args(argv)
    print(machine())
    threads = factor_threads()
    alone = []
    for n in args.orders:
        one, many = lu_alone(n, 1), lu_alone(n, threads)
        alone.append(
            {
                "n": n,
                "one_thread_s": one,
                "threads": threads,
                "threads_s": many,
                "speedup": one / many,
            }
        )
    table(alone, list(alone[0]), "the dense LU alone")
    write_csv("dense_threads_alone.csv", alone, list(alone[0]))
    default = jacobian_bases.THREADED_ORDER
    runs = []
    for text in args.cells:
        cells = [int(c) for c in text.split(",")]
        seen = {False: [], True: []}
        run_seconds(cells, False)  # warm: imports, the first PARDISO session
        for _ in range(args.repeat):
            for threaded in (False, True):
                seen[threaded].append(run_seconds(cells, threaded))
        row = {"cells": text, "contact_dofs": 3 * (cells[0] + 1) * (cells[1] + 1)}
        for threaded, name in ((False, "one"), (True, "threads")):
            runs_s, lus_s = np.array(seen[threaded]).T
            row[f"{name}_run_s"] = f"{runs_s.min():.3g}–{runs_s.max():.3g}"
            row[f"{name}_lus_s"] = f"{lus_s.min():.3g}–{lus_s.max():.3g}"
        runs.append(row)
    jacobian_bases.THREADED_ORDER = default
    table(runs, list(runs[0]), f"runs, 1 thread against {threads} for the dense LUs")
    write_csv("dense_threads_runs.csv", runs, list(runs[0]))


if __name__ == "__main__":
    main()
