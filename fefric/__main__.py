"""``python -m fefric`` and the ``fefric`` command: the command line (see :mod:`fefric.cli`).

:func:`entry` records Ctrl-C and SIGTERM while it imports the command line
(:func:`fefric.interrupts.recorded`; one raised inside an import can be lost), so that a
signal in the first tenth of a second ends as any other interrupt (one line, exit status
130) instead of a traceback or a silent exit 143. Once the command has its exit status
they are ignored: the interpreter's shutdown would otherwise die of a SIGTERM (exit 143)
after the command's work was done.
"""

import signal
import sys

EXIT_INTERRUPT = 130


def entry():
    """Run the command line on ``sys.argv``; return its exit status."""
    from fefric.interrupts import raise_interrupt, recorded

    # as Ctrl-C once the imports are done; never put back (shutdown ignores it, below)
    signal.signal(signal.SIGTERM, raise_interrupt)
    try:
        with recorded():
            from fefric.cli import main
            from fefric.cli.streams import robust_streams
        robust_streams()  # an ASCII locale, a closed pipe (fefric.cli.streams)
        status = main()
    except KeyboardInterrupt:  # while importing the command line
        print("fefric: interrupted; nothing written", file=sys.stderr)
        status = EXIT_INTERRUPT
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, signal.SIG_IGN)
    return status


if __name__ == "__main__":
    sys.exit(entry())
