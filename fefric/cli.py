"""The command line: ``fefric run | sweep | diagrams | fit | plot``.

Bad input ends with one line ``fefric: error: <file>: <key> = <value>: <allowed>`` and
exit status 2 (a traceback only with ``--debug``), as does a results folder or file that
cannot be written (a full disk: the folder stays consistent); a step that fails after
all cuts with exit status 3, an interrupt (Ctrl-C, SIGTERM, from the start of the
command on) with 130 — in both cases the results of the converged steps are kept.
"""

import argparse
import signal
import sys
import tomllib
import traceback
import warnings
from pathlib import Path

from fefric import __version__
from fefric.errors import ConvergenceError, InputError
from fefric.validate import (
    ANGLE_MAX,
    MAX_BETA_POINTS,
    MAX_BLAS_THREADS,
    MAX_FIT_TERMS,
    MAX_Q_VALUES,
    WEAR_Q_MAX,
    integer,
    number_list,
)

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

    run = sub.add_parser(
        "run",
        help="run a scene (no file: the built-in default scene)",
        description="Run a scene into a results folder. A folder that holds the results of "
        "another scene is replaced only with --overwrite; one run at a time per folder.",
    )
    run.add_argument("scene", nargs="?", metavar="SCENE.toml", help="scene file")
    run.add_argument("--out", metavar="DIR", help="results folder (default results/<scene>)")
    run.add_argument(
        "--resume",
        metavar="DIR",
        help="continue the run in DIR from its last checkpoint (its scene is DIR/scene.toml)",
    )
    run.add_argument(
        "--overwrite",
        action="store_true",
        help="replace the results of another scene in --out",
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

    diagrams = sub.add_parser(
        "diagrams",
        help="the fundamental diagrams of a friction law",
        description="Write DIR/diagrams.csv (columns beta, alpha, f, g, t_n, t_t, delta, d, "
        "vbar, j_<q>...; angles in radians) and DIR/diagrams.png, panels (a)-(f).",
    )
    diagrams.add_argument("law", metavar="LAW.toml", help="a [friction] table (or a scene)")
    diagrams.add_argument("--out", metavar="DIR", required=True)
    diagrams.add_argument(
        "--q",
        default=None,
        help="wear exponents q, comma-separated (default: the law file's [wear] q, else 0.5,1,2)",
    )
    diagrams.add_argument(
        "--n-beta", default="361", help=f"number of sliding directions (2..{MAX_BETA_POINTS})"
    )
    diagrams.add_argument(
        "--beta", default=None, help="the sliding directions, rad (comma-separated), instead"
    )
    diagrams.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks of errors"
    )

    fit = sub.add_parser("fit", help="fit a law to measured data")
    fit_sub = fit.add_subparsers(dest="what", metavar="WHAT", required=True)
    limit = fit_sub.add_parser(
        "limit",
        help="fit a limit function f(alpha) and p to measured t_n(beta)",
        description="DATA.csv has a header row with the columns beta,t_n: the sliding "
        "direction (rad, in the law's axes) and t_n = T_n/N along it (eqn 31); lines "
        "starting with # are comments. Without --limit every family is fitted and the "
        "equally good ones are listed: t_n(beta) alone often cannot tell them apart.",
    )
    limit.add_argument("data", metavar="DATA.csv")
    limit.add_argument(
        "--limit",
        default=None,
        help="limit function family: fourier, elliptic or superelliptic (default: all)",
    )
    limit.add_argument(
        "--terms",
        default="2",
        help=f"fourier: number of harmonics a0, a1, ... (default 2, at most {MAX_FIT_TERMS})",
    )
    limit.add_argument(
        "--p", default=None, help="potential parameter p in [0, 1] (default: fitted)"
    )
    limit.add_argument("--out", metavar="FILE", default=None, help="write the law as TOML")
    limit.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks of errors"
    )
    wear = fit_sub.add_parser(
        "wear",
        help="fit the wear law of eqn (37) to measured wear rates",
        description="DATA.csv has a header row with the columns beta,t_n,wear_rate: the "
        "sliding direction (rad), t_n = T_n/N and the wear rate (per unit N v); lines "
        "starting with # are comments. Fits wear_rate = gamma t_n^q (eqn 37).",
    )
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
    blas_threads = integer(
        _as_number(args.blas_threads), "--blas-threads", low=1, high=MAX_BLAS_THREADS
    )
    if args.resume:
        out_dir = Path(args.resume)
        if args.out and Path(args.out).resolve() != out_dir.resolve():
            raise InputError(
                "--out", args.out, f"must be the --resume folder {args.resume!r} (or left out)"
            )
        scene = load_scene(args.scene) if args.scene else _saved_scene(out_dir)
    else:
        scene = load_scene(args.scene) if args.scene else default_scene()
        name = Path(args.scene).stem if args.scene else "default"
        out_dir = Path(args.out) if args.out else Path("results") / name
    from fefric.io.progress import Progress
    from fefric.run import run_scene

    start_step = (last_step(out_dir) or 0) if args.resume else 0
    progress = Progress(scene.total_steps, quiet=args.quiet, start_step=start_step)
    try:
        with progress, warnings.catch_warnings():
            # as in the tests: a RuntimeWarning (an overflow the solver did not expect)
            # is an error of the step, reported in one line
            warnings.simplefilter("error", RuntimeWarning)
            summary = run_scene(
                scene,
                out_dir,
                resume=bool(args.resume),
                progress=progress,
                blas_threads=blas_threads,
                overwrite=args.overwrite,
            )
    except ConvergenceError as err:
        _error(f"{err}{_kept(out_dir, err.last_step)}", args.debug)
        return EXIT_CONVERGENCE
    except KeyboardInterrupt:
        if args.debug:
            traceback.print_exc()
        print(f"fefric: interrupted{_kept(out_dir)}", file=sys.stderr)
        return EXIT_INTERRUPT
    except OSError as err:  # a full disk, a folder removed under the run
        _error(f"{_os_error(err)}; the folder is consistent{_kept(out_dir)}", args.debug)
        return EXIT_INPUT
    _report_end(summary, out_dir, progress)
    return 0


def _saved_scene(out_dir):
    """The scene of the run in ``out_dir`` (its ``scene.toml``), to resume it."""
    from fefric.io.scene import load_scene
    from fefric.run import SCENE_FILE

    if not out_dir.is_dir():
        what = "is a file, not a results folder" if out_dir.exists() else "no such results folder"
        raise InputError("--resume", str(out_dir), what)
    saved = out_dir / SCENE_FILE
    if not saved.is_file():
        raise InputError(
            "--resume",
            str(out_dir),
            f"has no {SCENE_FILE}, so it holds no fefric run to resume (give its scene file "
            "as well if it was run by an older fefric)",
        )
    return load_scene(saved)


def _report_end(summary, out_dir, progress):
    """The last line of a run: where its results are (or that it was complete)."""
    total = summary.total_steps
    if summary.first_step and summary.first_step == total:
        print(
            f"fefric: the run in {out_dir} is complete ({total} of {total} steps); "
            "nothing to resume",
            file=sys.stderr,
        )
        return
    progress.message(
        f"fefric: done, steps {summary.first_step + 1}-{total} in {summary.wall_seconds:.3g} s; "
        f"results in {out_dir} (results.pvd for ParaView, history.csv)"
    )


def _os_error(err):
    """``<file>: <reason>`` of an OSError."""
    where = f"{err.filename}: " if err.filename else ""
    return f"{where}{err.strerror or err}"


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
    from fefric.io.folder import make_folder
    from fefric.laws import law_from_table, wear_from_table
    from fefric.laws.diagrams import write_diagrams
    from fefric.validate import check_table, read_toml

    doc = read_toml(args.law)
    n_beta = integer(_as_number(args.n_beta), "--n-beta", low=2, high=MAX_BETA_POINTS)
    beta = _angles(args.beta, "--beta") if args.beta is not None else None
    try:
        if "friction" in doc:
            table = check_table(doc["friction"], "friction")
        else:
            table = doc  # a bare [friction] table's keys
        law = law_from_table(table, key="friction")
        wear = wear_from_table(doc["wear"]) if "wear" in doc else None
    except InputError as err:
        raise err.in_file(args.law) if err.file is None else err from None
    if args.q is not None:
        q_values = number_list(args.q, "--q", positive=True)
        for q in q_values:
            if q > WEAR_Q_MAX:
                raise InputError("--q", args.q, f"each q must be in (0, {WEAR_Q_MAX:g}]")
        if len(q_values) > MAX_Q_VALUES:
            raise InputError("--q", args.q, f"at most {MAX_Q_VALUES} values")
    else:
        q_values = (wear.q,) if wear is not None else (0.5, 1.0, 2.0)
    out = Path(args.out)
    make_folder(out, "--out")
    from fefric.laws.diagrams import law_title

    title = f"{Path(args.law).name}: {law_title(table)}"
    write_diagrams(law, out, q_values, n_beta=n_beta, beta=beta, title=title)
    print(f"fefric: wrote {out / 'diagrams.csv'} and {out / 'diagrams.png'}", file=sys.stderr)
    return 0


def _angles(text, key):
    """Comma-separated angles in radians (at most MAX_BETA_POINTS, |angle| <= ANGLE_MAX)."""
    values = number_list(text, key)
    if len(values) > MAX_BETA_POINTS:
        raise InputError(key, f"{len(values)} values", f"at most {MAX_BETA_POINTS}")
    for v in values:
        if abs(v) > ANGLE_MAX:
            raise InputError(key, v, f"angles must be in [-{ANGLE_MAX:g}, {ANGLE_MAX:g}] rad")
    return values


def _cmd_fit(args):
    """``fefric fit limit DATA.csv`` (Fig. 11) or ``fefric fit wear DATA.csv`` (eqn 37):
    prints the fitted table as TOML (and writes it to ``--out``)."""
    from fefric.io.folder import output_file
    from fefric.io.measured import read_columns
    from fefric.io.output import atomic_write
    from fefric.io.toml_writer import dumps
    from fefric.laws.fitting import LIMITS, equally_good, fit_limit, fit_wear
    from fefric.validate import FRICTION_RANGE, MAGNITUDE, choice, number

    out = output_file(args.out, "--out") if args.out else None
    angle_bounds = {"beta": (-ANGLE_MAX, ANGLE_MAX), "t_n": (0.0, FRICTION_RANGE[1])}
    if args.what == "limit":
        terms = integer(_as_number(args.terms), "--terms", low=1, high=MAX_FIT_TERMS)
        p = None if args.p is None else number(_as_number(args.p), "--p", low=0.0, high=1.0)
        families = (choice(args.limit, "--limit", LIMITS),) if args.limit else LIMITS
        columns = read_columns(args.data, ("beta", "t_n"), bounds=angle_bounds)
        fits = [fit_limit(columns["beta"], columns["t_n"], f, terms, p) for f in families]
        fits.sort(key=lambda fit: fit.rms)
        fit, others = fits[0], equally_good(fits, columns["t_n"])
        comment = f"rms of t_n = {fit.rms:.3g}"
        if others:
            comment += (
                "\n# t_n(beta) alone does not tell these laws apart; they fit equally well:\n"
                + "\n".join(f"#   {_inline(o.table)}  (rms {o.rms:.3g})" for o in others)
            )
        table = {"friction": fit.table}
    else:
        bounds = {**angle_bounds, "wear_rate": (0.0, MAGNITUDE)}
        columns = read_columns(args.data, ("beta", "t_n", "wear_rate"), bounds=bounds)
        fit = fit_wear(columns["beta"], columns["wear_rate"], columns["t_n"])
        comment = f"wear_rate = gamma * t_n^q (eqn 37, gamma per unit N v), rms = {fit.rms:.3g}"
        table = {"wear": fit.table}
    text = f"# fitted to {args.data}: {comment}\n" + dumps(table)
    if out is not None:
        atomic_write(out, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))
    print(text, end="")
    return 0


def _inline(table):
    """A law table as a TOML inline table, ``{limit = "fourier", a = [0.3, 0.1], ...}``."""
    from fefric.io.toml_writer import dumps

    body = dumps({"t": table}).splitlines()[1:]
    return "{" + ", ".join(line for line in body if line.strip()) + "}"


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
    """Run the command line ``argv`` (default ``sys.argv[1:]``); return the exit status.

    SIGTERM is an interrupt from here on (as Ctrl-C), so that a run stopped at any
    moment, even while starting, ends with one line and exit status 130."""
    previous = _sigterm_as_interrupt()
    debug = False
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        debug = args.debug
        if args.command is None:
            parser.print_help(sys.stderr)
            return EXIT_INPUT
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
    except MemoryError:
        _error("out of memory (a mesh or a table too large for this machine)", debug)
        return EXIT_INPUT
    except OSError as err:
        _error(_os_error(err), debug)
        return EXIT_INPUT
    except KeyboardInterrupt:
        if debug:
            traceback.print_exc()
        print("fefric: interrupted; nothing written", file=sys.stderr)
        return EXIT_INTERRUPT
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _sigterm_as_interrupt():
    """Make SIGTERM raise KeyboardInterrupt; the previous handler (None: not possible
    here, e.g. outside the main thread)."""

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    try:
        return signal.signal(signal.SIGTERM, interrupt)
    except ValueError:
        return None


if __name__ == "__main__":
    sys.exit(main())
