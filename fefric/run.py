"""Run a scene: the march of its load steps, recorded step by step in its results folder.

:func:`run_scene` joins the three parts of a run: the march (:mod:`fefric.solve.march`: a
frozen state, advanced one step at a time by a pure function, its steps asked from a
plan), the folder (:class:`fefric.io.run_folder.RunFolder`: the one owner of the files)
and the history's columns (:mod:`fefric.run_history`). Each converged step is recorded
(its history row first, then at output steps the fields and a checkpoint) before the
next begins, so an interrupted or failed run keeps everything computed so far, the
folder lists only steps that are in history.csv, and ``resume`` continues from the last
checkpoint with identical results. A Ctrl-C or SIGTERM is recorded and takes effect at
the run's next check (:mod:`fefric.interrupts`): before the folder is touched, at each
Newton iteration and step, never within a step's files.
"""

import sys
import time as _time
from contextlib import nullcontext
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from threadpoolctl import ThreadpoolController

from .errors import ConvergenceError
from .interrupts import check, recorded
from .io.codec import encode
from .io.folder import SERIES_FILE
from .io.run_folder import RunFolder
from .io.scene import saved_scene_matches, scene_to_dict
from .io.toml_writer import dumps
from .preflight import preflight
from .run_history import FRICTION_COLUMNS, HISTORY_COLUMNS, WEAR_COLUMNS, columns, history_row
from .run_resume import restore, starts_again
from .solve.fields import counterface_mesh, point_fields
from .solve.march import ALL, FACE, initial_state, march
from .solve.model import build_model
from .solve.plan import scene_plan
from .solve.stepping import StepSolver

__all__ = ["run_scene", "RunSummary", "HISTORY_COLUMNS", "WEAR_COLUMNS", "FRICTION_COLUMNS"]


@dataclass
class RunSummary:
    """What a run did."""

    out_dir: Path
    steps: int
    solver: str
    newton_iterations: list = field(default_factory=list)
    residual_histories: list = field(default_factory=list)
    wall_seconds: float = 0.0
    setup_seconds: float = 0.0
    ever_touched: bool = False
    first_step: int = 0  # the step a resumed run started after (0: a new run)
    total_steps: int = 0
    # load modes → PathStatistics of the Newton path of those modes
    path_statistics: dict = field(default_factory=dict)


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
    options=None,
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
    solver : "condensed" | "sparse" | "full" | "iterative" | "auto" (default: the scene's
        ``solver.linear``)
    write : write VTU files (the history is written every step, and checkpoints every
        ``output.every`` steps and at the last, whether or not VTU files are)
    blas_threads : threads of OpenBLAS during the run (None: leave them as they are).
        The contact Newton solves many small dense systems, for which one thread is
        fastest (BENCHMARKS.md; a large one takes ``jacobian_bases.dense_threads``); the
        command line uses the same default.
    options : a :class:`fefric.solve.stepping.StepOptions` (the predictor, Newton's line
        search, an observer of the Newton iterations), default the solver's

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
    folder = RunFolder(out_dir, resume)
    notify = (progress.message if progress is not None else None) or _warn
    with _openblas_threads(blas_threads), recorded():
        check()  # a signal that came before (while the command line read the scene)
        preflight(scene, solver)  # what this machine must have, before any file
        with folder.held():
            if not resume:
                same = lambda saved: saved_scene_matches(saved, scene)  # noqa: E731
                folder.check_owner(same, overwrite, scene.file)
            summary = _run_in(folder, scene, solver, progress, options, write, wall_start)
    _warn_if_never_touched(summary, notify)
    return summary


def _run_in(folder, scene, solver, progress, options, write, wall_start):
    """The run in its held folder: the model, the solver, the plan, the start, then the
    march, each step recorded; the :class:`RunSummary`."""
    notify = (progress.message if progress is not None else None) or _warn
    model = build_model(scene, solver)
    check()  # the model can take minutes to build; nothing written yet
    message = progress.message if progress is not None else None
    stepper = StepSolver(model, scene.solver, scene.contact, scene.wear_law, message, options)
    plan = scene_plan(scene, model.dim, stepper.counterface_spacing)
    start = _begin(folder, scene, model, plan, notify)
    total = plan.total_steps(start)
    summary = RunSummary(folder.path, start.step, model.solver_kind, total_steps=total)
    summary.first_step = start.step
    _announce(progress, folder, start.step, total)
    summary.setup_seconds = _time.perf_counter() - wall_start
    try:
        with np.errstate(over="raise", divide="raise", invalid="raise"):
            every, face_every = scene.output.every, scene.output.face_every
            steps = march(model, stepper, plan, start, every, notify, face_every)
            for state, report, output in steps:
                _record(folder, scene, model, stepper, state, report, output, write)
                _count(summary, plan, state, report, progress)
    except ConvergenceError as err:
        err.out_dir = folder.path
        raise
    finally:
        summary.wall_seconds = _time.perf_counter() - wall_start
        summary.path_statistics = model.path_statistics()
    return summary


def _warn_if_never_touched(summary, notify):
    """A warning when the block, after steps, never touched the plane."""
    if not summary.ever_touched and summary.steps > summary.first_step:
        notify(
            "the block never touched the plane: no contact force at any step (check "
            "plane.point, plane.normal and the loads)"
        )


def _warn(text):
    print(f"fefric: warning: {text}", file=sys.stderr)


def _begin(folder, scene, model, plan, notify):
    """The state the march starts from: a new run's (its folder started) or the
    checkpoint's of a resumed one (its folder reopened after it)."""
    state = plan.start(initial_state(model, scene.contact, scene.wear_law))
    step = plan.next_step(state)
    if step is not None:  # factorise before the clock of step 1
        model.system_for(step.modes)
    history, compression = columns(scene), scene.output.compression
    if folder.resume and starts_again(folder, scene):
        notify(f"{folder.path} has no checkpoint yet: the run starts again from its first step")
    if folder.resume and folder.checkpoint_file.exists():
        state, extended = restore(folder, scene, model, plan.max_steps(), state)
        _report_lost(folder, folder.reopen(model.block, history, compression, state.step), notify)
        if extended:  # its scene is the longer one from now on
            folder.save_scene(dumps(scene_to_dict(scene)))
    else:
        folder.start(dumps(scene_to_dict(scene)), model.block, history, compression)
        _report_initial_gap(model, notify)
    return state


def _report_lost(folder, lost, notify):
    """Say which VTU files the resume found gone or cut short (and dropped)."""
    if lost:
        names = ", ".join(str(path.relative_to(folder.path)) for path in lost[:5])
        more = f" and {len(lost) - 5} more" if len(lost) > 5 else ""
        notify(
            f"{len(lost)} VTU files listed in the series are gone or cut short ({names}"
            f"{more}): dropped from their {SERIES_FILE}; their steps keep their history rows"
        )


def _announce(progress, folder, first, total):
    """Say where the results go (to the progress display, when there is one)."""
    if progress is None or first == total:  # complete: the caller says so
        return
    if first:
        text = f"resuming {folder.path} after step {first} of {total}"
    else:
        text = f"writing {total} steps to {folder.path}"
    progress.message(f"fefric: {text}")


def _report_initial_gap(model, notify):
    """Say so when the block starts penetrating the plane or away from it."""
    node_to_plane = model.node_to_plane
    gap = node_to_plane.plane.gap(node_to_plane.coordinates, 0.0)
    h = model.block.h_contact
    if gap.min() < -1e-9 * h:
        notify(
            f"the block starts penetrating the plane by {-gap.min():.4g} "
            f"({np.count_nonzero(gap < 0)} contact nodes below it); the penalty pushes it "
            "out in the first step"
        )
    elif gap.min() > 1e-9 * h:
        notify(f"the block starts {gap.min():.4g} away from the plane (no initial contact)")


def _record(folder, scene, model, stepper, state, report, output, write):
    """A step's files: its row, then at output steps (``output`` ALL) its fields and
    checkpoint, or (FACE) the contact face's fields without the stress (which needs the
    interior's displacement)."""
    fields = face = track = checkpoint = None
    if output == ALL and write:
        fields = point_fields(model, report.result, state.contact)
        if state.contact.counterface_keys is not None:
            spacing = stepper.counterface_spacing
            track = counterface_mesh(model, state.contact, state.time, spacing)
    elif output == FACE and write:
        face = point_fields(model, report.result, state.contact, stress=False)
    if output == ALL:
        arrays, tree = encode(state)
        checkpoint = ({**arrays, **model.solver_arrays()}, tree)
    row = history_row(model, scene, state, report)
    folder.record(state.step, state.time, row, fields, track, checkpoint, face)


def _count(summary, plan, state, report, progress):
    """The summary and the progress display after a step (told the plan's estimate of
    the total when it changes)."""
    total = plan.total_steps(state)
    changed = {"total": total} if total != summary.total_steps else {}
    summary.steps, summary.total_steps = state.step, total
    summary.ever_touched |= report.resultants["n_contact"] > 0
    summary.newton_iterations.append(report.iterations)
    summary.residual_histories.append(report.residuals)
    if progress is not None:
        if state.cycles is not None:
            changed["cycles"] = (state.cycles.represented, plan.cycles.count)
        progress.update(state.step, state.time, report.iterations, report.residuals[-1], **changed)


def _openblas_threads(n):
    """Within the block, OpenBLAS (every copy loaded: numpy's, scipy's) runs ``n``
    threads; MKL (PARDISO) keeps its own. None: no change."""
    if n is None:
        return nullcontext()
    return ThreadpoolController().select(internal_api="openblas").limit(limits=int(n))
