"""The contact examples run on their small size and show their physical result."""

import numpy as np
import pytest
from example_loader import load_example


def test_block_sliding_3d(tmp_path):
    r = load_example("block_sliding_3d").main("small", out_dir=tmp_path)
    assert r["t_n"][-1] == pytest.approx(r["rule_t_n"], abs=1e-3)
    assert r["t_t"][-1] == pytest.approx(r["rule_t_t"], abs=1e-3)
    # the force is not parallel to the slip: α − β as the rule predicts, and ≠ 0
    assert r["force_angle"][-1] == pytest.approx(r["rule_alpha"], abs=1e-3)
    assert abs(r["force_angle"][-1] - r["beta"]) > 0.03
    assert r["slip_angle"][-1] == pytest.approx(r["beta"], abs=1e-3)


def test_drift_3d(tmp_path):
    r = load_example("drift_3d").main("small", out_dir=tmp_path)
    for row in r["rows"]:
        assert row["drift_fe"] == pytest.approx(row["drift_rule"], abs=1e-3)
    assert max(abs(row["drift_rule"]) for row in r["rows"]) > 0.2


def test_block_sliding_2d(tmp_path):
    r = load_example("block_sliding_2d").main("small", out_dir=tmp_path)
    assert r["mu_forward"] != pytest.approx(r["mu_backward"], abs=1e-3)
    assert r["forward"] == pytest.approx(r["mu_forward"], abs=1e-3)
    assert r["backward"] == pytest.approx(-r["mu_backward"], abs=1e-3)
    assert r["n_slip"][-1] == r["n_contact"][-1]


def test_hertz_2d(tmp_path):
    r = load_example("hertz_2d").main("small", out_dir=tmp_path)
    (row,) = r["rows"]
    assert abs(row["p0_error"]) < 0.02 and abs(row["a_error"]) < 0.02
    assert np.all(np.diff(row["x"]) > 0)
