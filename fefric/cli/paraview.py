"""``fefric paraview DIR``: a ParaView script that opens the run in DIR styled
(:mod:`fefric.io.paraview_script` writes it)."""

import sys
from pathlib import Path

from fefric.cli.options import add_debug
from fefric.errors import InputError

__all__ = ["add_parser", "command"]


def add_parser(sub):
    """The ``paraview`` subcommand's arguments."""
    paraview = sub.add_parser(
        "paraview",
        help="a ParaView script that opens a run styled",
        description="Writes a ParaView Python script that opens the run in DIR at its last "
        "step: the contact face warped by the displacement and coloured by the wear depth "
        "(or the contact pressure) in its own range, the block grey around it, the "
        "counterface's wear track, seen from the plane. Open it with paraview "
        "--script=SCRIPT, or draw it with pvpython SCRIPT --screenshot PIC.png.",
    )
    paraview.add_argument("dir", metavar="DIR", help="results folder")
    paraview.add_argument(
        "--out",
        metavar="SCRIPT.py",
        default=None,
        help="the script (default DIR/open_in_paraview.py)",
    )
    add_debug(paraview)


def command(args):
    """Write the script of ``args``; return the exit status."""
    from fefric.io.folder import CONTACT_FACE_FOLDER, SERIES_FILE, output_file
    from fefric.io.output import atomic_write
    from fefric.io.paraview_script import SCRIPT_NAME, paraview_script
    from fefric.io.plot_folder import plane_basis, read_vtu, written_steps

    out_dir = Path(args.dir)
    if not out_dir.is_dir():
        raise InputError("DIR", args.dir, "no such results folder")
    steps = written_steps(out_dir)
    face = out_dir / CONTACT_FACE_FOLDER
    if not (face / SERIES_FILE).is_file():
        raise InputError("DIR", args.dir, f"has no {CONTACT_FACE_FOLDER}/{SERIES_FILE}")
    last = read_vtu(face / steps[-1].name)
    dim = int(last.get_cell(0).dimension) + 1
    normal, t1 = plane_basis(out_dir, dim)
    script = output_file(args.out or out_dir / SCRIPT_NAME, "--out")
    text = paraview_script(out_dir, script, dim, normal, t1, "wear_depth" in last.point_data)
    atomic_write(script, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))
    print(f"fefric: wrote {script}; open it with: paraview --script={script}", file=sys.stderr)
    return 0
