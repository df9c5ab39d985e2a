"""``fefric plot``: a picture of one field of a written step, offscreen (no display)."""

from pathlib import Path

from fefric.errors import InputError
from fefric.io.output import read_pvd

__all__ = ["plot_field", "available_fields"]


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


def _face_the_field(plotter, mesh, values):
    """Turn the camera to the side where a surface field lives (the contact fields are
    zero away from the contact face, which is usually below the block)."""
    import numpy as np

    magnitude = np.linalg.norm(np.asarray(values).reshape(len(values), -1), axis=1)
    if len(magnitude) != mesh.n_points:
        return
    on = magnitude > 0.0
    if not on.any() or on.all():
        return
    centre = np.asarray(mesh.center)
    side = mesh.points[on].mean(axis=0) - centre
    if np.linalg.norm(side) < 1e-12 * mesh.length:
        return
    side /= np.linalg.norm(side)
    oblique = np.array([1.0, 1.0, 1.0]) / np.sqrt(3.0)
    direction = 2.0 * side + 0.8 * (oblique - (oblique @ side) * side)
    plotter.camera.focal_point = centre
    plotter.camera.position = centre + 1.5 * mesh.length * direction / np.linalg.norm(direction)
    up = np.cross(side, oblique)
    plotter.camera.up = up if np.linalg.norm(up) > 1e-6 else np.array([0.0, 1.0, 0.0])
    plotter.reset_camera()  # the whole block in view, from that side


def plot_field(out_dir, field, out, step=None, warp_factor=1.0, window_size=(1200, 900)):
    """Colour the deformed mesh of a step by ``field`` and save a PNG.

    Parameters
    ----------
    out_dir : str or Path
        A results folder (``results.pvd`` and ``step_*.vtu``).
    field : str
        Point or cell data name; vectors and tensors are shown by their magnitude.
    out : str or Path
        PNG file to write.
    step : int, optional
        Step number (as in history.csv); default the last written step.
    warp_factor : float
        Scale of the displacement the mesh is warped by (if ``displacement`` exists).
    """
    import numpy as np
    import pyvista

    pyvista.OFF_SCREEN = True
    _quiet_vtk()
    out_dir = Path(out_dir)
    entries = _step_entries(out_dir)
    if step is None:
        _, time, name = entries[-1]
    else:
        match = [e for e in entries if e[0] == step]
        if not match:
            shown = ", ".join(str(e[0]) for e in entries[:20])
            more = ", ..." if len(entries) > 20 else ""
            raise InputError("--step", step, f"no such written step; written: {shown}{more}")
        _, time, name = match[0]
    mesh = pyvista.read(out_dir / name)
    fields = available_fields(mesh)
    if field not in fields:
        raise InputError("--field", field, "no such field; available: " + ", ".join(fields))
    if "displacement" in mesh.point_data:
        mesh = mesh.warp_by_vector("displacement", factor=warp_factor)
    data = mesh.point_data if field in mesh.point_data else mesh.cell_data
    values = np.asarray(data[field])
    scalar_name = field
    if values.ndim > 1:
        scalar_name = f"|{field}|"
        data[scalar_name] = np.linalg.norm(values.reshape(len(values), -1), axis=1)
    plotter = pyvista.Plotter(off_screen=True, window_size=list(window_size))
    plotter.add_mesh(
        mesh,
        scalars=scalar_name,
        show_edges=True,
        cmap="viridis",
        scalar_bar_args={"title": scalar_name},
    )
    plotter.add_text(f"{field}   t = {time:g}", font_size=10)
    if np.allclose(mesh.points[:, 2], 0.0):
        plotter.view_xy()
    else:
        plotter.view_isometric()
        _face_the_field(plotter, mesh, values)
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    plotter.screenshot(str(out))
    plotter.close()
    return Path(out)
