"""What a run needs of this machine, checked before any file is touched.

The scene schema (:mod:`fefric.io.scene`) checks the scene alone, so that a scene
validates to the same :class:`~fefric.io.scene.Scene` on every machine (a sweep's client
and its workers). :func:`preflight` checks what this machine must have to run it: the
sparse solver backend, pyamg for the iterative path, Gmsh for a curved body, and the
memory to assemble the mesh. :func:`fefric.run.run_scene` calls it first (and so
``fefric run``), and each sweep worker before its scratch folder is made; a refusal is
one :class:`~fefric.errors.InputError` line naming the key, its value and what is
missing.
"""

from decimal import Decimal

from . import machine
from .errors import InputError
from .fem import shapes
from .fem.elasticity import assembly_bytes
from .fem.mesh import box_cell_count
from .solve import factorization
from .validate import Shown

__all__ = ["preflight"]


def preflight(scene, solver=None):
    """InputError unless this machine can run ``scene`` (``solver``: the Newton path the
    run takes instead of ``solver.linear``), attributed to the scene's file if it has one."""
    try:
        _check_solver(scene, solver)
        if scene.mesh.shape is not None:
            shapes.load_gmsh()
        _check_memory(scene.mesh)
    except InputError as err:
        raise (err.in_file(scene.file) if scene.file else err) from None


def _check_solver(scene, solver):
    backend = scene.solver.backend
    if backend == "pardiso" and not factorization.pardiso_available():
        raise InputError(
            "solver.backend",
            backend,
            "needs MKL PARDISO, which is not installed (pip install mkl); use 'auto' or 'superlu'",
        )
    linear = solver or scene.solver.linear
    if linear == "iterative" and not machine.pyamg_installed():
        key = "solver.linear" if solver is None else "solver"
        raise InputError(
            key,
            linear,
            "needs pyamg, which is not installed (pip install 'fefric[large]'); use 'auto'",
        )


def _gigabytes(n):
    """``n`` bytes in GB, also for counts beyond the floating-point range (a mesh that
    could never exist: cells = [1e308, 1e308, 1e308]).

    >>> _gigabytes(2_500_000_000), _gigabytes(10**930)
    ('2.5 GB', '1.00e+921 GB')
    """
    try:
        return f"{n / 1e9:.3g} GB"
    except OverflowError:  # an int beyond the floats
        return f"{Decimal(n) / 10**9:.3g} GB"


def _count(n):
    """A count with thousands separators, or in powers of ten past 1e15 (not 600 digits).

    >>> _count(4_000_000_000), _count(10**616)
    ('4,000,000,000', '1.00e+616')
    """
    return f"{n:,}" if n < 10**15 else f"{Decimal(n):.3g}"


def _check_memory(spec):
    """Refuse a mesh whose assembly alone cannot fit in the memory available (a lower
    bound, :func:`fefric.fem.elasticity.assembly_bytes`: the run needs several times
    more), before any array of the run is allocated."""
    if spec.block is not None:
        key, value, element = "mesh.file", spec.file, spec.block.element
        n_cells = spec.block.mesh.t.shape[1]
    elif spec.shape is not None:  # the estimate over 2.5: a lower bound of Gmsh's elements
        key, value, element = "mesh.size", spec.shape.size, spec.shape.element
        n_cells = int(shapes.estimated_cells(spec.shape) / 2.5)
    else:
        key, value, element = "mesh.cells", list(spec.cells), spec.element
        if max(value) >= 10**30:  # a float such as 1e308 read as its 309 digits
            value = Shown("[" + ", ".join(map(_count, value)) + "]")
        n_cells = box_cell_count(spec.cells, spec.element)
    need = assembly_bytes(element, n_cells)
    available = machine.available_memory()
    if available is not None and need > available:
        raise InputError(
            key,
            value,
            f"{_count(n_cells)} {element} elements need at least {_gigabytes(need)} of memory to "
            f"assemble the stiffness (the run several times more); "
            f"{_gigabytes(available)} are available",
        )
