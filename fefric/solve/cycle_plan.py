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
from .wear_sensitivity import pressure_sensitivity

__all__ = ["CyclePlan", "is_steady"]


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
        trial profile y_n + h k1 (until then the state holds a profile the run stands for,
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
                jacobian=None,
                last_jump=0.0,
                last_error=0.0,
                least_gap=None,
            )
        if cycles.kind != PLAIN:
            cycles = replace(
                cycles,
                jacobian=_accumulate(model, stepper, before, step, report, cycles),
                least_gap=_least_gap(model, step, report, cycles.least_gap),
            )
        cycles = replace(cycles, phase=cycles.phase + 1)
        if cycles.phase < self.length:
            return replace(after, cycles=cycles)
        return _end_of_cycle(
            self, model, replace(cycles, phase=0, computed=cycles.computed + 1), after
        )


def _accumulate(model, stepper, before, step, report, cycles):
    """The cycle's Σ diag(Δw/p) ∂p/∂o with this step's term."""
    result = report.result
    pressure = result.response.pressure
    worn = result.state.wear - before.contact.wear
    loaded = pressure > 0.0
    scale = np.zeros_like(pressure)
    scale[loaded] = worn[loaded] / pressure[loaded]
    if not scale.any():
        return cycles.jacobian
    sensitivity = pressure_sensitivity(model, stepper, step, result.start, result)
    total = cycles.jacobian if cycles.jacobian is not None else 0.0
    return total + scale[:, None] * sensitivity


def _least_gap(model, step, report, least):
    """The least gap of each contact node over the cycle's steps so far."""
    result = report.result
    gap = model.node_to_plane.gap(result.displacement[model.contact_dofs], step.time, result.start)
    return gap if least is None else np.minimum(least, gap)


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
        )  # its last_jump, last_error and jacobian were cleared when it started
        return replace(after, cycles=cycles)
    if cycles.kind == FIRST:
        return _first_done(plan, model, replace(cycles, steady=steady), after)
    return _second_done(plan, model, cycles, after, steady)


def _first_done(plan, model, cycles, after):
    """The end of a jump's first cycle, computed from y_n: with F(y_n) and its Jacobian
    known, the second cycle is computed from y_n + h k1 (or, too near the count, the
    cycle is kept as a computed cycle)."""
    rate = profile_of(after.contact).minus(cycles.cycle_start)
    base = cycles.represented
    cycles = replace(cycles, represented=base + 1.0)
    if cycles.steady or plan.cycles.count - base < jumps.SHORTEST_JUMP + 1.0:
        return replace(after, cycles=reset(cycles, kind=PLAIN))  # the rest cycle by cycle
    start = cycles.cycle_start
    cycles = replace(cycles, jump_gap=cycles.least_gap, jump_closing=None)
    return _begin_jump(plan, cycles, after, base, start, rate, cycles.jacobian, cycles.jump)


def _entry_limit(cycles, jacobian=None):
    """:func:`~fefric.solve.cycle_jumps.entry_limit` of the jump's gaps, the nodes that
    wore in the cycle of ``jacobian`` left out."""
    gap = cycles.jump_gap
    worn = None if jacobian is None or gap is None else _worn(jacobian, len(gap))
    return jumps.entry_limit(gap, cycles.jump_closing, worn)


def _begin_jump(plan, cycles, after, base, start, rate, jacobian, h, shown=None):
    """A jump of ``h`` cycles from the profile ``start`` (``base`` cycles), whose wear per
    cycle is ``rate`` with Jacobian ``jacobian``: its second cycle starts from y_n + h k1
    (:meth:`CyclePlan.before_step`). Until then the state holds the profile ``shown``, one
    the run represents (default: the state's own)."""
    proposal = h
    h = min(h, max(_entry_limit(cycles, jacobian), jumps.SHORTEST_JUMP))
    # whole cycles: the jumps and the computed cycles meet the count exactly
    h = min(float(max(math.floor(h), jumps.SHORTEST_JUMP)), plan.cycles.count - base)
    k1 = replace(rate, wear=jumps.stage_one(rate.wear, jacobian, h))
    middle = start.plus(k1, h)
    contact = after.contact if shown is None else with_profile(after.contact, shown, plan.spacing)
    cycles = replace(
        cycles,
        kind=SECOND,
        jump=h,
        jump_proposal=proposal,
        jump_base=base,
        jump_start=start,
        jump_rate=rate,
        jump_jacobian=jacobian,
        jump_middle=middle,
        jacobian=None,
    )
    return replace(after, contact=contact, cycles=cycles)


def _second_done(plan, model, cycles, after, steady=False):
    """The end of a jump's second cycle: the jump accepted (and the next one begun from
    its end, its first stage the second cycle's wear carried to it by the Jacobian), tried
    again shorter, or (too short to be worth it) its first cycle kept as a computed one."""
    h, start, rate_one = cycles.jump, cycles.jump_start, cycles.jump_rate
    rate_two = profile_of(after.contact).minus(cycles.cycle_start)
    areas = model.node_to_plane.areas
    new, error, errors, entering = _second_stage(cycles, rate_two)
    reference = plan.reference_depth(new, cycles.jump_base + h, rate_one, rate_two, areas)
    relative = error / reference
    tolerance = plan.cycles.tolerance
    cycles = replace(cycles, last_jump=h, last_error=relative)
    if relative <= tolerance:
        after = replace(after, wear_volume=profile_volume(new, areas, plan.spacing))
        base = cycles.jump_base + h
        cycles = replace(cycles, represented=base, wait_next=1, steady=steady, entry_retry=False)
        if steady or plan.cycles.count - base < jumps.SHORTEST_JUMP:  # done, or cycle by cycle
            contact = with_profile(after.contact, new, plan.spacing)
            return replace(after, contact=contact, cycles=reset(cycles, kind=PLAIN))
        # the gaps at y_n + h k1 and their closing over the jump predict the next entry
        closing = (cycles.jump_gap - cycles.least_gap) / h
        cycles = replace(cycles, jump_gap=cycles.least_gap, jump_closing=closing)
        carried = rate_two.wear + cycles.jacobian @ (new.wear - cycles.jump_middle.wear)
        rate = replace(rate_two, wear=carried)
        # a jump an entry shortened grows from the one its error asked for
        largest = jumps.GROW * max(h, cycles.jump_proposal)
        following = jumps.next_jump(h, relative, tolerance, largest=largest)
        jacobian = cycles.jacobian
        return _begin_jump(plan, cycles, after, base, new, rate, jacobian, following, new)
    shorter = jumps.next_jump(h, relative, tolerance)
    entry, at_entry = _entry_limit(cycles), False
    if entering.any() and np.isfinite(entry) and not cycles.entry_retry:
        smooth = np.max(np.abs(errors[~entering]), initial=0.0) / reference
        if smooth <= tolerance:  # only the nodes that entered the contact erred: end at them
            shorter, at_entry = max(shorter, min(jumps.SHRINK_ENTRY * h, entry)), True
    if shorter >= jumps.SHORTEST_JUMP:
        jacobian = cycles.jump_jacobian
        base, kept = cycles.jump_base, start.plus(rate_one)  # the first cycle, as computed
        cycles = replace(cycles, represented=base + 1.0, entry_retry=at_entry)
        return _begin_jump(plan, cycles, after, base, start, rate_one, jacobian, shorter, kept)
    kept = start.plus(rate_one)  # the first cycle, as it was computed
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


def _second_stage(cycles, rate_two):
    """(y_{n+1}, its estimated error, ∞-norm) of a jump whose second cycle wore
    ``rate_two``: ROS2 on the block's wear; Heun's rule on the dissipation and the
    counterface's wear, whose error is (h/2)(F2 − F1)."""
    h, start, rate_one = cycles.jump, cycles.jump_start, cycles.jump_rate
    wear, raw = jumps.stage_two(start.wear, rate_one.wear, rate_two.wear, cycles.jump_jacobian, h)
    error = jumps.filtered_error(raw, cycles.jacobian, h)
    worn_one, worn_two = _worn(cycles.jump_jacobian, len(wear)), _worn(cycles.jacobian, len(wear))
    changed = worn_one != worn_two
    error[changed] = raw[changed]  # the linear relaxation does not hold across a status change
    new = replace(start.plus(rate_one.plus(rate_two), 0.5 * h), wear=wear)
    grid_error = 0.5 * h * _largest(rate_two.plus(rate_one, -1.0).depth)
    return new, max(np.max(np.abs(error), initial=0.0), grid_error), error, worn_two & ~worn_one


def _worn(jacobian, size):
    """The nodes (of ``size``) a cycle's Jacobian holds: those that wore in it."""
    return np.zeros(size, bool) if jacobian is None else np.diag(jacobian) != 0.0


def _copy(values):
    return None if values is None else values.copy()


def _largest(values):
    return 0.0 if values is None else float(np.max(np.abs(values), initial=0.0))
