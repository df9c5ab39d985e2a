"""The exit statuses of the command line and its one-line error messages."""

import sys
import traceback

__all__ = [
    "EXIT_INPUT",
    "EXIT_CONVERGENCE",
    "EXIT_INTERRUPT",
    "EXIT_UNAVAILABLE",
    "error",
    "os_error",
]

EXIT_INPUT = 2
EXIT_CONVERGENCE = 3
EXIT_INTERRUPT = 130
EXIT_UNAVAILABLE = 1  # a part of the machine fefric needs is missing (off-screen rendering)


def error(text, debug):
    """Print ``fefric: error: <text>`` (after the traceback with ``--debug``)."""
    if debug:
        traceback.print_exc()
    print(f"fefric: error: {text}", file=sys.stderr)


def os_error(err):
    """``<file>: <reason>`` of an OSError."""
    where = f"{err.filename}: " if err.filename else ""
    return f"{where}{err.strerror or err}"
