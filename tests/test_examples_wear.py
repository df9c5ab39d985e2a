"""The wear examples run on their small size and show the physics they claim."""

import numpy as np
import pytest
from example_loader import EXAMPLES, load_example

from fefric.io.scene import load_scene, scene_from_dict


def test_punch_wears_the_volume_of_eqn_36_per_cycle(out_dir):
    """Per cycle 2 s γ F d̃(0)^q, less the stick phases at the reversals (a few %)."""
    r = load_example("wear_punch_3d").main("small", out_dir=out_dir)
    ratio = r["per_cycle"] / r["expected_per_cycle"]
    assert np.all((ratio > 0.85) & (ratio < 1.0)), ratio
    assert ratio[-1] == pytest.approx(ratio[-2], rel=1e-4)  # steady cycles
    assert np.all(r["wear"] > 0.0)
    assert np.ptp(r["wear"]) > 0.05 * r["wear"].mean()  # the edges wear differently
    assert (out_dir / "results.pvd").exists()  # a run to open in ParaView


def test_punch_small_size_is_the_shipped_wear_scene():
    module = load_example("wear_punch_3d")
    shipped = load_scene(EXAMPLES / "scenes" / "wear_punch_3d.toml")
    assert shipped.wear_law is not None
    assert scene_from_dict(module.scene("small"), base_dir=EXAMPLES / "scenes") == shipped
    full = scene_from_dict(module.scene("full"))
    assert full.total_steps > shipped.total_steps and full.wear_law == shipped.wear_law


def test_circle_wear_rate_follows_j_of_beta(out_dir):
    r = load_example("wear_circle_3d").main("small", out_dir=out_dir)
    deviation = np.abs(r["rate"] / r["expected"] - 1.0)
    assert deviation[2:].max() < 0.01, deviation  # against the bottom's slip
    measured = r["rate"].max() / r["rate"].min()
    law = r["expected"].max() / r["expected"].min()
    assert law > 3.0  # (c1/c2)^q = 4 on the axes
    assert measured == pytest.approx(law, rel=0.05)
    # π-periodic: the two half turns agree
    half = len(r["rate"]) // 2
    np.testing.assert_allclose(r["rate"][half + 3 :], r["rate"][3:half], rtol=1e-3)
    # the top's travel is not the bottom's slip: the shear of the radial approach turns
    # at the start, and the slip lags the top's chord along the turn
    per_travel = np.abs(r["rate_per_travel"] / r["expected_top"] - 1.0)
    assert per_travel[0] > 5 * deviation[0]
    assert per_travel[2:].max() > 3 * deviation[2:].max()


def test_cylinder_wears_flat(out_dir):
    """From Hertz towards uniform: the centre pressure falls every cycle, the contact
    widens, and the worn profile is symmetric (the strokes alternate)."""
    module = load_example("wear_cylinder_2d")
    r = module.main("small", out_dir=out_dir)
    hertz = module.hertz(r["x"])[0]
    assert np.max(np.abs(r["pressure"][0] - hertz)) < 0.15 * r["hertz_p0"]
    assert np.all(np.diff(r["centre_pressure"]) < 0.0)
    assert r["centre_pressure"][-1] < 0.8 * r["centre_pressure"][0]
    assert np.all(np.diff(r["contact_width"]) >= 0.0)
    assert r["contact_width"][-1] > r["contact_width"][0]
    worn = r["wear"][-1]
    mirrored = np.interp(-r["x"], r["x"], worn)
    assert np.abs(worn - mirrored).max() < 0.03 * worn.max()
    # the press without friction is Hertz's; with it p(0) is higher (the next test)
    assert r["frictionless_press"].max() == pytest.approx(r["hertz_p0"], rel=0.01)
    assert r["centre_pressure"][0] > 1.03 * r["frictionless_press"].max()


def test_the_friction_of_the_press_raises_the_centre_pressure(out_dir, monkeypatch):
    """Why p(0) after the press exceeds Hertz's: friction holds back the inward slip of
    the surface (the plane's traction on the block points outward), and the effect comes
    with the (1 − 2ν) coupling of normal and tangential displacements: larger at ν = 0
    than at ν = 0.3; without friction the press is Hertz's at both."""
    module = load_example("wear_cylinder_2d")
    rise = {}
    for nu in (0.0, 0.3):
        monkeypatch.setattr(module, "NU", nu)
        x, p, q = module.pressed("small", out_dir / f"friction_{nu}")
        _, p_free, _ = module.pressed("small", out_dir / f"free_{nu}", friction=False)
        p0 = module.hertz(x, nu=nu)[2]
        assert p_free.max() == pytest.approx(p0, rel=0.01)
        loaded = p > 0.1 * p.max()
        assert np.all(q[loaded & (x > 0.02)] > 0) and np.all(q[loaded & (x < -0.02)] < 0)
        rise[nu] = p[np.argmin(np.abs(x))] / p0 - 1.0
    assert 0.03 < rise[0.3] < rise[0.0]
