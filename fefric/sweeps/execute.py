"""Run the variants of a sweep on Dask (``dask.distributed``).

Without a client or scheduler address, a ``LocalCluster`` of one single-threaded worker
process per core, with BLAS pinned to one thread per worker (the solver's small dense
solves are fastest single-threaded, and a core per worker is the point). With a
scheduler address (``tcp://host:8786``, or a scheduler file), the cluster that listens
there. The client submits one task per variant (:func:`fefric.sweeps.task.run_variant`)
and is the only writer of the sweep's folder (:mod:`fefric.sweeps.folders`).

Nothing is lost: a failed run is a row with its message, and the others go on; a task
whose worker dies is rerun by the scheduler on another worker (up to
``distributed.scheduler.allowed-failures`` times); an interrupt keeps every finished
variant and the summary, and ``resume`` skips the finished variants.
"""

import contextlib
import copy
import logging
import os
import signal
import time
from dataclasses import dataclass, field
from pathlib import Path

from fefric.errors import InputError

from . import folders
from .progress import SweepProgress
from .spec import spec_record, variants
from .summary import empty_row, run_row, write_summary
from .task import VariantJob, VariantResult, run_variant

__all__ = ["run_sweep", "SweepOutcome", "local_cores", "DaskUnavailable"]

#: the BLAS / OpenMP threads of each worker process, set before it imports numpy
SINGLE_THREADED = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
}
#: rewrite summary.csv at most this often while variants finish (every sweep.json is
#: written at once; the summary is rebuilt from them at the end and on an interrupt)
SUMMARY_INTERVAL_S = 2.0


class DaskUnavailable(RuntimeError):
    """dask.distributed is not installed."""


@dataclass
class SweepOutcome:
    """What a sweep did: the summary rows (variant order) and its counts."""

    out_dir: Path
    rows: list
    skipped: int = 0
    interrupted: bool = False
    wall_s: float = 0.0
    failed: list = field(default_factory=list)

    @property
    def finished(self):
        return sum(r["status"] in ("ok", "failed") for r in self.rows)


def _distributed():
    try:
        import distributed
    except ImportError as err:
        raise DaskUnavailable(
            f"fefric sweep needs dask.distributed: pip install 'fefric[cluster]' ({err})"
        ) from None
    return distributed


def local_cores():
    """The cores this process may run on (its CPU affinity where the OS tells it)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


@contextlib.contextmanager
def _client(client, scheduler, workers, notify):
    """The client to run on: the caller's, one of the cluster at ``scheduler``, or one
    of a LocalCluster made (and closed) here."""
    if client is not None:
        yield client
        return
    distributed = _distributed()
    import dask

    if scheduler is not None:
        kwargs = {"scheduler_file": scheduler} if str(scheduler).endswith(".json") else {}
        try:
            own = distributed.Client(None if kwargs else scheduler, timeout="10s", **kwargs)
        except (OSError, TimeoutError, ValueError) as err:
            raise InputError(
                "--scheduler",
                str(scheduler),
                f"no Dask scheduler answers there ({err}); start one with `dask scheduler`",
            ) from None
        with own:
            if not own.scheduler_info().get("workers"):
                notify(
                    f"waiting for workers to join {own.scheduler.address} "
                    f"(start them with `dask worker {own.scheduler.address}`)"
                )
                own.wait_for_workers(1)
            yield own
        return
    from .worker_plugin import QuietWorker

    environ = {**dask.config.get("distributed.nanny.pre-spawn-environ", {}), **SINGLE_THREADED}
    # the worker processes inherit SIGINT ignored: Ctrl-C is the client's to handle
    with dask.config.set({"distributed.nanny.pre-spawn-environ": environ}), _ignoring_interrupt():
        cluster = distributed.LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            # no dashboard; the scheduler's HTTP server on a free port of localhost (its
            # default, 8787, may be taken by another cluster: a warning on stderr)
            dashboard_address=None,
            scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
        )
    with cluster, distributed.Client(cluster) as own:
        own.register_plugin(QuietWorker())
        yield own


@contextlib.contextmanager
def _ignoring_interrupt():
    """SIGINT ignored within the block (in the main thread; elsewhere unchanged)."""
    try:
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


@contextlib.contextmanager
def _terminate_as_interrupt():
    """SIGTERM raises KeyboardInterrupt (in the main thread), as in ``fefric run``."""

    def handler(signum, frame):
        raise KeyboardInterrupt

    try:
        previous = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _mesh_payload(scene):
    """(name, bytes) of the scene's mesh file, or None for a generated box."""
    if scene.mesh.file is None:
        return None
    path = Path(scene.mesh.file)
    return (path.name, path.read_bytes())


def _failure(variant_id, err):
    """The result of a task that raised on Dask's side (a worker died too often, …)."""
    return VariantResult(variant_id, "failed", f"{type(err).__name__}: {err}", 0.0, "")


def _record(row, result):
    return {"row": row, "notes": result.notes}


def run_sweep(
    spec,
    out_dir,
    client=None,
    scheduler=None,
    workers=None,
    resume=False,
    quiet=True,
    stream=None,
    write_vtu=True,
):
    """Run every variant of ``spec`` into ``out_dir``; return a :class:`SweepOutcome`.

    Every variant is validated first (an InputError before anything runs or is
    written). ``client``: a ``dask.distributed.Client`` to use (not closed here);
    ``scheduler``: the address of one to connect to; neither: a LocalCluster of
    ``workers`` (default: the cores) single-threaded processes. ``resume`` skips the
    variants whose folder holds their finished run. Progress goes to ``stream``
    (default stderr) unless ``quiet`` (:class:`~fefric.sweeps.progress.SweepProgress`).

    A KeyboardInterrupt (Ctrl-C, SIGTERM) stops the sweep after writing the summary of
    the finished variants; the outcome is returned with ``interrupted`` set.
    """
    start = time.perf_counter()
    all_variants = variants(spec)  # raises InputError for the first bad variant
    if workers is not None and (
        isinstance(workers, bool) or not int(workers) == workers or workers < 1
    ):
        raise InputError("--workers", workers, "must be an integer >= 1")
    if workers is not None and (client is not None or scheduler is not None):
        raise InputError(
            "--workers",
            workers,
            "only for the local cluster: a cluster's workers are those started on it",
        )
    out_dir = Path(out_dir).resolve()
    token = folders.prepare(out_dir, resume, spec_record(spec))
    keys = spec.keys
    rows, todo = {}, []
    for v in all_variants:
        if resume and folders.is_finished(out_dir, v):
            record = folders.read_record(out_dir / v.id)
            rows[v.index] = {**record["row"], **dict(v.values), "variant": v.id}
        else:
            rows[v.index] = empty_row(v)
            todo.append(v)
    outcome = SweepOutcome(out_dir, [], skipped=len(all_variants) - len(todo))
    progress = SweepProgress(len(all_variants), outcome.skipped, quiet=quiet, stream=stream)
    if outcome.skipped:
        progress.message(
            f"{outcome.skipped} of {len(all_variants)} variants already finished in {out_dir}; "
            f"running the other {len(todo)}"
        )
    write_summary(out_dir, keys, [rows[i] for i in sorted(rows)])
    try:
        if todo:
            with _terminate_as_interrupt():
                _run_on_dask(
                    todo,
                    rows,
                    out_dir,
                    token,
                    keys,
                    client,
                    scheduler,
                    workers,
                    progress,
                    write_vtu,
                )
        folders.finish(out_dir)
    except KeyboardInterrupt:
        outcome.interrupted = True
    finally:
        outcome.rows = [rows[i] for i in sorted(rows)]
        write_summary(out_dir, keys, outcome.rows)
        progress.close()
        outcome.wall_s = time.perf_counter() - start
    outcome.failed = [r for r in outcome.rows if r["status"] == "failed"]
    return outcome


def _run_on_dask(todo, rows, out_dir, token, keys, client, scheduler, workers, progress, write_vtu):
    by_id = {v.id: v for v in todo}
    n_workers = workers or local_cores()
    with _client(client, scheduler, n_workers, progress.message) as dask_client:
        where = (
            f"{n_workers} local worker processes"
            if client is None and scheduler is None
            else f"the cluster at {dask_client.scheduler.address}"
        )
        progress.message(f"running {len(todo)} variants on {where}; results in {out_dir}")
        meshes = {}
        futures = {}
        for v in todo:
            folders.start_variant(out_dir, v)
            job = VariantJob(v.id, _job_scene(v.scene), str(out_dir), token, write_vtu=write_vtu)
            mesh = None
            if v.scene.mesh.file is not None:
                if v.scene.mesh.file not in meshes:
                    payload = _mesh_payload(v.scene)
                    meshes[v.scene.mesh.file] = dask_client.scatter(payload, broadcast=False)
                mesh = meshes[v.scene.mesh.file]
            key = f"fefric-variant-{v.id}-{token[:8]}"
            future = dask_client.submit(run_variant, job, mesh, key=key, pure=False)
            futures[future] = v.id
        try:
            _collect(dask_client, futures, by_id, rows, out_dir, keys, progress)
        except KeyboardInterrupt:
            # keep the variants that finished meanwhile, then stop the rest: a cluster
            # of our own by closing it, another by cancelling our tasks
            progress.message(f"interrupted; stopping the {len(futures)} unfinished variants")
            _quiet_dask_logs()
            for future in [f for f in futures if f.status == "finished"]:
                _publish(future, futures.pop(future), by_id, rows, out_dir, progress, 0)
            if client is not None or scheduler is not None:
                dask_client.cancel(list(futures))
            raise


def _quiet_dask_logs():
    """Stopping workers mid-task makes Dask log warnings that say nothing to a user."""
    for name in list(logging.root.manager.loggerDict):
        if name == "distributed" or name.startswith("distributed."):
            logging.getLogger(name).setLevel(logging.ERROR)


def _job_scene(scene):
    from fefric.io.scene import scene_to_dict

    return copy.deepcopy(scene_to_dict(scene))


def _running(client, futures):
    """Variants being run: the tasks a worker holds, up to its threads (the scheduler
    also assigns tasks that wait on the worker)."""
    keys = {f.key for f in futures}
    try:
        processing, threads = client.processing(), client.nthreads()
    except Exception:  # only for the display
        return 0
    return sum(
        min(sum(k in keys for k in tasks), threads.get(worker, 1))
        for worker, tasks in processing.items()
    )


def _publish(future, variant_id, by_id, rows, out_dir, progress, running):
    try:
        result = future.result()
    except Exception as err:  # Dask's own failures: the variant failed
        result = _failure(variant_id, err)
    future.release()
    variant = by_id[variant_id]
    folder = folders.publish(out_dir, result)
    row = run_row(variant, folder, result)
    folders.write_record(folder, _record(row, result))
    rows[variant.index] = row
    progress.finished(row, running)


def _collect(client, futures, by_id, rows, out_dir, keys, progress):
    """Publish each variant as it finishes; the summary every SUMMARY_INTERVAL_S."""
    from distributed import wait

    last_summary = time.monotonic()
    while futures:
        try:
            done = wait(list(futures), timeout=1.0, return_when="FIRST_COMPLETED").done
        except TimeoutError:
            done = set()
        running = _running(client, futures) if done or progress.tty else 0
        for future in done:
            variant_id = futures.pop(future)
            _publish(future, variant_id, by_id, rows, out_dir, progress, running)
        if not done:
            progress.tick(running)
        if time.monotonic() - last_summary > SUMMARY_INTERVAL_S:
            write_summary(out_dir, keys, [rows[i] for i in sorted(rows)])
            last_summary = time.monotonic()
