"""Wear past the model's validity: deeper than the elements at the face, or the block.

The worn face is not remeshed: the wear depth w_i enters the gap of each contact node as
an offset on the unworn mesh, g_i = n·(X_i + u_i − P) + w_i, which
holds while the wear is small against the elements there. Past the height of the
elements at the contact face the material the wear has removed still carries stress;
past the block's own height along the normal the run describes no body. The march says
each, once, at the step the block's wear passes it (the run goes on: a study of the
explicit update's stability, say, wears a block deeper than itself on purpose).

>>> import numpy as np
>>> from fefric.fem import box_mesh
>>> wear_limits(box_mesh([1.0, 0.1], [4, 2]), np.array([0.0, 1.0]))
WearLimits(layer=0.05, height=0.1)
"""

from typing import NamedTuple

import numpy as np

__all__ = ["WearLimits", "wear_limits", "check_wear_depth"]


class WearLimits(NamedTuple):
    """Heights along the plane's normal: of the lowest elements at the contact face (the
    smallest), and of the block."""

    layer: float
    height: float


def wear_limits(block, normal):
    """The :class:`WearLimits` of the :class:`~fefric.fem.BlockMesh` ``block`` pressed
    along the plane's unit ``normal``."""
    along = np.asarray(block.mesh.p).T @ np.asarray(normal, dtype=float)
    t = block.mesh.t
    at_face = np.isin(t, block.contact_nodes).any(axis=0)
    layer = float(np.ptp(along[t[:, at_face]], axis=0).min())
    return WearLimits(layer=layer, height=float(np.ptp(along)))


def _deepest(state):
    wear = state.contact.wear
    return 0.0 if wear is None or wear.size == 0 else float(np.max(wear))


def check_wear_depth(limits, before, after, step, notify):
    """After ``step`` (from the march state ``before`` to ``after``): a message through
    ``notify`` when the block's wear first passes the elements at the face
    (``limits.layer``), and again when it passes the block's height (``limits.height``)."""
    was, deepest = _deepest(before), _deepest(after)
    validity = (
        "the worn face is a gap offset on the unworn mesh, which holds while the wear is "
        f"small against the elements ({limits.layer:.3g} high at the contact face)"
    )
    if was < limits.height <= deepest:
        notify(
            f"step {step.number}: the block is worn {deepest:.3g} deep, deeper than the block "
            f"({limits.height:.3g} along the plane's normal): {validity}; the results from "
            "here on describe no body"
        )
    elif was < limits.layer <= deepest:
        notify(
            f"step {step.number}: the block is worn {deepest:.3g} deep, past the elements at "
            f"its contact face: {validity}; the results from here on are less accurate"
        )
