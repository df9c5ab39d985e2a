"""Signal handling shared by a run and a sweep: what Ctrl-C and SIGTERM do within a block.

A run records them and stops at its next check (:func:`recorded`, :func:`check`): at
each Newton iteration, each step, after the model is built. A handler that raises
KeyboardInterrupt raises it wherever the main thread is, and inside an import CPython
drops it (an exception in a module lock's weakref callback is only printed) or turns it
into a RuntimeError (in a class's ``__set_name__``): a signal sent while ``fefric run``
started could be lost, the run going on to exit 0, or end in a traceback (TRIED.md,
signals; BENCHMARKS.md, "Signals while a run or a sweep starts"). A recorded signal is never
lost, and a step's files, which contain no check, are written whole.

A sweep waits on Dask's futures, not on a loop of its own, so there SIGTERM raises as
Ctrl-C does (:func:`sigterm_as_interrupt`).

Each context manager installs its handlers in the main thread only (Python delivers
signals there; elsewhere ``signal.signal`` raises ValueError and the block runs with
the handlers it has) and puts the previous ones back at the end.
"""

import signal
from contextlib import contextmanager

__all__ = [
    "handlers",
    "recorded",
    "check",
    "raise_interrupt",
    "sigterm_as_interrupt",
]

#: the signals recorded and not yet acted on (by :func:`check`)
_pending = []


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


def _record(signum, frame):
    _pending.append(signum)


@contextmanager
def recorded():
    """Within the block, Ctrl-C and SIGTERM are recorded, not raised: :func:`check`
    raises KeyboardInterrupt for them, as does the end of the block. A block that ends
    with an exception forgets them (what they would stop has ended), so that no later
    check raises for them. A signal the process ignores stays ignored (a shell's
    background job ignores Ctrl-C)."""
    signums = [s for s in (signal.SIGINT, signal.SIGTERM) if signal.getsignal(s) != signal.SIG_IGN]
    with handlers(signums, _record):
        try:
            yield
        except BaseException:
            _pending.clear()
            raise
    check()


def check():
    """KeyboardInterrupt if a Ctrl-C or SIGTERM was recorded since the last check."""
    if _pending:
        _pending.clear()
        raise KeyboardInterrupt


def raise_interrupt(signum, frame):
    """The handler that makes a signal an interrupt: KeyboardInterrupt, as Ctrl-C."""
    raise KeyboardInterrupt


def sigterm_as_interrupt():
    """SIGTERM raises KeyboardInterrupt within the block, so that a killed command ends
    like Ctrl-C."""
    return handlers((signal.SIGTERM,), raise_interrupt)
