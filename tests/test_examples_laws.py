"""The laws examples run on small sizes and give the paper's physical results."""

import numpy as np
import pytest
from example_loader import EXAMPLES, load_example

from fefric.laws import load_law, point_rule
from fefric.laws.asperity import principal_coefficients
from fefric.validate import read_toml


def test_fundamental_diagrams():
    results = load_example("fundamental_diagrams").main(n_beta=37)
    assert set(results) == {"fig7", "fig9", "fig10"}
    for label, _, table in results["fig7"]:  # t_n(0) = c1, t_n(π/2) = c2, Fig. 7(c)
        assert table["t_n"][0] == pytest.approx(0.4, rel=1e-14), label
        assert table["t_n"][9] == pytest.approx(0.2, rel=1e-14), label
    p0 = results["fig7"][0][2]
    np.testing.assert_allclose(p0["delta"], 0.0, atol=1e-15)  # p = 0: α = β
    for _, _, table in results["fig9"]:  # superellipse: same principal coefficients
        assert (table["t_n"][0], table["t_n"][9]) == pytest.approx((0.4, 0.2), rel=1e-13)
    for _, law, table in results["fig10"]:  # f(0) = 2.5, f(π/4) = 1.5; p ≤ 3/16
        assert law.p <= 3 / 16
        assert table["t_n"][0] == pytest.approx(2.5, rel=1e-14)


def test_fit_jacobs_recovers_eqn_37():
    results = load_example("fit_jacobs").main(n_points=15, noise=0.01)
    exact = results["exact"]
    for key, value in {"a1": 0.111, "a2": 0.018, "a3": 6.72, "q": 2.78}.items():
        assert exact[key] == pytest.approx(value, rel=1e-6), key
        assert results["noisy"][key] == pytest.approx(value, rel=0.1), key
    assert results["wear_only"]["q"] == pytest.approx(2.78, rel=1e-6)


def _axis_values(friction):
    """t_n at slip directions on the orthotropy axes (law axes), where α = β: the
    parameters themselves (eqns 42, 58, 70) or the asperity model's eqn (13)."""
    limit = friction["limit"]
    if limit in ("elliptic", "superelliptic"):
        return {0.0: friction["c1"], np.pi / 2: friction["c2"]}
    if limit == "fourier":  # f = Σ a_k cos 2kα at α = 0 and π/4
        a = np.asarray(friction["a"])
        k = np.arange(a.size)
        return {0.0: a.sum(), np.pi / 4: float(a @ np.cos(k * np.pi / 2))}
    if "phi" in friction:
        return dict(
            zip(
                (0.0, np.pi / 2),
                principal_coefficients(friction["mu"], friction["phi"]),
                strict=True,
            )
        )
    return {}


@pytest.mark.parametrize("path", sorted((EXAMPLES / "laws").glob("*.toml")), ids=lambda p: p.stem)
def test_law_files_load_the_laws_they_describe(path):
    """Each law file gives the law of its table: t_n on the orthotropy axes (rotated by
    its θ), positive dissipation in every direction, and its wear table."""
    tables = read_toml(path)
    law, wear = load_law(path)
    theta = tables["friction"].get("theta", 0.0)
    assert law.theta == theta
    for beta, t_n in _axis_values(tables["friction"]).items():
        rule = point_rule(law, np.array([theta + beta, theta + beta + np.pi]))
        np.testing.assert_allclose(rule.t_n, t_n, rtol=1e-12)
        np.testing.assert_allclose(rule.t_t, 0.0, atol=1e-12)
    beta = np.linspace(0.0, 2.0 * np.pi, 73)
    assert np.all(point_rule(law, beta).t_n > 0.0)  # D = T·v > 0
    if "wear" in tables:
        assert (wear.gamma, wear.q) == (tables["wear"]["gamma"], tables["wear"]["q"])
    else:
        assert wear is None


def test_the_laws_examples_write_their_pictures_into_out_dir(tmp_path):
    load_example("fundamental_diagrams").main(n_beta=19, out_dir=tmp_path / "d")
    names = {p.name for p in (tmp_path / "d").iterdir()}
    assert {"fig7.png", "fig9.png", "fig10.png", "fig7_p0.5.csv"} <= names
    results = load_example("fit_jacobs").main(n_points=9, out_dir=tmp_path / "f")
    assert results["picture"] == tmp_path / "f" / "fit.png" and results["picture"].exists()
    samples = np.genfromtxt(tmp_path / "f" / "samples.csv", delimiter=",", names=True)
    assert samples.dtype.names == ("beta", "t_n", "wear_rate") and len(samples) == 9
