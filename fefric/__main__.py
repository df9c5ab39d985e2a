"""``python -m fefric`` and the ``fefric`` command: the command line (see :mod:`fefric.cli`).

:func:`entry` makes Ctrl-C and SIGTERM interrupts before it imports the command line, so
that a signal in the first tenth of a second ends as any other interrupt (one line, exit
status 130) instead of a traceback or a silent exit 143.
"""

import os
import signal
import sys

EXIT_INTERRUPT = 130


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def entry():
    """Run the command line on ``sys.argv``; return its exit status."""
    signal.signal(signal.SIGTERM, _interrupt)
    try:
        from fefric.cli import main

        status = main()
    except KeyboardInterrupt:  # while importing the command line
        print("fefric: interrupted; nothing written", file=sys.stderr)
        status = EXIT_INTERRUPT
    if status == EXIT_INTERRUPT:
        # An interrupt caught while the imports run can leave CPython's "unhandled
        # KeyboardInterrupt" flag set although it was handled (about one signal in 15,
        # 0.3 s after the start), and the interpreter then ends by killing itself with
        # SIGINT instead of exiting with 130. Every file is written and closed by now.
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(status)
    return status


if __name__ == "__main__":
    sys.exit(entry())
