"""The plan of a march: which step comes next, asked with the march state.

A plan is queried with the last converged :class:`~fefric.solve.march.MarchState` rather
than indexed, so that a plan may choose its steps as the march goes (a cycle jump sized
from the state); the number of steps is then known only as an estimate, which the
progress display and the resume checks take.
"""

from typing import Protocol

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
        """Whether ``step`` ends the march (its fields and a checkpoint are written)."""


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


def scene_plan(scene, dim):
    """The plan of a scene: its load segments and ``[cycles]`` as a fixed schedule."""
    return SchedulePlan(schedule(scene.loads, dim, scene.cycles))
