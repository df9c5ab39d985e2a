"""The stages of one run between its folder's checks and its end: start (a new run) or
restore (a resume, :mod:`fefric.run_resume`), then per load step: solve, write the
history row, the fields and a checkpoint.

Each converged step is written (its history.csv row first, then at output steps the VTU
+ PVD entry and a checkpoint) before the next begins. The run's Ctrl-C and SIGTERM take
effect at the checks (:func:`fefric.interrupts.check`) between steps and in the Newton
iterations, so never within a step's files.
"""

import sys
import time as _time
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np

from .contact.nodes import ContactState
from .errors import ConvergenceError
from .fem.mesh import vtk_cells
from .interrupts import check
from .io.contact_face import FACE_FOLDER, ContactFaceWriter
from .io.output import (
    HistoryWriter,
    SeriesWriter,
    atomic_write,
    clear_results,
    write_checkpoint,
)
from .io.scene import scene_to_dict
from .io.toml_writer import dumps
from .run_resume import (
    check_saved_scene,
    checked_checkpoint,
    damaged,
    drop_steps_after,
    remove_temporaries,
)
from .solve.fields import counterface_mesh, point_fields, resultants
from .solve.schedule import schedule
from .solve.stepping import StepSolver, Trend

__all__ = [
    "Run",
    "RunSummary",
    "HISTORY_COLUMNS",
    "WEAR_COLUMNS",
    "SCENE_FILE",
]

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
    first_step: int = 0  # the step a resumed run started after (0: a new run)
    total_steps: int = 0


def _warn(text):
    print(f"fefric: warning: {text}", file=sys.stderr)


def _state_arrays(state):
    return {
        f.name: getattr(state, f.name) for f in fields(state) if getattr(state, f.name) is not None
    }


class Run:
    """The state of a run between steps, and its named stages: start (a new run) or
    restore (a resume), then per step: step, write, checkpoint."""

    def __init__(self, scene, model, out_dir, progress, write):
        self.scene, self.out_dir, self.progress, self.write_fields = scene, out_dir, progress, write
        self.model = model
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
        self.summary = RunSummary(out_dir, 0, self.model.solver_kind, total_steps=len(self.steps))

    # --- start or restore ------------------------------------------------------------
    def _writers(self):
        cell_type, cells = vtk_cells(self.model.block)
        compression = self.scene.output.compression
        points = self.model.block.points
        self.series = SeriesWriter(self.out_dir, points, cells, cell_type, compression)
        try:
            self.face = ContactFaceWriter(self.out_dir, self.model.block, compression)
        except ET.ParseError as err:
            raise damaged(self.out_dir, f"{FACE_FOLDER}/results.pvd", err) from None
        columns = HISTORY_COLUMNS + (WEAR_COLUMNS if self.scene.wear_law is not None else ())
        self.history = HistoryWriter(self.out_dir, columns)

    def start(self):
        """A new run: the folder cleared of an earlier run's files, the scene saved."""
        clear_results(self.out_dir)
        text = dumps(scene_to_dict(self.scene))
        atomic_write(self.out_dir / SCENE_FILE, lambda tmp: Path(tmp).write_text(text, "utf-8"))
        self._writers()
        self._report_initial_gap()

    def restore(self):
        """A resume: the state of the last checkpoint; later files are dropped, and the
        temporary files of a killed run (:mod:`fefric.run_resume`)."""
        check_saved_scene(self.out_dir, self.out_dir / SCENE_FILE, self.scene)
        expected = {"block_displacement": self.u.shape}
        expected.update({k: np.shape(v) for k, v in _state_arrays(self.state).items()})
        arrays, meta = checked_checkpoint(self.out_dir, len(self.steps), expected)
        self.first = self.summary.steps = self.summary.first_step = int(meta["step"])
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
        remove_temporaries(self.out_dir)
        try:
            self._writers()
        except ET.ParseError as err:
            raise damaged(self.out_dir, "results.pvd", err) from None
        except ValueError as err:  # the header of history.csv
            raise damaged(self.out_dir, "history.csv", err) from None
        drop_steps_after(self.out_dir, self.history, self.series, self.first)
        self.face.truncate_after(self.first)

    def announce(self):
        """Say where the results go (to the progress display, when there is one)."""
        total = len(self.steps)
        if self.progress is None or self.first == total:  # complete: the caller says so
            return
        if self.first:
            text = f"resuming {self.out_dir} after step {self.first} of {total}"
        else:
            text = f"writing {total} steps to {self.out_dir}"
        self.progress.message(f"fefric: {text}")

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
            check()
            t_step = _time.perf_counter()
            # fields and checkpoints every ``output.every`` steps and at the last; the
            # steps between need the displacement on the contact DOFs only
            output = step.number % every == 0 or step.number == len(self.steps)
            result = self.step(step, output)
            row = self.history_row(step, result, _time.perf_counter() - t_step)
            # the row first: a kill between the files leaves no VTU without its row.
            # Durable (fsynced) with each checkpoint: the steps after the last one are
            # recomputed on resume anyway
            self.history.append(row, sync=output)
            if self.write_fields and output:
                self.write(step, result)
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
        except (FloatingPointError, RuntimeWarning) as err:
            raise ConvergenceError(
                f"step {step.number}: the solution left the floating-point range ({err}); "
                "check the magnitudes of the loads, the modulus and the penalties",
                self.summary.steps,
                self.out_dir,
            ) from None
        self.u, self.state, self.trend = result.displacement, result.state, result.trend
        self.time, self.values = step.time, step.values
        self.wear_volume += result.wear_volume_increment
        return result

    def write(self, step, result):
        """The step's fields, on the block and on its contact face, and the counterface's
        wear track, as VTU files."""
        fields = point_fields(self.model, result)
        self.series.write_step(step.number, step.time, fields)
        self.face.write_step(step.number, step.time, fields)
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
