"""fefric: FE frictional contact with anisotropic friction and wear (Mróz & Stupkiewicz 1994).

The public API is the names in ``__all__`` (README, "Python API"):

- :func:`load_scene` (a scene file), :func:`scene_from_dict` (a dict with the tables of a
  scene file) and :func:`default_scene` give a validated :class:`Scene`;
- :func:`run_scene` runs it into a folder (the files of ``fefric run``) and returns a
  :class:`RunSummary`; :func:`read_history` reads that folder's ``history.csv``,
  :func:`read_series` its fields (the ``results.pvd`` series: ``[(time, meshio.Mesh)]``);
- :func:`law_from_table` builds the friction law of one ``[friction]`` table;
  :func:`load_law` reads a law file, which may also hold a ``[wear]`` table, and returns
  both laws as a :class:`LawFile` ``(friction, wear)``; :func:`point_rule` evaluates a
  law's rule (α(β), t_n, t_t, d̃) at slip directions β; :func:`search_limits` (the
  search of ``fefric fit limit``: families, terms, p), :func:`fit_limit` (one family) and
  :func:`fit_wear` fit laws to measured data, :func:`limit_law` builds a law of a family
  from its coefficients;
- :func:`sweep` runs many variants of a scene on Dask (``fefric sweep``; needs the
  ``cluster`` extra) and returns their summary rows;
- bad input raises :class:`InputError`, a step that cannot converge
  :class:`ConvergenceError`.

A 2D block pressed onto the plane and slid in full slip: the friction force is μ times
the normal force (Coulomb, μ = 0.3).

>>> import tempfile
>>> import fefric
>>> scene = fefric.scene_from_dict({
...     "mesh": {"box": [1.0, 0.25], "cells": [8, 2]},
...     "friction": {"limit": "coulomb", "mu": 0.3},
...     "load": [{"steps": 2, "displacement": [0.0, -0.01]},
...              {"steps": 2, "displacement": [0.05, -0.01]}],
... })
>>> with tempfile.TemporaryDirectory() as out:
...     summary = fefric.run_scene(scene, out)
...     history = fefric.read_history(out)
>>> summary.steps, len(history["step"])
(4, 4)
>>> last = {key: float(values[-1]) for key, values in history.items()}
>>> round(-last["Ft1"] / last["Fn"], 9), last["n_slip"] == last["n_contact"]
(0.3, True)

The names are imported when first used, so that ``import fefric`` stays light.
"""

import importlib

__version__ = "0.1.0"

#: public name -> the module that defines it
_EXPORTS = {
    "Scene": "fefric.io.scene",
    "load_scene": "fefric.io.scene",
    "scene_from_dict": "fefric.io.scene",
    "default_scene": "fefric.io.scene",
    "run_scene": "fefric.run",
    "RunSummary": "fefric.run",
    "read_history": "fefric.io.history",
    "read_series": "fefric.io.output",
    "law_from_table": "fefric.laws.table",
    "load_law": "fefric.laws.table",
    "LawFile": "fefric.laws.table",
    "point_rule": "fefric.laws.rule",
    "limit_law": "fefric.laws.fitting",
    "fit_limit": "fefric.laws.fitting",
    "fit_wear": "fefric.laws.fitting",
    "search_limits": "fefric.laws.fit_search",
    "sweep": "fefric.sweeps.api",
    "InputError": "fefric.errors",
    "ConvergenceError": "fefric.errors",
}

__all__ = ["__version__", *_EXPORTS]


def __getattr__(name):
    if name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'fefric' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_EXPORTS))
