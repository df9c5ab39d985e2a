"""The wear examples run on their small size and show the physics they claim."""

import numpy as np
import pytest
from example_loader import load_example


def test_punch_wears_the_volume_of_eqn_36_per_cycle():
    """Per cycle 2 s γ F d̃(0)^q, less the stick phases at the reversals (a few %)."""
    r = load_example("wear_punch_3d").main("small")
    ratio = r["per_cycle"] / r["expected_per_cycle"]
    assert np.all((ratio > 0.85) & (ratio < 1.0)), ratio
    assert ratio[-1] == pytest.approx(ratio[-2], rel=1e-4)  # steady cycles
    assert np.all(r["wear"] > 0.0)
    assert np.ptp(r["wear"]) > 0.05 * r["wear"].mean()  # the edges wear differently


def test_circle_wear_rate_follows_j_of_beta():
    r = load_example("wear_circle_3d").main("small")
    deviation = np.abs(r["rate"] / r["expected"] - 1.0)
    assert deviation[3:].max() < 0.06, deviation  # elastic lag of the rotating shear
    measured = r["rate"].max() / r["rate"].min()
    law = r["expected"].max() / r["expected"].min()
    assert law > 3.0  # (c1/c2)^q = 4 on the axes
    assert measured == pytest.approx(law, rel=0.1)
    # π-periodic: the two half turns agree
    half = len(r["rate"]) // 2
    np.testing.assert_allclose(r["rate"][half + 3 :], r["rate"][3:half], rtol=1e-3)


def test_cylinder_wears_flat():
    """From Hertz towards uniform: the peak pressure falls and the contact widens."""
    module = load_example("wear_cylinder_2d")
    r = module.main("small")
    hertz = module.hertz(r["x"])[0]
    assert np.max(np.abs(r["pressure"][0] - hertz)) < 0.15 * r["hertz_p0"]
    assert np.all(np.diff(r["max_pressure"]) < 0.0)
    assert r["max_pressure"][-1] < 0.8 * r["max_pressure"][0]
    assert r["contact_width"][-1] > r["contact_width"][0]
