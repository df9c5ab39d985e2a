"""Imported first by the fork server of the local cluster's workers, before the server
saves the signal handlers its children get back: SIGINT ignored there, so that every
worker forked from it ignores Ctrl-C from its first instruction (the client stops the
workers itself). The client's process never ignores it, so a Ctrl-C while the cluster
starts is recorded there (:func:`fefric.interrupts.recorded`) and stops the sweep once
the cluster is up.

Anywhere but in :func:`multiprocessing.forkserver.main` importing this module does
nothing.
"""

import signal
import sys


def _in_fork_server():
    """Whether this import runs within the fork server's main function."""
    frame = sys._getframe()
    while frame is not None:
        code = frame.f_code
        if code.co_name == "main" and code.co_filename.endswith("forkserver.py"):
            return True
        frame = frame.f_back
    return False


if _in_fork_server():
    signal.signal(signal.SIGINT, signal.SIG_IGN)
