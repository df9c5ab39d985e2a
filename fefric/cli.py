"""The command line: ``fefric run | sweep | diagrams | fit | plot``.

Bad input ends with one line ``fefric: error: <file>: <key> = <value>: <allowed>`` and
exit status 2 (a traceback only with ``--debug``); a step that fails after all cuts
with exit status 3, an interrupt (Ctrl-C, SIGTERM) with 130 — in both cases the
results of the converged steps are kept.
"""

import argparse
import sys
import tomllib
import traceback
from pathlib import Path

from fefric import __version__
from fefric.errors import ConvergenceError, InputError
from fefric.validate import integer, number_list

__all__ = ["main", "build_parser"]

EXIT_INPUT = 2
EXIT_CONVERGENCE = 3
EXIT_INTERRUPT = 130
EXIT_UNAVAILABLE = 1  # a part of the machine fefric needs is missing (off-screen rendering)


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

    run = sub.add_parser("run", help="run a scene (no file: the built-in default scene)")
    run.add_argument("scene", nargs="?", metavar="SCENE.toml", help="scene file")
    run.add_argument("--out", metavar="DIR", help="results folder (default results/<scene>)")
    run.add_argument(
        "--resume", metavar="DIR", help="continue the run in DIR from its last checkpoint"
    )
    run.add_argument("--quiet", action="store_true", help="no progress output")
    run.add_argument(
        "--blas-threads",
        default="1",
        metavar="N",
        help="OpenBLAS threads (default 1: fastest for the contact Newton's small systems)",
    )
    run.add_argument(
        "--print-default",
        action="store_true",
        help="print the built-in default scene as TOML and exit",
    )
    run.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks of errors"
    )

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
    sweep.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks of errors"
    )

    diagrams = sub.add_parser("diagrams", help="pictures of a friction law")
    diagrams.add_argument("law", metavar="LAW.toml", help="a [friction] table (or a scene)")
    diagrams.add_argument("--out", metavar="DIR", required=True)
    diagrams.add_argument("--q", default="0.5,1,2", help="wear exponents q (comma-separated)")
    diagrams.add_argument("--n-beta", default="361", help="number of sliding directions")
    diagrams.add_argument(
        "--beta", default=None, help="sliding directions to mark, rad (comma-separated)"
    )
    diagrams.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks of errors"
    )

    fit = sub.add_parser("fit", help="fit a law to measured data")
    fit_sub = fit.add_subparsers(dest="what", metavar="WHAT", required=True)
    limit = fit_sub.add_parser("limit", help="fit a limit function f(alpha) to data")
    limit.add_argument("data", metavar="DATA.csv")
    limit.add_argument("--limit", default="fourier", help="limit function family")
    limit.add_argument("--terms", type=int, default=2, help="number of terms")
    limit.add_argument("--p", type=float, default=None, help="potential parameter p")
    limit.add_argument("--out", metavar="FILE", default=None, help="write the law as TOML")
    limit.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks of errors"
    )
    wear = fit_sub.add_parser("wear", help="fit a wear law to data")
    wear.add_argument("data", metavar="DATA.csv")
    wear.add_argument("--out", metavar="FILE", default=None, help="write the law as TOML")
    wear.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks of errors"
    )

    plot = sub.add_parser(
        "plot",
        help="pictures of a field of a written step",
        description="3D: the contact face seen from the plane and an oblique view; 2D: the "
        "block and the curves p, q, wear along the contact face.",
    )
    plot.add_argument("dir", metavar="DIR", help="results folder")
    plot.add_argument("--field", required=True, help="field name, e.g. wear_depth")
    plot.add_argument("--step", type=int, default=None, help="step (default: the last)")
    plot.add_argument(
        "--component",
        default=None,
        help="of a vector (x, y, z) or a tensor (xx, xy, ...); default: magnitude",
    )
    plot.add_argument(
        "--out",
        metavar="OUT",
        default=None,
        help="a folder (default DIR/pictures) or a file NAME.png",
    )
    plot.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks of errors"
    )
    return parser


def _cmd_run(args):
    from fefric.io.output import last_step
    from fefric.io.scene import default_scene, load_scene

    if args.print_default:
        from fefric.io.scene import DEFAULT_SCENE
        from fefric.io.toml_writer import dumps

        sys.stdout.write(dumps(DEFAULT_SCENE))
        return 0
    blas_threads = integer(_as_number(args.blas_threads), "--blas-threads", low=1)
    scene = load_scene(args.scene) if args.scene else default_scene()
    if args.resume:
        if args.out and Path(args.out).resolve() != Path(args.resume).resolve():
            raise InputError(
                "--out", args.out, f"must be the --resume folder {args.resume!r} (or left out)"
            )
        out_dir = Path(args.resume)
    else:
        name = Path(args.scene).stem if args.scene else "default"
        out_dir = Path(args.out) if args.out else Path("results") / name
    from fefric.io.progress import Progress
    from fefric.run import run_scene

    start_step = (last_step(out_dir) or 0) if args.resume else 0
    progress = Progress(scene.total_steps, quiet=args.quiet, start_step=start_step)
    try:
        with progress:
            run_scene(
                scene,
                out_dir,
                resume=bool(args.resume),
                progress=progress,
                blas_threads=blas_threads,
            )
    except ConvergenceError as err:
        _error(f"{err}{_kept(out_dir, err.last_step)}", args.debug)
        return EXIT_CONVERGENCE
    except KeyboardInterrupt:
        if args.debug:
            traceback.print_exc()
        print(f"fefric: interrupted{_kept(out_dir)}", file=sys.stderr)
        return EXIT_INTERRUPT
    return 0


def _as_number(text):
    """An option's text as an int or float where it reads as one (else unchanged)."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _kept(out_dir, written=None):
    """``; results up to step N kept in DIR`` (N: ``written``, else the last row of the
    folder's history), with the checkpoint a resume starts from when it is earlier."""
    from fefric.io.output import last_history_step, last_step

    written = last_history_step(out_dir) if written is None else written
    checkpoint = last_step(out_dir)
    if not written and checkpoint is None:
        return f"; no step converged, nothing kept in {out_dir}"
    text = f"; results up to step {written or checkpoint} kept in {out_dir}"
    if checkpoint is not None and written and checkpoint < written:
        text += f" (--resume continues from the checkpoint of step {checkpoint})"
    return text


def _cmd_sweep(args):
    from fefric.sweeps.command import command

    return command(args)


def _cmd_diagrams(args):
    from fefric.laws import law_from_table
    from fefric.laws.diagrams import write_diagrams
    from fefric.validate import read_toml

    doc = read_toml(args.law)
    table = doc["friction"] if isinstance(doc.get("friction"), dict) else doc
    q_values = number_list(args.q, "--q", positive=True)
    n_beta = integer(_as_number(args.n_beta), "--n-beta", low=2)
    beta = number_list(args.beta, "--beta") if args.beta is not None else None
    try:
        law = law_from_table(table, key="friction")
    except InputError as err:
        raise err.in_file(args.law) if err.file is None else err from None
    from fefric.laws.diagrams import law_title

    title = f"{Path(args.law).name}: {law_title(table)}"
    write_diagrams(law, Path(args.out), q_values, n_beta=n_beta, beta=beta, title=title)
    return 0


def _cmd_fit(args):
    """``fefric fit limit DATA.csv`` (Fig. 11) or ``fefric fit wear DATA.csv`` (eqn 37):
    prints the fitted table as TOML (and writes it to ``--out``)."""
    from fefric.io.measured import read_columns
    from fefric.io.toml_writer import dumps
    from fefric.laws.fitting import fit_limit, fit_wear

    if args.what == "limit":
        columns = read_columns(args.data, ("beta", "t_n"))
        fit = fit_limit(columns["beta"], columns["t_n"], args.limit, args.terms, args.p)
        comment = f"rms of t_n = {fit.rms:.3g}"
        table = {"friction": fit.table}
    else:
        columns = read_columns(args.data, ("beta", "t_n", "wear_rate"))
        fit = fit_wear(columns["beta"], columns["wear_rate"], columns["t_n"])
        comment = f"wear_rate = gamma * t_n^q (eqn 37, gamma per unit N v), rms = {fit.rms:.3g}"
        table = {"wear": fit.table}
    text = f"# fitted to {args.data}: {comment}\n" + dumps(table)
    print(text, end="")
    if args.out:
        Path(args.out).write_text(text, encoding="utf-8")
    return 0


def _cmd_plot(args):
    from fefric.io.plot import RenderingUnavailable, plot_field

    if not Path(args.dir).is_dir():
        raise InputError("DIR", args.dir, "no such results folder")
    try:
        plotted = plot_field(
            args.dir, args.field, args.out, step=args.step, component=args.component
        )
    except RenderingUnavailable as err:
        _error(str(err), args.debug)
        return EXIT_UNAVAILABLE
    for path in plotted.files:
        print(f"wrote {path}")
    return 0


_COMMANDS = {
    "run": _cmd_run,
    "sweep": _cmd_sweep,
    "diagrams": _cmd_diagrams,
    "fit": _cmd_fit,
    "plot": _cmd_plot,
}


def _error(text, debug):
    if debug:
        traceback.print_exc()
    print(f"fefric: error: {text}", file=sys.stderr)


def main(argv=None):
    """Run the command line ``argv`` (default ``sys.argv[1:]``); return the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help(sys.stderr)
        return EXIT_INPUT
    debug = args.debug
    try:
        return _COMMANDS[args.command](args)
    except InputError as err:
        _error(str(err), debug)
        return EXIT_INPUT
    except tomllib.TOMLDecodeError as err:
        _error(f"TOML syntax error: {err}", debug)
        return EXIT_INPUT
    except FileNotFoundError as err:
        _error(f"{err.filename}: no such file", debug)
        return EXIT_INPUT
    except KeyboardInterrupt:
        if debug:
            traceback.print_exc()
        print("fefric: interrupted; nothing written", file=sys.stderr)
        return EXIT_INTERRUPT


if __name__ == "__main__":
    sys.exit(main())
