"""``fefric plot``: pictures of one field of a written step, off screen (no display).

3D: one picture with two views of the deformed block — the contact face seen from the
plane (looking along the plane normal n into the block, parallel projection) and an
oblique view from the plane's side — each with labelled axes in mesh length units and a
triad, and the colour bar beside the views. Its title names the field, what is shown of
a vector or tensor (``magnitude`` by default, or a component) and the unit.

2D: the deformed block in its plane, and the curves along the contact face against the
coordinate along t1 (matplotlib): the contact pressure p, the tangential traction q
(the t1 component of the plane's traction on the block) and, with wear, the wear depth.

Where the pictures go (``out``): a name ending in ``.png`` is the picture of the block
(in 2D the curves go beside it, ``NAME_contact.png``); anything else is a folder, made if
needed, that gets ``FIELD_step_NNNNN.png`` (and in 2D ``contact_step_NNNNN.png``).
Without ``out`` the folder is ``DIR/pictures/``.

This module chooses the step, the field and what is shown of it; the views are drawn by
:mod:`fefric.io.plot_views` (pyvista), the curves by :mod:`fefric.io.plot_curves`
(matplotlib).
"""

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fefric.errors import InputError
from fefric.io.folder import SCENE_FILE, SERIES_FILE, output_file, step_of
from fefric.io.output import read_pvd
from fefric.io.plot_curves import contact_curves, curves_figure
from fefric.io.plot_views import RenderingUnavailable, check_rendering, quiet_vtk, render_views
from fefric.solve.fields import STRESS_COMPONENTS

__all__ = [
    "plot_field",
    "available_fields",
    "contact_curves",
    "curves_figure",
    "scalar_title",
    "Plotted",
    "RenderingUnavailable",
    "check_rendering",
]

#: the unit of each field written by ``fefric run`` (consistent units: lengths in mesh
#: units, stresses in the units of material.E)
UNITS = {
    "displacement": "length",
    "slip": "length",
    "wear_depth": "length",
    "counterface_wear_depth": "length",
    "stress": "units of E",
    "von_mises": "units of E",
    "contact_pressure": "units of E",
    "contact_traction": "units of E",
    "dissipation": "E × length",
    "contact_status": "0 open, 1 stick, 2 slip",
}
_VECTOR_COMPONENTS = ("x", "y", "z")
_TENSOR_COMPONENTS = tuple(a + b for a in "xyz" for b in "xyz")


@dataclass
class Plotted:
    """What :func:`plot_field` drew: the files, the colour bar's title, and in 2D the
    curves along the contact face (see :func:`contact_curves`)."""

    files: list
    title: str
    curves: dict = field(default_factory=dict)


def _step_entries(out_dir):
    entries = read_pvd(out_dir)
    if not entries:
        raise InputError("DIR", str(out_dir), f"has no {SERIES_FILE} with written steps")
    return [(step_of(Path(name).name), time, name) for time, name in entries]


def available_fields(mesh):
    """Point and cell data names of a pyvista mesh."""
    return sorted(set(mesh.point_data.keys()) | set(mesh.cell_data.keys()))


def _components(values):
    """The component names of a field's values: () for a scalar."""
    if values.ndim == 1:
        return ()
    width = values.reshape(len(values), -1).shape[1]
    if width == 6:
        return STRESS_COMPONENTS
    if width == 9:
        return _TENSOR_COMPONENTS
    return _VECTOR_COMPONENTS[:width] if width <= 3 else tuple(str(i) for i in range(width))


def _shown_values(name, values, component):
    """The scalar that colours the mesh, and what it is ("magnitude", "z", "xy", "")."""
    names = _components(values)
    if not names:
        if component not in (None, "magnitude"):
            raise InputError("--component", component, f"{name} is a scalar: leave it out")
        return values, ""
    flat = values.reshape(len(values), -1)
    if component in (None, "magnitude"):
        return np.linalg.norm(flat, axis=1), "magnitude"
    if component not in names:
        raise InputError("--component", component, "must be magnitude or " + ", ".join(names))
    return flat[:, names.index(component)], component


def scalar_title(name, shown):
    """The colour bar's title: the field, what is shown of it, its unit.

    >>> scalar_title("displacement", "magnitude")
    'displacement (magnitude) [length]'
    >>> scalar_title("contact_pressure", "")
    'contact_pressure [units of E]'
    """
    text = name + (f" ({shown})" if shown else "")
    unit = UNITS.get(name)
    return f"{text} [{unit}]" if unit else text


def _plane_basis(out_dir, dim):
    """The plane's normal n and tangent t1 of the run's scene.toml (default: the last
    axis), as in fefric.contact.plane: t1 = global x projected onto the plane (y if x is
    normal to it). Three components each."""
    from fefric.io.scene import read_toml

    normal = np.zeros(3)
    normal[dim - 1] = 1.0
    scene_file = Path(out_dir) / SCENE_FILE
    if scene_file.exists():
        given = read_toml(scene_file).get("plane", {}).get("normal")
        if given is not None and np.linalg.norm(given) > 0:
            normal[: len(given)] = given
    normal /= np.linalg.norm(normal)
    axis = np.array([1.0, 0.0, 0.0])
    if abs(axis @ normal) > 1.0 - 1e-12:
        axis = np.array([0.0, 1.0, 0.0])
    t1 = axis - (axis @ normal) * normal
    return normal, t1 / np.linalg.norm(t1)


def _check_out(out):
    """``out`` as a picture file (``.png``: not a folder, in a writable folder) or a
    folder (not a file), checked before any work."""
    if out.suffix.lower() == ".png":
        output_file(out, "--out")
    elif out.exists() and not out.is_dir():
        raise InputError("--out", str(out), "is a file; give a folder or a name ending in .png")


def _targets(out, out_dir, field, step, dim):
    """(picture of the block, picture of the curves or None) for ``out``."""
    out = Path(out) if out is not None else Path(out_dir) / "pictures"
    if out.suffix.lower() == ".png":
        curves = out.with_name(f"{out.stem}_contact.png") if dim == 2 else None
        return out, curves
    curves = out / f"contact_step_{step:05d}.png" if dim == 2 else None
    return out / f"{field}_step_{step:05d}.png", curves


def _written_step(entries, step):
    """The (number, time, file) entry of ``step`` (None: the last written one)."""
    if step is None:
        return entries[-1]
    match = [e for e in entries if e[0] == step]
    if not match:
        shown = ", ".join(str(e[0]) for e in entries[:20])
        more = ", ..." if len(entries) > 20 else ""
        raise InputError("--step", step, f"no such written step; written: {shown}{more}")
    return match[0]


def _colours(field, values):
    """The colour bar's range (the finite values' extremes) and colour map."""
    if field == "contact_status":
        return (0.0, 2.0), ["#440154", "#21918c", "#fde725"]  # open, stick, slip
    finite = values[np.isfinite(values)]
    low, high = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    if high <= low:
        high = low + (abs(low) or 1.0) * 1e-6
    return (low, high), "viridis"


def plot_field(
    out_dir, field, out=None, step=None, component=None, warp_factor=1.0, window_size=(1500, 600)
):
    """Draw ``field`` of a written step on the deformed block; save PNG pictures.

    Parameters
    ----------
    out_dir : str or Path
        A results folder (``results.pvd`` and ``step_*.vtu``).
    field : str
        Point or cell data name.
    out : str or Path, optional
        A ``.png`` file or a folder (module docstring); default ``out_dir/pictures/``.
    step : int, optional
        Step number (as in history.csv); default the last written step.
    component : str, optional
        Of a vector (``x``, ``y``, ``z``) or a tensor (``xx``, ``xy``, ...); default
        (or ``"magnitude"``) the magnitude.
    warp_factor : float
        Scale of the displacement the mesh is warped by (if ``displacement`` exists).
    window_size : (int, int)
        Size in pixels of the picture of a 3D block; a 2D one is narrower.

    Returns
    -------
    Plotted
    """
    import pyvista

    out_dir = Path(out_dir)
    if out is not None:
        _check_out(Path(out))
    entries = _step_entries(out_dir)
    check_rendering()
    pyvista.OFF_SCREEN = True
    quiet_vtk()
    number, time, name = _written_step(entries, step)
    mesh = pyvista.read(out_dir / name)
    fields = available_fields(mesh)
    if field not in fields:
        raise InputError("--field", field, "no such field; available: " + ", ".join(fields))
    dim = 2 if np.allclose(mesh.points[:, 2], 0.0) else 3
    normal, t1 = _plane_basis(out_dir, dim)
    reference = mesh.copy()
    if "displacement" in mesh.point_data and warp_factor:
        mesh = mesh.warp_by_vector("displacement", factor=warp_factor)
    data = mesh.point_data if field in mesh.point_data else mesh.cell_data
    values, shown = _shown_values(field, np.asarray(data[field]), component)
    scalars = f"{field} ({shown})" if shown else field
    data[scalars] = values
    clim, cmap = _colours(field, values)
    step_number = number if number is not None else len(entries)
    picture, curves_path = _targets(out, out_dir, field, step_number, dim)
    title = scalar_title(field, shown)
    text = f"step {step_number}, t = {time:g}"
    if warp_factor and "displacement" in mesh.point_data:
        text += ", deformed" + (f" × {warp_factor:g}" if warp_factor != 1.0 else "")
    render_views(mesh, scalars, clim, cmap, title, text, picture, dim, normal, t1, window_size)
    plotted = Plotted([picture], title)
    if curves_path is not None:
        plotted.curves = contact_curves(reference, t1)
        if plotted.curves:
            figure = curves_figure(
                plotted.curves, f"contact face, step {step_number}, t = {time:g}"
            )
            figure.savefig(curves_path, dpi=100)
            plotted.files.append(curves_path)
    return plotted
