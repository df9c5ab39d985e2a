"""``fefric plot DIR --field NAME``: pictures of a field of a written step
(:mod:`fefric.io.plot` draws them)."""

from pathlib import Path

from fefric.cli.exits import EXIT_UNAVAILABLE, error
from fefric.cli.options import add_debug
from fefric.errors import InputError

__all__ = ["add_parser", "command"]


def add_parser(sub):
    """The ``plot`` subcommand's arguments."""
    plot = sub.add_parser(
        "plot",
        help="pictures of a field of a written step",
        description="A field of the block colours the block, a contact field the contact "
        "face alone (with its range). 3D: the contact face seen from the plane and an oblique "
        "view; 2D: the block and the curves p, q, stick/slip, wear along the contact face.",
    )
    plot.add_argument("dir", metavar="DIR", help="results folder")
    plot.add_argument("--field", required=True, help="field name, e.g. wear_depth")
    plot.add_argument("--step", type=int, default=None, help="step (default: the last)")
    plot.add_argument(
        "--component",
        default=None,
        help="of a vector (x, y, z) or the stress (xx, yy, zz, xy, yz, xz); default: magnitude",
    )
    plot.add_argument(
        "--out",
        metavar="OUT",
        default=None,
        help="a folder (default DIR/pictures) or a file NAME.png",
    )
    add_debug(plot)


def command(args):
    """Draw the pictures of ``args``; return the exit status."""
    from fefric.io.plot import RenderingUnavailable, plot_field

    if not Path(args.dir).is_dir():
        raise InputError("DIR", args.dir, "no such results folder")
    try:
        plotted = plot_field(
            args.dir, args.field, args.out, step=args.step, component=args.component
        )
    except RenderingUnavailable as err:
        error(str(err), args.debug)
        return EXIT_UNAVAILABLE
    for path in plotted.files:
        print(f"wrote {path}")
    return 0
