"""``fefric plot``: the pictures exist, have the size asked for and show something; the
2D curves are the VTU's arrays; what ``--out`` means."""

import meshio
import numpy as np
import pytest

from fefric.cli import main
from fefric.io.output import step_file
from fefric.io.plot import contact_curves, curves_figure, plot_field, scalar_title
from fefric.io.scene import scene_from_dict
from fefric.run import run_scene

pytest.importorskip("pyvista")

FRICTION = {"limit": "elliptic", "c1": 0.4, "c2": 0.2, "theta": 0.5}


@pytest.fixture(scope="module")
def run_3d(tmp_path_factory):
    out = tmp_path_factory.mktemp("run3d")
    scene = scene_from_dict(
        {
            "mesh": {"box": [1.0, 1.0, 0.5], "cells": [4, 4, 2]},
            "friction": FRICTION,
            "wear": {"gamma": 0.1},
            "load": [
                {"steps": 2, "displacement": [0.0, 0.0, -0.01]},
                {"steps": 2, "displacement": [0.05, 0.02, -0.01]},
            ],
        }
    )
    run_scene(scene, out)
    return out


@pytest.fixture(scope="module")
def run_2d(tmp_path_factory):
    out = tmp_path_factory.mktemp("run2d")
    scene = scene_from_dict(
        {
            "mesh": {"box": [2.0, 0.5], "cells": [10, 3]},
            "friction": FRICTION,
            "wear": {"gamma": 0.1},
            "load": [
                {"steps": 2, "displacement": [0.0, -0.01]},
                {"steps": 3, "displacement": [0.05, -0.01]},
            ],
        }
    )
    run_scene(scene, out)
    return out


def _image(path):
    import matplotlib.image

    return matplotlib.image.imread(path)[..., :3]


def _colours(pixels):
    return len(np.unique((pixels * 255).astype(np.uint8).reshape(-1, 3), axis=0))


def test_3d_picture_has_both_views_and_the_colour_bar_beside_them(run_3d, tmp_path):
    plotted = plot_field(run_3d, "contact_pressure", tmp_path, window_size=(1150, 460))
    (path,) = plotted.files
    assert path == tmp_path / f"contact_pressure_{step_file(4)[:-4]}.png"
    image = _image(path)
    assert image.shape[:2] == (460, 1150)
    assert _colours(image) > 200  # shaded mesh, labels, bar: not one colour
    # three columns of weights 1 : 1 : 0.3: the face view, the oblique view, the bar
    width = image.shape[1]
    face, oblique = image[:, : width // 3], image[:, width // 2 : 4 * width // 5]
    bar = image[:, int(0.9 * width) :]
    for part in (face, oblique, bar):
        assert _colours(part) > 20
    assert plotted.title == "contact_pressure [units of E]"


def test_vectors_are_drawn_by_magnitude_or_a_named_component(run_3d, tmp_path):
    plotted = plot_field(run_3d, "displacement", tmp_path / "u.png", window_size=(700, 300))
    assert plotted.title == "displacement (magnitude) [length]"
    assert plotted.files == [tmp_path / "u.png"] and (tmp_path / "u.png").exists()
    plotted = plot_field(run_3d, "stress", tmp_path, component="xz", window_size=(700, 300))
    assert plotted.title == "stress (xz) [units of E]"
    assert main(["plot", str(run_3d), "--field", "displacement", "--component", "w"]) == 2


def test_contact_status_goes_to_the_default_folder(run_3d):
    plotted = plot_field(run_3d, "contact_status", window_size=(700, 300))
    assert plotted.files == [run_3d / "pictures" / "contact_status_step_00004.png"]
    assert plotted.title == "contact_status [0 open, 1 stick, 2 slip]"


def test_2d_curves_are_the_contact_faces_arrays(run_2d, tmp_path):
    plotted = plot_field(run_2d, "contact_pressure", tmp_path, window_size=(900, 400))
    picture, curves_png = plotted.files
    assert curves_png == tmp_path / "contact_step_00005.png"
    assert _colours(_image(picture)) > 50 and _colours(_image(curves_png)) > 20
    vtu = meshio.read(run_2d / step_file(5))
    bottom = np.isclose(vtu.points[:, 1], 0.0)  # the contact face of the box
    order = np.argsort(vtu.points[bottom, 0])
    c = plotted.curves
    np.testing.assert_array_equal(c["s"], vtu.points[bottom, 0][order])
    np.testing.assert_array_equal(c["p"], vtu.point_data["contact_pressure"][bottom][order])
    np.testing.assert_array_equal(c["q"], vtu.point_data["contact_traction"][bottom, 0][order])
    np.testing.assert_array_equal(c["wear"], vtu.point_data["wear_depth"][bottom][order])
    np.testing.assert_array_equal(c["status"], vtu.point_data["contact_status"][bottom][order])
    assert np.all(c["p"] > 0) and np.all(c["wear"] > 0)
    # sliding in +x: the plane's friction traction on the block points in -x, every
    # node slipping
    assert np.all(c["q"] < 0) and np.all(c["status"] == 2)
    # the figure draws exactly these arrays, one panel each, sharing s
    figure = curves_figure(c)
    lines = [ax.get_lines()[0] for ax in figure.axes]
    for line, key in zip(lines, ("p", "q", "status", "wear"), strict=True):
        np.testing.assert_array_equal(line.get_xdata(), c["s"])
        np.testing.assert_array_equal(line.get_ydata(), c[key])
    labels = [ax.get_ylabel() for ax in figure.axes]
    assert all(labels) and len(set(labels)) == 4
    assert [t.get_text() for t in figure.axes[2].get_yticklabels()] == ["open", "stick", "slip"]


def test_curves_follow_the_plane_basis_of_an_inclined_plane():
    """t1 = x projected on the plane: for n = (0, 1, 0) rotated by 0.3 about z, the
    coordinate along t1 of a point is its projection, and q the traction along t1; the
    points without load are kept (open nodes of the face), marked unloaded."""
    import pyvista

    n = np.array([-np.sin(0.3), np.cos(0.3), 0.0])
    t1 = np.array([np.cos(0.3), np.sin(0.3), 0.0])
    points = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    mesh = pyvista.PolyData(points)
    mesh.point_data["contact_pressure"] = np.array([1.0, 2.0, 0.0])
    mesh.point_data["contact_traction"] = np.array([t1 - n, 2 * t1, [0.0, 0.0, 0.0]])
    curves = contact_curves(mesh, t1)
    np.testing.assert_allclose(curves["s"], [-np.sin(0.3), 0.0, np.cos(0.3)])
    np.testing.assert_allclose(curves["q"], [0.0, 1.0, 2.0])
    np.testing.assert_array_equal(curves["loaded"], [False, True, True])
    assert "wear" not in curves and "status" not in curves  # frictionless, no wear


def test_the_curves_show_where_the_face_carries_load():
    """A face much wider than its contact (a cylinder): the s-axis is the loaded
    part, two nodes wider on each side."""
    s = np.linspace(-1.0, 1.0, 41)
    p = np.where(np.abs(s) < 0.12, 1.0 - (s / 0.12) ** 2, 0.0)
    curves = {"s": s, "p": p, "q": 0.3 * p, "loaded": p > 0}
    figure = curves_figure(curves)
    assert figure.axes[0].get_xlim() == pytest.approx((-0.2, 0.2))


def test_out_is_a_folder_unless_it_names_a_png(run_2d, tmp_path, capsys):
    folder = tmp_path / "pictures.d"
    args = ["plot", str(run_2d), "--field", "wear_depth", "--step", "4"]
    assert main([*args, "--out", str(folder)]) == 0
    assert sorted(p.name for p in folder.iterdir()) == [
        "contact_step_00004.png",
        "wear_depth_step_00004.png",
    ]
    out = capsys.readouterr().out
    assert f"wrote {folder / 'wear_depth_step_00004.png'}" in out
    assert main([*args, "--out", str(tmp_path / "w.png")]) == 0
    assert (tmp_path / "w.png").exists() and (tmp_path / "w_contact.png").exists()
    assert not (tmp_path / "w.png.png").exists()
    a_file = tmp_path / "notes.txt"
    a_file.write_text("x")
    assert main([*args, "--out", str(a_file)]) == 2
    err = capsys.readouterr().err
    assert f"--out = '{a_file}': is a file; give a folder or a name ending in .png" in err


def test_scalar_title_without_a_known_unit():
    assert scalar_title("my_field", "") == "my_field"


def test_without_offscreen_rendering_plot_ends_with_one_line_naming_the_packages(
    run_2d, monkeypatch, capsys
):
    """Without the OpenGL libraries VTK dies with a segmentation fault: the check draws
    a test picture in a child process first. Here that child crashes as VTK would."""
    import fefric.io.plot_views as plot

    crash = "import os, signal; os.kill(os.getpid(), signal.SIGSEGV)"
    monkeypatch.setattr(plot, "RENDERING_PROBE", crash)
    plot.check_rendering.cache_clear()
    try:
        assert main(["plot", str(run_2d), "--field", "contact_pressure"]) == 1
    finally:
        plot.check_rendering.cache_clear()
    err = capsys.readouterr().err
    assert err == (
        "fefric: error: VTK cannot draw off screen here (a test picture ended with status "
        "-11): it needs OpenGL libraries; on Debian/Ubuntu: apt-get install libegl1 "
        "libgl1-mesa-dri\n"
    )


def test_a_contact_field_is_coloured_on_the_face_with_the_faces_range(run_3d, tmp_path):
    """wear_depth is zero away from the contact face: its colour range is that of the
    face's nodes (all worn here), not [0, max] over the block."""
    plotted = plot_field(run_3d, "wear_depth", tmp_path, window_size=(700, 300))
    face = meshio.read(run_3d / "contact_face" / step_file(4))
    wear = face.point_data["wear_depth"]
    assert wear.min() > 0.0
    assert plotted.coloured == "face"
    assert plotted.clim == pytest.approx((wear.min(), wear.max()), rel=1e-12)
    # a field of the whole block keeps the block's range
    block = meshio.read(run_3d / step_file(4))
    plotted = plot_field(run_3d, "von_mises", tmp_path, window_size=(700, 300))
    assert plotted.coloured == "block"
    vm = block.point_data["von_mises"]
    assert plotted.clim == pytest.approx((vm.min(), vm.max()), rel=1e-12)


def test_a_2d_contact_field_is_drawn_along_the_contact_line(run_2d, tmp_path):
    """The block grey, the contact line in the colours of the field: the unlit picture
    holds the colour map's colours of the face's pressures (not only its minimum's)."""
    import matplotlib

    plotted = plot_field(run_2d, "contact_pressure", tmp_path, window_size=(900, 400))
    assert plotted.coloured == "face" and plotted.dim == 2
    pixels = (_image(plotted.files[0]) * 255).astype(int).reshape(-1, 3)
    face = meshio.read(run_2d / "contact_face" / step_file(5))
    low, high = plotted.clim
    viridis = matplotlib.colormaps["viridis"]
    for p in face.point_data["contact_pressure"][[0, -1]]:  # both ends of the line
        colour = np.array(viridis((p - low) / (high - low))[:3]) * 255
        assert np.min(np.abs(pixels - colour).max(axis=1)) < 12, p


def test_contact_status_names_its_three_states(run_3d, tmp_path):
    plotted = plot_field(run_3d, "contact_status", tmp_path, window_size=(700, 300))
    assert plotted.coloured == "face" and plotted.clim == (-0.5, 2.5)


def test_the_counterface_track_is_not_called_the_block(tmp_path):
    """A run whose counterface keeps half the wear: its series is drawn as the track in
    the plane, with one view."""
    out = tmp_path / "run"
    scene = scene_from_dict(
        {
            "mesh": {"box": [1.0, 1.0, 0.5], "cells": [3, 3, 1]},
            "friction": FRICTION,
            "wear": {"gamma": 0.1, "counterface_fraction": 0.5},
            "load": [
                {"steps": 1, "displacement": [0.0, 0.0, -0.01]},
                {"steps": 2, "displacement": [0.1, 0.0, -0.01]},
            ],
        }
    )
    run_scene(scene, out)
    track = tmp_path / "track.png"
    plotted = plot_field(
        out / "counterface", "counterface_wear_depth", track, window_size=(700, 300)
    )
    assert plotted.coloured == "counterface" and plotted.dim == 3
    image = _image(tmp_path / "track.png")
    assert image.shape[1] == int(700 * 1.3 / 2.3)  # one view (weight 1) and the bar (0.3)


def test_a_3d_block_a_hundred_millionth_thick_is_3d(tmp_path):
    """The dimension comes from the cells, not from the coordinates."""
    from fefric.fem import box_mesh
    from fefric.fem.mesh import vtk_cells
    from fefric.io.output import SeriesWriter

    block = box_mesh([1.0, 1.0, 1e-8], [2, 2, 1], "hex1")
    writer = SeriesWriter(tmp_path, block.points, vtk_cells(block)[1], "hexahedron")
    writer.write_step(1, 1.0, {"von_mises": block.points[:, 0].copy()})
    plotted = plot_field(tmp_path, "von_mises", tmp_path / "pic.png", window_size=(700, 300))
    assert plotted.dim == 3
    assert _image(tmp_path / "pic.png").shape[:2] == (300, 700)


def test_out_may_end_in_png_in_any_case_in_a_new_folder(run_3d, tmp_path):
    picture = tmp_path / "new" / "p.PNG"
    assert main(["plot", str(run_3d), "--field", "slip", "--out", str(picture)]) == 0
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
