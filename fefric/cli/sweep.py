"""``fefric sweep SWEEP.toml --out DIR``: a parameter study on Dask
(:mod:`fefric.sweeps.command` runs it)."""

from fefric.cli.options import add_debug
from fefric.interrupts import recorded

__all__ = ["add_parser", "command"]


def add_parser(sub):
    """The ``sweep`` subcommand's arguments."""
    sweep = sub.add_parser("sweep", help="run a parameter study (many scenes) on Dask")
    sweep.add_argument("sweep", metavar="SWEEP.toml", help="base scene + parameters to vary")
    sweep.add_argument("--out", metavar="DIR", required=True, help="the sweep's folder")
    sweep.add_argument(
        "--scheduler", metavar="ADDRESS", help="a Dask scheduler: tcp://host:8786 or its .json file"
    )
    sweep.add_argument(
        "--workers", metavar="N", help="processes of the local cluster (default: one per core)"
    )
    sweep.add_argument("--resume", action="store_true", help="skip the finished variants in DIR")
    sweep.add_argument("--quiet", action="store_true", help="no progress output")
    add_debug(sweep)


def command(args):
    """Run the sweep of ``args``; return the exit status."""
    with recorded():  # the imports (fefric.interrupts); the block's end raises a signal
        from fefric.sweeps.command import command as sweep_command

    return sweep_command(args)
