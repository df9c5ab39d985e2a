"""``fefric.sweep``: a parameter study from Python, e.g. in a notebook.

>>> import fefric
>>> fefric.sweep is sweep
True
"""

import copy
import tempfile
from pathlib import Path

from fefric.errors import InputError
from fefric.io.scene import Scene, scene_to_dict
from fefric.validate import read_toml

from .execute import run_sweep
from .spec import SweepSpec, _check_zip, parameters_from_table

__all__ = ["sweep", "spec_from_python"]


def _base(base):
    """(scene table, folder of its mesh file, file name) of a Scene, a table or a path."""
    if isinstance(base, Scene):
        return scene_to_dict(base), Path("."), base.file
    if isinstance(base, dict):
        return copy.deepcopy(base), Path("."), None
    if isinstance(base, str | Path):
        return read_toml(base), Path(base).parent, str(base)
    raise InputError("base", type(base).__name__, "must be a Scene, a scene table or a path")


def spec_from_python(base, grid, mode="grid"):
    """The :class:`SweepSpec` of :func:`sweep`'s arguments."""
    table, base_dir, base_file = _base(base)
    if isinstance(grid, list | tuple):  # explicit variants: {key: value} each
        if not grid or not all(isinstance(v, dict) for v in grid):
            raise InputError("grid", "[...]", "a list of variants must hold {key: value} dicts")
        names = list(grid[0])
        for i, v in enumerate(grid):
            if list(v) != names:
                raise InputError(f"grid[{i}]", sorted(v), f"must set the keys {names}")
        grid, mode = {k: [v[k] for v in grid] for k in names}, "zip"
    if not isinstance(grid, dict):
        raise InputError("grid", type(grid).__name__, "must be a dict {key: values} or a list")
    if mode not in ("grid", "zip"):
        raise InputError("mode", mode, "must be 'grid' (all combinations) or 'zip'")
    parameters = parameters_from_table(grid)
    if mode == "zip":
        _check_zip(parameters)
    return SweepSpec(
        table,
        parameters,
        mode,
        base_dir=base_dir,
        base_file=base_file if not isinstance(base, Scene) else None,
    )


def sweep(
    base,
    grid,
    client=None,
    *,
    mode="grid",
    out=None,
    resume=False,
    workers=None,
    quiet=True,
    write_vtu=True,
):
    """Run a parameter study; return its summary as a list of dicts, one per variant.

    Parameters
    ----------
    base : the base scene: a :class:`fefric.io.scene.Scene`, a scene table (dict) or
        a scene file's path.
    grid : ``{key: values}`` with scene keys as in a sweep file's ``[parameters]``
        (``"friction.theta": [0.0, 0.3]``, ``"load.1.direction": {"start": 0,
        "stop": 6.28, "num": 36, "endpoint": False}``), combined as ``mode`` says; or
        a list of variants, ``[{key: value, ...}, ...]`` (each dict one variant).
    client : a ``dask.distributed.Client`` to run on (left open); default: a
        LocalCluster of ``workers`` (default: one per core) single-threaded processes,
        closed at the end.
    mode : "grid" (all combinations, the last key fastest) or "zip".
    out : the sweep's folder (default: a new temporary folder, kept).
    resume : skip the variants whose folder holds their finished run.
    quiet : no progress output (else on stderr).
    write_vtu : write each variant's VTU series (False: history and checkpoint only).

    Returns
    -------
    list of dict
        The rows of ``summary.csv`` (README, "Parameter studies"): ``variant``, the
        varied keys, ``status``, the final forces, ratios, wear, Newton statistics,
        ``wall_s``, ``worker``; missing values are None. Each row also has ``folder``,
        the variant's run folder. ``pandas.DataFrame(rows)`` makes a data frame.

    Raises
    ------
    fefric.errors.InputError
        For a bad key or value of any variant, before anything runs.
    KeyboardInterrupt
        After an interrupt, once the finished variants and the summary are written
        (``resume=True`` continues).
    """
    spec = spec_from_python(base, grid, mode)
    out = Path(out) if out is not None else Path(tempfile.mkdtemp(prefix="fefric-sweep-"))
    outcome = run_sweep(
        spec, out, client=client, workers=workers, resume=resume, quiet=quiet, write_vtu=write_vtu
    )
    if outcome.interrupted:
        raise KeyboardInterrupt
    return [{**row, "folder": str(outcome.out_dir / row["variant"])} for row in outcome.rows]
