"""Run the variants of a sweep on Dask (``dask.distributed``).

On the caller's client, the cluster at a scheduler address, or a local cluster
(:mod:`fefric.sweeps.cluster`). The client submits one task per variant
(:func:`fefric.sweeps.task.run_variant`) and is the only writer of the sweep's folder
(:mod:`fefric.sweeps.folders`).

Nothing is lost: a failed run is a row with its message, and the others go on; a task
whose worker dies is rerun by the scheduler on another worker (up to
``distributed.scheduler.allowed-failures`` times); an interrupt keeps every finished
variant and the summary, and ``resume`` skips the finished variants.
"""

import contextlib
import copy
import logging
import time
from dataclasses import dataclass, field
from pathlib import Path

from fefric.errors import InputError
from fefric.interrupts import sigterm_as_interrupt
from fefric.io.folder import folder_lock, make_folder
from fefric.io.scene import scene_to_dict
from fefric.validate import integer

from . import folders
from .cluster import local_client, local_cores, scheduler_client
from .progress import SweepProgress
from .spec import spec_record, variants
from .summary import empty_row, run_row, write_summary
from .task import VariantJob, VariantResult, run_variant

__all__ = ["run_sweep", "SweepOutcome"]

#: rewrite summary.csv at most this often while variants finish (every sweep.json is
#: written at once; the summary is rebuilt from them at the end and on an interrupt)
SUMMARY_INTERVAL_S = 2.0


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


@contextlib.contextmanager
def _client(client, scheduler, workers, notify):
    """The caller's client, one of the cluster at ``scheduler``, or a local one."""
    if client is not None:
        yield client
    elif scheduler is not None:
        with scheduler_client(scheduler, notify) as own:
            yield own
    else:
        with local_client(workers) as own:
            yield own


@contextlib.contextmanager
def _held(out_dir):
    """The sweep's folder, made if missing and locked for the session: a second sweep
    (or a run) into it stops at once, instead of mixing their results."""
    make_folder(out_dir, "--out")
    with folder_lock(out_dir, "--out"):
        yield


def _quiet_dask_logs():
    """Stopping workers mid-task makes Dask log warnings that say nothing to a user."""
    for name in list(logging.root.manager.loggerDict):
        if name == "distributed" or name.startswith("distributed."):
            logging.getLogger(name).setLevel(logging.ERROR)


def _check_workers(workers, client, scheduler):
    """``workers`` as an int >= 1 (or None), only for a local cluster."""
    if workers is None:
        return None
    if isinstance(workers, str):  # the command line's text
        try:
            workers = int(workers)
        except ValueError:
            pass
    workers = integer(workers, "--workers", low=1)
    if client is not None or scheduler is not None:
        raise InputError(
            "--workers",
            workers,
            "only for the local cluster: a cluster's workers are those started on it",
        )
    return workers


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
    workers = _check_workers(workers, client, scheduler)
    out_dir = Path(out_dir).resolve()
    table = spec_record(spec)
    folders.check_free(out_dir, resume, table)
    session = _Session(out_dir, spec.keys)
    todo = session.rows_to_run(all_variants, resume)
    outcome = SweepOutcome(out_dir, [], skipped=len(all_variants) - len(todo))
    progress = SweepProgress(len(all_variants), outcome.skipped, quiet, stream)
    session.progress = progress
    # the cluster first: a scheduler that does not answer, or no dask, writes nothing
    cluster = _client(client, scheduler, workers, progress.message) if todo else None
    try:
        with sigterm_as_interrupt(), cluster or contextlib.nullcontext() as dask, _held(out_dir):
            _prepare(session, out_dir, resume, table)
            if outcome.skipped:
                progress.message(
                    f"{outcome.skipped} of {len(all_variants)} variants already finished in "
                    f"{out_dir}; running the other {len(todo)}"
                )
            if todo:
                own = client is None and scheduler is None
                where = _where(own, workers, dask)
                progress.message(f"running {len(todo)} variants on {where}; results in {out_dir}")
                session.run(dask, todo, write_vtu, cancel_on_interrupt=not own)
        folders.finish(out_dir)
    except KeyboardInterrupt:
        outcome.interrupted = True
    finally:
        outcome.rows = session.ordered_rows()
        if session.token is not None:  # the folder was prepared
            session.write_summary()
        progress.close()
        outcome.wall_s = time.perf_counter() - start
    outcome.failed = [r for r in outcome.rows if r["status"] == "failed"]
    return outcome


def _prepare(session, out_dir, resume, table):
    """The sweep's folder, held now: checked again (another sweep may have finished in it
    meanwhile), prepared, with its summary."""
    folders.check_free(out_dir, resume, table)
    session.token = folders.prepare(out_dir, table)
    session.write_summary()


def _where(own, workers, dask):
    """Where the variants run, as the progress says it."""
    if own:
        return f"{workers or local_cores()} local worker processes"
    return f"the cluster at {dask.scheduler.address}"


class _Session:
    """The client's side of one sweep session: submit, publish, summarise."""

    def __init__(self, out_dir, keys):
        self.out_dir, self.keys = out_dir, keys
        self.token = None  # set when the folder is prepared
        self.rows = {}  # variant index -> summary row
        self.variants = {}  # variant id -> Variant, of the submitted ones
        self.progress = None

    def rows_to_run(self, all_variants, resume):
        """The variants to run; each finished one (with ``resume``) has its recorded row,
        each other an empty one."""
        todo = []
        for v in all_variants:
            if resume and folders.is_finished(self.out_dir, v):
                record = folders.read_record(self.out_dir / v.id)
                self.rows[v.index] = {**record["row"], **dict(v.values), "variant": v.id}
            else:
                self.rows[v.index] = empty_row(v)
                todo.append(v)
        return todo

    def ordered_rows(self):
        return [self.rows[i] for i in sorted(self.rows)]

    def write_summary(self):
        write_summary(self.out_dir, self.keys, self.ordered_rows())

    def submit(self, dask, todo, write_vtu, futures):
        """One task per variant, its ``scene.toml`` saved first, added to ``futures``
        ({future: variant id}, so that an interrupt meanwhile knows them)."""
        meshes = {}
        for v in todo:
            folders.start_variant(self.out_dir, v)
            self.variants[v.id] = v
            scene = copy.deepcopy(scene_to_dict(v.scene))
            job = VariantJob(v.id, scene, str(self.out_dir), self.token, write_vtu=write_vtu)
            mesh = None
            if v.scene.mesh.file is not None:  # sent to each worker once
                if v.scene.mesh.file not in meshes:
                    path = Path(v.scene.mesh.file)
                    payload = (path.name, path.read_bytes())
                    meshes[v.scene.mesh.file] = dask.scatter(payload, broadcast=False)
                mesh = meshes[v.scene.mesh.file]
            key = f"fefric-variant-{v.id}-{self.token[:8]}"
            futures[dask.submit(run_variant, job, mesh, key=key, pure=False)] = v.id

    def run(self, dask, todo, write_vtu, cancel_on_interrupt):
        futures = {}
        try:
            self.submit(dask, todo, write_vtu, futures)
            self.collect(dask, futures)
        except KeyboardInterrupt:
            # keep the variants that finished meanwhile, then stop the rest: a cluster
            # of our own by closing it, another by cancelling our tasks
            _quiet_dask_logs()
            for future in [f for f in futures if f.status == "finished"]:
                self.publish(future, futures.pop(future), running=0)
            self.progress.message(f"interrupted; stopping the {len(futures)} unfinished variants")
            if cancel_on_interrupt:
                dask.cancel(list(futures))
            raise

    def collect(self, dask, futures):
        """Publish each variant as it finishes; the summary every SUMMARY_INTERVAL_S."""
        from distributed import wait

        last_summary = time.monotonic()
        while futures:
            try:
                done = wait(list(futures), timeout=1.0, return_when="FIRST_COMPLETED").done
            except TimeoutError:
                done = set()
            running = _running(dask, futures) if done or self.progress.tty else 0
            for future in done:
                self.publish(future, futures.pop(future), running)
            if not done:
                self.progress.tick(running)
            if time.monotonic() - last_summary > SUMMARY_INTERVAL_S:
                self.write_summary()
                last_summary = time.monotonic()

    def publish(self, future, variant_id, running):
        """A finished task: its run folder in place, its record, its summary row."""
        try:
            result = future.result()
        except Exception as err:  # Dask's own failures (a worker died too often, ...)
            result = VariantResult(variant_id, "failed", f"{type(err).__name__}: {err}", 0.0, "")
        future.release()
        variant = self.variants[variant_id]
        folder = folders.publish(self.out_dir, result)
        row = run_row(variant, folder, result)
        folders.write_record(folder, {"row": row, "notes": result.notes})
        self.rows[variant.index] = row
        self.progress.finished(row, running)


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
