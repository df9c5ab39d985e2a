"""TOML text of scene-like documents, by tomli-w (``tomllib`` reads back what it wrote,
with any key and any string: quoted, escaped).

:func:`dumps` writes a whole document (``scene.toml``, ``sweep.toml``, a law file);
:func:`inline_table` one table as a single line ``{key = value, ...}``, for a value
shown in a message or a comment.

>>> print(dumps({"mesh": {"cells": [2, 1]}}), end="")
[mesh]
cells = [
    2,
    1,
]
>>> print(inline_table({"limit": "fourier", "a": [0.3, 0.1], "odd key": 'say "hi"'}))
{limit = "fourier", a = [0.3, 0.1], "odd key" = "say \\"hi\\""}
"""

import tomli_w

__all__ = ["dumps", "inline_table"]


def dumps(doc):
    """The TOML text of the document ``doc`` (a dict of tables, arrays and values)."""
    return tomli_w.dumps(doc)


def inline_table(table):
    """``table`` as one TOML inline table (its arrays and tables inline too)."""
    return _inline(table)


def _inline(value):
    if isinstance(value, dict):
        pairs = (f"{_key(k)} = {_inline(v)}" for k, v in value.items())
        return "{" + ", ".join(pairs) + "}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_inline(v) for v in value) + "]"
    return tomli_w.dumps({"v": value})[len("v = ") : -1]  # a scalar: one line


def _key(key):
    return tomli_w.dumps({key: 0})[: -len(" = 0\n")]
