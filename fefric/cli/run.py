"""``fefric run [SCENE.toml] [--out DIR | --resume DIR]``: run a scene into a results
folder; its end (exit 3 for a step that cannot converge, 130 for an interrupt) names the
steps kept."""

import shlex
import sys
import traceback
import warnings
from pathlib import Path

from fefric.cli.exits import EXIT_CONVERGENCE, EXIT_INPUT, EXIT_INTERRUPT, error, os_error
from fefric.cli.options import add_debug, as_number
from fefric.errors import ConvergenceError, InputError
from fefric.interrupts import recorded
from fefric.validate import MAX_BLAS_THREADS, integer

__all__ = ["add_parser", "command"]


def add_parser(sub):
    """The ``run`` subcommand's arguments."""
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
        help="continue the run in DIR from its last checkpoint (with the scene saved in DIR)",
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
    add_debug(run)


def command(args):
    """Run the scene of ``args``; return the exit status."""
    if args.print_default:
        from fefric.io.scene import DEFAULT_SCENE
        from fefric.io.toml_writer import dumps

        sys.stdout.write(dumps(DEFAULT_SCENE))
        return 0
    blas_threads = integer(
        as_number(args.blas_threads), "--blas-threads", low=1, high=MAX_BLAS_THREADS
    )
    # Ctrl-C and SIGTERM are recorded from here on, and take effect at the run's checks
    # or the end of a block: one raised inside an import can be lost (fefric.interrupts)
    with recorded():  # its end raises one (main: "interrupted; nothing written")
        from fefric.io.output import last_step
        from fefric.io.progress import Progress
        from fefric.run import run_scene

        scene, out_dir = _scene_and_folder(args)
        start_step = (last_step(out_dir) or 0) if args.resume else 0
        progress = Progress(scene.total_steps, quiet=args.quiet, start_step=start_step)
    try:
        with recorded(), progress, warnings.catch_warnings():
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
        error(f"{err}{_kept(out_dir, err.last_step)}", args.debug)
        return EXIT_CONVERGENCE
    except KeyboardInterrupt:
        if args.debug:
            traceback.print_exc()
        print(
            f"fefric: interrupted{_kept(out_dir)}; continue with: fefric run --resume "
            f"{shlex.quote(str(out_dir))}",
            file=sys.stderr,
        )
        return EXIT_INTERRUPT
    except OSError as err:  # a full disk, a folder removed under the run
        error(f"{os_error(err)}; the folder is consistent{_kept(out_dir)}", args.debug)
        return EXIT_INPUT
    _report_end(summary, out_dir, progress)
    return 0


def _scene_and_folder(args):
    """The scene to run and its results folder."""
    from fefric.io.scene import default_scene, load_scene

    if args.resume:
        out_dir = Path(args.resume)
        if args.out and Path(args.out).resolve() != out_dir.resolve():
            raise InputError(
                "--out", args.out, f"must be the --resume folder {args.resume!r} (or left out)"
            )
        return (load_scene(args.scene) if args.scene else _saved_scene(out_dir)), out_dir
    name = Path(args.scene).stem if args.scene else "default"
    out_dir = Path(args.out) if args.out else Path("results") / name
    return (load_scene(args.scene) if args.scene else default_scene()), out_dir


def _saved_scene(out_dir):
    """The scene of the run in ``out_dir`` (its ``scene.toml``), to resume it."""
    from fefric.io.folder import SCENE_FILE
    from fefric.io.scene import load_scene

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
    from fefric.io.folder import HISTORY_FILE, SERIES_FILE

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
        f"results in {out_dir} ({SERIES_FILE} for ParaView, {HISTORY_FILE})"
    )


def _kept(out_dir, written=None):
    """``; results up to step N kept in DIR`` (N: ``written``, else the last row of the
    folder's history), with the checkpoint a resume starts from when it is earlier."""
    from fefric.io.output import last_history_step, last_step

    written = last_history_step(out_dir) if written is None else written
    checkpoint = last_step(out_dir)
    if not written and checkpoint is None:
        return f"; no step converged, nothing kept in {out_dir}"
    text = f"; results up to step {written or checkpoint} kept in {out_dir}"
    if checkpoint is None:
        return text + " (no checkpoint yet: --resume starts the run again)"
    if checkpoint is not None and written and checkpoint < written:
        text += f" (--resume continues from the checkpoint of step {checkpoint})"
    return text
