"""Identification (Fig. 11, eqn 37): recovered parameters from exact synthetic data."""

import tomllib

import numpy as np
import pytest

from fefric.cli import main
from fefric.errors import InputError
from fefric.laws import jacobs_model, point_rule
from fefric.laws.fitting import fit_jacobs_model, fit_limit, fit_wear, limit_law

BETA = np.linspace(0.0, np.pi, 31)


@pytest.mark.parametrize(
    ("limit", "coefficients", "p", "terms"),
    [
        ("fourier", [0.1, 0.035], 0.05, (0, 2)),  # eqn (71), Casey–Wilks type
        ("fourier", [2.0, 0.0, 0.5], 0.15, 3),  # Fig. 10
        ("elliptic", [0.4, 0.2], 0.3, 2),
        ("superelliptic", [0.4, 0.2, 4.0], 0.6, 2),
    ],
)
def test_fit_limit_recovers_coefficients(limit, coefficients, p, terms):
    true = limit_law(limit, coefficients, p, terms if limit == "fourier" else None)
    fit = fit_limit(BETA, point_rule(true, BETA).t_n, limit, terms, p)
    assert fit.rms < 1e-10
    np.testing.assert_allclose(fit.law.limit.f(BETA), true.limit.f(BETA), atol=1e-9)
    assert fit.table["p"] == p


def test_fit_limit_searches_p():
    true = limit_law("elliptic", [0.4, 0.2], 0.3)
    fit = fit_limit(BETA, point_rule(true, BETA).t_n, "elliptic", p=None)
    assert fit.table["p"] == pytest.approx(0.3, abs=1e-6)
    assert fit.table["c1"] == pytest.approx(0.4, rel=1e-8)


def test_fit_limit_keeps_the_potential_convex():
    """Fig. 10 data, p = 0.3 > p_max = 3/16: only convex fits are returned."""
    true = limit_law("fourier", [2.0, 0.0, 0.5], 0.1)
    fit = fit_limit(BETA, point_rule(true, BETA).t_n, "fourier", 3, p=[0.1, 0.3])
    assert fit.table["p"] == 0.1
    from fefric.laws import law_from_table

    law_from_table(fit.table)  # admissible
    with pytest.raises(InputError, match="p = 1.5"):
        fit_limit(BETA, point_rule(true, BETA).t_n, "fourier", 3, p=1.5)


def test_fit_wear_and_jacobs():
    t_n, rate = jacobs_model(BETA, 0.111, 0.018, 6.72, 2.78)
    wear = fit_wear(BETA, rate, t_n)
    assert (wear.a3, wear.q) == pytest.approx((6.72, 2.78), rel=1e-10)
    wear = fit_wear(BETA, rate, lambda b: jacobs_model(b, 0.111, 0.018)[0])
    assert wear.q == pytest.approx(2.78, rel=1e-10)
    assert fit_jacobs_model(BETA, t_n, rate) == pytest.approx((0.111, 0.018, 6.72, 2.78), rel=1e-9)


def test_fit_command_prints_toml(tmp_path, capsys):
    true = limit_law("fourier", [0.1, 0.0, 0.035], 0.05)
    path = tmp_path / "tn.csv"
    t_n = point_rule(true, BETA).t_n
    rate = 6.72 * t_n**2.78
    path.write_text(
        "beta,t_n,wear_rate\n"
        + "".join(
            f"{float(b)!r},{float(t)!r},{float(r)!r}\n"
            for b, t, r in zip(BETA, t_n, rate, strict=True)
        )
    )
    assert main(["fit", "limit", str(path), "--terms", "3", "--p", "0.05"]) == 0
    table = tomllib.loads(capsys.readouterr().out)["friction"]
    np.testing.assert_allclose(table["a"], [0.1, 0.0, 0.035], atol=1e-10)
    assert table["potential"] == "power" and table["p"] == 0.05
    out = tmp_path / "w.toml"
    assert main(["fit", "wear", str(path), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    wear = tomllib.loads(printed)["wear"]
    assert (wear["gamma"], wear["q"]) == pytest.approx((6.72, 2.78), rel=1e-10)
    assert out.read_text() == printed
    path.write_text("beta,x\n0,1\n1,2\n")
    assert main(["fit", "limit", str(path)]) == 2
    assert "must include beta,t_n" in capsys.readouterr().err
