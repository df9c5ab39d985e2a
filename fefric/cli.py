"""The command line: ``fefric run | diagrams | fit | plot``.

Bad input ends with one line ``fefric: error: <file>: <key> = <value>: <allowed>`` and
exit status 2 (a traceback only with ``--debug``); a step that fails after all cuts
with exit status 3, an interrupt (Ctrl-C, SIGTERM) with 130 — in both cases the
results of the converged steps are kept.
"""

import os

# The contact Newton solves many small dense systems, for which threaded OpenBLAS is
# several times slower than one thread on these machines (BENCHMARKS.md); set before
# numpy is first imported, and only where the user has not chosen.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import math  # noqa: E402
import signal
import sys
import tomllib
import traceback
from pathlib import Path

from fefric import __version__
from fefric.errors import ConvergenceError, InputError

__all__ = ["main", "build_parser"]

EXIT_INPUT = 2
EXIT_CONVERGENCE = 3
EXIT_INTERRUPT = 130


class _Unavailable(RuntimeError):
    """A part of fefric that this command needs is not installed / not written yet."""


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
        "--print-default",
        action="store_true",
        help="print the built-in default scene as TOML and exit",
    )
    run.add_argument(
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


def _numbers(text, key, positive=False):
    """Comma-separated numbers of an option, as a tuple of floats."""
    try:
        values = tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError:
        values = None
    ok = values and all(math.isfinite(v) and (v > 0 or not positive) for v in values)
    if not ok:
        allowed = "must be comma-separated " + ("numbers > 0" if positive else "numbers")
        raise InputError(key, text, allowed)
    return values


def _import(module, name, what):
    import importlib

    try:
        return getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError) as err:
        raise _Unavailable(f"{what} is not available ({module}.{name}: {err})") from err


def _cmd_run(args):
    from fefric.io.scene import default_scene, load_scene

    if args.print_default:
        from fefric.io.scene import DEFAULT_SCENE
        from fefric.io.toml_writer import dumps

        sys.stdout.write(dumps(DEFAULT_SCENE))
        return 0
    scene = load_scene(args.scene) if args.scene else default_scene()
    if args.resume:
        if args.out and Path(args.out).resolve() != Path(args.resume).resolve():
            raise InputError(
                "--out", args.out, f"must be the --resume folder {args.resume!r} (or left out)"
            )
        out_dir = Path(args.resume)
    else:
        out_dir = (
            Path(args.out)
            if args.out
            else Path("results") / (Path(args.scene).stem if args.scene else "default")
        )
    run_scene = _import("fefric.run", "run_scene", "fefric run")
    start_step = _prepare_out_dir(scene, out_dir, resume=bool(args.resume))
    from fefric.io.progress import Progress

    progress = Progress(scene.total_steps, quiet=args.quiet, start_step=start_step)
    args._out_dir = out_dir
    with _TerminateAsInterrupt(), progress:
        run_scene(scene, out_dir, resume=bool(args.resume), progress=progress)
    return 0


def _prepare_out_dir(scene, out_dir, resume):
    """Check a --resume folder (checkpoint, same scene); for a new run clear the files
    of an earlier run in ``out_dir`` and save the scene as ``out_dir/scene.toml``.

    Returns the step the run starts after (0 for a new run).
    """
    from fefric.io.output import atomic_write, clear_results, last_step
    from fefric.io.scene import read_toml, scene_from_dict, scene_to_dict
    from fefric.io.toml_writer import dumps

    saved = out_dir / "scene.toml"
    if resume:
        if not (out_dir / "checkpoint.json").exists():
            raise InputError("--resume", str(out_dir), "has no checkpoint.json to resume from")
        if saved.exists():
            previous = scene_from_dict(read_toml(saved), file=str(saved))
            if previous != scene:
                raise InputError(
                    "--resume",
                    str(out_dir),
                    f"was run with another scene "
                    f"({saved}); resume with that scene or choose a new --out",
                )
        return last_step(out_dir) or 0
    out_dir.mkdir(parents=True, exist_ok=True)
    clear_results(out_dir)
    text = dumps(scene_to_dict(scene))

    def write(tmp):
        Path(tmp).write_text(text, encoding="utf-8")

    atomic_write(saved, write)
    return 0


class _TerminateAsInterrupt:
    """Within the block, SIGTERM raises KeyboardInterrupt (as Ctrl-C does)."""

    def __enter__(self):
        def handler(signum, frame):
            raise KeyboardInterrupt

        try:
            self.previous = signal.signal(signal.SIGTERM, handler)
        except ValueError:  # not in the main thread
            self.previous = None
        return self

    def __exit__(self, *exc):
        if self.previous is not None:
            signal.signal(signal.SIGTERM, self.previous)
        return False


def _cmd_diagrams(args):
    from fefric.io.scene import read_toml

    doc = read_toml(args.law)
    table = doc["friction"] if isinstance(doc.get("friction"), dict) else doc
    q_values = _numbers(args.q, "--q", positive=True)
    try:
        n_beta = int(args.n_beta)
    except ValueError:
        n_beta = 0
    if n_beta < 2:
        raise InputError("--n-beta", args.n_beta, "must be an integer >= 2")
    beta = _numbers(args.beta, "--beta") if args.beta is not None else None
    law_from_table = _import("fefric.laws", "law_from_table", "fefric diagrams")
    write_diagrams = _import("fefric.laws.diagrams", "write_diagrams", "fefric diagrams")
    try:
        law = law_from_table(table, key="friction")
    except InputError as err:
        raise err.in_file(args.law) if err.file is None else err from None
    from fefric.laws.diagrams import law_title

    title = f"{Path(args.law).name}: {law_title(table)}"
    write_diagrams(law, Path(args.out), q_values, n_beta=n_beta, beta=beta, title=title)
    return 0


def _cmd_fit(args):
    cli_fit = _import("fefric.laws.fitting", "cli_fit", "fefric fit")
    status = cli_fit(args)
    return 0 if status is None else int(status)


def _cmd_plot(args):
    from fefric.io.plot import RenderingUnavailable, plot_field

    if not Path(args.dir).is_dir():
        raise InputError("DIR", args.dir, "no such results folder")
    try:
        plotted = plot_field(
            args.dir, args.field, args.out, step=args.step, component=args.component
        )
    except RenderingUnavailable as err:
        raise _Unavailable(str(err)) from None
    for path in plotted.files:
        print(f"wrote {path}")
    return 0


_COMMANDS = {"run": _cmd_run, "diagrams": _cmd_diagrams, "fit": _cmd_fit, "plot": _cmd_plot}


def _error(text, debug):
    if debug:
        traceback.print_exc()
    print(f"fefric: error: {text}", file=sys.stderr)


def _kept(out_dir):
    from fefric.io.output import last_history_step, last_step

    if out_dir is None:
        return ""
    written, checkpoint = last_history_step(out_dir), last_step(out_dir)
    if written is None and checkpoint is None:
        return f"; no step converged, nothing kept in {out_dir}"
    text = f"; results up to step {written or checkpoint} kept in {out_dir}"
    if checkpoint is not None and written is not None and checkpoint < written:
        text += f" (--resume continues from the checkpoint of step {checkpoint})"
    return text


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
    except ConvergenceError as err:
        kept = "" if "kept in" in str(err) else _kept(getattr(args, "_out_dir", None))
        _error(f"{err}{kept}", debug)
        return EXIT_CONVERGENCE
    except _Unavailable as err:
        _error(str(err), debug)
        return 1
    except KeyboardInterrupt:
        if debug:
            traceback.print_exc()
        out_dir = getattr(args, "_out_dir", None)
        kept = _kept(out_dir).removeprefix("; ") if out_dir is not None else "nothing written"
        print(f"fefric: interrupted; {kept}", file=sys.stderr)
        return EXIT_INTERRUPT


if __name__ == "__main__":
    sys.exit(main())
