"""Wall time of a 16-variant sweep: serial against a LocalCluster, and the scheduler's
per-variant overhead.

The sweep: the default scene's block at 10×10×5 (press, then a slide of 0.12 in 40
steps) slid in 16 directions β (``load.1.direction``), VTU files written as in a
default run. Measured in rounds, each of them one after another in this process (the
machine's speed drifts by ±20 % over minutes: each round's ratios are taken within it,
and the table gives their medians over ``--repeat`` rounds):

- **serial**: the 16 scenes run one by one with ``run_scene`` in this process (what a
  user would do without a cluster; the solver already imported);
- **plain processes**: the same 16 runs on a ``multiprocessing`` pool of 2 single-threaded
  processes, no Dask: what 2 processes on this machine can do at best (the ceiling of
  any pool; the cores share their caches and the hypervisor's time);
- **run_sweep** on ``fefric.sweeps.local_client`` with 1 and 2 workers, on a client made
  beforehand (cluster start-up timed apart), and with 2 workers as Dask's own defaults
  make them (``MALLOC_TRIM_THRESHOLD_`` and the profiler, which ``local_client`` leaves
  out);
- **end to end**: ``fefric.sweep`` making its own cluster of 2, as ``fefric sweep`` does;
- **overhead per variant** (1 worker): (sweep wall time − the variants' own wall times on
  the worker) / 16: submitting, scheduling, moving the run folder into place, sweep.json
  and summary.csv;
- **an idle cluster**: the CPU that a cluster of 2 takes while it runs nothing, over
  ``--idle-seconds``, in the client's process (scheduler, nannies, client) and in each
  worker: ``local_client`` against Dask's defaults;
- **glibc's trim threshold**: 8 of the variants run one by one in a new process, with and
  without ``MALLOC_TRIM_THRESHOLD_=65536`` (what Dask's nanny sets in its workers and
  ``local_client`` leaves out), ``--malloc-pairs`` pairs: wall time, minor page faults,
  system time.

Run ``OPENBLAS_NUM_THREADS=1 python benchmarks/sweep.py [--variants 16] [--cells 10 10 5]
[--repeat 3] [--idle-seconds 10] [--malloc-pairs 3] [--out DIR]``; prints tables and
writes results/bench/sweep.csv, sweep_idle.csv and sweep_malloc.csv. The runs go to
tmpfs (/dev/shm) where there is one: every step is fsynced, which on a disk measures
the disk. The speed-up needs two idle cores: run it when the load average is low (it is
printed).
"""

import argparse
import contextlib
import json
import math
import multiprocessing
import os
import resource
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import RESULTS, block_scene, machine, table, write_csv  # noqa: E402

import fefric  # noqa: E402
from fefric.run import run_scene  # noqa: E402
from fefric.sweeps import local_client, run_sweep, spec_from_python, variants  # noqa: E402
from fefric.sweeps.cluster import SINGLE_THREADED  # noqa: E402
from fefric.sweeps.worker_plugin import QuietWorker  # noqa: E402

SHM = Path("/dev/shm/fefric-bench-sweep")
COLUMNS = ("run", "workers", "variants", "wall_s", "wall_min_s", "wall_max_s", "startup_s",
           "variant_s", "speedup", "overhead_per_variant_ms", "loadavg")  # fmt: skip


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


def _timed_run(job):
    scene, out = job
    t = time.perf_counter()
    run_scene(scene, Path(out))
    return time.perf_counter() - t


def _pinned():
    """A pool process: BLAS on one thread, as a sweep worker (set before numpy loads)."""
    os.environ.update(SINGLE_THREADED)
    import fefric.run  # noqa: F401  (the solver imported before the clock starts)


def _pid(_):
    return os.getpid()


def serial(spec, out):
    """The variants one by one in this process: (wall, their own walls)."""
    walls = [_timed_run((v.scene, out / v.id)) for v in variants(spec)]
    return sum(walls), walls


def plain_processes(spec, out, workers):
    """The variants on a pool of plain processes: (start-up, wall, their own walls)."""
    jobs = [(v.scene, str(out / v.id)) for v in variants(spec)]
    t = time.perf_counter()
    context = multiprocessing.get_context("spawn")
    with context.Pool(workers, initializer=_pinned) as pool:
        # every process has started and imported the solver once each has run a task
        # (the initializer comes first): one answer alone may come from the first ready
        while len(set(pool.map(_pid, range(4 * workers), chunksize=1))) < workers:
            pass
        startup = time.perf_counter() - t
        t = time.perf_counter()
        walls = pool.map(_timed_run, jobs, chunksize=1)
        return startup, time.perf_counter() - t, walls


@contextlib.contextmanager
def dask_default_client(workers):
    """A LocalCluster as Dask's defaults make it (BLAS pinned as in ``local_client``)."""
    import dask
    import distributed

    environ = {**dask.config.get("distributed.nanny.pre-spawn-environ"), **SINGLE_THREADED}
    saved = dict(os.environ)  # the nannies set ``environ`` in this process too
    try:
        with dask.config.set({"distributed.nanny.pre-spawn-environ": environ}):
            cluster = distributed.LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
            )
        with cluster, distributed.Client(cluster) as client:
            client.register_plugin(QuietWorker())  # as local_client: logs and SIGINT only
            yield client
    finally:
        os.environ.clear()
        os.environ.update(saved)


def on_cluster(spec, out, make_client, workers):
    """run_sweep on a cluster made beforehand: (start-up, wall, the variants' own walls)."""
    t = time.perf_counter()
    with make_client(workers) as client:
        client.run(lambda: __import__("fefric.run"))  # workers import the solver first
        startup = time.perf_counter() - t
        t = time.perf_counter()
        outcome = run_sweep(spec, out, client=client)
        wall = time.perf_counter() - t
    assert all(r["status"] == "ok" for r in outcome.rows), outcome.failed
    return startup, wall, [r["wall_s"] for r in outcome.rows]


def end_to_end(base, n, out, workers):
    """fefric.sweep making its own LocalCluster, as the command line does."""
    t = time.perf_counter()
    rows = fefric.sweep(base, grid(n), out=out, workers=workers)
    assert all(r["status"] == "ok" for r in rows)
    return None, time.perf_counter() - t, None


def rounds(spec, base, n, out, repeat):
    """Each way of running the sweep, ``repeat`` rounds: {name: [(wall, start-up,
    variant walls, speed-up against the round's serial, load)]}."""
    ways = {
        ("serial, one process", 1): lambda o: (None, *serial(spec, o)),
        ("plain processes, no Dask", 2): lambda o: plain_processes(spec, o, 2),
        ("run_sweep, local_client", 1): lambda o: on_cluster(spec, o, local_client, 1),
        ("run_sweep, local_client", 2): lambda o: on_cluster(spec, o, local_client, 2),
        ("run_sweep, Dask's defaults", 2): lambda o: on_cluster(spec, o, dask_default_client, 2),
        ("fefric.sweep end to end", 2): lambda o: end_to_end(base, n, o, 2),
    }
    measured = {key: [] for key in ways}
    for r in range(repeat):
        t_serial = None
        for key, way in ways.items():
            # every process started here inherits this environment (glibc reads it at start)
            assert "MALLOC_TRIM_THRESHOLD_" not in os.environ, key
            folder = out / f"{key[0][:6]}{key[1]}".replace(" ", "_")
            shutil.rmtree(folder, ignore_errors=True)
            load = _load()
            startup, wall, walls = way(folder)
            t_serial = t_serial or wall
            measured[key].append((wall, startup, walls, t_serial / wall, load))
            shutil.rmtree(folder, ignore_errors=True)
        print(f"round {r + 1}: " + ", ".join(f"{k[0]} ×{k[1]} {m[-1][0]:.2f} s"
                                             for k, m in measured.items()), flush=True)  # fmt: skip
    return measured


def row(key, runs, n):
    (name, workers), median = key, statistics.median
    walls = [w for w, *_ in runs]
    out = {"run": name, "workers": workers, "variants": n, "wall_s": median(walls),
           "wall_min_s": min(walls), "wall_max_s": max(walls),
           "speedup": median(s for *_, s, _ in runs), "loadavg": runs[0][-1]}  # fmt: skip
    if runs[0][1] is not None:
        out["startup_s"] = median(s for _, s, *_ in runs)
    if runs[0][2] is not None:
        out["variant_s"] = median(sum(v) / n for _, _, v, *_ in runs)
        if name.startswith("run_sweep") and workers == 1:
            own = [(w - sum(v)) / n for w, _, v, *_ in runs]
            out["overhead_per_variant_ms"] = 1e3 * median(own)
    return out


IDLE_COLUMNS = ("cluster", "workers", "seconds", "client_process_cpu_pct", "worker_cpu_pct")


def _cpu_seconds():
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def idle_rows(seconds, workers=2):
    """CPU of an idle cluster, in % of a core: the client's process, each worker (mean)."""
    rows = []
    for name, make_client in (
        ("local_client", local_client),
        ("Dask's defaults", dask_default_client),
    ):
        with make_client(workers) as client:
            time.sleep(1.0)  # started
            client0, workers0 = _cpu_seconds(), client.run(_cpu_seconds)
            time.sleep(seconds)
            client1, workers1 = _cpu_seconds(), client.run(_cpu_seconds)
        per_worker = [workers1[w] - workers0[w] for w in workers1]
        rows.append({"cluster": name, "workers": workers, "seconds": seconds,
                     "client_process_cpu_pct": 100 * (client1 - client0) / seconds,
                     "worker_cpu_pct": 100 * statistics.mean(per_worker) / seconds})  # fmt: skip
    return rows


MALLOC_COLUMNS = ("MALLOC_TRIM_THRESHOLD_", "pairs", "wall_s", "minor_faults", "system_s",
                  "slowdown")  # fmt: skip


def malloc_child(n, cells, out):
    """(In a new process) ``n`` variants one by one; print wall, faults, system time."""
    spec = spec_from_python(base_scene(cells), grid(16))
    t = time.perf_counter()
    for v in list(variants(spec))[:n]:
        run_scene(v.scene, out / v.id)
    wall = time.perf_counter() - t
    usage = resource.getrusage(resource.RUSAGE_SELF)
    shutil.rmtree(out, ignore_errors=True)
    print(json.dumps({"wall_s": wall, "minor_faults": usage.ru_minflt, "system_s": usage.ru_stime}))


def malloc_pairs(pairs, cells, out, n=8):
    """Rows of :data:`MALLOC_COLUMNS`: the medians over ``pairs`` pairs of new processes
    running ``n`` variants without and with Dask's trim threshold, one after the other."""
    measured = {"unset": [], "65536": []}
    for _ in range(pairs):
        for value in measured:
            env = {**os.environ, **SINGLE_THREADED}
            env.pop("MALLOC_TRIM_THRESHOLD_", None)
            if value != "unset":
                env["MALLOC_TRIM_THRESHOLD_"] = value
            argv = [sys.executable, __file__, "--malloc-child", str(n), "--cells", *map(str, cells),
                    "--out", str(out / "malloc")]  # fmt: skip
            done = subprocess.run(argv, env=env, capture_output=True, text=True, check=True)
            measured[value].append(json.loads(done.stdout.strip().splitlines()[-1]))
    rows, median = [], statistics.median
    for value, runs in measured.items():
        row = {k: median(r[k] for r in runs) for k in ("wall_s", "minor_faults", "system_s")}
        rows.append({"MALLOC_TRIM_THRESHOLD_": value, "pairs": pairs, **row})
    ratios = [b["wall_s"] / a["wall_s"] for a, b in zip(*measured.values(), strict=True)]
    rows[1]["slowdown"] = median(ratios)
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", type=int, default=16)
    parser.add_argument("--cells", type=int, nargs=3, default=[10, 10, 5])
    parser.add_argument("--repeat", type=int, default=3, help="rounds (medians); 0: none")
    parser.add_argument(
        "--out",
        type=Path,
        default=SHM if SHM.parent.is_dir() else RESULTS / "sweep",
        help="the runs' folder (default on tmpfs: every step is fsynced, which on a "
        "disk-backed folder measures the disk)",
    )
    parser.add_argument("--idle-seconds", type=float, default=10.0, help="0: not measured")
    parser.add_argument("--malloc-pairs", type=int, default=3, help="0: not measured")
    parser.add_argument("--malloc-child", type=int, default=0, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.malloc_child:
        return malloc_child(args.malloc_child, args.cells, args.out)
    print(machine())
    base = base_scene(args.cells)
    spec = spec_from_python(base, grid(args.variants))
    if args.repeat:
        measured = rounds(spec, base, args.variants, args.out, args.repeat)
        rows = [row(key, runs, args.variants) for key, runs in measured.items()]
        table(rows, COLUMNS, f"Sweep of {args.variants} variants, {args.cells} hex block, "
              f"42 steps each; medians of {args.repeat} rounds")  # fmt: skip
        write_csv("sweep.csv", rows, COLUMNS)
    if args.idle_seconds:
        rows = idle_rows(args.idle_seconds)
        table(rows, IDLE_COLUMNS, "An idle local cluster: CPU in % of one core")
        write_csv("sweep_idle.csv", rows, IDLE_COLUMNS)
    if args.malloc_pairs:
        rows = malloc_pairs(args.malloc_pairs, args.cells, args.out)
        table(rows, MALLOC_COLUMNS, "8 variants one by one in a new process, medians of pairs")
        write_csv("sweep_malloc.csv", rows, MALLOC_COLUMNS)
    shutil.rmtree(args.out, ignore_errors=True)


if __name__ == "__main__":
    main()
