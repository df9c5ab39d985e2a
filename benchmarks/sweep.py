"""Wall time of a 16-variant sweep: serial against a LocalCluster, and the scheduler's
per-variant overhead.

The sweep: the default scene's block at 10×10×5 (press, then a slide of 0.12 in 40
steps) slid in 16 directions β (``load.1.direction``), VTU files written as in a
default run. Measured, one after another in this process:

- **serial**: the 16 scenes run one by one with ``run_scene`` in this process (what a
  user would do without a cluster; the solver already imported);
- **1 worker / 2 workers**: ``run_sweep`` on a LocalCluster of that many single-threaded
  worker processes, on a client made beforehand (cluster start-up timed apart), and the
  same end to end (``fefric.sweep`` making its own cluster, as ``fefric sweep`` does);
- **overhead per variant** (1 worker): (sweep wall time − the variants' own wall times on
  the worker) / 16: submitting, scheduling, moving the run folder into place, sweep.json
  and summary.csv.

Run ``OPENBLAS_NUM_THREADS=1 python benchmarks/sweep.py [--variants 16] [--cells 10 10 5]
[--out DIR]``; prints a table and writes results/bench/sweep.csv. The runs go to tmpfs
(/dev/shm) where there is one: every step is fsynced, which on a disk measures the disk.
The speed-up needs two idle cores: run it when the load average is low (it is printed).
"""

import argparse
import math
import os
import shutil
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import RESULTS, block_scene, machine, table, write_csv  # noqa: E402

import fefric  # noqa: E402
from fefric.run import run_scene  # noqa: E402
from fefric.sweeps import local_client, run_sweep, spec_from_python, variants  # noqa: E402

SHM = Path("/dev/shm/fefric-bench-sweep")
COLUMNS = ("run", "workers", "variants", "wall_s", "startup_s", "variant_s_sum", "speedup",
           "overhead_per_variant_ms", "loadavg")  # fmt: skip


def base_scene(cells):
    return block_scene(
        cells,
        load=[
            {"steps": 2, "displacement": [0.0, 0.0, -0.01]},
            {"steps": 40, "displacement": [0.12, 0.0, -0.01]},
        ],
    )


def grid(n):
    return {"load.1.direction": {"start": 0.0, "stop": 2 * math.pi, "num": n, "endpoint": False}}


def _load():
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def serial(spec, out):
    """The variants one by one in this process; (wall, per-variant walls)."""
    shutil.rmtree(out, ignore_errors=True)
    walls = []
    start = time.perf_counter()
    for v in variants(spec):
        t = time.perf_counter()
        run_scene(v.scene, out / v.id)
        walls.append(time.perf_counter() - t)
    return time.perf_counter() - start, walls


def on_cluster(spec, out, workers):
    """run_sweep on a LocalCluster made beforehand: (startup, wall, variants' own walls)."""
    shutil.rmtree(out, ignore_errors=True)
    t = time.perf_counter()
    with local_client(workers) as client:
        client.run(lambda: __import__("fefric.run"))  # workers import the solver first
        startup = time.perf_counter() - t
        t = time.perf_counter()
        outcome = run_sweep(spec, out, client=client)
        wall = time.perf_counter() - t
    assert all(r["status"] == "ok" for r in outcome.rows), outcome.failed
    return startup, wall, [r["wall_s"] for r in outcome.rows]


def end_to_end(base, n, out, workers):
    """fefric.sweep making its own LocalCluster, as the command line does."""
    shutil.rmtree(out, ignore_errors=True)
    t = time.perf_counter()
    rows = fefric.sweep(base, grid(n), out=out, workers=workers)
    assert all(r["status"] == "ok" for r in rows)
    return time.perf_counter() - t


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", type=int, default=16)
    parser.add_argument("--cells", type=int, nargs=3, default=[10, 10, 5])
    parser.add_argument(
        "--out",
        type=Path,
        default=SHM if SHM.parent.is_dir() else RESULTS / "sweep",
        help="the runs' folder (default on tmpfs: every step is fsynced, which on a "
        "disk-backed folder measures the disk)",
    )
    args = parser.parse_args(argv)
    print(machine())
    base = base_scene(args.cells)
    spec = spec_from_python(base, grid(args.variants))
    out = args.out
    n = args.variants
    rows = []
    load = _load()
    wall, walls = serial(spec, out / "serial")
    rows.append({"run": "serial, one process", "workers": 1, "variants": n, "wall_s": wall,
                 "variant_s_sum": sum(walls), "loadavg": load})  # fmt: skip
    t_serial = wall
    for workers in (1, 2):
        load = _load()
        startup, wall, own = on_cluster(spec, out / f"cluster{workers}", workers)
        rows.append(
            {
                "run": "run_sweep, cluster made before",
                "workers": workers,
                "variants": n,
                "wall_s": wall,
                "startup_s": startup,
                "variant_s_sum": sum(own),
                "speedup": t_serial / wall,
                "overhead_per_variant_ms": 1e3 * (wall - sum(own) / workers) / n,
                "loadavg": load,
            }
        )
    load = _load()
    wall = end_to_end(base, n, out / "end_to_end", 2)
    rows.append({"run": "fefric.sweep end to end", "workers": 2, "variants": n, "wall_s": wall,
                 "speedup": t_serial / wall, "loadavg": load})  # fmt: skip
    table(rows, COLUMNS, f"Sweep of {n} variants, {args.cells} hex block, 42 steps each")
    write_csv("sweep.csv", rows, COLUMNS)
    shutil.rmtree(out, ignore_errors=True)


if __name__ == "__main__":
    main()
