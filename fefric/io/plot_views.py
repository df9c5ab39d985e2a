"""The pyvista views of ``fefric plot``, drawn off screen (no display): in 3D the contact
face seen from the plane (looking along the plane normal n into the block, parallel
projection) and an oblique view from the plane's side, in 2D the block in its plane; each
with labelled axes in mesh length units and a triad, and the colour bar beside the views.
"""

import functools
import subprocess
import sys

import numpy as np

__all__ = ["RenderingUnavailable", "check_rendering", "quiet_vtk", "render_views"]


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


def quiet_vtk():
    """Silence VTK's log on stderr (e.g. "bad X server connection" when offscreen)."""
    try:
        from vtkmodules.vtkCommonCore import vtkLogger

        vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)
    except (ImportError, AttributeError):
        pass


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


def render_views(mesh, scalars, clim, cmap, title, text, path, dim, normal, t1, window_size):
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
