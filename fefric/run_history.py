"""The columns of ``history.csv``, declared once: each a name, its value for a converged
step (a function of the model, the scene, the march state after the step and the step's
report) and the scenes it appears in.

Adding a column is one entry of :data:`COLUMNS`; the header, the rows and the resume
check of the header follow from it.
"""

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .solve.cycle_state import SECOND
from .solve.fields import dissipated_energy
from .solve.schedule import cycle_factor

__all__ = [
    "Column",
    "COLUMNS",
    "HISTORY_COLUMNS",
    "WEAR_COLUMNS",
    "FRICTION_COLUMNS",
    "CYCLE_COLUMNS",
    "columns",
    "history_row",
]


def _always(scene):
    return True


def _with_wear(scene):
    return scene.wear_law is not None


def _with_friction(scene):
    return scene.law is not None


def _with_cycles(scene):
    return scene.cycles is not None


def _with_jumps(scene):
    return scene.cycles is not None and scene.cycles.tolerance is not None


def _represented(model, scene, state, report):
    """The cycles represented at the end of the step: those of the completed computed
    cycles and jumps, and the part of the current cycle done (for a fixed factor, times
    it; a jump's second cycle adds none: it counts when the jump is accepted). 0 before
    the first cycle."""
    cycles = state.cycles
    if cycles.phase == 0 or cycles.kind == SECOND:
        return cycles.represented
    length = sum(segment.steps for segment in scene.loads[scene.cycles.first - 1 :])
    factor = 1.0
    if scene.cycles.tolerance is None:
        factor = cycle_factor(scene.cycles, cycles.computed + 1)
    return cycles.represented + factor * cycles.phase / length


def _jump(model, scene, state, report):
    """The jump a row belongs to: h on the steps of a jump's second cycle (computed from
    the jump's end ỹ(h)) and at its end; 0 elsewhere."""
    cycles = state.cycles
    return cycles.jump if cycles.kind == SECOND and cycles.phase > 0 else cycles.last_jump


@dataclass(frozen=True)
class Column:
    """One column: ``value(model, scene, state, report)`` in the scenes where
    ``applies(scene)``."""

    name: str
    value: Callable
    applies: Callable = _always


def _resultant(name):
    return Column(name, lambda model, scene, state, report: report.resultants[name])


COLUMNS = (
    Column("step", lambda model, scene, state, report: state.step),
    Column("time", lambda model, scene, state, report: state.time),
    # the plane's resultant force on the block (fefric.solve.fields.resultants)
    *(_resultant(name) for name in ("Fx", "Fy", "Fz", "Fn", "Ft1", "Ft2")),
    *(_resultant(name) for name in ("n_contact", "n_slip")),
    # the contact area and the loaded face's mean displacement (fields.contact_measures)
    *(_resultant(name) for name in ("contact_area", "approach", "delta1", "delta2")),
    Column("newton_iterations", lambda model, scene, state, report: report.iterations),
    Column("residual", lambda model, scene, state, report: report.residuals[-1]),
    Column("wall_s", lambda model, scene, state, report: report.wall_seconds),
    Column("wear_volume", lambda model, scene, state, report: state.wear_volume, _with_wear),
    Column(
        "max_wear_depth",
        lambda model, scene, state, report: float(np.max(state.contact.wear)),
        _with_wear,
    ),
    Column(
        "dissipated_energy",
        lambda model, scene, state, report: dissipated_energy(model, state.contact),
        _with_friction,
    ),
    Column("cycles", _represented, _with_cycles),
    Column("jump", _jump, _with_jumps),
    Column("jump_error", lambda model, scene, state, report: state.cycles.last_error, _with_jumps),
)

#: the columns of every run
HISTORY_COLUMNS = tuple(c.name for c in COLUMNS if c.applies is _always)
#: the columns added with wear
WEAR_COLUMNS = tuple(c.name for c in COLUMNS if c.applies is _with_wear)
#: the columns added with friction (with or without wear)
FRICTION_COLUMNS = tuple(c.name for c in COLUMNS if c.applies is _with_friction)
#: the columns added with [cycles] (with a tolerance: also the jumps')
CYCLE_COLUMNS = tuple(c.name for c in COLUMNS if c.applies in (_with_cycles, _with_jumps))


def columns(scene):
    """The history's columns for ``scene``, in order."""
    return tuple(c.name for c in COLUMNS if c.applies(scene))


def history_row(model, scene, state, report):
    """The history.csv row of a converged step (a dict by column name)."""
    return {c.name: c.value(model, scene, state, report) for c in COLUMNS if c.applies(scene)}
