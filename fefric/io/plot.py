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
"""

import functools
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fefric.errors import InputError
from fefric.io.folder import output_file
from fefric.io.output import read_pvd

__all__ = [
    "plot_field",
    "available_fields",
    "contact_curves",
    "curves_figure",
    "scalar_title",
    "Plotted",
    "RenderingUnavailable",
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
#: what marks a node of the contact face in a written step
_CONTACT_FIELDS = ("contact_pressure", "contact_traction", "slip", "wear_depth")


class RenderingUnavailable(RuntimeError):
    """VTK cannot draw off screen on this machine (missing OpenGL libraries)."""


#: a picture of 8 x 8 pixels, drawn in a child process: without the OpenGL libraries
#: VTK crashes (a segmentation fault, no Python error) instead of failing
_PROBE = (
    "import pyvista; pyvista.OFF_SCREEN = True; "
    "p = pyvista.Plotter(off_screen=True, window_size=[8, 8]); "
    "p.add_mesh(pyvista.Cube()); p.screenshot(); p.close()"
)


@functools.cache
def check_rendering():
    """Raise :class:`RenderingUnavailable`, with the packages to install, if VTK cannot
    draw off screen here (checked once per process, in a child process)."""
    try:
        probe = subprocess.run(
            [sys.executable, "-c", _PROBE], capture_output=True, text=True, timeout=120
        )
    except subprocess.TimeoutExpired:
        probe = None
    if probe is None or probe.returncode != 0:
        how = "timed out" if probe is None else f"ended with status {probe.returncode}"
        raise RenderingUnavailable(
            f"VTK cannot draw off screen here (a test picture {how}): it needs OpenGL "
            "libraries; on Debian/Ubuntu: apt-get install libegl1 libgl1-mesa-dri"
        )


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
        raise InputError("DIR", str(out_dir), "has no results.pvd with written steps")
    steps = []
    for time, name in entries:
        stem = Path(name).stem
        steps.append((int(stem.split("_")[-1]) if stem.startswith("step_") else None, time, name))
    return steps


def _quiet_vtk():
    """Silence VTK's log on stderr (e.g. "bad X server connection" when offscreen)."""
    try:
        from vtkmodules.vtkCommonCore import vtkLogger

        vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)
    except (ImportError, AttributeError):
        pass


def available_fields(mesh):
    """Point and cell data names of a pyvista mesh."""
    return sorted(set(mesh.point_data.keys()) | set(mesh.cell_data.keys()))


def _components(values):
    """The component names of a field's values: () for a scalar."""
    if values.ndim == 1:
        return ()
    width = values.reshape(len(values), -1).shape[1]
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
    scene_file = Path(out_dir) / "scene.toml"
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


def contact_curves(mesh, t1):
    """The contact fields along the contact face of a written step, sorted along t1.

    The nodes of the face are those that carry a contact field (pressure, traction,
    slip or wear ≠ 0). Returns a dict of arrays: ``s`` (reference coordinate along t1),
    ``p`` (contact_pressure), ``q`` (contact_traction · t1) and, where written,
    ``wear`` (wear_depth); empty if no node carries a contact field.
    """
    data = mesh.point_data
    on = np.zeros(mesh.n_points, dtype=bool)
    for name in _CONTACT_FIELDS:
        if name in data:
            values = np.asarray(data[name]).reshape(mesh.n_points, -1)
            on |= np.any(values != 0.0, axis=1)
    if not on.any():
        return {}
    s = np.asarray(mesh.points)[on] @ t1
    order = np.argsort(s, kind="stable")
    curves = {"s": s[order]}
    if "contact_pressure" in data:
        curves["p"] = np.asarray(data["contact_pressure"])[on][order]
    if "contact_traction" in data:
        traction = np.asarray(data["contact_traction"]).reshape(mesh.n_points, -1)[on][order]
        curves["q"] = traction[:, :3] @ t1[: traction.shape[1]]
    if "wear_depth" in data:
        curves["wear"] = np.asarray(data["wear_depth"])[on][order]
    return curves


def curves_figure(curves, title=""):
    """The matplotlib figure of p(s), q(s) and wear(s), one panel each, s shared."""
    from matplotlib.figure import Figure

    panels = [
        ("p", "contact pressure p [units of E]"),
        ("q", "tangential traction q = t·t1 [units of E]"),
        ("wear", "wear depth [length]"),
    ]
    panels = [(key, label) for key, label in panels if key in curves]
    fig = Figure(figsize=(7, 2.0 + 1.6 * len(panels)), layout="constrained")
    axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (key, label) in zip(axes, panels, strict=True):
        ax.plot(curves["s"], curves[key], "o-", ms=3, lw=1)
        ax.set_ylabel(label, fontsize=8)
        ax.axhline(0.0, color="0.6", lw=0.5)
        ax.grid(True, lw=0.3)
    axes[-1].set_xlabel("position along t1 on the contact face [length]")
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


def _camera_from(plotter, mesh, direction, up, parallel):
    centre = np.asarray(mesh.center)
    plotter.camera.focal_point = centre
    plotter.camera.position = centre - 2.0 * mesh.length * direction / np.linalg.norm(direction)
    plotter.camera.up = up
    if parallel:
        plotter.enable_parallel_projection()
    plotter.reset_camera()


def _add_block(plotter, mesh, scalars, clim, cmap, lighting=True):
    # tick labels with the decimals the block's size needs (not 4.9e-17 for a zero)
    decimals = max(0, 2 - int(np.floor(np.log10(max(mesh.length, 1e-300)))))
    plotter.add_mesh(
        mesh,
        scalars=scalars,
        clim=clim,
        cmap=cmap,
        show_edges=True,
        show_scalar_bar=False,
        lighting=lighting,
        ambient=0.35 if lighting else 0.0,
    )
    plotter.show_bounds(
        xtitle="x [length]",
        ytitle="y [length]",
        ztitle="z [length]",
        font_size=9,
        location="outer",
        fmt=f"%.{decimals}f",
        n_xlabels=4,
        n_ylabels=3,
        n_zlabels=3,
    )
    plotter.add_axes(interactive=False, line_width=3, viewport=(0.0, 0.0, 0.22, 0.22))


def _fill_view(plotter, mesh, aspect, padding=1.3):
    """Zoom a parallel projection so that the mesh fills the view (width : height =
    ``aspect``), leaving room for the axes' labels."""
    camera = plotter.camera
    direction = np.asarray(camera.focal_point) - np.asarray(camera.position)
    up = np.asarray(camera.up, dtype=float)
    right = np.cross(direction, up)
    right /= np.linalg.norm(right)
    up = np.cross(right, direction)
    up /= np.linalg.norm(up)
    xmin, xmax, ymin, ymax, zmin, zmax = mesh.bounds
    corners = np.array(
        [[x, y, z] for x in (xmin, xmax) for y in (ymin, ymax) for z in (zmin, zmax)]
    )
    half_width, half_height = 0.5 * np.ptp(corners @ right), 0.5 * np.ptp(corners @ up)
    camera.parallel_scale = padding * max(half_height, half_width / aspect, 1e-12)


def _render(mesh, scalars, clim, cmap, title, text, path, dim, normal, t1, window_size):
    import pyvista

    if dim == 2:
        shape, weights, views = (1, 2), [1.0, 0.3], ["plane"]
    else:
        shape, weights, views = (1, 3), [1.0, 1.0, 0.3], ["face", "oblique"]
    width = int(window_size[0] * sum(weights) / 2.3)
    height = int(window_size[1])
    view_width = width * weights[0] / sum(weights)
    if dim == 2:  # no taller than a wide block needs (and its labels)
        xmin, xmax, ymin, ymax, _, _ = mesh.bounds
        shape_ratio = (ymax - ymin) / max(xmax - xmin, 1e-300)
        height = int(np.clip(1.9 * view_width * shape_ratio + 200, 0.5 * height, height))
    plotter = pyvista.Plotter(
        off_screen=True,
        shape=shape,
        col_weights=weights,
        window_size=[width, height],
        border=False,
    )
    t2 = np.cross(normal, t1)
    for column, view in enumerate(views):
        plotter.subplot(0, column)
        _add_block(plotter, mesh, scalars, clim, cmap, lighting=view == "oblique")
        if view == "plane":
            plotter.view_xy()
            plotter.enable_parallel_projection()
            _fill_view(plotter, mesh, view_width / height, padding=1.2)
            label = "the block in its plane (x right, y up)"
        elif view == "face":
            # looking along n into the block, t1 to the right: the camera's up is -t2
            _camera_from(plotter, mesh, normal, -t2, parallel=True)
            _fill_view(plotter, mesh, view_width / height, padding=1.5)
            label = "contact face, seen from the plane"
        else:
            _camera_from(plotter, mesh, normal - 0.9 * t1 - 1.4 * t2, normal, parallel=False)
            label = "oblique view, from the plane's side"
        plotter.add_text(f"{label}\n{text}", font_size=9, position="upper_left")
    plotter.subplot(0, len(views))
    mapper = next(iter(plotter.renderers[0].actors.values())).mapper
    plotter.add_text(title.replace(" [", "\n["), font_size=9, position="upper_left")
    plotter.add_scalar_bar(
        title="",
        mapper=mapper,
        vertical=True,
        position_x=0.3,
        position_y=0.08,
        width=0.3,
        height=0.72,
        label_font_size=12,
        n_labels=5,
        fmt="%.3g",
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    plotter.screenshot(str(path))
    plotter.close()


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
    _quiet_vtk()
    if step is None:
        number, time, name = entries[-1]
    else:
        match = [e for e in entries if e[0] == step]
        if not match:
            shown = ", ".join(str(e[0]) for e in entries[:20])
            more = ", ..." if len(entries) > 20 else ""
            raise InputError("--step", step, f"no such written step; written: {shown}{more}")
        number, time, name = match[0]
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
    finite = values[np.isfinite(values)]
    low, high = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    if high <= low:
        high = low + (abs(low) or 1.0) * 1e-6
    cmap = "viridis"
    if field == "contact_status":
        low, high, cmap = 0.0, 2.0, ["#440154", "#21918c", "#fde725"]  # open, stick, slip
    step_number = number if number is not None else len(entries)
    picture, curves_path = _targets(out, out_dir, field, step_number, dim)
    title = scalar_title(field, shown)
    text = f"step {step_number}, t = {time:g}"
    if warp_factor and "displacement" in mesh.point_data:
        text += ", deformed" + (f" × {warp_factor:g}" if warp_factor != 1.0 else "")
    _render(mesh, scalars, (low, high), cmap, title, text, picture, dim, normal, t1, window_size)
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
