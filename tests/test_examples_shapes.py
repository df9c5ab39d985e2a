"""The curved-body examples on their small size: Hertz for the sphere, Cattaneo–Mindlin
and Mindlin–Deresiewicz for its shear and cycle, the fretting scars; quadratic elements
against linear ones on the same problem."""

import numpy as np
import pytest
from example_loader import load_example


def test_hertz_3d_sphere(tmp_path):
    """a/h = 5, linear tetrahedra: a and p0 of the fitted profile within 2.5 % and 4 %
    (measured 1.5 % and 3.2 %); every step within 8 Newton iterations."""
    (row,) = load_example("hertz_3d").main("small", out_dir=tmp_path)["rows"]
    assert abs(row["a_error"]) < 0.025 and abs(row["p0_error"]) < 0.04
    assert row["newton_iterations"].max() <= 8


@pytest.mark.slow
def test_hertz_3d_linear_tetrahedra_at_a_h_10(tmp_path):
    """The issue's target: a and p0 within 2 % with linear tetrahedra at a/h = 10."""
    row = load_example("hertz_3d").solve("tet1", 10, tmp_path)
    assert abs(row["a_error"]) < 0.02 and abs(row["p0_error"]) < 0.02
    assert row["newton_iterations"].max() <= 8


def test_generated_half_disc_equals_the_hand_made_one_and_quadratic_elements(tmp_path):
    """2D Hertz (examples/hertz_2d.py, plane strain) on Gmsh's half disc with the sizes of
    meshes/make_meshes.py (0.01 within R/4, grading 0.15 to 0.0625): p0 and a as on the
    hand-made mesh (within 1 %: both within 1 % of Hertz); six-node triangles and
    nine-node quadrilaterals of the same size within 1 % too (they are not more accurate:
    the error is the contact edge's, between two nodes, BENCHMARKS.md)."""
    hertz = load_example("hertz_2d")
    file = hertz.solve("half_cylinder_2d.msh", tmp_path / "file")
    sizes = {"shape": "cylinder", "size": 0.01, "size_far": 0.0625, "fine_radius": 0.25}
    for element in ("tri1", "tri2", "quad2"):
        row = hertz.solve_generated({**sizes, "element": element}, tmp_path / element)
        for key in ("p0_error", "a_error"):
            assert abs(row[key]) < 0.01 and abs(file[key]) < 0.01
            if element == "tri1":
                assert abs(row[key] - file[key]) < 0.01
        assert row["newton_iterations"].max() <= 8


def test_cattaneo_mindlin_3d_stick_radius_in_seconds(tmp_path):
    """The sphere pressed and sheared to Q = 0.8 μP at a/h = 4: the stick radius within
    one element size of c = a (1 − Q/μP)^(1/3), every step within 8 Newton iterations."""
    mindlin = load_example("mindlin_3d")
    d = mindlin.cycle_scene(0.8, 4.0, 4)
    d["load"] = d["load"][:-2]  # the press and the shear, not the cycle
    summary = mindlin.run_scene(mindlin.scene_from_dict(d), tmp_path)
    c = mindlin.stick_radius(tmp_path, summary.steps)
    assert abs(c - mindlin.A * 0.2 ** (1 / 3)) < mindlin.A / 4.0
    assert max(summary.newton_iterations) <= 8


@pytest.mark.slow
def test_mindlin_3d_stick_radius_and_loop_energy(tmp_path):
    """Q raised to 0.5 and 0.8 μP: the stick radius within one element size of
    c = a (1 − x)^(1/3); the cycle's frictional work equals its Q–δ loop area (the elastic
    energy returns) and is within 12 % of Mindlin–Deresiewicz at this a/h = 5 (BENCHMARKS.md:
    the error against a/h)."""
    rows = load_example("mindlin_3d").main("small", out_dir=tmp_path)["rows"]
    for row in rows:
        assert abs(row["c"] - row["c_theory"]) < row["spacing"]
        assert row["loop_area"] == pytest.approx(row["W"], rel=0.01)
        assert abs(row["W_error"]) < 0.12
        assert row["newton_max"] <= 8
    assert rows[1]["W"] > 4 * rows[0]["W"]  # W(0.8) / W(0.5) = 6.3 in the closed form


@pytest.mark.slow
def test_mindlin_deresiewicz_energy_within_5_percent_in_its_own_case(tmp_path):
    """The closed form's own case (a half-space, a frictionless press): the sphere of
    R = 8 (a/R = 0.0125) pressed with ``friction = false``, at a/h = 14. The energy per
    cycle is within 5 % of Mindlin–Deresiewicz's at x = 0.5 and 0.8 (issue 21's target),
    the stick radius within one element size of Cattaneo–Mindlin's, and the frictional
    work of the cycle is the Q–δ loop's area (about 3 minutes)."""
    mindlin = load_example("mindlin_3d")
    rows = mindlin.check_rows(tmp_path)
    assert [row["x"] for row in rows] == [0.5, 0.8]
    for row in rows:
        assert not row["press_friction"] and row["a_over_R"] == pytest.approx(0.0125)
        assert abs(row["W_error"]) < 0.05
        assert abs(row["c"] - row["c_theory"]) < row["spacing"]
        assert row["loop_area"] == pytest.approx(row["W"], rel=0.01)
        assert row["newton_max"] <= 8


@pytest.mark.slow
def test_mindlin_3d_anisotropic_slip_is_not_along_the_load(tmp_path):
    """The elliptic law sheared at 45° to its axes: the slipping nodes' mean slip turns
    towards the weak axis (the normal of the limit ellipse at 45°: 76°; measured 65°),
    and the loop dissipates less than the isotropic law of the same limit force."""
    mindlin = load_example("mindlin_3d")
    r = mindlin.anisotropic_case(0.5, 5.0, 8, tmp_path)
    assert mindlin.LOAD_ANGLE + 0.2 < r["slip_angle"] < np.radians(76.0)
    assert 0.0 < r["W"] < r["W_isotropic"]
    assert r["newton_max"] <= 8


@pytest.mark.slow
def test_fretting_3d_scars(tmp_path):
    """Partial slip: no wear inside the stick zone, an annular scar; gross slip: the
    deepest wear near the centre, the peak pressure below Hertz's p0."""
    result = load_example("fretting_3d").main("small", out_dir=tmp_path)
    partial, gross = result["partial"], result["gross"]
    prof = partial["profile"]
    inside = prof["r"] < 0.8 * partial["c_theory"]
    # inside, at most a trace: the radial slip of the press (friction against the sphere's
    # radial contraction; 6e-10 inside 0.9 c against 1.8e-5 in the annulus)
    assert prof["wear"][inside].max() < 1e-4 * prof["wear"].max()
    assert prof["r"][np.argmax(prof["wear"])] > partial["c_theory"]
    g = gross["profile"]
    assert g["r"][np.argmax(g["wear"])] < 0.5 * load_example("hertz_3d").A
    assert g["pressure"].max() < gross["press"]["pressure"].max()
    assert gross["contact_area"][-1] > gross["contact_area"][len(load_example("hertz_3d").RAMP) - 1]
    assert partial["newton_max"] <= 8 and gross["newton_max"] <= 8
