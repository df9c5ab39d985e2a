"""One serializer of frozen dataclasses and its inverse: the checkpoint's format.

:func:`encode` turns a dataclass whose fields are arrays, floats, ints, bools, strings,
tuples, None or further such dataclasses into ``(arrays, tree)``: the arrays by dotted
field path (``"contact.wear"``) for an npz file, and a tree of JSON values mirroring the
fields, with each array replaced by its path. :func:`decode` rebuilds the dataclass from
them, guided by its field annotations, so that a field added to a dataclass is saved
and restored without a change here.

A tree or arrays that do not fit the annotations (a missing or unknown field, a number
where an array belongs, a missing array) raise :class:`CodecError` naming the field.

>>> from dataclasses import dataclass
>>> @dataclass(frozen=True)
... class Inner:
...     a: np.ndarray
...     n: int | None = None
>>> @dataclass(frozen=True)
... class Outer:
...     inner: Inner
...     pair: tuple = (1, "x")
>>> arrays, tree = encode(Outer(Inner(np.arange(3))))
>>> sorted(arrays), tree
(['inner.a'], {'inner': {'a': 'inner.a', 'n': None}, 'pair': [1, 'x']})
>>> decode(Outer, arrays, tree)
Outer(inner=Inner(a=array([0, 1, 2]), n=None), pair=(1, 'x'))
"""

import dataclasses
import types
import typing

import numpy as np

__all__ = ["CodecError", "encode", "decode", "array_shapes"]


class CodecError(ValueError):
    """The arrays and tree do not fit the dataclass (the message names the field)."""


def encode(value):
    """``(arrays, tree)`` of a dataclass instance ``value`` (see the module docstring)."""
    arrays = {}
    return arrays, _encode(value, "", arrays)


def _join(path, name):
    return f"{path}.{name}" if path else str(name)


def _encode(value, path, arrays):
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {
            f.name: _encode(getattr(value, f.name), _join(path, f.name), arrays)
            for f in dataclasses.fields(value)
        }
    if isinstance(value, np.ndarray):
        arrays[path] = value
        return path
    if isinstance(value, tuple):
        return [_encode(v, _join(path, i), arrays) for i, v in enumerate(value)]
    if value is None or isinstance(value, bool | str):
        return value
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return float(value)
    raise TypeError(f"{path}: a {type(value).__name__} cannot be encoded")


def decode(cls, arrays, tree):
    """The instance of the dataclass ``cls`` that :func:`encode` gave ``(arrays, tree)``
    for; CodecError where they do not fit ``cls``'s annotations."""
    return _decode(cls, tree, "", arrays)


def _fail(path, text):
    raise CodecError(f"{path or 'the state'} {text}")


def _decode(kind, value, path, arrays):
    origin = typing.get_origin(kind)
    if origin in (typing.Union, types.UnionType):
        options = [k for k in typing.get_args(kind) if k is not type(None)]
        if value is None and len(options) < len(typing.get_args(kind)):
            return None
        if len(options) != 1:
            raise TypeError(f"{path}: only X | None unions can be decoded")
        kind, origin = options[0], typing.get_origin(options[0])
    if dataclasses.is_dataclass(kind):
        return _decode_dataclass(kind, value, path, arrays)
    if kind is np.ndarray:
        if not isinstance(value, str) or value not in arrays:
            _fail(path, f"is not one of the arrays (found {value!r})")
        return np.asarray(arrays[value])
    if kind is tuple or origin is tuple:
        if not isinstance(value, list | tuple):
            _fail(path, f"is not a sequence (found {value!r})")
        return tuple(
            _decode(k, v, _join(path, i), arrays)
            for i, (k, v) in enumerate(zip(_item_kinds(kind, value, path), value, strict=True))
        )
    return _decode_scalar(kind, value, path)


def _item_kinds(kind, value, path):
    """The annotation of each item of a tuple: ``tuple`` (anything), ``tuple[X, ...]``
    or ``tuple[X, Y]``."""
    items = typing.get_args(kind)
    if not items:
        return [typing.Any] * len(value)
    if items[-1] is Ellipsis:
        return [items[0]] * len(value)
    if len(items) != len(value):
        _fail(path, f"has {len(value)} items, not {len(items)}")
    return list(items)


def _decode_dataclass(kind, value, path, arrays):
    if not isinstance(value, dict):
        _fail(path, f"is not a table of {kind.__name__} (found {value!r})")
    hints = typing.get_type_hints(kind)
    names = [f.name for f in dataclasses.fields(kind)]
    missing = [n for n in names if n not in value]
    if missing:
        _fail(path, f"has no field {missing[0]!r}")
    unknown = sorted(set(value) - set(names))
    if unknown:
        _fail(path, f"has an unknown field {unknown[0]!r}")
    return kind(**{n: _decode(hints[n], value[n], _join(path, n), arrays) for n in names})


_SCALARS = {float: "a number", int: "an integer", bool: "true or false", str: "a string"}


def _decode_scalar(kind, value, path):
    if kind is typing.Any or kind is object:
        return tuple(value) if isinstance(value, list) else value
    if kind is float and isinstance(value, int | float) and not isinstance(value, bool):
        return float(value)
    if kind is int and isinstance(value, int) and not isinstance(value, bool):
        return value
    if kind in (bool, str) and isinstance(value, kind):
        return value
    if kind in _SCALARS:
        _fail(path, f"is not {_SCALARS[kind]} (found {value!r})")
    raise TypeError(f"{path}: a {kind} cannot be decoded")


def array_shapes(value):
    """The shapes of the arrays of a dataclass instance, by dotted field path."""
    return {k: np.shape(v) for k, v in encode(value)[0].items()}
