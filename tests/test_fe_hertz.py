"""Frictionless 2D Hertz: a cylinder (plane strain) pressed onto the plane by a dead load.

With P the load per unit length and E* = E/(1 − ν²), Hertz gives the peak pressure
p0 = √(P E*/(π R)) and the half-width a = √(4 P R/(π E*)); the profile is
p = p0 √(1 − x²/a²), so p² is linear in x² and the half-width is where that line
reaches p = 0. The load is chosen for a/R = 0.1 (a half-space is a good model).
"""

import importlib.util

import numpy as np
import pytest
from test_fe_support import MESHES, iterations_line, point_data, read_history, run

E, NU, R = 1.0, 0.3, 1.0
E_STAR = E / (1.0 - NU**2)
A_HERTZ = 0.1
P = A_HERTZ**2 * np.pi * E_STAR / (4.0 * R)
P0_HERTZ = np.sqrt(P * E_STAR / (np.pi * R))


def hertz_scene(mesh_file, method="penalty", penalty=1e3):
    return {
        "mesh": {"file": mesh_file, "contact": "contact", "loaded": "loaded"},
        "material": {"E": E, "nu": NU},
        "plane": {"point": [0.0, 0.0], "normal": [0.0, 1.0]},
        "contact": {"method": method, "penalty_normal": penalty},
        "load": [{"steps": 4, "displacement": [0.0, "free"], "force": ["free", -P]}],
    }


def pressure_profile(out_dir, step):
    """(x, p, uy) of the contact nodes in contact, sorted by x."""
    points, data = point_data(out_dir, step)
    p = data["contact_pressure"]
    on = p > 0.0
    order = np.argsort(points[on, 0])
    return points[on, 0][order], p[on][order], points[on, 1][order], data["displacement"]


def hertz_measures(x, p):
    """Peak pressure (largest nodal value) and half-width (p² vs x² fitted, p² = 0)."""
    inner = p > 0.3 * p.max()
    slope, intercept = np.polyfit(x[inner] ** 2, p[inner] ** 2, 1)
    return p.max(), np.sqrt(-intercept / slope)


def _make_meshes():
    spec = importlib.util.spec_from_file_location("make_meshes", MESHES / "make_meshes.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


#: element sizes at the contact of the three meshes of the convergence study (each mesh
#: the shipped half_cylinder_2d.msh with every element size scaled alike)
SIZES = (0.02, 0.01, 0.005)


def test_hertz_peak_pressure_and_half_width_converge(tmp_path):
    """Errors of p0 and a against Hertz on three uniformly refined meshes: the rate
    fitted by np.polyfit (log error against log h) is at least 1, the order of the
    tractions of linear elements, whose contact edge is located to O(h).

    The augmented Lagrangian removes the penalty's own error, so what converges is the
    discretisation's.
    """
    make_meshes = _make_meshes()
    errors = []
    for h in SIZES:
        mesh = make_meshes.half_cylinder_2d(tmp_path / f"h{h}.msh", scale=h / 0.01)
        out = tmp_path / f"out{h}"
        _, summary, history = run(hertz_scene(str(mesh), "augmented", 100.0), out)
        iterations_line(f"hertz h = {h}", summary)
        assert history[-1]["Fy"] == pytest.approx(P, rel=1e-10)  # the dead load is carried
        assert abs(history[-1]["Fx"]) < 1e-10 * P  # frictionless, symmetric
        x, p, _, _ = pressure_profile(out, len(history))
        p0, a = hertz_measures(x, p)
        errors.append((abs(p0 / P0_HERTZ - 1.0), abs(a / A_HERTZ - 1.0)))
        print(f"h = {h}: p0 error {errors[-1][0]:.2e}, a error {errors[-1][1]:.2e}")
    errors = np.array(errors)
    rates = [np.polyfit(np.log(SIZES), np.log(errors[:, k]), 1)[0] for k in (0, 1)]
    print(f"fitted rates: p0 {rates[0]:.2f}, a {rates[1]:.2f}")
    assert np.all(np.diff(errors, axis=0) < 0.0)  # every refinement is closer
    assert min(rates) > 1.0, rates
    assert np.all(errors[1] < 0.01)  # the shipped mesh's size: within 1 %


def test_hertz_penetration_is_negligible(tmp_path):
    """Max penetration ≪ a²/(2R), the depth of the arc over the contact width."""
    name = "half_cylinder_2d.msh"
    mesh = str(MESHES / name)
    out = tmp_path / "out"
    run(hertz_scene(mesh), out)
    h = read_history(out)
    points, data = point_data(out, len(h))
    gap = points[:, 1] + data["displacement"][:, 1]
    on = data["contact_pressure"] > 0.0
    penetration = -gap[on].min()
    assert 0.0 < penetration < 1e-3 * A_HERTZ**2 / (2.0 * R)
