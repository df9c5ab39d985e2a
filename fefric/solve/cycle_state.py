"""The march's bookkeeping of ``[cycles]``: what the computed cycles represent, and the jump
in progress (:mod:`fefric.solve.cycle_jumps`), as a frozen part of the march state.

A :class:`CycleState` is a field of :class:`~fefric.solve.march.MarchState`, so that a
checkpoint holds it whole: a run resumed in the middle of a jump repeats the one that was
not interrupted. The functions here are pure: the wear profile of a contact state, and the
contact state with another profile (a jump).
"""

from dataclasses import dataclass, replace

import numpy as np

from ..contact.counterface import combine, gap_offset
from ..contact.nodes import ContactState
from .wear_surrogate import CycleModel, CycleResponse

__all__ = [
    "PLAIN",
    "FIRST",
    "SECOND",
    "CycleState",
    "Profile",
    "profile_of",
    "with_profile",
    "profile_volume",
    "reset",
]

#: the kinds of computed cycle: a cycle of its own (it counts once, or for a fixed factor),
#: the first of a jump (the wear per cycle at y_n), the second (at the jump's end ỹ(h))
PLAIN, FIRST, SECOND = 0, 1, 2


@dataclass(frozen=True)
class Profile:
    """A wear profile: the block's depth at its contact nodes, the counterface's on its
    grid (keys, depth; None without counterface wear) and the dissipation per area."""

    wear: np.ndarray  # (nc,)
    dissipation: np.ndarray  # (nc,)
    keys: np.ndarray | None = None  # (m, k)
    depth: np.ndarray | None = None  # (m,)

    def plus(self, other, scale=1.0):
        """self + scale · other (grids on the union of their points)."""
        keys, depth = self.keys, self.depth
        if keys is not None:
            keys, depth = combine([(self.keys, self.depth), (other.keys, other.depth)], [1, scale])
        return Profile(
            self.wear + scale * other.wear,
            self.dissipation + scale * other.dissipation,
            keys,
            depth,
        )

    def minus(self, other):
        """self − other."""
        return self.plus(other, -1.0)


@dataclass(frozen=True)
class CycleState:
    """Where the march is in its cycles.

    ``represented`` counts the cycles the completed computed cycles and jumps stand for;
    ``computed`` the computed cycles; ``phase`` the steps done of the current one, a
    ``kind`` (PLAIN, FIRST, SECOND). ``jump`` is the jump to try next, after ``wait``
    more plain cycles (``wait_next`` after the next fall-back). ``last_jump`` and
    ``last_error``: the jump the last second cycle tried and its estimated error (for the
    history). ``cycle_start``: the profile at the start of the current computed cycle. The jump in
    progress: from ``jump_start`` y_n (``jump_base`` cycles), the wear per cycle
    ``jump_rate`` F(y₀) of the cycle computed at y₀ (y_n itself, or the last jump's
    ỹ(h)), whose steps linearized give ``jump_model`` F̃ (its Jacobian there
    is the cycle's A); the second cycle from ``jump_middle`` ỹ(h), the solution of
    dy/dn = F̃(y). ``jump_contact`` and ``jump_displacement``: the contact state
    and the displacement the jump began with, which a retry and a fall-back start from
    (the rejected cycle's friction memory belongs to another profile). ``response``: the
    current cycle's steps linearized so far (jump cycles only).
    """

    represented: float = 0.0
    computed: int = 0
    phase: int = 0
    kind: int = PLAIN
    jump: float = 2.0
    wait: int = 0
    wait_next: int = 1
    steady: bool = False
    last_jump: float = 0.0
    last_error: float = 0.0
    cycle_start: Profile | None = None
    cycle_offset: np.ndarray | None = None  # (nc,) the gap offset at the cycle's start
    jump_base: float = 0.0  # the cycles y_n represents
    jump_start: Profile | None = None
    jump_rate: Profile | None = None
    jump_middle: Profile | None = None  # ỹ(h), the second cycle's start
    response: CycleResponse | None = None  # the current cycle's steps linearized
    jump_model: CycleModel | None = None  # F̃ of the cycle computed at y_n (or ỹ(h) before)
    jump_contact: ContactState | None = None  # the contact state the jump started from
    jump_displacement: np.ndarray | None = None  # (ndof,) and the displacement


def profile_of(contact):
    """The wear :class:`Profile` of a committed contact state."""
    return Profile(
        contact.wear.copy(),
        contact.dissipation.copy(),
        contact.counterface_keys,
        contact.counterface_depth,
    )


def with_profile(contact, profile, spacing):
    """``contact`` with the wear and dissipation of ``profile`` (a jump): the gap offsets
    follow, and their change is added to ``offset_increment``, so that the next step
    starts with the gaps the jump left (:meth:`fefric.solve.stepping.StepSolver.step`)."""
    grid, changes = None, {}
    if profile.keys is not None:
        grid = (profile.keys, profile.depth)
        changes = {"counterface_keys": grid[0], "counterface_depth": grid[1]}
    offset = gap_offset(profile.wear, grid, contact.tangential_position, spacing)
    increment = contact.offset_increment + (offset - contact.gap_offset)
    return replace(
        contact,
        wear=profile.wear,
        dissipation=profile.dissipation,
        gap_offset=offset,
        offset_increment=increment,
        **changes,
    )


def profile_volume(profile, areas, spacing):
    """The worn volume of both bodies: Σ A w on the block, the grid's depth × cell area."""
    volume = float(profile.wear @ areas)
    if profile.depth is not None:
        volume += float(np.sum(profile.depth)) * spacing ** profile.keys.shape[1]
    return volume


def reset(cycles, **changes):
    """``cycles`` with ``changes``, its jump-in-progress fields cleared."""
    cleared = {
        "jump_start": None,
        "jump_rate": None,
        "jump_middle": None,
        "jump_model": None,
        "jump_contact": None,
        "jump_displacement": None,
    }
    return replace(cycles, response=None, **cleared, **changes)
