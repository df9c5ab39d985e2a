"""The command line: ``fefric run | sweep | diagrams | fit | plot | paraview``.

Bad input ends with one line ``fefric: error: <file>: <key> = <value>: <allowed>`` and
exit status 2 (a traceback only with ``--debug``), as does a results folder or file that
cannot be written (a full disk: the folder stays consistent); a step that fails after
all cuts (or data that no law fefric accepts fits, ``fefric fit``) with exit status
3, an interrupt (Ctrl-C, SIGTERM, from the start of the
command on) with 130 — in both cases the results of the converged steps are kept.

Each subcommand has its module here, with its arguments (``add_parser``) and its action
(``command``): :mod:`~fefric.cli.run`, :mod:`~fefric.cli.sweep`,
:mod:`~fefric.cli.diagrams`, :mod:`~fefric.cli.fit`, :mod:`~fefric.cli.plot`,
:mod:`~fefric.cli.paraview`; the exit
statuses and the error line are in :mod:`~fefric.cli.exits`.
"""

import argparse
import sys
import tomllib
import traceback

from fefric import __version__
from fefric.cli import diagrams, fit, paraview, plot, run, sweep
from fefric.cli.exits import EXIT_CONVERGENCE, EXIT_INPUT, EXIT_INTERRUPT, error, os_error
from fefric.errors import FitError, InputError
from fefric.interrupts import sigterm_as_interrupt

__all__ = ["main", "build_parser"]

#: the subcommands in the order of ``fefric --help``
_COMMANDS = {
    "run": run,
    "sweep": sweep,
    "diagrams": diagrams,
    "fit": fit,
    "plot": plot,
    "paraview": paraview,
}


def build_parser():
    """The argparse parser of all subcommands."""
    parser = argparse.ArgumentParser(
        prog="fefric",
        description="Frictional contact of an elastic block on a rigid plane "
        "(anisotropic friction and wear of Mróz & Stupkiewicz).",
    )
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    parser.add_argument("--version", action="version", version=f"fefric {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in _COMMANDS.values():
        module.add_parser(sub)
    return parser


def main(argv=None):
    """Run the command line ``argv`` (default ``sys.argv[1:]``); return the exit status.

    SIGTERM is an interrupt from here on (as Ctrl-C), so that a run stopped at any
    moment, even while starting, ends with one line and exit status 130."""
    with sigterm_as_interrupt():
        return _main(argv)


def _main(argv):
    debug = False
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        debug = args.debug
        if args.command is None:
            parser.print_help(sys.stderr)
            return EXIT_INPUT
        return _COMMANDS[args.command].command(args)
    except InputError as err:
        error(str(err), debug)
        return EXIT_INPUT
    except FitError as err:  # data that no law fefric accepts fits
        error(str(err), debug)
        return EXIT_CONVERGENCE
    except tomllib.TOMLDecodeError as err:
        error(f"TOML syntax error: {err}", debug)
        return EXIT_INPUT
    except FileNotFoundError as err:
        error(f"{err.filename}: no such file", debug)
        return EXIT_INPUT
    except MemoryError:
        error("out of memory (a mesh or a table too large for this machine)", debug)
        return EXIT_INPUT
    except OSError as err:
        error(os_error(err), debug)
        return EXIT_INPUT
    except KeyboardInterrupt:
        if debug:
            traceback.print_exc()
        print("fefric: interrupted; nothing written", file=sys.stderr)
        return EXIT_INTERRUPT
