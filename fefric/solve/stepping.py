"""One load step: Newton (inside augmented-Lagrangian updates), wear, step cutting.

A step starts Newton from the linear extrapolation of the last step's increment (within
one load segment; steady sliding then starts near its solution), else from the last
solution. Each attempt returns an :class:`Attempt`: converged, or why not (Newton did
not converge, or the explicit wear increment is above ``solver.max_wear_increment``); a
failed attempt halves the increment, up to ``solver.max_cuts`` times.
"""

from dataclasses import dataclass, replace

import numpy as np

from ..contact.counterface import deposit, gap_offset
from ..contact.wear import wear_increment, wear_stiffness
from ..errors import ConvergenceError
from .equilibrium import Equilibrium, split_values
from .newton import NewtonResult

__all__ = ["Attempt", "LoadPoint", "StepOptions", "StepResult", "StepSolver", "Trend"]


@dataclass(frozen=True)
class StepOptions:
    """How a step is solved beyond the scene's settings (the defaults are the solver's).

    extrapolate : start Newton from the extrapolation of the last increment (:class:`Trend`);
        False: from the last solution
    line_search : let Newton shorten a step that changes no branch and lowers the residual
        by less than half (:func:`fefric.solve.newton.newton`); False: full steps only
    observer : called with each Newton iteration (:class:`fefric.solve.newton.Iteration`)
    """

    extrapolate: bool = True
    line_search: bool = True
    observer: object = None


@dataclass(frozen=True)
class LoadPoint:
    """Where a (sub-)step ends: its time, the loaded boundary's values, the
    counterface's angle and whether the contact has friction there (a step of a
    ``friction = false`` segment has not)."""

    time: float
    values: np.ndarray
    angle: float = 0.0
    friction: bool = True

    def halfway(self, start):
        """The point halfway from ``start`` (a step cut in half), in this point's step."""
        return LoadPoint(
            0.5 * (start.time + self.time),
            0.5 * (start.values + self.values),
            0.5 * (start.angle + self.angle),
            self.friction,
        )


@dataclass(frozen=True)
class Trend:
    """The displacement increment of the last converged (sub-)step, over ``dt``, in load
    segment ``segment`` (load segment, cycle): the next step in the same segment starts
    from its linear extrapolation."""

    increment: np.ndarray  # full (ndof,)
    dt: float
    segment: tuple  # (load segment, cycle)


@dataclass
class StepResult:
    """A converged step: full displacement, contact response, the committed state."""

    displacement: np.ndarray  # full (ndof,)
    forces: np.ndarray  # (nc, dim) contact forces on the block
    response: object
    state: object  # committed ContactState
    iterations: int  # Newton iterations (all sub-steps and augmentations)
    residuals: list  # residual history of the last Newton solve
    cuts: int
    wear_volume_increment: float = 0.0
    trend: Trend | None = None
    start: object = None  # the committed ContactState the last (sub-)step started from


@dataclass
class Attempt:
    """One attempt at a (sub-)step: converged, or the reason it failed."""

    converged: bool
    iterations: int
    reason: str = ""  # why not: "newton" or "wear"
    newton: NewtonResult | None = None
    displacement: np.ndarray | None = None  # full (ndof,)
    state: object = None  # the committed ContactState
    volume: float = 0.0  # worn volume of the step
    wear_ratio: float = 0.0  # the largest Δw k / p of the step

    def describe(self):
        """Why the attempt failed, for the user."""
        if self.reason == "wear":
            return f"wear increment {self.wear_ratio:.3g} above the limit"
        return "Newton did not converge"


class StepSolver:
    """Solves the load steps of a model: Newton, augmentations, wear, cutting."""

    def __init__(
        self, model, settings, contact_settings, wear_law=None, on_message=None, options=None
    ):
        self.model = model
        self.options = options or StepOptions()
        self.settings = settings
        self.wear_law = wear_law
        self.on_message = on_message or (lambda text: None)
        c = model.node_to_plane
        self.wear_k = wear_stiffness(c.penalty_normal, model.E, model.block.h_contact)
        self.counterface_spacing = model.block.h_contact
        self.equilibrium = Equilibrium(
            model, settings, contact_settings, self.options, self.on_message
        )

    def split(self, modes, values):
        """(prescribed displacements, total forces) per component
        (:func:`~fefric.solve.equilibrium.split_values`)."""
        return split_values(modes, values)

    def _attempt(self, start, point, modes, state, wear_factor, interior=True):
        """The equilibrium at the :class:`LoadPoint` ``point`` from the displacement
        ``start`` and the committed ``state`` (:class:`~fefric.solve.equilibrium.
        Equilibrium`), then its wear. ``interior``: see :meth:`step`."""
        solved = self.equilibrium.solve(start, point, modes, state, interior)
        if solved.state is None:
            return Attempt(False, solved.iterations, "newton", solved.newton)
        attempt = Attempt(
            True,
            solved.iterations,
            newton=solved.newton,
            displacement=solved.displacement,
            state=solved.state,
        )
        if self.wear_law is not None:
            self._wear(attempt, solved.newton.response, wear_factor)
        return attempt

    def _wear(self, attempt, resp, factor):
        """Add the explicit wear increment of a converged attempt to its gap offset, or
        mark the attempt failed (reason "wear") when the increment is above the limit.

        The block's share wears the block at its nodes; the counterface's share is
        deposited on the plane's grid at the nodes' plane coordinates and read back
        there, so the block meets the track it has worn (lagged by one step).
        """
        contact = self.model.node_to_plane
        state = attempt.state
        block, counter = wear_increment(
            contact.law, self.wear_law, resp.pressure, resp.slip_increment, factor
        )
        loaded = resp.pressure > 0.0
        if loaded.any():
            attempt.wear_ratio = float(
                np.max((block + counter)[loaded] * self.wear_k / resp.pressure[loaded])
            )
            if attempt.wear_ratio > self.settings.max_wear_increment:
                attempt.converged, attempt.reason = False, "wear"
                return
        wear = state.wear + block
        grid, changes = None, {}
        if state.counterface_keys is not None:
            grid = (state.counterface_keys, state.counterface_depth)
            position = state.tangential_position
            grid = deposit(grid, position, counter * contact.areas, self.counterface_spacing)
            changes = {"counterface_keys": grid[0], "counterface_depth": grid[1]}
        offset = gap_offset(wear, grid, state.tangential_position, self.counterface_spacing)
        attempt.volume = float((block + counter) @ contact.areas)
        increment = offset - state.gap_offset
        attempt.state = replace(
            state, wear=wear, gap_offset=offset, offset_increment=increment, **changes
        )

    def _predict(self, u, state, sign=1.0):
        """The start of a step: the last solution (or its extrapolation) ``u`` with the
        contact nodes moved along −n by the last wear increment, so that their gaps stay
        as they were. Under a dead load a worn face would otherwise start off the plane,
        with no contact stiffness to hold the block. ``sign=-1`` takes that shift out of
        an increment (see :meth:`step`)."""
        if state.offset_increment is None or not state.offset_increment.any():
            return u
        u = np.array(u, dtype=float, copy=True)
        shift = -state.offset_increment[:, None] * self.model.node_to_plane.plane.normal
        u[self.model.contact_dofs] += sign * shift
        return u

    def step(self, march, step, interior=True):
        """Advance from the converged state ``march`` (a :class:`~fefric.solve.march.
        MarchState`: its time, values, displacement u, contact state and trend) to ``step``.

        The trend (:class:`Trend`, from the last step's result) predicts the start of
        Newton in the same load segment: u + (Δt/Δt_last) Δu_last; without it, in a new
        segment or with ``options.extrapolate`` off, Newton starts from u. A failed attempt
        halves the increment, up to ``max_cuts`` times; sub-steps are solved and committed
        internally. Raises ConvergenceError when cutting fails.

        ``interior=False``: the displacement is needed on the contact DOFs only (a step
        whose fields are not written). The condensed path then skips the back-substitution
        of the interior DOFs, which keep the predicted start there; everything the next
        step, the history and the contact state use is exact.
        """
        u, state = march.displacement, march.contact
        trend = march.trend if self.options.extrapolate else None
        end = LoadPoint(step.time, np.asarray(step.values, dtype=float), step.angle, step.friction)
        # a released component ("free" now) starts from its current value: NaN either way
        values = np.where(np.isnan(end.values), np.nan, np.asarray(march.values, dtype=float))
        begin = LoadPoint(march.time, values, state.angle)
        todo = [end]
        segment = (step.segment, step.cycle)
        cuts, total_iterations, depth, volume = 0, 0, 0, 0.0
        while todo:
            point, start_state = todo[-1], state
            start = _extrapolated(u, trend, segment, point.time - begin.time)
            attempt = self._attempt(
                self._predict(start, state), point, step.modes, state, step.wear_factor, interior
            )
            total_iterations += attempt.iterations
            if not attempt.converged:
                depth, cuts = depth + 1, cuts + 1
                _check_cuts(step, attempt, depth, self.settings.max_cuts, point.time)
                self.on_message(f"step {step.number}: {attempt.describe()}; cutting the increment")
                todo.append(point.halfway(begin))
                continue
            # the trend is the increment without the accommodation of the wear increment
            # this (sub-)step started from: the next start adds its own (``_predict``), so
            # a wear increment that changes from step to step (a moving contact patch) is
            # neither extrapolated nor counted twice
            increment = self._predict(attempt.displacement - u, state, sign=-1.0)
            trend = Trend(increment, point.time - begin.time, segment)
            state, u, begin = attempt.state, attempt.displacement, point
            volume += attempt.volume
            todo.pop()
            depth = max(depth - 1, 0)
        newton = attempt.newton
        rest = (state, total_iterations, newton.residuals, cuts, volume, trend, start_state)
        return StepResult(u, newton.forces, newton.response, *rest)


def _extrapolated(u, trend, segment, dt):
    """The start of a (sub-)step of ``dt`` in ``segment``: u extrapolated along the
    trend of the same segment, else u."""
    if trend is not None and trend.segment == segment and trend.dt > 0:
        return u + (dt / trend.dt) * trend.increment
    return u


def _check_cuts(step, attempt, depth, max_cuts, time):
    """A ConvergenceError when the failed ``attempt`` is one cut more than allowed."""
    if depth > max_cuts:
        raise ConvergenceError(
            f"step {step.number}: {attempt.describe()} after {max_cuts} step cuts (t = {time:.6g})"
        )
