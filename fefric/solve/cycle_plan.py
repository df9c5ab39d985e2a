"""The plan of a scene with ``[cycles]``: the steps of its computed cycles, chosen as the
march goes, and what each computed cycle does to the wear profile.

The segments before ``cycles.first`` run once; the segments from it to the last form a
cycle. With a fixed factor k (``cycles.accelerate``) ⌈count / k⌉ cycles are computed and
each one's wear stands for k cycles (the last for what is left). With a ``tolerance`` the
computed cycles are plain cycles or the two cycles of a jump (:mod:`fefric.solve.
cycle_jumps`), and :meth:`CyclePlan.after_step` decides after each cycle what the next
one is. Steps are numbered from 1 and timed as computed, one period per computed cycle;
the cycles they stand for are :attr:`CycleState.represented` (the history's ``cycles``).
"""

import math
from dataclasses import replace

import numpy as np

from ..errors import ConvergenceError
from ..validate import MAX_STEPS
from . import cycle_jumps as jumps
from . import wear_surrogate as surrogate
from .cycle_state import (
    FIRST,
    PLAIN,
    SECOND,
    CycleState,
    profile_of,
    profile_volume,
    reset,
    with_profile,
)
from .schedule import computed_cycle_factors, segment_steps
from .wear_sensitivity import step_response

__all__ = ["CyclePlan", "is_steady"]

#: the share of the tolerance the integration of a jump's F̃ may use
INNER_SHARE = 0.1


def is_steady(increment, areas, tolerance):
    """Whether the gap-offset increment of a cycle (nc,) is the same at every node that
    wore, within ``tolerance`` of its area-weighted mean: the steady state of the wear, in
    which the block only approaches the plane (the pressure no longer changes)."""
    worn = increment > 0.0
    if not worn.any():
        return False
    mean = float(increment[worn] @ areas[worn] / areas[worn].sum())
    return bool(np.max(np.abs(increment[worn] - mean)) <= tolerance * mean)


class CyclePlan:
    """The steps of a scene with ``[cycles]`` (see the module docstring)."""

    def __init__(self, loads, dim, cycles, spacing):
        self.cycles = cycles
        self.spacing = spacing  # the counterface grid's spacing
        first = cycles.first - 1
        self.press = segment_steps(loads, [(i, 0) for i in range(first)], dim)
        end = self.press[-1] if self.press else None
        start = np.zeros(dim) if end is None else np.where(np.isnan(end.values), 0.0, end.values)
        order = [(i, 1) for i in range(first, len(loads))]
        self.first_cycle = segment_steps(loads, order, dim, start=start)
        later = np.where(np.isnan(self.first_cycle[-1].values), 0.0, self.first_cycle[-1].values)
        self.later_cycle = segment_steps(loads, order, dim, start=later)
        self.length = len(self.first_cycle)  # steps per cycle
        self.period = self.first_cycle[-1].time
        self.turn = self.first_cycle[-1].angle
        self.start_time = 0.0 if end is None else end.time
        self.start_angle = 0.0 if end is None else end.angle
        self.factors = computed_cycle_factors(cycles) if cycles.tolerance is None else None

    # --- the Plan protocol (fefric.solve.plan) -----------------------------------------
    def start(self, state):
        """The march's first state with its cycle bookkeeping."""
        kind = PLAIN if self.cycles.tolerance is None else FIRST
        return replace(state, cycles=CycleState(kind=kind, jump=jumps.SHORTEST_JUMP))

    def next_step(self, state):
        """The step after ``state``: a step of the segments before the cycle, of the
        current computed cycle, or None when the cycles are done."""
        if state.step < len(self.press):
            return self.press[state.step]
        cycles = state.cycles
        if self._done(cycles):
            return None
        if state.step >= MAX_STEPS:
            raise ConvergenceError(
                f"cycles.tolerance = {self.cycles.tolerance:g}: {cycles.represented:g} of "
                f"{self.cycles.count} cycles after {MAX_STEPS:,} steps, the most a run takes; "
                "a larger tolerance needs fewer computed cycles",
                state.step,
            )
        template = (self.first_cycle if cycles.computed == 0 else self.later_cycle)[cycles.phase]
        number = cycles.computed + 1
        return replace(
            template,
            number=state.step + 1,
            time=self.start_time + cycles.computed * self.period + template.time,
            angle=self.start_angle + cycles.computed * self.turn + template.angle,
            cycle=number,
            wear_factor=1.0 if self.factors is None else self.factors[number],
        )

    def total_steps(self, state):
        """The steps of the whole march: exact for a fixed factor; with a tolerance an
        estimate from the cycles left and the jump to try next."""
        press = len(self.press)
        if self.factors is not None:
            return press + len(self.factors) * self.length
        cycles = state.cycles
        if cycles is None:
            return press + self.length * min(self.cycles.count, 2)
        left = max(self.cycles.count - cycles.represented, 0.0)
        per_cycle = 2.0 / max(cycles.jump, 1.0) if cycles.jump >= jumps.SHORTEST_JUMP else 1.0
        estimate = (cycles.computed + math.ceil(left * min(per_cycle, 1.0))) * self.length
        return max(press + estimate, state.step + (0 if self._done(cycles) else 1))

    def max_steps(self):
        """At most this many steps."""
        if self.factors is not None:
            return len(self.press) + len(self.factors) * self.length
        return MAX_STEPS

    def is_last(self, step):
        """Whether ``step`` may end the march: the last step of a cycle after which the
        count may be reached or the wear be steady."""
        if step.number <= len(self.press):
            return False
        if (step.number - len(self.press)) % self.length:
            return False
        if self.factors is not None and self.cycles.until != "steady":
            return step.cycle == len(self.factors)
        return True

    def reference_depth(self, profile, represented, rate_one, rate_two, areas):
        """The depth the tolerance is relative to: the largest depth of the run, known
        only at its end. Not below the largest depth of ``profile`` (the jump's end, at
        ``represented`` cycles) nor below the mean depth the run will reach over the whole
        contact face at the jump's rate of worn volume, (V + (count − n) V̇) / A, which
        the largest depth cannot be below either while the rate holds (a dead load holds
        it). Until the steady state, the count is not known: the profile's largest depth."""
        largest = max(np.max(np.abs(profile.wear), initial=0.0), _largest(profile.depth))
        if self.cycles.until == "steady":
            return max(largest, 1e-300)
        rate = 0.5 * float((rate_one.wear + rate_two.wear) @ areas)
        left = max(self.cycles.count - represented, 0.0)
        mean = (float(profile.wear @ areas) + left * max(rate, 0.0)) / areas.sum()
        return max(largest, mean, 1e-300)

    def before_step(self, state, step):
        """The state a step starts from: at the start of a jump's second cycle, with the
        trial profile ỹ(h) (until then the state holds a profile the run stands for,
        which its history row and checkpoint show)."""
        cycles = state.cycles
        second_begins = cycles is not None and cycles.kind == SECOND and not cycles.phase
        if not second_begins or step.number <= len(self.press):
            return state
        contact = with_profile(state.contact, cycles.jump_middle, self.spacing)
        return replace(state, contact=contact)

    def _done(self, cycles):
        if cycles.steady:
            return True
        if self.factors is not None:
            return cycles.computed >= len(self.factors)
        return cycles.represented >= self.cycles.count

    # --- what a step does to the cycle bookkeeping -------------------------------------
    def after_step(self, model, stepper, before, after, step, report):
        """The march state after ``step`` with its cycle bookkeeping: the wear Jacobian
        of a jump's cycle accumulated, and at a cycle's end what the cycle represents
        (and the jump it ends)."""
        if step.number <= len(self.press):
            return after
        cycles = before.cycles
        if cycles.phase == 0:  # the cycle starts: its profile and gap offsets
            cycles = replace(
                cycles,
                # the profile a jump's cycle starts from (a plain cycle needs none)
                cycle_start=None if cycles.kind == PLAIN else profile_of(before.contact),
                cycle_offset=_copy(before.contact.gap_offset),  # None without wear
                response=None,
                last_jump=0.0,
                last_error=0.0,
            )
        if cycles.kind != PLAIN:
            cycles = _accumulate(model, stepper, before, step, report, cycles)
        cycles = replace(cycles, phase=cycles.phase + 1)
        if cycles.phase < self.length:
            return replace(after, cycles=cycles)
        return _end_of_cycle(
            self, model, replace(cycles, phase=0, computed=cycles.computed + 1), after
        )


def _accumulate(model, stepper, before, step, report, cycles):
    """``cycles`` with this step in the cycle's piecewise-linear response
    (:mod:`fefric.solve.wear_surrogate`; its Jacobian at the cycle's profile is A =
    Σ diag(Δw/p) ∂p/∂o)."""
    result = report.result
    worn = result.state.wear - before.contact.wear
    if not (worn[result.response.pressure > 0.0] > 0.0).any():
        return cycles
    response = step_response(model, stepper, step, result.start, result, worn)
    return replace(cycles, response=surrogate.stack(cycles.response, response))


def _end_of_cycle(plan, model, cycles, after):
    """What the computed cycle just ended represents, and the next cycle's kind."""
    steady = False
    if plan.cycles.until == "steady":  # a scene with [wear]
        increment = after.contact.gap_offset - cycles.cycle_offset
        areas = model.node_to_plane.areas
        steady = is_steady(increment, areas, plan.cycles.steady_tolerance)
    if cycles.kind == PLAIN:
        factor = 1.0 if plan.factors is None else plan.factors[cycles.computed]
        waiting = max(cycles.wait - 1, 0)
        kind = PLAIN if plan.factors is not None or waiting else FIRST
        cycles = replace(
            cycles,
            represented=cycles.represented + factor,
            wait=waiting,
            kind=kind,
            steady=steady,
        )  # its last_jump, last_error and response were cleared when it started
        return replace(after, cycles=cycles)
    if cycles.kind == FIRST:
        return _first_done(plan, model, replace(cycles, steady=steady), after)
    return _second_done(plan, model, cycles, after, steady)


def _first_done(plan, model, cycles, after):
    """The end of a jump's first cycle, computed from y_n: with F(y_n) and its Jacobian
    known, the second cycle is computed from ỹ(h) (or, too near the count, the
    cycle is kept as a computed cycle)."""
    rate = profile_of(after.contact).minus(cycles.cycle_start)
    base = cycles.represented
    cycles = replace(cycles, represented=base + 1.0)
    if cycles.steady or plan.cycles.count - base < jumps.SHORTEST_JUMP + 1.0:
        return replace(after, cycles=reset(cycles, kind=PLAIN))  # the rest cycle by cycle
    start = cycles.cycle_start
    model = surrogate.CycleModel(cycles.response, rate.wear, start.wear)
    cycles = replace(cycles, jump_model=model)
    return _begin_jump(plan, cycles, after, base, start, rate, cycles.jump)


def _begin_jump(plan, cycles, after, base, start, rate, h, shown=None, retry=False):
    """A jump of ``h`` cycles from the profile ``start`` (``base`` cycles): its second
    cycle starts from ỹ(h), the solution of dy/dn = F̃(y) of the jump's model, whose wear
    per cycle at its origin is ``rate`` (:meth:`CyclePlan.before_step`). Until then the
    state holds the profile ``shown``, one the run represents (default: the state's
    own). ``retry``: the jump again, shorter (the state it began with is kept)."""
    # whole cycles: the jumps and the computed cycles meet the count exactly
    h = min(float(max(math.floor(h), jumps.SHORTEST_JUMP)), plan.cycles.count - base)
    wear, _ = surrogate.integrate(cycles.jump_model, start.wear, h, _inner(plan, start, rate, h))
    middle = replace(start.plus(rate, h), wear=wear)
    contact = after.contact if shown is None else with_profile(after.contact, shown, plan.spacing)
    if not retry:  # the state the jump's second cycle starts from, but its profile
        cycles = replace(cycles, jump_contact=contact, jump_displacement=after.displacement)
    cycles = replace(
        cycles,
        kind=SECOND,
        jump=h,
        jump_base=base,
        jump_start=start,
        jump_rate=rate,
        jump_middle=middle,
        response=None,
    )
    return replace(after, contact=contact, cycles=cycles)


def _inner(plan, start, rate, h):
    """The tolerance (absolute) of a jump's integrations of F̃: a share of the jump's."""
    scale = np.max(np.abs(start.wear), initial=0.0) + h * np.max(np.abs(rate.wear), initial=0.0)
    return INNER_SHARE * plan.cycles.tolerance * max(scale, 1e-300)


def _second_done(plan, model, cycles, after, steady=False):
    """The end of a jump's second cycle: the jump accepted (and the next one begun from
    its end, with the second cycle's response as its F̃), tried again shorter, or (too
    short to be worth it) its first cycle kept as a computed one."""
    h, start, rate_one = cycles.jump, cycles.jump_start, cycles.jump_rate
    rate_two = profile_of(after.contact).minus(cycles.cycle_start)
    areas = model.node_to_plane.areas
    end_model = _end_model(cycles, rate_two)
    new, error = _second_stage(plan, cycles, rate_two, end_model)
    reference = plan.reference_depth(new, cycles.jump_base + h, rate_one, rate_two, areas)
    relative = error / reference
    tolerance = plan.cycles.tolerance
    cycles = replace(cycles, last_jump=h, last_error=relative)
    if relative <= tolerance:
        after = replace(after, wear_volume=profile_volume(new, areas, plan.spacing))
        base = cycles.jump_base + h
        cycles = replace(cycles, represented=base, wait_next=1, steady=steady)
        if steady or plan.cycles.count - base < jumps.SHORTEST_JUMP:  # done, or cycle by cycle
            contact = with_profile(after.contact, new, plan.spacing)
            return replace(after, contact=contact, cycles=reset(cycles, kind=PLAIN))
        following = jumps.next_jump(h, relative, tolerance)
        cycles = replace(cycles, jump_model=end_model)
        return _begin_jump(plan, cycles, after, base, new, rate_two, following, new)
    shorter = jumps.next_jump(h, relative, tolerance)
    kept = start.plus(_rate_at(cycles, start))  # a cycle from y_n, as F̃ gives it
    # the march state the jump began with, not the rejected cycle's (the same point of
    # the cycle, on another profile, with its friction's memory), at the time and angle
    # reached
    memory = cycles.jump_contact
    contact = replace(memory, time=after.contact.time, angle=after.contact.angle)
    after = replace(after, contact=contact, displacement=cycles.jump_displacement)
    if shorter >= jumps.SHORTEST_JUMP:
        base = cycles.jump_base
        cycles = replace(cycles, represented=base + 1.0)
        return _begin_jump(plan, cycles, after, base, start, rate_one, shorter, kept, True)
    contact = with_profile(after.contact, kept, plan.spacing)
    wait = cycles.wait_next
    fallen = reset(
        cycles,
        kind=PLAIN,
        represented=cycles.jump_base + 1.0,
        jump=jumps.SHORTEST_JUMP,
        wait=wait,
        wait_next=2 * wait,
    )
    return replace(after, contact=contact, cycles=fallen)


def _rate_at(cycles, profile):
    """The jump's F̃ at ``profile`` (its wear; the rest as F(y₀)): F(y_n) itself where
    y_n is the profile of the cycle computed."""
    rate = surrogate.wear_rate(cycles.jump_model, profile.wear, jacobian=False)[0]
    return replace(cycles.jump_rate, wear=rate)


def _end_model(cycles, rate_two):
    """F̃ of the jump's second cycle, computed from ỹ(h)."""
    return surrogate.CycleModel(cycles.response, rate_two.wear, cycles.jump_middle.wear)


def _second_stage(plan, cycles, rate_two, end_model):
    """(y_{n+1}, its estimated error, ∞-norm) of a jump whose second cycle, from ỹ(h),
    wore ``rate_two`` (its F̃ ``end_model``): ỹ(h) corrected by the defect of the jump's
    F̃ there, relaxed by A₂, ``end_model``'s Jacobian at ỹ(h)
    (:func:`~fefric.solve.cycle_jumps.corrected_jump`); Heun's rule on the dissipation and
    the counterface's wear, whose error is (h/2)(F2 − F1)."""
    h, start, rate_one = cycles.jump, cycles.jump_start, cycles.jump_rate
    middle = cycles.jump_middle
    predicted = _rate_at(cycles, middle).wear
    jacobian = surrogate.wear_rate(end_model, end_model.origin)[1]
    wear, raw = jumps.corrected_jump(middle.wear, rate_two.wear, predicted, jacobian, h)
    new = replace(start.plus(rate_one.plus(rate_two), 0.5 * h), wear=wear)
    grid_error = 0.5 * h * _largest(rate_two.plus(rate_one, -1.0).depth)
    return new, max(np.max(np.abs(raw), initial=0.0), grid_error)


def _copy(values):
    return None if values is None else values.copy()


def _largest(values):
    return 0.0 if values is None else float(np.max(np.abs(values), initial=0.0))
