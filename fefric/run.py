"""Run a scene: load steps, outputs after every converged step, checkpoints, resume.

Each converged step is written (its history.csv row first, then at output steps the VTU
+ PVD entry and a checkpoint) before the next begins, so an interrupted or failed run
keeps everything computed so far, the folder lists only steps that are in history.csv,
and ``resume`` continues from the last checkpoint with identical results. A Ctrl-C or
SIGTERM that arrives while a step is written takes effect once its files are complete.

:func:`run_scene` owns its results folder (:mod:`fefric.io.folder`): it holds a lock on
it for the whole run, replaces only a run of the same scene unless told to overwrite,
clears a new run's folder (after the model is built, so a scene that cannot be meshed
touches no file), writes the validated scene as ``scene.toml``, and removes the
temporary files a killed run left. Damaged files of a folder to resume are reported as
one :class:`~fefric.errors.InputError` naming the file.
"""

import json
import signal
import sys
import time as _time
import xml.etree.ElementTree as ET
import zipfile
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np
from threadpoolctl import ThreadpoolController

from .contact.nodes import ContactState
from .errors import ConvergenceError, InputError
from .fem.mesh import vtk_cells
from .io.folder import check_owner, folder_lock, make_folder
from .io.output import (
    CHECKPOINT_NAME,
    HistoryWriter,
    SeriesWriter,
    atomic_write,
    clear_results,
    last_history_step,
    read_checkpoint,
    remove_stale_temporaries,
    write_checkpoint,
)
from .io.scene import saved_scene_matches, scene_to_dict
from .io.toml_writer import dumps
from .solve.fields import counterface_mesh, point_fields, resultants
from .solve.model import build_model
from .solve.schedule import schedule
from .solve.stepping import StepSolver, Trend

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
    first_step: int = 0  # the step a resumed run started after (0: a new run)
    total_steps: int = 0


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
    with _openblas_threads(blas_threads), _sigterm_as_interrupt():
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
                run = _Run(scene, out_dir, progress, solver, write)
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


@contextmanager
def _interrupts_deferred():
    """Within the block, Ctrl-C and SIGTERM wait: they take effect (KeyboardInterrupt)
    when it ends, so that a step's files are written whole."""
    pending = []

    def hold(signum, frame):
        pending.append(signum)

    try:
        previous = {s: signal.signal(s, hold) for s in (signal.SIGINT, signal.SIGTERM)}
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
    if pending:
        raise KeyboardInterrupt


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
        self.summary = RunSummary(out_dir, 0, self.model.solver_kind, total_steps=len(self.steps))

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
        clear_results(self.out_dir)
        text = dumps(scene_to_dict(self.scene))
        atomic_write(self.out_dir / SCENE_FILE, lambda tmp: Path(tmp).write_text(text, "utf-8"))
        self._writers()
        self._report_initial_gap()

    def _damaged(self, name, reason):
        return InputError(
            "--resume",
            str(self.out_dir),
            f"its {name} is damaged ({reason}); it cannot be resumed (run the scene again "
            "with --overwrite)",
        )

    def restore(self):
        """A resume: the state of the last checkpoint; later files are dropped, and the
        temporary files of a killed run."""
        saved = self.out_dir / SCENE_FILE
        if saved.exists() and not saved_scene_matches(saved, self.scene):
            raise InputError(
                "--resume",
                str(self.out_dir),
                f"was run with another scene ({saved}); resume with that scene (or without "
                "a scene file) or choose a new --out",
            )
        arrays, meta = self._read_checkpoint()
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
        for folder in (self.out_dir, self.out_dir / "counterface"):
            if folder.is_dir():
                remove_stale_temporaries(folder)
        try:
            self._writers()
        except ET.ParseError as err:
            raise self._damaged("results.pvd", err) from None
        except ValueError as err:  # the header of history.csv
            raise self._damaged("history.csv", err) from None
        try:
            self.history.truncate_after(self.first)
        except (ValueError, IndexError) as err:
            raise self._damaged("history.csv", err) from None
        self.series.truncate_after(self.first)
        if (self.out_dir / "counterface" / "results.pvd").exists():
            try:
                track = SeriesWriter(self.out_dir / "counterface", np.zeros((0, 3)), [], "quad")
            except ET.ParseError as err:
                raise self._damaged("counterface/results.pvd", err) from None
            track.truncate_after(self.first)

    def _read_checkpoint(self):
        """The checkpoint's (arrays, meta), checked against this run (InputError if it
        is missing, unreadable, or not of this scene's steps and arrays)."""
        index = self.out_dir / CHECKPOINT_NAME
        if not index.exists():
            raise InputError("--resume", str(self.out_dir), "has no checkpoint.json to resume from")
        try:
            content = json.loads(index.read_text(encoding="utf-8"))
            arrays_name, _ = str(content["arrays"]), content["meta"]["step"]
        except (OSError, ValueError, KeyError, TypeError) as err:
            raise self._damaged(CHECKPOINT_NAME, f"{type(err).__name__}: {err}") from None
        try:
            checkpoint = read_checkpoint(self.out_dir)
        except (OSError, ValueError, KeyError, TypeError, zipfile.BadZipFile, EOFError) as err:
            reason = err.strerror if isinstance(err, OSError) and err.strerror else err
            raise self._damaged(str(arrays_name), f"{type(err).__name__}: {reason}") from None
        arrays, meta = checkpoint
        try:
            step = meta["step"]
            if not (isinstance(step, int) and 1 <= step <= len(self.steps)):
                raise ValueError(f"step {step!r} is not a step of this scene, 1..{len(self.steps)}")
            expected = {"block_displacement": self.u.shape}
            expected.update({k: np.shape(v) for k, v in _state_arrays(self.state).items()})
            for name, shape in expected.items():
                if name not in arrays:
                    raise ValueError(f"it has no array {name!r}")
                got = np.shape(arrays[name])
                # the counterface's wear grid grows with the track; the rest is per node
                growing = name.startswith("counterface_")
                if got != shape and not (growing and got[1:] == shape[1:]):
                    raise ValueError(f"{name} has shape {got}, not {shape}")
            float(meta["time"]), list(meta["values"])
        except (ValueError, KeyError, TypeError) as err:
            raise self._damaged("checkpoint.json", err) from None
        history_end = last_history_step(self.out_dir)
        if history_end is None or history_end < step:
            raise self._damaged(
                "history.csv", f"its rows end at step {history_end}, before the checkpoint's {step}"
            )
        return arrays, meta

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
            t_step = _time.perf_counter()
            # fields and checkpoints every ``output.every`` steps and at the last; the
            # steps between need the displacement on the contact DOFs only
            output = step.number % every == 0 or step.number == len(self.steps)
            result = self.step(step, output)
            row = self.history_row(step, result, _time.perf_counter() - t_step)
            with _interrupts_deferred():
                # the row first: a kill between the files leaves no VTU without its row.
                # Durable (fsynced) with each checkpoint: the steps after the last one
                # are recomputed on resume anyway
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
