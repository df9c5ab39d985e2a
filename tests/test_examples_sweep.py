"""The sweep examples run on their small size (one local cluster for both) and show
their physical result."""

import numpy as np
import pytest
from example_loader import load_example

pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client():
    from fefric.sweeps import local_client

    with local_client(2) as c:
        yield c


def test_friction_map_3d(tmp_path, client):
    r = load_example("friction_map_3d").main("small", out_dir=tmp_path, client=client)
    fmap, rule = r["map"], r["map"]["rule"]
    assert len(fmap["beta"]) == 8 and len(r["drift"]["theta"]) == 6
    # in steady sliding the block's macroscopic ratios are the point rule's, eqns (29)-(31)
    assert r["errors"]["t_n"] < 1e-4 and r["errors"]["t_t"] < 1e-4
    assert r["errors"]["delta"] < 1e-3 and r["errors"]["drift"] < 1e-3
    # ... of an anisotropic, non-associated law: the force is not along the slip
    assert np.max(np.abs(rule.delta)) > 0.3 and np.ptp(fmap["t_n"]) > 0.15
    # the edge effect: the friction moment shifts the pressure toward the leading edge,
    # every node still slides at the rule
    edge = r["edge"]
    assert edge["pressure_centre_shift"] > 0.01 and edge["peak_over_mean_pressure"] > 1.2
    assert edge["node_tn_error_edge"] < 1e-4 and edge["node_tn_error_inside"] < 1e-4
    assert 0 < edge["run_in"] < 0.12
    assert (tmp_path / "map_sweep" / "summary.csv").exists()


def test_identify_law_3d(tmp_path, client):
    module = load_example("identify_law_3d")
    r = module.main("small", out_dir=tmp_path, client=client)
    assert len(r["beta"]) == 6
    assert abs(r["errors"]["theta"]) < 1e-3 and abs(r["errors"]["p"]) < 1e-3
    assert abs(r["errors"]["c1"]) < 1e-4 and abs(r["errors"]["c2"]) < 1e-4
    # the scan over θ points at the hidden orientation, or at the same law turned by
    # π/2 (c1 and c2 swapped): the two minima are equal to rounding
    theta, rms = np.array(r["scan"]).T
    off = (theta[np.argmin(rms)] - module.HIDDEN["theta"] + np.pi / 4) % (np.pi / 2) - np.pi / 4
    assert abs(off) <= np.pi / len(theta)
