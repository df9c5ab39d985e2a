"""The pyvista views of ``fefric plot``, drawn off screen (no display): in 3D the contact
face seen from the plane (looking along the plane normal n into the block, parallel
projection) and an oblique view from the plane's side, in 2D the block in its plane; each
with labelled axes in mesh length units and a triad, and the colour bar beside the views.

A field of the contact face colours the face alone; the block around it is grey (3D: its
surface without the contact face, so that the two do not overlap; 2D: the block, with
the contact line drawn thick over its edge).
"""

import functools
import subprocess
import sys
from dataclasses import dataclass

import numpy as np

__all__ = [
    "Drawing",
    "RenderingUnavailable",
    "RENDERING_PROBE",
    "check_rendering",
    "quiet_vtk",
    "render_views",
]

_GREY = "#c8c8c8"


class RenderingUnavailable(RuntimeError):
    """VTK cannot draw off screen on this machine (missing OpenGL libraries)."""


@dataclass
class Drawing:
    """What one picture shows.

    ``coloured`` carries the scalars ``scalars`` (range ``clim``, colour map ``cmap``;
    ``labels`` names the values 0, 1, 2 of a categorical field); ``kind`` says what it
    is: "block" (the whole block), "face" (the contact face; ``block`` then is the
    deformed block drawn grey around it, or None) or "counterface" (the wear track in
    the plane). ``dim`` is the run's dimension, ``normal`` and ``t1`` the plane's normal
    and first tangent (3 components each).
    """

    block: object
    coloured: object
    kind: str
    scalars: str
    clim: tuple
    cmap: object
    labels: tuple
    title: str
    text: str
    dim: int
    normal: np.ndarray
    t1: np.ndarray


#: a picture of 8 x 8 pixels, drawn in a child process: without the OpenGL libraries
#: VTK crashes (a segmentation fault, no Python error) instead of failing
RENDERING_PROBE = (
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
            [sys.executable, "-c", RENDERING_PROBE], capture_output=True, text=True, timeout=120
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


def _outside_the_face(block, face):
    """The block's surface without the facets of the contact face (whose nodes are all
    face nodes): drawn grey around the coloured face, which it would otherwise cover."""
    surface = block.extract_surface(algorithm=None)
    nodes = np.zeros(block.n_points, dtype=bool)
    nodes[np.asarray(face.point_data["block_node"]).astype(np.int64)] = True
    original = np.asarray(surface.point_data["vtkOriginalPointIds"])
    on_face = nodes[original]
    faces = surface.irregular_faces
    keep = [i for i, f in enumerate(faces) if not np.all(on_face[np.asarray(f)])]
    return surface.extract_cells(keep)


def _bounds_titles(dim):
    titles = {"xtitle": "x [length]", "ytitle": "y [length]"}
    return {**titles, "ztitle": "z [length]"} if dim == 3 else {**titles, "show_zaxis": False}


def _add_axes(plotter, mesh, dim, oblique):
    # tick labels with the decimals the block's size needs, at bounds rounded to them
    # (not 4.9e-17 or -0.00 for a zero moved by rounding or the displacement)
    decimals = max(0, 2 - int(np.floor(np.log10(max(mesh.length, 1e-300)))))
    bounds = np.round(np.asarray(mesh.bounds, dtype=float), decimals) + 0.0
    plotter.show_bounds(
        bounds=bounds,
        **_bounds_titles(dim),
        font_size=9,
        location="outer",
        fmt=f"%.{decimals}f",
        n_xlabels=4,
        n_ylabels=3,
        n_zlabels=2,
        # the oblique view's x and y labels crowd the corner where its axes meet; the
        # face view has them, and the oblique one the height
        show_xlabels=not oblique,
        show_ylabels=not oblique,
    )
    plotter.add_axes(interactive=False, line_width=3, viewport=(0.0, 0.0, 0.22, 0.22))


def _add_coloured(plotter, drawing, lighting):
    mesh = drawing.coloured
    lines = mesh.get_cell(0).dimension == 1
    plotter.add_mesh(
        mesh,
        scalars=drawing.scalars,
        clim=drawing.clim,
        cmap=drawing.cmap,
        n_colors=3 if drawing.labels else 256,
        show_edges=not lines,
        show_scalar_bar=False,
        lighting=lighting,
        ambient=0.35 if lighting else 0.0,
        line_width=10 if lines else 1,
        render_lines_as_tubes=lines,
    )


def _add_grey(plotter, drawing, lighting):
    """The block around a coloured face (3D: its surface outside the face)."""
    if drawing.block is None:
        return
    grey = drawing.block if drawing.dim == 2 else _outside_the_face(drawing.block, drawing.coloured)
    plotter.add_mesh(
        grey, color=_GREY, show_edges=True, lighting=lighting, ambient=0.35 if lighting else 1.0
    )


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


def _views(drawing):
    """The views of a picture: (name, what the label says)."""
    if drawing.kind == "counterface":
        what = "the counterface's wear track, in the plane"
        return [("plane" if drawing.dim == 2 else "face", f"{what} (t1 right)")]
    if drawing.dim == 2:
        what = "the contact line on the block" if drawing.kind == "face" else "the block"
        return [("plane", f"{what} in its plane (x right, y up)")]
    face = "the contact face, seen from the plane"
    return [("face", face), ("oblique", "oblique view, from the plane's side")]


def _window(drawing, views, window_size):
    """(width, height, width of one view) of the picture: the views and the colour bar's
    column; a 2D picture no taller than its block needs (and its labels)."""
    weights = [1.0] * len(views) + [0.3]
    width = int(window_size[0] * sum(weights) / 2.3)
    height = int(window_size[1])
    view_width = width / sum(weights)
    if views[0][0] == "plane":
        mesh = drawing.block if drawing.block is not None else drawing.coloured
        xmin, xmax, ymin, ymax, _, _ = mesh.bounds
        shape_ratio = (ymax - ymin) / max(xmax - xmin, 1e-300)
        height = int(np.clip(1.9 * view_width * shape_ratio + 200, 0.5 * height, height))
    return weights, width, height, view_width


def _draw_view(plotter, drawing, view, aspect):
    """One view: the grey block, the coloured mesh, the axes and the camera."""
    oblique = view == "oblique"
    shown = drawing.block if drawing.block is not None else drawing.coloured
    if view != "face" or drawing.kind == "block":
        _add_grey(plotter, drawing, lighting=oblique)
    _add_coloured(plotter, drawing, lighting=oblique)
    axes_mesh = drawing.coloured if view == "face" else shown
    _add_axes(plotter, axes_mesh, drawing.dim, oblique)
    normal, t1 = drawing.normal, drawing.t1
    t2 = np.cross(normal, t1)
    if view == "plane":
        plotter.view_xy()
        plotter.enable_parallel_projection()
        _fill_view(plotter, shown, aspect, padding=1.4)
    elif view == "face":
        # looking along n into the block, t1 to the right: the camera's up is -t2
        _camera_from(plotter, axes_mesh, normal, -t2, parallel=True)
        _fill_view(plotter, axes_mesh, aspect, padding=1.5)
    else:
        _camera_from(plotter, shown, normal - 0.9 * t1 - 1.4 * t2, normal, parallel=False)
        plotter.camera.zoom(0.85)  # room for the height's title at the view's left edge


def _add_colour_bar(plotter, drawing):
    mapper = next(
        a.mapper for a in plotter.renderers[0].actors.values() if a.mapper.scalar_visibility
    )
    plotter.add_text(drawing.title.replace(" [", "\n["), font_size=9, position="upper_left")
    if drawing.labels:  # the states' names at the middles of their colours
        lut = mapper.lookup_table
        lut.annotations = dict(enumerate(drawing.labels))
    plotter.add_scalar_bar(
        title="",
        mapper=mapper,
        vertical=True,
        position_x=0.3,
        position_y=0.08,
        width=0.3,
        height=0.72,
        label_font_size=12,
        n_labels=0 if drawing.labels else 5,
        fmt="%.3g",
    )


def render_views(drawing, path, window_size):
    """Draw ``drawing`` (:class:`Drawing`) and save it as a PNG file ``path`` (any case
    of the suffix)."""
    import pyvista
    from PIL import Image

    views = _views(drawing)
    weights, width, height, view_width = _window(drawing, views, window_size)
    plotter = pyvista.Plotter(
        off_screen=True,
        shape=(1, len(weights)),
        col_weights=weights,
        window_size=[width, height],
        border=False,
    )
    for column, (view, label) in enumerate(views):
        plotter.subplot(0, column)
        _draw_view(plotter, drawing, view, view_width / height)
        plotter.add_text(f"{label}\n{drawing.text}", font_size=9, position="upper_left")
    plotter.subplot(0, len(views))
    _add_colour_bar(plotter, drawing)
    image = plotter.screenshot(return_img=True)
    plotter.close()
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(image).save(path, format="PNG")
