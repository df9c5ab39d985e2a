"""``python -m fefric`` and the ``fefric`` command: the command line (see :mod:`fefric.cli`).

:func:`entry` makes Ctrl-C and SIGTERM interrupts before it imports the command line, so
that a signal in the first tenth of a second ends as any other interrupt (one line, exit
status 130) instead of a traceback or a silent exit 143.
"""

import signal
import sys


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def entry():
    """Run the command line on ``sys.argv``; return its exit status."""
    signal.signal(signal.SIGTERM, _interrupt)
    try:
        from fefric.cli import main

        return main()
    except KeyboardInterrupt:  # while importing the command line
        print("fefric: interrupted; nothing written", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(entry())
