"""Run a scene: load steps, outputs after every converged step, checkpoints, resume.

Each converged step is written (its history.csv row first, then at output steps the VTU
+ PVD entry and a checkpoint) before the next begins, so an interrupted or failed run
keeps everything computed so far, the folder lists only steps that are in history.csv,
and ``resume`` continues from the last checkpoint with identical results. A Ctrl-C or
SIGTERM is recorded and takes effect at the run's next check (:mod:`fefric.interrupts`):
before the folder is touched, at each Newton iteration and step, never within a step's
files.

:func:`run_scene` owns its results folder (:mod:`fefric.io.folder`): it holds a lock on
it for the whole run, replaces only a run of the same scene unless told to overwrite,
clears a new run's folder (after the model is built, so a scene that cannot be meshed
touches no file), writes the validated scene as ``scene.toml``, and removes the
temporary files a killed run left. Damaged files of a folder to resume are reported as
one :class:`~fefric.errors.InputError` naming the file.

The stages of the run (start or restore, then step, write, checkpoint) are those of
:class:`fefric.run_stages.Run`; the checks of a resume are in :mod:`fefric.run_resume`.
"""

import time as _time
from contextlib import nullcontext
from pathlib import Path

import numpy as np
from threadpoolctl import ThreadpoolController

from .errors import InputError
from .interrupts import check, recorded
from .io.folder import check_owner, folder_lock, make_folder
from .io.scene import saved_scene_matches
from .run_stages import HISTORY_COLUMNS, SCENE_FILE, WEAR_COLUMNS, Run, RunSummary
from .solve.model import build_model

__all__ = ["run_scene", "RunSummary", "HISTORY_COLUMNS", "WEAR_COLUMNS", "SCENE_FILE"]


def run_scene(
    scene,
    out_dir,
    resume=False,
    progress=None,
    solver=None,
    write=True,
    *,
    blas_threads=1,
    overwrite=False,
):
    """Run ``scene``, writing into ``out_dir``.

    Parameters
    ----------
    scene : fefric.io.scene.Scene
    out_dir : path
    resume : continue from the checkpoint in ``out_dir`` (which must hold a run of the
        same scene)
    overwrite : a new run may replace the results of another scene in ``out_dir``
        (without it, InputError; the results of the same scene are always replaced)
    progress : a fefric.io.progress.Progress or None (its ``message`` is told where the
        results go)
    solver : "condensed" | "full" | "iterative" | "auto" (default: the scene's
        ``solver.linear``)
    write : write VTU files (the history is written every step, and checkpoints every
        ``output.every`` steps and at the last, whether or not VTU files are)
    blas_threads : threads of OpenBLAS during the run (None: leave them as they are).
        The contact Newton solves many small dense systems, for which one thread is
        fastest (BENCHMARKS.md); the command line uses the same default.

    Raises
    ------
    InputError
        The folder cannot be used (a file, not writable, in use by another run, another
        scene's results without ``overwrite``; to resume: no checkpoint, another scene,
        a damaged file).
    ConvergenceError
        With ``last_step`` (the last converged step) and ``out_dir`` set; also when the
        solution overflows the floating-point range.
    KeyboardInterrupt
        On Ctrl-C or SIGTERM; the steps before are kept.
    """
    wall_start = _time.perf_counter()
    out_dir = Path(out_dir)
    key = "--resume" if resume else "--out"
    with _openblas_threads(blas_threads), recorded():
        check()  # a signal that came before (while the command line read the scene)
        if resume and not out_dir.is_dir():
            what = (
                "is a file, not a results folder" if out_dir.exists() else "no such results folder"
            )
            raise InputError(key, str(out_dir), what)
        created = make_folder(out_dir, key)
        try:
            with folder_lock(out_dir, key):
                if not resume:
                    check_owner(
                        out_dir,
                        lambda saved: saved_scene_matches(saved, scene),
                        overwrite,
                        scene.file,
                        key,
                    )
                run = Run(scene, build_model(scene, solver), out_dir, progress, write)
                check()  # the model can take minutes to build; nothing written yet
                run.restore() if resume else run.start()
                run.announce()
                run.summary.setup_seconds = _time.perf_counter() - wall_start
                try:
                    with np.errstate(over="raise", divide="raise", invalid="raise"):
                        run.steps_from(run.first)
                finally:
                    run.summary.wall_seconds = _time.perf_counter() - wall_start
        except BaseException:
            if created and not any(out_dir.iterdir()):
                out_dir.rmdir()  # a folder made for a run that wrote nothing
            raise
    run.report_no_contact()
    return run.summary


def _openblas_threads(n):
    """Within the block, OpenBLAS (every copy loaded: numpy's, scipy's) runs ``n``
    threads; MKL (PARDISO) keeps its own. None: no change."""
    if n is None:
        return nullcontext()
    return ThreadpoolController().select(internal_api="openblas").limit(limits=int(n))
