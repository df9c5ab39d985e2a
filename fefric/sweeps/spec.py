"""The sweep file: a base scene, the parameters to vary, and the variants they make.

A sweep file (README, "Parameter studies") is TOML::

    scene = "block.toml"          # the base scene: a path (relative to this file) ...
    mode = "grid"                 # "grid": all combinations; "zip": the i-th values together

    [parameters]                  # scene keys (fefric.sweeps.keys) and their values
    friction.theta = [0.0, 0.3, 0.6]
    load.1.direction = {start = 0.0, stop = 6.283185307179586, num = 36, endpoint = false}

or names the base scene as a ``[scene]`` table instead of a path. Every variant is a
scene, validated by :func:`fefric.io.scene.scene_from_dict` before anything runs.

>>> spec = sweep_from_dict({"scene": {"mesh": {"box": [1.0, 0.5], "cells": [4, 2]},
...                                   "load": [{"steps": 2, "displacement": [0.1, -0.01]}]},
...                         "parameters": {"material": {"nu": [0.2, 0.3]},
...                                        "load.0.steps": {"start": 2, "stop": 4, "num": 2}}})
>>> [(v.id, v.values) for v in variants(spec)]  # doctest: +NORMALIZE_WHITESPACE
[('v000', (('material.nu', 0.2), ('load.0.steps', 2))),
 ('v001', (('material.nu', 0.2), ('load.0.steps', 4))),
 ('v002', (('material.nu', 0.3), ('load.0.steps', 2))),
 ('v003', (('material.nu', 0.3), ('load.0.steps', 4)))]
"""

import copy
import dataclasses
import itertools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fefric.errors import InputError
from fefric.io.scene import Scene, scene_from_dict, scene_to_dict
from fefric.validate import MAX_VARIANTS, Shown, check_keys, check_table, read_toml

from .keys import dotted, is_direction, parse_key, set_direction, set_key

__all__ = ["SweepSpec", "Parameter", "Variant", "read_sweep", "sweep_from_dict", "variants"]

MODES = ("grid", "zip")
_RANGE_KEYS = ("start", "stop", "num", "endpoint")


@dataclass(frozen=True)
class Parameter:
    """A scene key (its parts, see :mod:`fefric.sweeps.keys`) and the values it takes."""

    parts: tuple
    values: tuple

    @property
    def key(self):
        """The canonical dotted key, ``load.1.displacement.0``."""
        return dotted(self.parts)


@dataclass(frozen=True)
class SweepSpec:
    """A parsed sweep: the base scene table, the parameters and how they combine.

    ``base`` has a relative ``mesh.file`` taken from ``base_dir``; ``file`` names the
    sweep file in messages (None for a sweep built in Python).
    """

    base: dict
    parameters: tuple[Parameter, ...]
    mode: str = "grid"
    base_dir: Path = Path(".")
    file: str | None = None
    base_file: str | None = None

    @property
    def keys(self):
        return tuple(p.key for p in self.parameters)


@dataclass(frozen=True)
class Variant:
    """One scene of a sweep: its folder name, the values of the parameters, the scene."""

    index: int
    id: str
    values: tuple  # ((key, value), ...) in the order of the parameters
    scene: Scene


def read_sweep(path):
    """Read a sweep file; the base scene and mesh files are relative to its folder."""
    path = Path(path)
    return sweep_from_dict(read_toml(path), file=str(path), base_dir=path.parent)


def sweep_from_dict(doc, file=None, base_dir="."):
    """A :class:`SweepSpec` from the sweep table ``doc`` (the parsed TOML file)."""
    try:
        return _sweep(doc, file, Path(base_dir))
    except InputError as err:
        if err.file is None and file is not None:
            raise err.in_file(file) from None
        raise


def _sweep(doc, file, base_dir):
    check_table(doc, "sweep")
    check_keys(doc, ("scene", "mode", "parameters"), "")
    base, scene_dir, base_file = _base(doc.get("scene"), base_dir)
    mode = doc.get("mode", "grid")
    if mode not in MODES:
        raise InputError("mode", mode, "must be 'grid' (all combinations) or 'zip'")
    if "parameters" not in doc:
        raise InputError(
            "parameters", Shown("missing"), "a [parameters] table of scene keys to vary"
        )
    parameters = parameters_from_table(check_table(doc["parameters"], "parameters"))
    if mode == "zip":
        _check_zip(parameters)
    _check_count(parameters, mode)
    return SweepSpec(base, parameters, mode, scene_dir, file, base_file)


def _base(value, base_dir):
    """The base scene table, the folder its mesh file is relative to, its file name."""
    if value is None:
        raise InputError(
            "scene",
            Shown("missing"),
            "the base scene: a scene file's path or a [scene] table",
        )
    if isinstance(value, str):
        path = base_dir / value
        return read_toml(path), path.parent, str(path)
    if isinstance(value, dict):
        return value, base_dir, None
    raise InputError("scene", value, "must be a scene file's path or a [scene] table")


def parameters_from_table(table):
    """The parameters of a ``[parameters]`` table (nested tables or dotted keys)."""
    found = []
    _flatten(table, (), found)
    if not found:
        raise InputError("parameters", Shown("{}"), "name at least one scene key to vary")
    seen = set()
    for p in found:
        if p.key in seen:
            raise InputError(f"parameters.{p.key}", Shown("..."), "is given twice")
        seen.add(p.key)
    return tuple(found)


def _is_range(value):
    return isinstance(value, dict) and any(k in value for k in ("start", "stop", "num"))


def _flatten(table, prefix, found):
    for name, value in table.items():
        parts = prefix + parse_key(name)
        if isinstance(value, dict) and not _is_range(value):
            _flatten(value, parts, found)
        else:
            found.append(Parameter(parts, _values(value, f"parameters.{dotted(parts)}")))


def _values(value, key):
    """The values of one parameter: a non-empty list, or ``{start, stop, num}``."""
    if _is_range(value):
        return _range(value, key)
    if isinstance(value, list | tuple) and len(value) > 0:
        return tuple(_plain(v) for v in value)
    raise InputError(
        key,
        Shown("[]") if isinstance(value, list | tuple) else value,
        "must be a non-empty list of values or {start, stop, num} (num evenly spaced "
        "values from start to stop)",
    )


def _plain(value):
    """numpy scalars as Python numbers (the scene's TOML record needs them)."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


def _finite(value, key):
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(key, value, "must be a finite number")
    return value


def _range(table, key):
    """``{start, stop, num, endpoint}`` as numpy.linspace: num values, stop included
    unless ``endpoint = false`` (for angles over a full turn)."""
    check_keys(table, _RANGE_KEYS, key)
    for name in ("start", "stop", "num"):
        if name not in table:
            raise InputError(f"{key}.{name}", Shown("missing"), "a range needs start, stop, num")
    start = _finite(table["start"], f"{key}.start")
    stop = _finite(table["stop"], f"{key}.stop")
    num = table["num"]
    if isinstance(num, bool) or not isinstance(num, int) or not 1 <= num <= MAX_VARIANTS:
        raise InputError(f"{key}.num", num, f"must be an integer from 1 to {MAX_VARIANTS:,}")
    endpoint = table.get("endpoint", True)
    if not isinstance(endpoint, bool):
        raise InputError(f"{key}.endpoint", endpoint, "must be true or false")
    values = np.linspace(start, stop, num, endpoint=endpoint)
    # integer ends and integer steps give integers (load.N.steps, max_iterations)
    if all(isinstance(v, int) for v in (start, stop)) and np.all(values == np.round(values)):
        return tuple(int(v) for v in values)
    return tuple(float(v) for v in values)


def _check_count(parameters, mode):
    """At most :data:`~fefric.validate.MAX_VARIANTS` variants (each is validated as a
    scene before the sweep starts; a grid multiplies its lists' lengths)."""
    counts = [len(p.values) for p in parameters]
    count = counts[0] if mode == "zip" else math.prod(counts)
    if count > MAX_VARIANTS:
        shown = " x ".join(map(str, counts)) if mode == "grid" else str(count)
        raise InputError(
            "parameters",
            Shown(f"{shown} = {count:,} variants"),
            f"must make at most {MAX_VARIANTS:,} variants (split the sweep, or use mode = 'zip')",
        )


def _check_zip(parameters):
    n = len(parameters[0].values)
    for p in parameters[1:]:
        if len(p.values) != n:
            raise InputError(
                f"parameters.{p.key}",
                Shown(f"{len(p.values)} values"),
                f"mode 'zip' needs the same number of values for every key "
                f"({parameters[0].key} has {n})",
            )


def combinations(spec):
    """The values of each variant, in order: the grid in the order of the keys (the
    last key varies fastest), or the zipped lists."""
    lists = [p.values for p in spec.parameters]
    if spec.mode == "zip":
        return list(zip(*lists, strict=True))
    return list(itertools.product(*lists))


def variant_id(index, count):
    """Folder name of variant ``index`` of ``count``: ``v007`` (zero-padded)."""
    return f"v{index:0{max(3, len(str(count - 1)))}d}"


def base_scene(spec):
    """The validated base scene (its errors name the base scene's file or table)."""
    try:
        return scene_from_dict(
            copy.deepcopy(spec.base), file=spec.base_file, base_dir=spec.base_dir
        )
    except InputError as err:
        if spec.base_file is None:  # a [scene] table of the sweep file
            raise InputError(f"scene.{err.key}", err.value, err.allowed, spec.file) from None
        raise


def variants(spec):
    """Every variant of ``spec`` as a validated scene; the first bad one raises an
    InputError naming the sweep file, the variant, the key and the value."""
    base = base_scene(spec)
    combos = combinations(spec)
    out = []
    for index, values in enumerate(combos):
        vid = variant_id(index, len(combos))
        try:
            scene = _variant_scene(spec, values)
        except InputError as err:
            where = f"{spec.file}: variant {vid}" if spec.file else f"variant {vid}"
            raise InputError(err.key, err.value, err.allowed, file=where) from None
        if scene.mesh == base.mesh:  # one copy of a mesh read from a file, not one each
            scene = dataclasses.replace(scene, mesh=base.mesh)
        pairs = tuple((p.key, v) for p, v in zip(spec.parameters, values, strict=True))
        out.append(Variant(index, vid, pairs, scene))
    return out


def _variant_scene(spec, values):
    doc = copy.deepcopy(spec.base)
    directions = []
    for p, value in zip(spec.parameters, values, strict=True):
        if is_direction(p.parts):
            directions.append((p.parts, value))
        else:
            set_key(doc, p.parts, copy.deepcopy(value))
    for parts, value in directions:  # after the displacements they turn
        set_direction(doc, parts, value)
    return scene_from_dict(doc, base_dir=spec.base_dir)


def spec_record(spec):
    """The sweep as a self-contained TOML table (``DIR/sweep.toml``): the validated base
    scene inlined, with its mesh file's absolute path."""
    parameters = {p.key: list(p.values) for p in spec.parameters}
    return {"mode": spec.mode, "scene": scene_to_dict(base_scene(spec)), "parameters": parameters}
