"""The plan of a march: which step comes next, asked with the march state.

A plan is queried with the last converged :class:`~fefric.solve.march.MarchState` rather
than indexed, so that a plan may choose its steps as the march goes (a cycle jump sized
from the state); the number of steps is then known only as an estimate, which the
progress display and the resume checks take.
"""

from typing import Protocol

from .cycle_plan import CyclePlan
from .schedule import Step, schedule

__all__ = ["Plan", "SchedulePlan", "scene_plan"]


class Plan(Protocol):
    """The steps of a march."""

    def next_step(self, state) -> Step | None:
        """The step after ``state`` (a MarchState), or None when the march is over."""

    def total_steps(self, state) -> int:
        """An estimate of the number of steps of the whole march, seen from ``state``
        (exact for a fixed schedule)."""

    def is_last(self, step) -> bool:
        """Whether ``step`` may end the march (it is solved everywhere, for its fields)."""

    def max_steps(self) -> int:
        """An upper bound of the number of steps (a checkpoint's step is at most this)."""

    def start(self, state):
        """The march's first state, with the plan's own bookkeeping."""

    def before_step(self, state, step):
        """The state ``step`` is solved from (the plan may change its own part)."""

    def after_step(self, model, stepper, before, after, step, report):
        """The state after ``step`` (solved from ``before`` to ``after``) with the plan's
        own part updated."""


class SchedulePlan:
    """A fixed list of steps (:func:`fefric.solve.schedule.schedule`), numbered from 1."""

    def __init__(self, steps):
        self.steps = tuple(steps)

    def next_step(self, state):
        """The step numbered ``state.step + 1``, None after the last."""
        return self.steps[state.step] if state.step < len(self.steps) else None

    def total_steps(self, state=None):
        """The number of steps (the same from every state)."""
        return len(self.steps)

    def is_last(self, step):
        """``step`` is the schedule's last."""
        return step.number == len(self.steps)

    def max_steps(self):
        """The number of steps."""
        return len(self.steps)

    @staticmethod
    def start(state):
        """The state itself: a schedule keeps no bookkeeping of its own."""
        return state

    @staticmethod
    def before_step(state, step):
        """The state itself."""
        return state

    @staticmethod
    def after_step(model, stepper, before, after, step, report):
        """The state after the step, unchanged."""
        return after


def scene_plan(scene, dim, spacing=1.0):
    """The plan of a scene: its load segments as a fixed schedule, or with ``[cycles]`` a
    :class:`~fefric.solve.cycle_plan.CyclePlan` (``spacing``: the counterface grid's)."""
    if scene.cycles is not None:
        return CyclePlan(scene.loads, dim, scene.cycles, spacing)
    return SchedulePlan(schedule(scene.loads, dim))
