"""Run a scene: load steps, outputs after every converged step, checkpoints, resume.

Each converged step is written (history.csv row; at output steps the VTU + PVD entry and
a checkpoint) before the next begins, so an interrupted or failed run keeps everything
computed so far, and ``resume`` continues from the last checkpoint with identical
results. :func:`run_scene` owns its results folder: it clears a new run's folder (after
the model is built, so a scene that cannot be meshed touches no file), writes the
validated scene as ``scene.toml``, and turns SIGTERM into an interrupt.
"""

import signal
import sys
import time as _time
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np
from threadpoolctl import ThreadpoolController

from .contact.nodes import ContactState
from .errors import ConvergenceError, InputError
from .fem.mesh import vtk_cells
from .io.output import (
    HistoryWriter,
    SeriesWriter,
    atomic_write,
    clear_results,
    read_checkpoint,
    write_checkpoint,
)
from .io.scene import scene_to_dict
from .io.toml_writer import dumps
from .solve.fields import counterface_mesh, point_fields, resultants
from .solve.model import build_model
from .solve.schedule import schedule
from .solve.stepping import StepSolver, Trend
from .validate import read_toml

__all__ = ["run_scene", "RunSummary", "HISTORY_COLUMNS", "WEAR_COLUMNS", "SCENE_FILE"]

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
#: the validated scene of a run, in its folder
SCENE_FILE = "scene.toml"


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


def run_scene(
    scene, out_dir, resume=False, progress=None, solver=None, write=True, *, blas_threads=1
):
    """Run ``scene``, writing into ``out_dir``.

    Parameters
    ----------
    scene : fefric.io.scene.Scene
    out_dir : path
    resume : continue from the checkpoint in ``out_dir`` (which must hold a run of the
        same scene)
    progress : a fefric.io.progress.Progress or None
    solver : "condensed" | "full" | "iterative" | "auto" (default: the scene's
        ``solver.linear``)
    write : write VTU files (the history is written every step, and checkpoints every
        ``output.every`` steps and at the last, whether or not VTU files are)
    blas_threads : threads of OpenBLAS during the run (None: leave them as they are).
        The contact Newton solves many small dense systems, for which one thread is
        fastest (BENCHMARKS.md); the command line uses the same default.

    Raises
    ------
    ConvergenceError
        With ``last_step`` (the last converged step) and ``out_dir`` set.
    KeyboardInterrupt
        On Ctrl-C or SIGTERM; the steps before are kept.
    """
    wall_start = _time.perf_counter()
    with _openblas_threads(blas_threads), _sigterm_as_interrupt():
        run = _Run(scene, Path(out_dir), progress, solver, write)
        if resume:
            run.restore()
        else:
            run.start()
        run.summary.setup_seconds = _time.perf_counter() - wall_start
        try:
            run.steps_from(run.first)
        finally:
            run.summary.wall_seconds = _time.perf_counter() - wall_start
    run.report_no_contact()
    return run.summary


def _openblas_threads(n):
    """Within the block, OpenBLAS (every copy loaded: numpy's, scipy's) runs ``n``
    threads; MKL (PARDISO) keeps its own. None: no change."""
    if n is None:
        return nullcontext()
    return ThreadpoolController().select(internal_api="openblas").limit(limits=int(n))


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


def _warn(text):
    print(f"fefric: warning: {text}", file=sys.stderr)


def _state_arrays(state):
    return {
        f.name: getattr(state, f.name) for f in fields(state) if getattr(state, f.name) is not None
    }


class _Run:
    """The state of a run between steps, and its named stages: start (a new run) or
    restore (a resume), then per step: step, write, checkpoint."""

    def __init__(self, scene, out_dir, progress, solver, write):
        self.scene, self.out_dir, self.progress, self.write_fields = scene, out_dir, progress, write
        self.model = build_model(scene, solver)
        message = progress.message if progress is not None else None
        self.notify = message or _warn
        self.stepper = StepSolver(
            self.model, scene.solver, scene.contact, scene.wear_law, on_message=message
        )
        self.steps = schedule(scene.loads, self.model.dim, scene.cycles)
        node_to_plane = self.model.node_to_plane
        self.state = ContactState.initial(
            node_to_plane.plane.tangential_position(node_to_plane.coordinates, 0.0),
            augmented=scene.contact.method == "augmented",
            wear=scene.wear_law is not None,
            counterface=scene.wear_law is not None and scene.wear_law.counterface_fraction > 0,
        )
        self.model.system_for(self.steps[0].modes)  # factorise before the clock of step 1
        self.u = np.zeros(self.model.block.ndof)
        self.time, self.values = 0.0, np.zeros(self.model.dim)
        self.first, self.wear_volume = 0, 0.0
        self.trend = None  # the last step's increment: the predictor of the next one
        self.summary = RunSummary(out_dir, 0, self.model.solver_kind)

    # --- start or restore ------------------------------------------------------------
    def _writers(self):
        cell_type, cells = vtk_cells(self.model.block)
        compression = self.scene.output.compression
        points = self.model.block.points
        self.series = SeriesWriter(self.out_dir, points, cells, cell_type, compression)
        columns = HISTORY_COLUMNS + (WEAR_COLUMNS if self.scene.wear_law is not None else ())
        self.history = HistoryWriter(self.out_dir, columns)

    def start(self):
        """A new run: the folder cleared of an earlier run's files, the scene saved."""
        self.out_dir.mkdir(parents=True, exist_ok=True)
        clear_results(self.out_dir)
        text = dumps(scene_to_dict(self.scene))
        atomic_write(self.out_dir / SCENE_FILE, lambda tmp: Path(tmp).write_text(text, "utf-8"))
        self._writers()
        self._report_initial_gap()

    def restore(self):
        """A resume: the state of the last checkpoint; later files are dropped."""
        checkpoint = read_checkpoint(self.out_dir)
        if checkpoint is None:
            raise InputError("--resume", str(self.out_dir), "has no checkpoint.json to resume from")
        saved = self.out_dir / SCENE_FILE
        if saved.exists() and read_toml(saved) != scene_to_dict(self.scene):
            raise InputError(
                "--resume",
                str(self.out_dir),
                f"was run with another scene ({saved}); resume with that scene or choose a "
                "new --out",
            )
        arrays, meta = checkpoint
        self.first = self.summary.steps = int(meta["step"])
        self.u = arrays["block_displacement"]
        self.state = replace(self.state, **{k: arrays[k] for k in _state_arrays(self.state)})
        self.model.restore_solvers(arrays)  # the same preconditioners: the same iterates
        self.time = float(meta["time"])
        self.values = np.array([np.nan if v is None else v for v in meta["values"]], dtype=float)
        self.wear_volume = float(meta.get("wear_volume", 0.0))
        if "trend_increment" in arrays:
            self.trend = Trend(
                arrays["trend_increment"], meta["trend_dt"], tuple(meta["trend_segment"])
            )
        self._writers()
        self.series.truncate_after(self.first)
        self.history.truncate_after(self.first)
        if (self.out_dir / "counterface" / "results.pvd").exists():
            track = SeriesWriter(self.out_dir / "counterface", np.zeros((0, 3)), [], "quad")
            track.truncate_after(self.first)

    def _report_initial_gap(self):
        """Say so when the block starts penetrating the plane or away from it."""
        node_to_plane = self.model.node_to_plane
        gap = node_to_plane.plane.gap(node_to_plane.coordinates, 0.0)
        h = self.model.block.h_contact
        if gap.min() < -1e-9 * h:
            self.notify(
                f"the block starts penetrating the plane by {-gap.min():.4g} "
                f"({np.count_nonzero(gap < 0)} contact nodes below it); the penalty pushes it "
                "out in the first step"
            )
        elif gap.min() > 1e-9 * h:
            self.notify(
                f"the block starts {gap.min():.4g} away from the plane (no initial contact)"
            )

    # --- the steps -------------------------------------------------------------------
    def steps_from(self, first):
        """Solve, write and checkpoint the steps after ``first``."""
        every = self.scene.output.every
        for step in self.steps[first:]:
            t_step = _time.perf_counter()
            # fields and checkpoints every ``output.every`` steps and at the last; the
            # steps between need the displacement on the contact DOFs only
            output = step.number % every == 0 or step.number == len(self.steps)
            result = self.step(step, output)
            if self.write_fields and output:
                self.write(step, result)
            row = self.history_row(step, result, _time.perf_counter() - t_step)
            # durable (fsynced) with each checkpoint: the steps after the last one are
            # recomputed on resume anyway
            self.history.append(row, sync=output)
            if output:
                self.checkpoint(step)
            self.summary.steps = step.number
            self.summary.ever_touched |= row["n_contact"] > 0
            self.summary.newton_iterations.append(result.iterations)
            self.summary.residual_histories.append(result.residuals)
            if self.progress is not None:
                self.progress.update(
                    step.number, step.time, result.iterations, result.residuals[-1]
                )

    def step(self, step, output):
        """Solve one load step from the last converged one, and commit it."""
        try:
            result = self.stepper.step(
                self.u, self.time, self.values, step, self.state, self.trend, output
            )
        except ConvergenceError as err:
            err.last_step, err.out_dir = self.summary.steps, self.out_dir
            raise
        self.u, self.state, self.trend = result.displacement, result.state, result.trend
        self.time, self.values = step.time, step.values
        self.wear_volume += result.wear_volume_increment
        return result

    def write(self, step, result):
        """The step's fields (and the counterface's wear track) as VTU files."""
        self.series.write_step(step.number, step.time, point_fields(self.model, result))
        if self.state.counterface_keys is None:
            return
        points, cells, kind, depth = counterface_mesh(
            self.model, self.state, step.time, self.stepper.counterface_spacing
        )
        if len(cells):
            track = SeriesWriter(
                self.out_dir / "counterface", points, cells, kind, self.scene.output.compression
            )
            track.write_step(step.number, step.time, {"counterface_wear_depth": depth})

    def history_row(self, step, result, wall_seconds):
        """The history.csv row of a converged step."""
        row = {"step": step.number, "time": step.time, **resultants(self.model, result)}
        row.update(
            newton_iterations=result.iterations,
            residual=result.residuals[-1],
            wall_s=wall_seconds,
        )
        if self.scene.wear_law is not None:
            row.update(
                wear_volume=self.wear_volume,
                max_wear_depth=float(np.max(self.state.wear)),
                dissipated_energy=float(self.state.dissipation @ self.model.node_to_plane.areas),
            )
        return row

    def checkpoint(self, step):
        """Everything a resume after ``step`` needs, written atomically."""
        arrays = {"block_displacement": self.u, **_state_arrays(self.state)}
        meta = {
            "step": step.number,
            "time": step.time,
            "values": [None if np.isnan(v) else float(v) for v in step.values],
            "wear_volume": self.wear_volume,
        }
        if self.trend is not None:
            arrays["trend_increment"] = self.trend.increment
            meta.update(trend_dt=self.trend.dt, trend_segment=self.trend.segment)
        write_checkpoint(self.out_dir, {**arrays, **self.model.solver_arrays()}, meta)

    def report_no_contact(self):
        """Say so when the block never touched the plane in this run's steps."""
        if not self.summary.ever_touched and self.summary.steps > self.first:
            self.notify(
                "the block never touched the plane: no contact force at any step (check "
                "plane.point, plane.normal and the loads)"
            )
