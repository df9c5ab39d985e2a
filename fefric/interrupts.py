"""Signal handling shared by a run and a sweep: what Ctrl-C and SIGTERM do within a block.

Each context manager installs its handlers in the main thread only (Python delivers
signals there; elsewhere ``signal.signal`` raises ValueError and the block runs with
the handlers it has) and puts the previous ones back at the end.
"""

import signal
from contextlib import contextmanager

__all__ = ["handlers", "sigterm_as_interrupt", "interrupts_deferred", "ignoring_interrupt"]


@contextmanager
def handlers(signums, handler):
    """Within the block, ``handler`` for each signal of ``signums``."""
    try:
        previous = {s: signal.signal(s, handler) for s in signums}
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        for signum, old in previous.items():
            signal.signal(signum, old)


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt


def sigterm_as_interrupt():
    """SIGTERM raises KeyboardInterrupt, so a killed run or sweep ends like Ctrl-C."""
    return handlers((signal.SIGTERM,), _raise_interrupt)


def ignoring_interrupt():
    """SIGINT ignored within the block (child processes started in it inherit that)."""
    return handlers((signal.SIGINT,), signal.SIG_IGN)


@contextmanager
def interrupts_deferred():
    """Within the block, Ctrl-C and SIGTERM wait: they take effect (KeyboardInterrupt)
    when it ends, so that a step's files are written whole."""
    pending = []
    with handlers((signal.SIGINT, signal.SIGTERM), lambda signum, frame: pending.append(signum)):
        yield
    if pending:
        raise KeyboardInterrupt
