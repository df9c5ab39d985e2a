"""A small TOML writer for scene-like documents (tables, arrays of tables, scalars, lists).

>>> print(dumps({"mesh": {"box": [1.0, 0.5]}, "load": [{"steps": 2}]}), end="")
[mesh]
box = [1.0, 0.5]
<BLANKLINE>
[[load]]
steps = 2
"""

import math

__all__ = ["dumps"]


def _value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        escaped = v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
        return f'"{escaped}"'
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")


def _is_table_array(v):
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def dumps(doc):
    """The TOML text of ``doc`` (top-level scalars first, then tables)."""
    lines = [f"{k} = {_value(v)}" for k, v in doc.items() if not _is_nested(v)]
    for key, v in doc.items():
        if isinstance(v, dict):
            lines += ([""] if lines else []) + [f"[{key}]"]
            lines += [f"{k} = {_value(x)}" for k, x in v.items()]
        elif _is_table_array(v):
            for item in v:
                lines += ([""] if lines else []) + [f"[[{key}]]"]
                lines += [f"{k} = {_value(x)}" for k, x in item.items()]
    return "\n".join(lines) + "\n"


def _is_nested(v):
    return isinstance(v, dict) or _is_table_array(v)
