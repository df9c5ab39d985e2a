"""One load step: Newton (inside augmented-Lagrangian updates), wear, step cutting."""

from dataclasses import dataclass, replace

import numpy as np

from ..contact.counterface import deposit, sample
from ..contact.return_map import SLIP, STICK
from ..contact.wear import wear_increment, wear_stiffness
from ..errors import ConvergenceError

__all__ = ["StepResult", "StepSolver", "Trend"]


@dataclass(frozen=True)
class Trend:
    """The displacement increment of the last converged (sub-)step, over ``dt``, in load
    segment ``segment``: the next step in the same segment starts from its linear
    extrapolation (steady sliding then starts near its solution); ``segment`` is the
    step's (load segment, cycle). ``values_increment`` (the loaded boundary's values,
    0 where free) tells a new segment that reverses the load."""

    increment: np.ndarray  # full (ndof,)
    dt: float
    segment: tuple  # (load segment, cycle)
    values_increment: np.ndarray | None = None  # (dim,)

    def reversed_by(self, values_increment):
        """True if a new segment's increment of the values points against this one."""
        if self.values_increment is None:
            return False
        return float(np.nan_to_num(values_increment) @ self.values_increment) < 0.0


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


#: Residual norms the first Newton attempt of a step may exceed once (non-monotone
#: line search, ``fefric.solve.newton._line_search``).
_FIRST_MEMORY = 4


class _Rejected(Exception):
    """A converged sub-step whose explicit wear increment is too large."""


class StepSolver:
    """Solves the load steps of a model: Newton, augmentations, wear, cutting."""

    def __init__(self, model, settings, contact_settings, wear_law=None, on_message=None):
        self.model = model
        self.settings = settings
        self.augmented = contact_settings.method == "augmented"
        self.penetration_tol = contact_settings.tolerance * model.block.h_contact
        self.max_augmentations = contact_settings.max_augmentations
        self.wear_law = wear_law
        self.on_message = on_message or (lambda text: None)
        c = model.contact
        self.wear_k = wear_stiffness(c.penalty_normal, model.E, model.block.h_contact)
        self.counterface_spacing = model.block.h_contact

    def _split(self, modes, values):
        """(prescribed displacements, total forces) per component."""
        disp, force = np.zeros(self.model.dim), np.zeros(self.model.dim)
        for c, mode in enumerate(modes):
            if mode == "displacement":
                disp[c] = values[c]
            elif mode == "force":
                force[c] = values[c]
        return disp, force

    def _solve(
        self,
        u_old,
        time,
        values,
        modes,
        state,
        wear_factor,
        start=None,
        turning=False,
        interior=True,
    ):
        """Newton at (time, values) from the committed ``state``; None if it fails.
        ``start``: the predicted displacement (default: ``u_old``); ``interior``: see
        :meth:`step`."""
        model = self.model
        seg = model.system_for(modes)
        system = seg.system
        disp, force = self._split(modes, values)
        load = system.reduced_load(disp, force)
        contact_up = system.prescribed_displacement(disp)[model.contact_dofs]
        z0 = system.restrict(self._predict(u_old if start is None else start, state))
        iterations = 0
        for _ in range(self.max_augmentations if self.augmented else 1):
            result, its = self._newton(seg, load, contact_up, time, state, z0, turning, interior)
            iterations += its
            if result is None:
                return None, iterations
            z0 = result.z
            if not self.augmented:
                break
            gap = model.contact.gap(result.z[seg.contact_index] + contact_up, time, state)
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
        committed = model.contact.commit(u[model.contact_dofs], time, state, resp)
        if self.augmented:
            committed = replace(committed, multiplier=resp.pressure.copy())
        volume = 0.0
        if self.wear_law is not None:
            committed, volume = self._wear(committed, resp, wear_factor)
        return (result, u, committed, volume), iterations

    def _newton(self, seg, load, contact_up, time, state, z0, turning=False, interior=True):
        """Newton at one load; when it is slow, branch prediction and continuation.

        Newton starts from the predicted displacement, with a non-monotone line search.
        At the first step of a load segment that reverses the load (``turning``) it
        starts on the predicted branches (item 1) when the probe finds reversing nodes.
        When it fails with friction:

        1. Branch prediction. At the start of a step a node that slipped sits exactly on
           the limit surface and takes the slip tangent, which is right when it goes on
           slipping and wrong when the load reverses it (the slip tangent lets it slide
           back freely). One Newton iteration probes the motion; nodes it moves against
           their last slip direction start on the stick branch instead (repeated while
           the probe finds more such nodes), and Newton starts again.
        2. Continuation in the tangential penalty. A stiff elastic-slip penalty makes
           the stick/slip switch nearly a jump; the step is then solved with the penalty
           divided by 100, 100², ... (down to E/h), each solution starting the next,
           stiffer solve (with its elastic slip rescaled), up to the true penalty.
        3. Failing both, the step fails (and is cut).

        Only the starting point and the first tangents change, never the equations of
        the result. Returns (NewtonResult or None, iterations).
        """
        tol, cap = self.settings.tolerance, self.settings.max_iterations
        contact = self.model.contact

        def solve(contact_law, start, state, max_iter=cap, memory=1):
            def evaluate(uc):
                try:
                    return contact_law.evaluate(uc + contact_up, time, state)
                except FloatingPointError:  # a return map without a solution: give up
                    nan = np.full_like(uc, np.nan)
                    return nan, np.zeros(uc.shape + uc.shape[-1:]), None

            return seg.newton.solve(
                load, evaluate, start, tol, max_iter, memory=memory, interior=interior
            )

        iterations, predicted = 0, None
        if turning:  # the load reverses: predict the branches, and continue on them
            predicted = self._predict_branches(solve, seg, contact_up, time, state, z0)
        if predicted is not None:
            iterations += predicted[1]
            result = solve(contact, z0, predicted[0], max_iter=min(cap, 12))
            iterations += result.iterations
            if result.converged:
                return result, iterations
            result, more = self._continuation(solve, seg, contact_up, predicted[0], z0)
            iterations += more
            if result is not None:
                return result, iterations
        # the first attempt lets one full step raise the residual (non-monotone search);
        # the fallbacks below keep the monotone one
        result = solve(contact, z0, state, memory=_FIRST_MEMORY)
        iterations += result.iterations
        if result.converged or contact.law is None:
            return (result if result.converged else None), iterations
        if not turning:
            predicted = self._predict_branches(solve, seg, contact_up, time, state, z0)
            if predicted is not None:
                iterations += predicted[1]
                result = solve(contact, z0, predicted[0])
                iterations += result.iterations
                if result.converged:
                    return result, iterations
        predicted = state if predicted is None else predicted[0]
        result, more = self._continuation(solve, seg, contact_up, predicted, z0)
        return result, iterations + more

    def _predict_branches(self, solve, seg, contact_up, time, state, z0):
        """(state with the reversing nodes set to stick, probe iterations), or None when
        no slipping node reverses (see :meth:`_newton`, item 1)."""
        if self.model.contact.law is None or not np.any(state.status == SLIP):
            return None
        predicted, iterations = state, 0
        for _ in range(4):  # probe until no further node is predicted to reverse
            probe = solve(self.model.contact, z0, predicted, max_iter=1)
            iterations += probe.iterations
            found = self._reversing(probe.z[seg.contact_index] + contact_up, time, predicted)
            if found is None:
                break
            predicted = found
        return None if predicted is state else (predicted, iterations)

    def _continuation(self, solve, seg, contact_up, state, z0):
        """The step by continuation in the tangential penalty (see :meth:`_newton`);
        (NewtonResult or None, iterations)."""
        contact = self.model.contact
        floor = self.model.E / self.model.block.h_contact
        levels = []
        penalty = contact.penalty_tangential / 100.0
        while penalty >= floor:
            levels.insert(0, penalty)
            penalty /= 100.0
        if not levels:
            return None, 0
        start, previous, iterations = z0, None, 0
        for penalty in [*levels, contact.penalty_tangential]:
            if previous is not None:
                start = self._rescale_elastic_slip(seg, previous, contact_up, state, penalty)
            result = solve(replace(contact, penalty_tangential=penalty), start, state)
            iterations += result.iterations
            if not result.converged:
                return None, iterations
            previous = (result, penalty)
        return result, iterations

    def _rescale_elastic_slip(self, seg, previous, contact_up, state, penalty):
        """The start of a stiffer solve from the solution at a softer penalty.

        The elastic part of each contact node's slip, (T − T_n)/ε, shrinks to that of
        the new penalty while its irreversible part stays: the tractions of the start
        are those of the softer solution, stick nodes trial inside and slip nodes
        outside the limit surface, so the stiffer Newton starts on the right branches.
        """
        result, soft = previous
        z = np.array(result.z, dtype=float, copy=True)
        closed = result.response.pressure > 0.0
        elastic = (result.response.traction - state.traction) * (1.0 / soft - 1.0 / penalty)
        shift = np.where(closed[:, None], elastic, 0.0) @ self.model.contact.plane.tangents
        z[seg.contact_index] -= shift
        return z

    def _reversing(self, displacement, time, state):
        """The state with the nodes that a predicted motion reverses set to stick (their
        first tangent then is the stick one), or None if no node reverses."""
        contact = self.model.contact
        slipping = state.status == SLIP
        if not slipping.any():
            return None
        increment = contact.slip_increment(displacement, time, state)
        traction = state.traction
        if traction.shape[1] == 1:
            direction = np.sign(traction)
        else:
            alpha = np.arctan2(traction[:, 1], traction[:, 0])
            beta = contact.law.slip_direction(alpha)
            direction = np.stack([np.cos(beta), np.sin(beta)], axis=1)
        reverse = slipping & (np.sum(increment * direction, axis=1) < 0.0)
        if not reverse.any():
            return None
        return replace(state, status=np.where(reverse, STICK, state.status))

    def _wear(self, state, resp, factor):
        """Add the explicit wear increment of a converged step to the gap offset.

        The block's share wears the block at its nodes; the counterface's share is
        deposited on the plane's grid at the nodes' plane coordinates and read back
        there, so the block meets the track it has worn (lagged by one step).
        """
        contact = self.model.contact
        block, counter = wear_increment(
            contact.law, self.wear_law, resp.pressure, resp.slip_increment, factor
        )
        loaded = resp.pressure > 0.0
        if loaded.any():
            ratio = np.max((block + counter)[loaded] * self.wear_k / resp.pressure[loaded])
            if ratio > self.settings.max_wear_increment:
                raise _Rejected(ratio)
        wear = state.wear + block
        offset = wear
        changes = {}
        if state.counterface_keys is not None:
            grid = (state.counterface_keys, state.counterface_depth)
            position = state.tangential_position
            grid = deposit(grid, position, counter * contact.areas, self.counterface_spacing)
            offset = wear + sample(grid, position, self.counterface_spacing)
            changes = {"counterface_keys": grid[0], "counterface_depth": grid[1]}
        volume = float((block + counter) @ contact.areas)
        increment = offset - state.gap_offset
        state = replace(state, wear=wear, gap_offset=offset, offset_increment=increment, **changes)
        return state, volume

    def _predict(self, u, state, sign=1.0):
        """The start of a step: the last solution (or its extrapolation) ``u`` with the
        contact nodes moved along −n by the last wear increment, so that their gaps stay
        as they were. Under a dead load a worn face would otherwise start off the plane,
        with no contact stiffness to hold the block. ``sign=-1`` takes that shift out of
        an increment (see :meth:`step`)."""
        if state.offset_increment is None or not state.offset_increment.any():
            return u
        u = np.array(u, dtype=float, copy=True)
        shift = -state.offset_increment[:, None] * self.model.contact.plane.normal
        u[self.model.contact_dofs] += sign * shift
        return u

    def step(self, u, time_old, values_old, step, state, trend=None, interior=True):
        """Advance from the converged (time_old, values_old, u, state) to ``step``.

        ``trend`` (:class:`Trend`, from the last step's result) predicts the start of
        Newton in the same load segment: u + (Δt/Δt_last) Δu_last; without it, or in a new
        segment, Newton starts from u. On failure (Newton, or a wear increment above
        ``solver.max_wear_increment``) the increment is halved, up to ``max_cuts`` times;
        sub-steps are solved and committed internally. Raises ConvergenceError when cutting fails.

        ``interior=False``: the displacement is needed on the contact DOFs only (a step
        whose fields are not written). The condensed solver then skips the back-substitution
        of the interior DOFs, which keep the predicted start there; everything the next
        step, the history and the contact state use is exact.
        """
        todo = [(step.time, np.asarray(step.values, dtype=float))]
        t0, v0 = time_old, np.asarray(values_old, dtype=float)
        # a released component ("free" now) starts from its current value: NaN either way
        v0 = np.where(np.isnan(todo[0][1]), np.nan, v0)
        cuts, total_iterations, depth, volume = 0, 0, 0, 0.0
        while todo:
            t1, v1 = todo[-1]
            starts, turning = [None], False
            if trend is not None and trend.segment == (step.segment, step.cycle) and trend.dt > 0:
                # the extrapolation first; from u if it started Newton on wrong branches
                starts.insert(0, u + ((t1 - t0) / trend.dt) * trend.increment)
            elif trend is not None:
                turning = trend.reversed_by(v1 - v0)
            iterations = 0
            for start in starts:
                try:
                    solved, its = self._solve(
                        u, t1, v1, step.modes, state, step.wear_factor, start, turning, interior
                    )
                    reason = "Newton did not converge"
                except _Rejected as err:
                    solved, its = None, 0
                    reason = f"wear increment {err.args[0]:.3g} above the limit"
                iterations += its
                if solved is not None or reason != "Newton did not converge":
                    break
            total_iterations += iterations
            if solved is None:
                depth += 1
                cuts += 1
                if depth > self.settings.max_cuts:
                    raise ConvergenceError(
                        f"step {step.number}: {reason} after {self.settings.max_cuts} "
                        f"step cuts (t = {t1:.6g})"
                    )
                self.on_message(f"step {step.number}: {reason}; cutting the increment")
                todo.append((0.5 * (t0 + t1), 0.5 * (v0 + v1)))
                continue
            result, u_new, committed, dv = solved
            # the trend is the increment without the accommodation of the wear increment
            # this (sub-)step started from: the next start adds its own (``_predict``), so
            # a wear increment that changes from step to step (a moving contact patch) is
            # neither extrapolated nor counted twice
            increment = self._predict(u_new - u, state, sign=-1.0)
            trend = Trend(increment, t1 - t0, (step.segment, step.cycle), np.nan_to_num(v1 - v0))
            state = committed
            u = u_new
            volume += dv
            t0, v0 = t1, v1
            todo.pop()
            depth = max(depth - 1, 0)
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
        )
