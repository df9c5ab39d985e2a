"""Scene keys of a sweep: a dotted path into the scene table, and setting its value.

A key names a value of the scene file by its tables and keys, with 0-based indices
into arrays: ``friction.theta``, ``contact.penalty_normal``, ``load.1.steps`` (the
second ``[[load]]`` segment), ``load.1.displacement.0`` (its x component). The spelling
of the scene's messages, ``load[1].displacement[0]``, is accepted too.

One derived key: ``load.N.direction`` sets the direction of the in-plane move of
segment N, keeping its length (see :func:`set_direction`).

>>> doc = {"friction": {"theta": 0.0}, "load": [{"steps": 2, "displacement": [1.0, 0.0]}]}
>>> set_key(doc, parse_key("friction.theta"), 0.5)
>>> set_key(doc, parse_key("load[0].displacement[1]"), -0.1)
>>> doc
{'friction': {'theta': 0.5}, 'load': [{'steps': 2, 'displacement': [1.0, -0.1]}]}
"""

import math
import re

from fefric.errors import InputError
from fefric.validate import Shown

__all__ = ["parse_key", "dotted", "set_key", "is_direction", "set_direction"]

_BRACKETS = re.compile(r"\[(\d+)\]")


def parse_key(text):
    """The parts of a dotted key; digits are array indices.

    >>> parse_key("load[1].displacement.0")
    ('load', 1, 'displacement', 0)
    """
    parts = _BRACKETS.sub(r".\1", str(text)).split(".")
    if not all(parts):
        raise InputError("parameters", Shown(str(text)), "not a dotted scene key")
    return tuple(int(p) if p.isdigit() else p for p in parts)


def dotted(parts):
    """The canonical spelling of a key, ``load.1.displacement.0``."""
    return ".".join(str(p) for p in parts)


def is_direction(parts):
    """Whether ``parts`` is the derived key ``load.N.direction``."""
    return (
        len(parts) == 3
        and parts[0] == "load"
        and isinstance(parts[1], int)
        and (parts[2] == "direction")
    )


def _describe(node):
    if isinstance(node, dict):
        return "a table"
    if isinstance(node, list):
        return f"an array of {len(node)}"
    return f"the value {node!r}"


def set_key(doc, parts, value):
    """Set the value at ``parts`` in the scene table ``doc`` (in place).

    Missing tables are created (``wear.gamma`` in a scene without ``[wear]``); an
    array index must exist in the base scene. What the value means is checked later,
    by the scene's own validation.
    """
    node = doc
    for depth, part in enumerate(parts):
        last = depth == len(parts) - 1
        here = dotted(parts[:depth]) or "the scene"
        if isinstance(part, int):
            if not isinstance(node, list):
                raise InputError(
                    f"parameters.{dotted(parts)}",
                    Shown("..."),
                    f"{here} is {_describe(node)} in the base scene, not an array",
                )
            if not 0 <= part < len(node):
                raise InputError(
                    f"parameters.{dotted(parts)}",
                    Shown("..."),
                    f"index {part} is out of range: {here} has {len(node)} items "
                    f"(0..{len(node) - 1}) in the base scene",
                )
        elif not isinstance(node, dict):
            raise InputError(
                f"parameters.{dotted(parts)}",
                Shown("..."),
                f"{here} is {_describe(node)} in the base scene, not a table",
            )
        if last:
            node[part] = value
        else:
            if isinstance(node, dict) and part not in node:
                node[part] = {}
            node = node[part]


def _number(value, key):
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(key, value, "must be a finite number (an angle in radians)")
    return float(value)


def _tangential(segment, key, which):
    """Components 0 and 1 of a segment's prescribed displacement, as numbers."""
    disp = segment.get("displacement") if isinstance(segment, dict) else None
    if not isinstance(disp, list) or len(disp) < 3:
        raise InputError(
            key,
            Shown("..."),
            f"{which} must prescribe a 3D displacement (3 components) in the base scene",
        )
    x, y = disp[0], disp[1]
    if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in (x, y)):
        raise InputError(
            key,
            Shown("..."),
            f"{which} must prescribe displacement components 0 and 1 (not 'free')",
        )
    return float(x), float(y)


def set_direction(doc, parts, beta):
    """``load.N.direction = β``: segment N moves in the direction β (radians, from the
    global x axis in the x–y plane), as far as in the base scene.

    Components 0 and 1 of ``load[N].displacement`` become ``start + r (cos β, sin β)``,
    where start is their value at the end of segment N − 1 (zero for the first) and r
    the length of the segment's in-plane move in ``doc``.

    >>> doc = {"load": [{"steps": 1, "displacement": [0.0, 0.0, -0.01]},
    ...                 {"steps": 5, "displacement": [0.1, 0.0, -0.01]}]}
    >>> set_direction(doc, ("load", 1, "direction"), math.pi / 2)
    >>> [round(v, 12) for v in doc["load"][1]["displacement"]]
    [0.0, 0.1, -0.01]
    """
    key = f"parameters.{dotted(parts)}"
    n = parts[1]
    loads = doc.get("load")
    if not isinstance(loads, list) or not 0 <= n < len(loads):
        count = len(loads) if isinstance(loads, list) else 0
        raise InputError(
            key, Shown("..."), f"the base scene has {count} load segments (0..{count - 1})"
        )
    beta = _number(beta, f"{dotted(parts)}")
    start = (0.0, 0.0) if n == 0 else _tangential(loads[n - 1], key, f"load[{n - 1}]")
    end = _tangential(loads[n], key, f"load[{n}]")
    r = math.hypot(end[0] - start[0], end[1] - start[1])
    if r == 0.0:
        raise InputError(
            key,
            Shown("..."),
            f"load[{n}] does not move components 0 and 1 in the base scene; give it an "
            "in-plane displacement whose direction the sweep sets",
        )
    disp = loads[n]["displacement"]
    disp[0] = start[0] + r * math.cos(beta)
    disp[1] = start[1] + r * math.sin(beta)
