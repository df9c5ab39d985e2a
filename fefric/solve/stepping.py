"""One load step: Newton (inside augmented-Lagrangian updates), wear, step cutting.

A step starts Newton from the linear extrapolation of the last step's increment (within
one load segment; steady sliding then starts near its solution), else from the last
solution. Each attempt returns an :class:`Attempt`: converged, or why not (Newton did
not converge, or the explicit wear increment is above ``solver.max_wear_increment``); a
failed attempt halves the increment, up to ``solver.max_cuts`` times.
"""

from dataclasses import dataclass, replace

import numpy as np

from ..contact.counterface import deposit, sample
from ..contact.wear import wear_increment, wear_stiffness
from ..errors import ConvergenceError
from ..fem.constraints import LoadMode
from .newton import NewtonResult, newton

__all__ = ["Attempt", "ContactAtStep", "StepOptions", "StepResult", "StepSolver", "Trend"]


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
    """Where a (sub-)step ends: its time, the loaded boundary's values and the
    counterface's angle."""

    time: float
    values: np.ndarray
    angle: float = 0.0

    def halfway(self, start):
        """The point halfway from ``start`` (a step cut in half)."""
        return LoadPoint(
            0.5 * (start.time + self.time),
            0.5 * (start.values + self.values),
            0.5 * (start.angle + self.angle),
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


class ContactAtStep:
    """The contact laws of the contact nodes at one load (time, prescribed displacement
    of the contact DOFs, committed state, the counterface's angle), in the form
    :func:`fefric.solve.newton.newton` uses: ``evaluate``, ``linearize`` and ``tractions``
    of u_c (nc, dim)."""

    def __init__(self, contact, prescribed, time, state, angle=0.0):
        self.contact = contact
        self.prescribed = prescribed  # (nc, dim) prescribed part of the contact DOFs
        self.time = time
        self.state = state
        self.angle = angle
        self.tractions = contact.tractions

    def evaluate(self, uc):
        """(forces, response); NaN forces where the return map has no solution."""
        try:
            return self.contact.response(uc + self.prescribed, self.time, self.state, self.angle)
        except FloatingPointError:
            return np.full_like(uc, np.nan), None

    def linearize(self, uc, iterate):
        """(predicted forces, tangent blocks, linearization) at the traction iterate."""
        try:
            return self.contact.linearize(
                uc + self.prescribed, self.time, self.state, iterate, self.angle
            )
        except FloatingPointError:
            nan = np.full_like(uc, np.nan)
            return nan, np.full(uc.shape + uc.shape[-1:], np.nan), None


class StepSolver:
    """Solves the load steps of a model: Newton, augmentations, wear, cutting."""

    def __init__(
        self, model, settings, contact_settings, wear_law=None, on_message=None, options=None
    ):
        self.model = model
        self.options = options or StepOptions()
        self.settings = settings
        self.augmented = contact_settings.method == "augmented"
        self.penetration_tol = contact_settings.tolerance * model.block.h_contact
        self.max_augmentations = contact_settings.max_augmentations
        self.wear_law = wear_law
        self.on_message = on_message or (lambda text: None)
        c = model.node_to_plane
        self.wear_k = wear_stiffness(c.penalty_normal, model.E, model.block.h_contact)
        self.counterface_spacing = model.block.h_contact

    def split(self, modes, values):
        """(prescribed displacements, total forces) per component."""
        disp, force = np.zeros(self.model.dim), np.zeros(self.model.dim)
        for c, mode in enumerate(modes):
            if mode is LoadMode.DISPLACEMENT:
                disp[c] = values[c]
            elif mode is LoadMode.FORCE:
                force[c] = values[c]
        return disp, force

    def _attempt(self, start, point, modes, state, wear_factor, interior=True):
        """Newton at the :class:`LoadPoint` ``point`` from the displacement ``start`` and the
        committed ``state``; with the augmented Lagrangian, repeated with updated
        multipliers until the penetration is below the tolerance. ``interior``: see
        :meth:`step`."""
        model = self.model
        time = point.time
        mode_system = model.system_for(modes)
        system = mode_system.system
        disp, force = self.split(modes, point.values)
        load = system.reduced_load(disp, force)
        prescribed = system.prescribed_displacement(disp)[model.contact_dofs]
        z0 = system.restrict(start)
        tol, cap = self.settings.tolerance, self.settings.max_iterations
        iterations = 0
        for _ in range(self.max_augmentations if self.augmented else 1):
            contact = ContactAtStep(model.node_to_plane, prescribed, time, state, point.angle)
            result = newton(
                mode_system.path,
                contact,
                load,
                z0,
                tol,
                cap,
                interior,
                observer=self.options.observer,
                line_search=self.options.line_search,
            )
            iterations += result.iterations
            if not result.converged:
                return Attempt(False, iterations, "newton", result)
            z0 = result.z
            if not self.augmented:
                break
            gap = model.node_to_plane.gap(
                result.z[mode_system.contact_index] + prescribed, time, state
            )
            penetration = np.max(-gap, where=result.response.pressure > 0, initial=0.0)
            state = replace(state, multiplier=result.response.pressure.copy())
            if penetration <= self.penetration_tol:
                break
        else:
            self.on_message(
                f"augmented Lagrangian: penetration {penetration:.3g} > tolerance "
                f"{self.penetration_tol:.3g} after {self.max_augmentations} updates"
            )
        u = system.expand(result.z, disp)
        resp = result.response
        committed = model.node_to_plane.commit(
            u[model.contact_dofs], time, state, resp, point.angle
        )
        if self.augmented:
            committed = replace(committed, multiplier=resp.pressure.copy())
        attempt = Attempt(True, iterations, newton=result, displacement=u, state=committed)
        if self.wear_law is not None:
            self._wear(attempt, resp, wear_factor)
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
        offset = wear
        changes = {}
        if state.counterface_keys is not None:
            grid = (state.counterface_keys, state.counterface_depth)
            position = state.tangential_position
            grid = deposit(grid, position, counter * contact.areas, self.counterface_spacing)
            offset = wear + sample(grid, position, self.counterface_spacing)
            changes = {"counterface_keys": grid[0], "counterface_depth": grid[1]}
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
        end = LoadPoint(step.time, np.asarray(step.values, dtype=float), step.angle)
        # a released component ("free" now) starts from its current value: NaN either way
        values = np.where(np.isnan(end.values), np.nan, np.asarray(march.values, dtype=float))
        begin = LoadPoint(march.time, values, state.angle)
        todo = [end]
        segment = (step.segment, step.cycle)
        cuts, total_iterations, depth, volume = 0, 0, 0, 0.0
        while todo:
            point, start_state = todo[-1], state
            start = u
            if trend is not None and trend.segment == segment and trend.dt > 0:
                start = u + ((point.time - begin.time) / trend.dt) * trend.increment
            attempt = self._attempt(
                self._predict(start, state), point, step.modes, state, step.wear_factor, interior
            )
            total_iterations += attempt.iterations
            if not attempt.converged:
                depth += 1
                cuts += 1
                if depth > self.settings.max_cuts:
                    raise ConvergenceError(
                        f"step {step.number}: {attempt.describe()} after "
                        f"{self.settings.max_cuts} step cuts (t = {point.time:.6g})"
                    )
                self.on_message(f"step {step.number}: {attempt.describe()}; cutting the increment")
                todo.append(point.halfway(begin))
                continue
            # the trend is the increment without the accommodation of the wear increment
            # this (sub-)step started from: the next start adds its own (``_predict``), so
            # a wear increment that changes from step to step (a moving contact patch) is
            # neither extrapolated nor counted twice
            increment = self._predict(attempt.displacement - u, state, sign=-1.0)
            trend = Trend(increment, point.time - begin.time, segment)
            state = attempt.state
            u = attempt.displacement
            volume += attempt.volume
            begin = point
            todo.pop()
            depth = max(depth - 1, 0)
        result = attempt.newton
        return StepResult(
            u,
            result.forces,
            result.response,
            state,
            total_iterations,
            result.residuals,
            cuts,
            volume,
            trend,
            start_state,
        )
