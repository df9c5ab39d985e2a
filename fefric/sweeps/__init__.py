"""Parameter studies: many variants of a scene run on Dask (``fefric sweep``).

- :mod:`~fefric.sweeps.keys`, :mod:`~fefric.sweeps.spec`: the sweep file, scene keys,
  the variants (each validated before anything runs);
- :mod:`~fefric.sweeps.task`: one variant on a worker;
- :mod:`~fefric.sweeps.cluster`: Dask clients (a local cluster, or a scheduler's);
- :mod:`~fefric.sweeps.execute`: the variants on a Dask cluster;
- :mod:`~fefric.sweeps.folders`, :mod:`~fefric.sweeps.summary`: the sweep's folder and
  ``summary.csv``;
- :func:`sweep` (also ``fefric.sweep``): the same from Python.

dask and distributed are imported only when variants run (``pip install
'fefric[cluster]'``).
"""

from .api import spec_from_python, sweep
from .cluster import local_client, scheduler_client
from .execute import SweepOutcome, run_sweep
from .spec import SweepSpec, Variant, read_sweep, sweep_from_dict, variants

__all__ = [
    "sweep",
    "spec_from_python",
    "run_sweep",
    "local_client",
    "scheduler_client",
    "SweepOutcome",
    "SweepSpec",
    "Variant",
    "read_sweep",
    "sweep_from_dict",
    "variants",
]
