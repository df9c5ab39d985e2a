"""``fefric plot``: pictures of one field of a written step, off screen (no display).

What is coloured: a field of the whole block (``displacement``, ``stress``,
``von_mises``) on the deformed block; a contact field (``contact_pressure``,
``contact_traction``, ``contact_status``, ``slip``, ``dissipation``, ``wear_depth``) on
the contact face alone (the run's ``contact_face/`` series), with the colour range of
the face's values, and the rest of the block grey: the contact fields are zero away from
the face, and a range from 0 would hide the variation over the face.

3D: one picture with two views — the contact face seen from the plane (looking along
the plane normal n into the block, parallel projection) and an oblique view from the
plane's side — each with labelled axes in mesh length units and a triad, and the colour
bar beside the views. Its title names the field, what is shown of a vector or tensor
(``magnitude`` by default, or a component) and the unit. ``contact_status`` has a bar of
three colours: open, stick (closed without friction), slip.

2D: the deformed block in its plane (a contact field drawn along its contact line), and
the curves along the contact face against the coordinate along t1 (matplotlib): the
contact pressure p, the tangential traction q (the t1 component of the plane's traction
on the block), with friction the stick and slip zones, with wear the wear depth.

A counterface series (``DIR/counterface``) is drawn as the wear track in the plane.

Where the pictures go (``out``): a name ending in ``.png`` is the picture of the block
(in 2D the curves go beside it, ``NAME_contact.png``); anything else is a folder, made if
needed, that gets ``FIELD_step_NNNNN.png`` (and in 2D ``contact_step_NNNNN.png``).
Without ``out`` the folder is ``DIR/pictures/``.

This module chooses the step, the field and what is shown of it; the folder's files are
read by :mod:`fefric.io.plot_folder`, the views drawn by :mod:`fefric.io.plot_views`
(pyvista), the curves by :mod:`fefric.io.plot_curves` (matplotlib).
"""

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fefric.errors import InputError
from fefric.io.folder import CONTACT_FACE_FOLDER, output_file
from fefric.io.plot_curves import contact_curves, curves_figure
from fefric.io.plot_folder import plane_basis, read_vtu, series_kind, written_steps
from fefric.io.plot_views import (
    Drawing,
    RenderingUnavailable,
    check_rendering,
    quiet_vtk,
    render_views,
)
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
    "CONTACT_FIELDS",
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
#: the fields that live on the contact face (zero elsewhere): drawn on the face alone
CONTACT_FIELDS = (
    "contact_pressure",
    "contact_traction",
    "contact_status",
    "slip",
    "dissipation",
    "wear_depth",
)
_VECTOR_COMPONENTS = ("x", "y", "z")
_TENSOR_COMPONENTS = tuple(a + b for a in "xyz" for b in "xyz")
#: contact_status: the colour of each state (open, stick, slip)
STATUS_COLOURS = ("#440154", "#21918c", "#fde725")


@dataclass
class Plotted:
    """What :func:`plot_field` drew: the files, the colour bar's title, the colour range,
    what was coloured, the run's dimension, and in 2D the curves along the contact face
    (see :func:`contact_curves`)."""

    files: list
    title: str
    curves: dict = field(default_factory=dict)
    clim: tuple = (0.0, 1.0)
    coloured: str = "block"  # what the colours are on: "block", "face" or "counterface"
    dim: int = 3


def available_fields(mesh):
    """Point and cell data names of a pyvista mesh (``block_node`` is bookkeeping)."""
    names = set(mesh.point_data.keys()) | set(mesh.cell_data.keys())
    return sorted(names - {"block_node"})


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
    """The scalar that colours the mesh, and what it is ("magnitude", "z", "xy", "").

    The magnitude of a symmetric tensor's six components counts each shear twice, as
    the full tensor's Frobenius norm."""
    names = _components(values)
    if not names:
        if component not in (None, "magnitude"):
            raise InputError("--component", component, f"{name} is a scalar: leave it out")
        return values, ""
    flat = values.reshape(len(values), -1)
    if component in (None, "magnitude"):
        weights = np.array([1.0, 1.0, 1.0, 2.0, 2.0, 2.0]) if names == STRESS_COMPONENTS else 1.0
        return np.sqrt(np.sum(weights * flat**2, axis=1)), "magnitude"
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


def _check_out(out):
    """``out`` as a picture file (``.png``: not a folder, in a writable folder, made if
    missing) or a folder (not a file), checked before any work."""
    if out.suffix.lower() == ".png":
        output_file(out, "--out")
    elif out.exists() and not out.is_dir():
        raise InputError("--out", str(out), "is a file; give a folder or a name ending in .png")


def _targets(out, out_dir, field, step, curves):
    """(picture of the block, picture of the curves or None) for ``out``."""
    out = Path(out) if out is not None else Path(out_dir) / "pictures"
    if out.suffix.lower() == ".png":
        return out, out.with_name(f"{out.stem}_contact.png") if curves else None
    return (
        out / f"{field}_step_{step:05d}.png",
        out / f"contact_step_{step:05d}.png" if curves else None,
    )


def _written_step(steps, number):
    """The written step ``number`` (None: the last written one)."""
    if number is None:
        return steps[-1]
    match = [s for s in steps if s.number == number]
    if not match:
        shown = ", ".join(str(s.number) for s in steps[:20])
        more = ", ..." if len(steps) > 20 else ""
        raise InputError("--step", number, f"no such written step; written: {shown}{more}")
    return match[0]


def _colours(field, values):
    """The colour bar's range (the finite values' extremes) and colour map."""
    if field == "contact_status":
        return (-0.5, 2.5), list(STATUS_COLOURS)  # 0, 1, 2 at the middles of the colours
    finite = values[np.isfinite(values)]
    low, high = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    if high <= low:
        high = low + (abs(low) or 1.0) * 1e-6
    return (low, high), "viridis"


def _dimension(mesh, kind):
    """The run's dimension from the cells (not the coordinates: a block 1e-8 thick is
    still 3D): the block's cells are of its dimension, a face's or a track's one less."""
    cell = int(mesh.get_cell(0).dimension)
    return cell if kind == "block" else cell + 1


def _warped(mesh, warp_factor):
    if "displacement" in mesh.point_data and warp_factor:
        return mesh.warp_by_vector("displacement", factor=warp_factor)
    return mesh


def _status_labels(mesh):
    """The names of the three contact states (a frictionless run has no slip field:
    its state 1 is "closed")."""
    return ("open", "stick" if "slip" in mesh.point_data else "closed", "slip")


def _face(out_dir, step, field):
    """The contact face of ``step`` (the run's ``contact_face/`` series)."""
    folder = Path(out_dir) / CONTACT_FACE_FOLDER
    if not folder.is_dir():
        raise InputError(
            "--field",
            field,
            f"a contact field, drawn on the contact face, and {folder} is missing (fefric "
            "run writes it since 0.1.0: run the scene again, or plot a field of the block)",
        )
    return read_vtu(folder / step.name)


def _drawing(out_dir, step, field, component, warp_factor):
    """What to draw of ``field`` at ``step``: a :class:`~fefric.io.plot_views.Drawing`."""
    kind = series_kind(out_dir)
    mesh = read_vtu(Path(out_dir) / step.name)
    fields = available_fields(mesh)
    if field not in fields:
        raise InputError("--field", field, "no such field; available: " + ", ".join(fields))
    dim = _dimension(mesh, kind)
    normal, t1 = plane_basis(out_dir, dim)
    block, coloured = None, mesh
    if kind == "block" and field in CONTACT_FIELDS:
        block, coloured, kind = mesh, _face(out_dir, step, field), "face"
    values, shown = _shown_values(field, np.asarray(coloured[field]), component)
    scalars = f"{field} ({shown})" if shown else field
    coloured = _warped(coloured, warp_factor)
    data = coloured.point_data if field in coloured.point_data else coloured.cell_data
    data[scalars] = values
    clim, cmap = _colours(field, values)
    text = f"step {step.number}, t = {step.time:g}"
    if warp_factor and "displacement" in mesh.point_data:
        text += ", deformed" + (f" × {warp_factor:g}" if warp_factor != 1.0 else "")
    return Drawing(
        block=None if block is None else _warped(block, warp_factor),
        coloured=coloured,
        kind=kind,
        scalars=scalars,
        clim=clim,
        cmap=cmap,
        labels=_status_labels(mesh) if field == "contact_status" else None,
        title=scalar_title(field, shown),
        text=text,
        dim=dim,
        normal=normal,
        t1=t1,
    )


def plot_field(
    out_dir, field, out=None, step=None, component=None, warp_factor=1.0, window_size=(1500, 600)
):
    """Draw ``field`` of a written step (module docstring); save PNG pictures.

    Parameters
    ----------
    out_dir : str or Path
        A results folder (``results.pvd`` and ``step_*.vtu``), or its ``counterface/``
        or ``contact_face/`` series.
    field : str
        Point or cell data name.
    out : str or Path, optional
        A ``.png`` file or a folder (module docstring); default ``out_dir/pictures/``.
    step : int, optional
        Step number (as in history.csv); default the last written step.
    component : str, optional
        Of a vector (``x``, ``y``, ``z``) or a tensor (``xx``, ``yy``, ``zz``, ``xy``,
        ``yz``, ``xz``); default (or ``"magnitude"``) the magnitude.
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
    steps = written_steps(out_dir)
    written = _written_step(steps, step)
    check_rendering()
    pyvista.OFF_SCREEN = True
    quiet_vtk()
    drawing = _drawing(out_dir, written, field, component, warp_factor)
    with_curves = drawing.dim == 2 and series_kind(out_dir) != "counterface"
    picture, curves_path = _targets(out, out_dir, field, written.number, with_curves)
    render_views(drawing, picture, window_size)
    plotted = Plotted(
        [picture], drawing.title, clim=drawing.clim, coloured=drawing.kind, dim=drawing.dim
    )
    if curves_path is not None:
        face = out_dir / CONTACT_FACE_FOLDER if series_kind(out_dir) == "block" else out_dir
        plotted.curves = contact_curves(read_vtu(face / written.name), drawing.t1)
        title = f"contact face, step {written.number}, t = {written.time:g}"
        curves_figure(plotted.curves, title).savefig(curves_path, dpi=100)
        plotted.files.append(curves_path)
    return plotted
