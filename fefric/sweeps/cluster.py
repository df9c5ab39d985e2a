"""Dask clients for a sweep: a local cluster, or the cluster at a scheduler's address.

The local cluster has one single-threaded worker process per core, with BLAS and
OpenMP pinned to one thread per worker before it imports numpy (the solver's small
dense solves are fastest single-threaded, and a core per worker is the point). Two of
Dask's defaults are left out there: ``MALLOC_TRIM_THRESHOLD_``, which fixes glibc's mmap
threshold, so that every array above 128 kB is mapped and unmapped afresh (its cost
in page faults and time: BENCHMARKS.md, the sweep section), and the
statistical profiler, a thread that samples the stacks every 10 ms for a dashboard the
local cluster does not start; and its event loops tick every 500 ms, not 20 ms.

>>> local_cores() >= 1
True
"""

import contextlib
import json
import os
import re
import signal
from pathlib import Path

from fefric.errors import InputError
from fefric.interrupts import handlers, recorded
from fefric.machine import processors as local_cores

__all__ = [
    "local_client",
    "local_cluster",
    "scheduler_client",
    "local_cores",
    "DaskUnavailable",
    "WORKER_SETTINGS",
]

#: the BLAS / OpenMP threads of each local worker process, set before it imports numpy
SINGLE_THREADED = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
}


#: Dask settings of the local cluster (examples/dask/workers.yaml has them for the
#: workers of a cluster of your own, with the trim threshold taken out)
WORKER_SETTINGS = {
    "distributed.worker.profile.enabled": False,
    # every event loop (scheduler, client, nannies, workers) wakes at each tick to time
    # itself, which only serves to warn of a blocked loop; Dask's 20 ms tick and its
    # profiler keep an idle cluster busy (BENCHMARKS.md, the sweep section)
    "distributed.admin.tick.interval": "500ms",
    "distributed.admin.system-monitor.interval": "2s",  # the dashboard's CPU graph
}

#: glibc's variable that Dask's nannies set (``distributed.nanny.pre-spawn-environ``)
_TRIM = "MALLOC_TRIM_THRESHOLD_"


class DaskUnavailable(RuntimeError):
    """dask.distributed is not installed."""


def _distributed():
    """``distributed`` (and dask), imported with Ctrl-C and SIGTERM recorded: one raised
    inside an import can be lost (:mod:`fefric.interrupts`); the block's end raises it."""
    try:
        with recorded():
            import distributed
    except ImportError as err:
        raise DaskUnavailable(
            f"fefric sweep needs dask.distributed: pip install 'fefric[cluster]' ({err})"
        ) from None
    return distributed


@contextlib.contextmanager
def local_client(workers=None):
    """A client of a new LocalCluster of ``workers`` (default: :func:`local_cores`)
    single-threaded worker processes; both are closed at the end of the block.

    Its workers ignore Ctrl-C (the client stops them) and log only errors. A Ctrl-C or
    SIGTERM while the cluster starts is recorded and takes effect once it is up (an
    interrupt within LocalCluster's constructor leaves workers half started, which
    Dask's exit handler then fails to close, with a traceback), so that it is closed
    whole.
    """
    distributed = _distributed()
    import dask

    from .worker_plugin import QuietWorker

    configured = dask.config.get("distributed.nanny.pre-spawn-environ", {})
    environ = {**{k: v for k, v in configured.items() if k != _TRIM}, **SINGLE_THREADED}
    # the nannies set these in this process too, before they start a worker, and the
    # workers inherit this process's environment (where a cluster made with Dask's
    # defaults may have left the trim threshold): put back what the caller had once
    # the cluster is closed
    saved = {k: os.environ.get(k) for k in (*environ, "PYTHONHASHSEED", _TRIM)}
    os.environ.pop(_TRIM, None)
    try:
        with contextlib.ExitStack() as stack:
            with recorded():  # its end raises a signal that came meanwhile
                cluster = stack.enter_context(local_cluster(distributed, dask, environ, workers))
                client = stack.enter_context(distributed.Client(cluster))
                client.register_plugin(QuietWorker())
            yield client
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


@contextlib.contextmanager
def local_cluster(distributed, dask, environ, workers):
    """The LocalCluster of ``workers`` processes, forked from a server that ignores
    SIGINT (Ctrl-C is the client's to handle) and that was started with ``environ``,
    which they inherit (:func:`_start_fork_server`)."""
    settings = {
        "distributed.nanny.pre-spawn-environ": environ,
        "distributed.worker.multiprocessing-method": "forkserver",
        **WORKER_SETTINGS,
    }
    with dask.config.set(settings):
        _start_fork_server(environ)
        cluster = distributed.LocalCluster(
            n_workers=workers or local_cores(),
            threads_per_worker=1,
            processes=True,
            # no dashboard; the scheduler's HTTP server on a free port of localhost
            # (its default, 8787, may be taken by another cluster: a warning)
            dashboard_address=None,
            scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
        )
    with cluster:
        yield cluster


def _start_fork_server(environ):
    """The fork server of the workers, started (if it is not running yet) with
    ``environ`` (BLAS pinned before the server imports numpy) and with SIGINT ignored,
    which it keeps from its first instruction and gives every worker it forks (a
    terminal's Ctrl-C goes to them too: the client stops them itself); it preloads
    ``distributed``, so that a worker starts in a fraction of a second. This process
    ignores SIGINT only while it forks and executes the server, not the rest of the
    server's start (a Ctrl-C in that moment is lost: BENCHMARKS.md, signals)."""
    import multiprocessing.forkserver
    from multiprocessing import util

    # the one fork server of this process, which Dask's forkserver context uses too
    multiprocessing.get_context("forkserver").set_forkserver_preload(["distributed"])
    spawn = util.spawnv_passfds  # the fork and exec of the server, and nothing else

    def spawn_ignoring_interrupt(*args):
        with handlers((signal.SIGINT,), signal.SIG_IGN):
            return spawn(*args)

    os.environ.update(environ)  # as the nannies do before each worker (local_client restores)
    util.spawnv_passfds = spawn_ignoring_interrupt
    try:
        multiprocessing.forkserver.ensure_running()
    finally:
        util.spawnv_passfds = spawn


def _check_scheduler_file(path):
    """A scheduler file that exists and holds a scheduler's address (Dask would wait for
    a missing one without end)."""
    try:
        content = json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError("--scheduler", str(path), "no such scheduler file") from None
    except (OSError, ValueError) as err:
        raise InputError("--scheduler", str(path), f"is not a scheduler file ({err})") from None
    address = content.get("address") if isinstance(content, dict) else None
    if not (isinstance(address, str) and address.startswith("tcp://")):
        raise InputError(
            "--scheduler",
            str(path),
            "is not a scheduler file (a JSON table whose address is tcp://HOST:PORT, as "
            "`dask scheduler --scheduler-file` writes)",
        )


@contextlib.contextmanager
def scheduler_client(address, notify=print):
    """A client of the cluster at ``address`` (``tcp://host:8786``, or a scheduler file
    ``*.json``); waits, saying so through ``notify``, until a worker has joined."""
    distributed = _distributed()
    kwargs = {"scheduler_file": address} if str(address).endswith(".json") else {}
    if kwargs:
        _check_scheduler_file(address)
    elif not re.fullmatch(r"tcp://[^/:\s]+:\d+", str(address)):
        raise InputError(
            "--scheduler",
            str(address),
            "must be tcp://HOST:PORT (the address `dask scheduler` prints) or a scheduler "
            "file NAME.json; for other protocols (tls, ucx) pass your own client to "
            "fefric.sweep",
        )
    try:
        client = distributed.Client(None if kwargs else address, timeout="10s", **kwargs)
    except (OSError, TimeoutError, ValueError) as err:
        raise InputError(
            "--scheduler",
            str(address),
            f"no Dask scheduler answers there ({err}); start one with `dask scheduler`",
        ) from None
    with client:
        if not client.scheduler_info().get("workers"):
            notify(
                f"waiting for workers to join {client.scheduler.address} "
                f"(start them with `dask worker {client.scheduler.address}`)"
            )
            client.wait_for_workers(1)
        yield client
