"""Run a scene: load steps, outputs after every converged step, checkpoints, resume.

Each converged step is written (VTU + PVD entry, history.csv row, checkpoint) before the
next begins, so an interrupted or failed run keeps everything computed so far, and
``resume`` continues from the last checkpoint with identical results.
"""

import signal
import sys
import time as _time
from contextlib import contextmanager
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

import numpy as np

from .contact.nodes import ContactState
from .errors import ConvergenceError, InputError
from .fem.mesh import vtk_cells
from .io.output import (
    HistoryWriter,
    SeriesWriter,
    clear_results,
    read_checkpoint,
    write_checkpoint,
)
from .solve.fields import counterface_mesh, point_fields, resultants
from .solve.model import build_model
from .solve.schedule import schedule
from .solve.stepping import StepSolver, Trend

__all__ = ["run_scene", "RunSummary", "HISTORY_COLUMNS", "WEAR_COLUMNS"]

HISTORY_COLUMNS = (
    "step",
    "time",
    "Fx",
    "Fy",
    "Fz",
    "Fn",
    "Ft1",
    "Ft2",
    "n_contact",
    "n_slip",
    "newton_iterations",
    "residual",
    "wall_s",
)
WEAR_COLUMNS = ("wear_volume", "max_wear_depth", "dissipated_energy")


@dataclass
class RunSummary:
    """What a run did."""

    out_dir: Path
    steps: int
    newton_iterations: list
    residual_histories: list
    wall_seconds: float
    setup_seconds: float
    solver: str
    interrupted: bool = False
    ever_touched: bool = False


@contextmanager
def _sigterm_as_interrupt():
    """SIGTERM raises KeyboardInterrupt, so a killed run ends like Ctrl-C."""

    def handler(signum, frame):
        raise KeyboardInterrupt

    try:
        previous = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _state_arrays(state):
    return {
        f.name: getattr(state, f.name) for f in fields(state) if getattr(state, f.name) is not None
    }


def _trend_arrays(trend):
    return {} if trend is None else {"trend_increment": trend.increment}


def _trend_meta(trend):
    return {} if trend is None else {"trend_dt": trend.dt, "trend_segment": trend.segment}


def _state_from_arrays(arrays, template):
    return replace(template, **{k: arrays[k] for k in _state_arrays(template)})


def _warn(text):
    print(f"fefric: warning: {text}", file=sys.stderr)


def _report_initial_gap(model, notify):
    """Say so when the block starts penetrating the plane or away from it."""
    contact = model.contact
    gap = contact.plane.gap(contact.coordinates, 0.0)
    h = model.block.h_contact
    if gap.min() < -1e-9 * h:
        notify(
            f"the block starts penetrating the plane by {-gap.min():.4g} "
            f"({np.count_nonzero(gap < 0)} contact nodes below it); the penalty pushes it out "
            "in the first step"
        )
    elif gap.min() > 1e-9 * h:
        notify(f"the block starts {gap.min():.4g} away from the plane (no initial contact)")


def _columns(scene):
    if scene.wear_law is None:
        return HISTORY_COLUMNS
    return HISTORY_COLUMNS + WEAR_COLUMNS


def run_scene(scene, out_dir, resume=False, progress=None, solver=None, write=True):
    """Run ``scene``, writing into ``out_dir``.

    Parameters
    ----------
    scene : fefric.io.scene.Scene
    out_dir : path
    resume : continue from the checkpoint in ``out_dir``
    progress : a fefric.io.progress.Progress or None
    solver : "condensed" | "full" | "auto" (default: the scene's ``solver.linear``)
    write : write VTU files (the history is written every step, and checkpoints every
        ``output.every`` steps and at the last, whether or not VTU files are)
    """
    wall_start = _time.perf_counter()
    out_dir = Path(out_dir)
    if not resume:  # a new run: the files of an earlier run in out_dir go
        clear_results(out_dir)
    model = build_model(scene, solver)
    message = progress.message if progress is not None else None
    stepper = StepSolver(model, scene.solver, scene.contact, scene.wear_law, on_message=message)
    cycles = None if scene.cycles is None else tuple(vars(scene.cycles).values())
    steps = schedule(scene.loads, model.dim, cycles)
    contact = model.contact
    state = ContactState.initial(
        contact.plane.tangential_position(contact.coordinates, 0.0),
        augmented=scene.contact.method == "augmented",
        wear=scene.wear_law is not None,
        counterface=scene.wear_law is not None and scene.wear_law.counterface_fraction > 0,
    )
    model.system_for(steps[0].modes)  # factorise before the clock of step 1 starts
    notify = message or _warn
    if not resume:
        _report_initial_gap(model, notify)
    setup_seconds = _time.perf_counter() - wall_start
    u = np.zeros(model.block.ndof)
    time_old, values_old, first, wear_volume = 0.0, np.zeros(model.dim), 0, 0.0
    trend = None  # the last step's increment: the predictor of the next (and resumed) one
    cell_type, cells = vtk_cells(model.block)
    compression = scene.output.compression
    series = SeriesWriter(out_dir, model.block.points, cells, cell_type, compression)
    history = HistoryWriter(out_dir, _columns(scene))
    if resume:
        checkpoint = read_checkpoint(out_dir)
        if checkpoint is None:
            raise InputError("--resume", str(out_dir), "no checkpoint found in that folder")
        arrays, meta = checkpoint
        first = int(meta["step"])
        u = arrays["block_displacement"]
        state = _state_from_arrays(arrays, state)
        model.restore_solvers(arrays)  # the same preconditioners: the same iterates
        time_old = float(meta["time"])
        values_old = np.array([np.nan if v is None else v for v in meta["values"]], dtype=float)
        wear_volume = float(meta.get("wear_volume", 0.0))
        if "trend_increment" in arrays:
            segment = tuple(meta["trend_segment"])
            trend = Trend(arrays["trend_increment"], meta["trend_dt"], segment)
        series.truncate_after(first)
        history.truncate_after(first)
        if (out_dir / "counterface" / "results.pvd").exists():
            track = SeriesWriter(out_dir / "counterface", np.zeros((0, 3)), [], "quad")
            track.truncate_after(first)
    summary = RunSummary(out_dir, first, [], [], 0.0, setup_seconds, model.solver_kind)
    every = scene.output.every
    try:
        with _sigterm_as_interrupt():
            for step in steps[first:]:
                t_step = _time.perf_counter()
                # fields and checkpoints every ``output.every`` steps and at the last; the
                # steps between need the displacement on the contact DOFs only
                output = step.number % every == 0 or step.number == len(steps)
                result = stepper.step(u, time_old, values_old, step, state, trend, output)
                u, state, trend = result.displacement, result.state, result.trend
                time_old, values_old = step.time, step.values
                wear_volume += result.wear_volume_increment
                if write and output:
                    series.write_step(step.number, step.time, point_fields(model, result))
                    if state.counterface_keys is not None:
                        _write_counterface(out_dir, model, state, step, stepper, compression)
                row = {"step": step.number, "time": step.time, **resultants(model, result)}
                row.update(
                    newton_iterations=result.iterations,
                    residual=result.residuals[-1],
                    wall_s=_time.perf_counter() - t_step,
                )
                if scene.wear_law is not None:
                    row.update(
                        wear_volume=wear_volume,
                        max_wear_depth=float(np.max(state.wear)),
                        dissipated_energy=float(state.dissipation @ contact.areas),
                    )
                # durable (fsynced) with each checkpoint: the steps after the last one are
                # recomputed on resume anyway
                history.append(row, sync=output)
                if output:
                    values = [None if np.isnan(v) else float(v) for v in step.values]
                    write_checkpoint(
                        out_dir,
                        {
                            "block_displacement": u,
                            **_state_arrays(state),
                            **_trend_arrays(trend),
                            **model.solver_arrays(),
                        },
                        {
                            **_trend_meta(trend),
                            "step": step.number,
                            "time": step.time,
                            "values": values,
                            "wear_volume": wear_volume,
                        },
                    )
                summary.steps = step.number
                summary.ever_touched |= row["n_contact"] > 0
                summary.newton_iterations.append(result.iterations)
                summary.residual_histories.append(result.residuals)
                if progress is not None:
                    progress.update(step.number, step.time, result.iterations, result.residuals[-1])
    except KeyboardInterrupt:
        summary.interrupted = True
        raise
    except ConvergenceError as err:
        raise ConvergenceError(
            f"{err}; results up to step {summary.steps} kept in {out_dir}"
        ) from None
    finally:
        summary.wall_seconds = _time.perf_counter() - wall_start
    if not summary.ever_touched and summary.steps > first:
        notify(
            "the block never touched the plane: no contact force at any step (check "
            "plane.point, plane.normal and the loads)"
        )
    return summary


def _write_counterface(out_dir, model, state, step, stepper, compression="zlib"):
    """The counterface's wear track as its own series, ``DIR/counterface/``."""
    points, cells, kind, depth = counterface_mesh(
        model, state, step.time, stepper.counterface_spacing
    )
    if len(cells) == 0:
        return
    writer = SeriesWriter(out_dir / "counterface", points, cells, kind, compression)
    writer.write_step(step.number, step.time, {"counterface_wear_depth": depth})


def summary_dict(summary):
    """A JSON-friendly summary."""
    d = asdict(summary)
    d["out_dir"] = str(summary.out_dir)
    return d
