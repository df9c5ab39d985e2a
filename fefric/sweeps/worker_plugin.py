"""A Dask worker plugin for the local cluster's workers: warnings are the client's
business (as Ctrl-C is: the workers are forked from a server that ignores it,
:func:`fefric.sweeps.cluster.local_cluster`).

Their logs are kept to errors: stopping a worker mid-task logs warnings that say nothing
to a user (the client's own Dask log, e.g. "Restarting worker", is kept). One error is
dropped too: a heartbeat that fails. The local cluster's scheduler lives in the
client's process, so it goes away only when the client closes it, and a worker whose
heartbeat was on its way then logged the failure with a traceback (TRIED.md, sweeps).
"""

import logging

try:
    from distributed.diagnostics.plugin import WorkerPlugin
except ImportError:  # without the [cluster] extra (this module is then not used)
    WorkerPlugin = object

__all__ = ["QuietWorker"]


#: the worker's log line of a heartbeat that found the scheduler gone
HEARTBEAT_FAILED = "Failed to communicate with scheduler during heartbeat."


def _not_heartbeat_failure(record):
    return record.msg != HEARTBEAT_FAILED


class QuietWorker(WorkerPlugin):
    """Only errors logged in the worker process; not the failed heartbeat of a closing
    scheduler."""

    idempotent = True
    name = "fefric-quiet-worker"

    def setup(self, worker):
        for name in list(logging.root.manager.loggerDict):
            if name == "distributed" or name.startswith("distributed."):
                logging.getLogger(name).setLevel(logging.ERROR)
        heartbeat = logging.getLogger("distributed.worker")
        if _not_heartbeat_failure not in heartbeat.filters:
            heartbeat.addFilter(_not_heartbeat_failure)
