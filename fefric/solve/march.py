"""The march of a run through its load steps, apart from any file.

A :class:`MarchState` is everything the march has after a converged step (and all a
checkpoint holds of it): the step's number, time and loaded-boundary values, the full
displacement, the committed :class:`~fefric.contact.nodes.ContactState`, the predictor
of the next step (:class:`~fefric.solve.stepping.Trend`) and the accumulated wear volume.
It is frozen: :func:`advance` returns a new one, so that a state handed to a writer or a
checkpoint is never changed afterwards.

The steps come from a plan (:mod:`fefric.solve.plan`), asked with the state for the next
one; :func:`advance` solves it and touches no file.
"""

import time as _time
from dataclasses import dataclass

import numpy as np

from ..contact.nodes import ContactState
from ..errors import ConvergenceError
from ..interrupts import check as check_interrupt
from .cycle_state import CycleState
from .fields import contact_measures, resultants
from .stepping import StepResult, Trend
from .wear_depth import check_wear_depth, wear_limits

__all__ = ["ALL", "FACE", "MarchState", "StepReport", "initial_state", "advance", "march"]

#: what :func:`march` says is written of a step: the fields everywhere and a checkpoint,
#: or the contact face's fields alone
ALL, FACE = "all", "face"


@dataclass(frozen=True)
class MarchState:
    """The march after its last converged step (step 0: the start).

    Every field is an array, a number, a string, a tuple, None or a frozen dataclass of
    those, so that :mod:`fefric.io.codec` checkpoints a field added here without change.
    """

    step: int  # the last converged step's number (0 before the first)
    time: float  # its time
    values: np.ndarray  # (dim,) its loaded-boundary values (NaN: a free component)
    displacement: np.ndarray  # (ndof,) the full displacement
    contact: ContactState  # the committed contact history
    trend: Trend | None = None  # the last increment: the predictor of the next step
    wear_volume: float = 0.0  # worn volume of both bodies since the start
    cycles: CycleState | None = None  # where the march is in its [cycles] (and its jump)


@dataclass(frozen=True)
class StepReport:
    """What solving one step did (the march state holds what it left)."""

    result: StepResult  # the converged step: forces, response, Newton's record
    resultants: dict  # the plane's resultant force on the block, the node counts, the
    # contact area and the loaded face's mean displacement (fields.contact_measures)
    wall_seconds: float  # the time the step took to solve

    @property
    def iterations(self):
        """Newton iterations of the step (all sub-steps and augmentations)."""
        return self.result.iterations

    @property
    def residuals(self):
        """The relative residuals of the step's last Newton solve."""
        return self.result.residuals


def initial_state(model, contact_settings, wear_law):
    """The state before the first step: no displacement, no contact history."""
    node_to_plane = model.node_to_plane
    counterface = wear_law is not None and wear_law.counterface_fraction > 0
    contact = ContactState.initial(
        node_to_plane.plane.tangential_position(node_to_plane.coordinates, 0.0),
        augmented=contact_settings.method == "augmented",
        wear=wear_law is not None,
        counterface=counterface,
    )
    return MarchState(0, 0.0, np.zeros(model.dim), np.zeros(model.block.ndof), contact)


def advance(model, stepper, state, step, interior=True):
    """Solve ``step`` from ``state``: (the state after it, its :class:`StepReport`).

    ``interior=False``: the displacement is needed on the contact DOFs only (a step whose
    fields are not written; :meth:`fefric.solve.stepping.StepSolver.step`). Raises
    ConvergenceError (``last_step``: ``state.step``) when the step cannot converge or its
    solution leaves the floating-point range.
    """
    clock = _time.perf_counter()
    try:
        result = stepper.step(state, step, interior)
    except ConvergenceError as err:
        err.last_step = state.step
        raise
    except (FloatingPointError, RuntimeWarning) as err:
        raise ConvergenceError(
            f"step {step.number}: the solution left the floating-point range ({err}); "
            "check the magnitudes of the loads, the modulus and the penalties",
            state.step,
        ) from None
    after = MarchState(
        step=step.number,
        time=step.time,
        values=np.asarray(step.values, dtype=float),
        displacement=result.displacement,
        contact=result.state,
        trend=result.trend,
        wear_volume=state.wear_volume + result.wear_volume_increment,
        cycles=state.cycles,
    )
    wall = _time.perf_counter() - clock
    columns = {**resultants(model, result), **contact_measures(model, result)}
    return after, StepReport(result, columns, wall)


def march(model, stepper, plan, state, every=1, notify=None, face_every=None):
    """The steps of ``plan`` after ``state``, solved one by one: yields (the state after
    each step, its report, what is written of it: :data:`ALL` at an output step, every
    ``every``-th and the last; :data:`FACE` at the other ``face_every``-th steps
    (default ``every``), whose contact face's fields need the contact DOFs only; else
    None). Output steps have the displacement everywhere; the others on the contact
    DOFs only (``advance(interior=False)``). A step the plan says may be the last is
    solved everywhere, and is an output step when it is. Before and after each step the
    plan updates its own part of the state (``plan.before_step``, ``plan.after_step``:
    a cycle's bookkeeping, a jump). A Ctrl-C
    or SIGTERM of the run stops it before a step (:mod:`fefric.interrupts`); wear past the
    elements at the face, and past the block, is said through ``notify`` (default: the
    stepper's messages; :mod:`fefric.solve.wear_depth`)."""
    limits = wear_limits(model.block, model.node_to_plane.plane.normal)
    face_every = every if face_every is None else face_every
    while (step := plan.next_step(state)) is not None:
        check_interrupt()
        every_th = step.number % every == 0
        # the loaded face's mean displacement (history.csv) needs the interior DOFs where
        # a component there is a force or free
        loaded_free = any(mode != "displacement" for mode in step.modes)
        interior = every_th or loaded_free or plan.is_last(step)
        state = plan.before_step(state, step)
        after, report = advance(model, stepper, state, step, interior=interior)
        after = plan.after_step(model, stepper, state, after, step, report)
        check_wear_depth(limits, state, after, step, notify or stepper.on_message)
        state = after
        if every_th or plan.next_step(state) is None:
            yield state, report, ALL
        else:
            yield state, report, FACE if step.number % face_every == 0 else None
