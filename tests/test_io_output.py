"""Results on disk: VTU + PVD series, history.csv, checkpoints; atomic against kills."""

import os
from pathlib import Path

import numpy as np
import pytest

from fefric.io.output import (
    HistoryWriter,
    SeriesWriter,
    last_step,
    read_checkpoint,
    read_pvd,
    read_series,
    write_checkpoint,
)


def _box3d():
    x, y, z = np.meshgrid([0.0, 1.0], [0.0, 1.0], [0.0, 0.5], indexing="ij")
    points = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    hexa = np.array([[0, 4, 6, 2, 1, 5, 7, 3]])
    return points, hexa


def _write_series(out, n=3, compression="zlib"):
    points, hexa = _box3d()
    w = SeriesWriter(out, points, hexa, "hexahedron", compression)
    for step in range(1, n + 1):
        u = np.zeros_like(points)
        u[:, 0] = 0.01 * step * points[:, 2]
        w.write_step(
            step,
            0.1 * step,
            {
                "displacement": u,
                "contact_pressure": np.full(len(points), float(step)),
                "stress": np.tile(np.eye(3), (len(points), 1, 1)),
            },
            cell_data={"von_mises": np.array([step * 1.0])},
        )
    return w, points


def test_series_reads_back_with_meshio(tmp_path):
    _, points = _write_series(tmp_path)
    series = read_series(tmp_path)
    assert [t for t, _ in series] == pytest.approx([0.1, 0.2, 0.3])
    t, mesh = series[-1]
    assert set(mesh.point_data) == {"displacement", "contact_pressure", "stress"}
    np.testing.assert_allclose(mesh.points, points)
    np.testing.assert_allclose(mesh.point_data["displacement"][:, 0], 0.03 * points[:, 2])
    assert mesh.point_data["stress"].shape == (8, 9)
    assert mesh.cell_data["von_mises"][0][0] == 3.0
    assert sorted(os.listdir(tmp_path)) == [
        "results.pvd",
        "step_00001.vtu",
        "step_00002.vtu",
        "step_00003.vtu",
    ]


def test_series_reads_back_with_pyvista(tmp_path):
    pv = pytest.importorskip("pyvista")
    _write_series(tmp_path)
    reader = pv.get_reader(str(tmp_path / "results.pvd"))
    assert reader.time_values == pytest.approx([0.1, 0.2, 0.3])
    reader.set_active_time_value(0.2)
    mesh = reader.read()[0]
    assert {"displacement", "contact_pressure", "stress"} <= set(mesh.point_data.keys())
    assert np.all(np.asarray(mesh.point_data["contact_pressure"]) == 2.0)
    assert isinstance(pv.read(str(tmp_path / "results.pvd")), pv.MultiBlock)


@pytest.mark.parametrize("compression", ["none", "lzma"])
def test_compression_changes_the_file_not_the_data(tmp_path, compression):
    """``output.compression``: the same arrays read back (meshio and pyvista); the VTU
    header names the compressor, or none."""
    pv = pytest.importorskip("pyvista")
    _write_series(tmp_path / "zlib")
    _write_series(tmp_path / compression, compression=compression)
    for (_, a), (_, b) in zip(
        read_series(tmp_path / "zlib"), read_series(tmp_path / compression), strict=True
    ):
        for name in a.point_data:
            np.testing.assert_array_equal(b.point_data[name], a.point_data[name])
    header = (tmp_path / compression / "step_00003.vtu").read_bytes()[:400].decode("latin-1")
    names = {"none": None, "lzma": "vtkLZMADataCompressor"}
    if names[compression] is None:
        assert "compressor" not in header
    else:
        assert names[compression] in header
    mesh = pv.read(str(tmp_path / compression / "step_00002.vtu"))
    assert np.all(np.asarray(mesh.point_data["contact_pressure"]) == 2.0)
    with pytest.raises(ValueError, match="compression must be"):
        SeriesWriter(tmp_path / "bad", *_box3d(), "hexahedron", "gzip")


def test_2d_vectors_padded_for_paraview(tmp_path):
    points = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    w = SeriesWriter(tmp_path, points, np.array([[0, 1, 2, 3]]), "quad")
    w.write_step(0, 0.0, {"displacement": np.ones((4, 2)), "stress": np.ones((4, 2, 2))})
    ((t, mesh),) = read_series(tmp_path)
    assert mesh.points.shape == (4, 3) and mesh.point_data["displacement"].shape == (4, 3)
    np.testing.assert_array_equal(mesh.point_data["displacement"][:, 2], 0.0)
    assert mesh.point_data["stress"].shape == (4, 9)
    np.testing.assert_array_equal(mesh.point_data["stress"][0], [1, 1, 0, 1, 1, 0, 0, 0, 0])


def test_leftover_temporary_file_does_not_corrupt(tmp_path):
    _write_series(tmp_path, n=2)
    # a kill during the next write leaves a half-written temporary file behind
    (tmp_path / ".tmp-step_00003.vtu.abc123").write_bytes(b'<?xml version="1.0"?><VTKFi')
    (tmp_path / ".tmp-results.pvd.xyz").write_text("<VTKFile")
    series = read_series(tmp_path)
    assert [t for t, _ in series] == pytest.approx([0.1, 0.2])
    # a resumed writer removes the leftovers and continues the collection
    points, hexa = _box3d()
    w = SeriesWriter(tmp_path, points, hexa, "hexahedron")
    assert not list(tmp_path.glob(".tmp-*"))
    w.write_step(3, 0.3, {"displacement": np.zeros_like(points)})
    assert [name for _, name in read_pvd(tmp_path)] == [
        "step_00001.vtu",
        "step_00002.vtu",
        "step_00003.vtu",
    ]


def test_kill_during_write_keeps_old_file(tmp_path, monkeypatch):
    _write_series(tmp_path, n=1)
    before = (tmp_path / "results.pvd").read_text()
    points, hexa = _box3d()
    w = SeriesWriter(tmp_path, points, hexa, "hexahedron")

    def killed(path, data):  # half of the file written, then the kill
        with open(path, "wb") as f:
            f.write(data[: len(data) // 2])
        raise KeyboardInterrupt

    monkeypatch.setattr(Path, "write_bytes", killed)
    with pytest.raises(KeyboardInterrupt):
        w.write_step(2, 0.2, {"displacement": np.zeros_like(points)})
    assert (tmp_path / "results.pvd").read_text() == before
    assert not (tmp_path / "step_00002.vtu").exists()
    assert not list(tmp_path.glob(".tmp-*"))


def test_series_truncate_after(tmp_path):
    w, _ = _write_series(tmp_path, n=3)
    w.truncate_after(1)
    assert [name for _, name in read_pvd(tmp_path)] == ["step_00001.vtu"]
    assert not (tmp_path / "step_00003.vtu").exists()


def test_rewriting_a_step_replaces_its_entry(tmp_path):
    w, points = _write_series(tmp_path, n=2)
    w.write_step(2, 0.25, {"displacement": np.zeros_like(points)})
    assert read_pvd(tmp_path) == [(0.1, "step_00001.vtu"), (0.25, "step_00002.vtu")]


COLUMNS = ["step", "time", "Fz", "newton_iterations"]


def test_history_rows_and_full_precision(tmp_path):
    h = HistoryWriter(tmp_path, COLUMNS)
    h.append({"step": 1, "time": 0.1, "Fz": 1 / 3, "newton_iterations": 4})
    h.append({"step": 2, "time": 0.2, "Fz": np.float64(2 / 3), "newton_iterations": np.int64(3)})
    text = (tmp_path / "history.csv").read_text().splitlines()
    assert text[0] == "step,time,Fz,newton_iterations"
    assert float(text[1].split(",")[2]) == 1 / 3 and len(text) == 3
    assert last_step(tmp_path) == 2
    with pytest.raises(KeyError):
        h.append({"step": 3, "Fx": 1.0})


def test_history_resume_keeps_rows_and_truncates(tmp_path):
    h = HistoryWriter(tmp_path, COLUMNS)
    for step in range(1, 5):
        h.append({"step": step, "time": 0.1 * step, "Fz": 1.0, "newton_iterations": 2})
    with open(tmp_path / "history.csv", "a") as f:
        f.write("5,0.5,1.")  # a row cut short by a kill
    again = HistoryWriter(tmp_path, COLUMNS)  # header written once
    again.truncate_after(3)
    rows = again.rows()
    assert [r["step"] for r in rows] == ["1", "2", "3"]
    again.append({"step": 4, "time": 0.4, "Fz": 2.0, "newton_iterations": 1})
    lines = (tmp_path / "history.csv").read_text().splitlines()
    assert lines.count("step,time,Fz,newton_iterations") == 1 and len(lines) == 5
    with pytest.raises(ValueError, match="header"):
        HistoryWriter(tmp_path, ["step", "time"])


def test_checkpoint_round_trip_and_commit_point(tmp_path):
    assert read_checkpoint(tmp_path) is None
    u = np.linspace(0, 1, 7)
    write_checkpoint(tmp_path, {"u": u, "slip": np.zeros((3, 2))}, {"step": 4, "time": 0.4})
    arrays, meta = read_checkpoint(tmp_path)
    np.testing.assert_array_equal(arrays["u"], u)
    assert meta == {"step": 4, "time": 0.4}
    write_checkpoint(tmp_path, {"u": 2 * u}, {"step": 5, "time": 0.5})
    assert sorted(p.name for p in tmp_path.glob("checkpoint*")) == [
        "checkpoint.json",
        "checkpoint_00005.npz",
    ]
    # a kill after the new npz but before the json: the old checkpoint stays valid
    (tmp_path / "checkpoint_00006.npz").write_bytes(b"PK\x03\x04 half")
    arrays, meta = read_checkpoint(tmp_path)
    assert meta["step"] == 5 and np.allclose(arrays["u"], 2 * u)
    assert last_step(tmp_path) == 5


PVPYTHON_SCRIPT = """
import sys
from paraview.simple import OpenDataFile, UpdatePipeline
reader = OpenDataFile(sys.argv[1])
reader.UpdatePipelineInformation()
print("TIMES", *reader.TimestepValues)
UpdatePipeline(time=0.2, proxy=reader)
print("FIELDS", *sorted(reader.PointData.keys()))
"""


def test_series_opens_in_paraview(tmp_path):
    import shutil
    import subprocess

    pvpython = shutil.which("pvpython")
    if pvpython is None:
        pytest.skip("pvpython (Debian package paraview) is not installed")
    _write_series(tmp_path / "res")
    script = tmp_path / "open.py"
    script.write_text(PVPYTHON_SCRIPT)
    proc = subprocess.run(
        [pvpython, "--force-offscreen-rendering", str(script), str(tmp_path / "res/results.pvd")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    lines = {line.split()[0]: line.split()[1:] for line in proc.stdout.splitlines() if line}
    assert [float(t) for t in lines["TIMES"]] == pytest.approx([0.1, 0.2, 0.3])
    assert lines["FIELDS"] == ["contact_pressure", "displacement", "stress"]
