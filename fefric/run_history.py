"""The columns of ``history.csv``, declared once: each a name, its value for a converged
step (a function of the model, the scene, the march state after the step and the step's
report) and the scenes it appears in.

Adding a column is one entry of :data:`COLUMNS`; the header, the rows and the resume
check of the header follow from it.
"""

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .solve.fields import dissipated_energy

__all__ = [
    "Column",
    "COLUMNS",
    "HISTORY_COLUMNS",
    "WEAR_COLUMNS",
    "FRICTION_COLUMNS",
    "columns",
    "history_row",
]


def _always(scene):
    return True


def _with_wear(scene):
    return scene.wear_law is not None


def _with_friction(scene):
    return scene.law is not None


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
)

#: the columns of every run
HISTORY_COLUMNS = tuple(c.name for c in COLUMNS if c.applies is _always)
#: the columns added with wear
WEAR_COLUMNS = tuple(c.name for c in COLUMNS if c.applies is _with_wear)
#: the columns added with friction (with or without wear)
FRICTION_COLUMNS = tuple(c.name for c in COLUMNS if c.applies is _with_friction)


def columns(scene):
    """The history's columns for ``scene``, in order."""
    return tuple(c.name for c in COLUMNS if c.applies(scene))


def history_row(model, scene, state, report):
    """The history.csv row of a converged step (a dict by column name)."""
    return {c.name: c.value(model, scene, state, report) for c in COLUMNS if c.applies(scene)}
