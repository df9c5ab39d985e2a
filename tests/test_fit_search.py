"""``fefric fit`` searches what it needs (families, Fourier terms, p), says when a fit
explains little, names the data file in its errors, and never writes a law that fefric
refuses (exit 3: the data cannot be fitted within fefric's bounds)."""

import tomllib
from pathlib import Path

import numpy as np
import pytest

from fefric.cli import main
from fefric.laws import law_from_table, point_rule
from fefric.laws.fit_search import explained, information_criterion, search_limits
from fefric.laws.fitting import limit_law

DATA = Path(__file__).resolve().parents[1] / "examples" / "data"
FIG11 = DATA / "limit_fig11.csv"


def _fit(capsys, *args):
    status = main(["fit", *args])
    out, err = capsys.readouterr()
    return status, out, err


def _write(path, columns):
    names = list(columns)
    rows = zip(*(columns[n] for n in names), strict=True)
    lines = [",".join(repr(float(x)) for x in row) for row in rows]
    path.write_text(",".join(names) + "\n" + "\n".join(lines))
    return path


@pytest.mark.parametrize("options", [[], ["--limit", "fourier"]], ids=["default", "fourier"])
def test_the_fig11_law_is_found_without_being_told_its_terms(capsys, options):
    """Eqn (71), a = [0.1, 0, 0.035], p = 0.05: found by the default search (which
    picked an isotropic circle, rms 0.0141 against a spread of 0.0239) and by
    --limit fourier alone (which returned a constant)."""
    status, out, _ = _fit(capsys, "limit", str(FIG11), *options)
    assert status == 0
    fitted = tomllib.loads(out)["friction"]
    assert fitted["limit"] == "fourier"
    np.testing.assert_allclose(fitted["a"], [0.1, 0.0, 0.035], rtol=0, atol=1e-9)
    assert fitted["p"] == pytest.approx(0.05, abs=1e-9)
    assert "explains little" not in out


def test_a_fit_that_explains_little_says_so(capsys):
    status, out, _ = _fit(capsys, "limit", str(FIG11), "--limit", "fourier", "--terms", "2")
    assert status == 0
    spread = np.std(np.loadtxt(FIG11, delimiter=",", skiprows=2)[:, 1])
    assert f"against a spread of {spread:.3g}" in out
    assert "# this fit explains little of the data: 0% of the variance of t_n" in out


def test_explained_is_the_share_of_the_variance():
    t_n = np.array([0.1, 0.2, 0.3, 0.4])
    assert explained(0.0, t_n) == 1.0
    assert explained(np.std(t_n), t_n) == pytest.approx(0.0)
    assert explained(0.5 * np.std(t_n), t_n) == pytest.approx(0.75)


def test_more_terms_must_pay_for_themselves():
    """An exact fit with fewer parameters beats an exact one with more (both at the
    rms floor); a parameter more is kept only for a large enough drop of the rms."""
    t_n = np.full(19, 0.2)
    assert information_criterion(1e-18, 3, t_n) < information_criterion(1e-17, 4, t_n)
    assert information_criterion(0.010, 3, t_n) < information_criterion(0.0099, 4, t_n)
    assert information_criterion(0.010, 3, t_n) > information_criterion(0.005, 4, t_n)


def test_the_search_stops_at_the_terms_the_data_has():
    """A law with harmonics 0 and 2 (none of 1): the search goes past the useless second
    term and stops at three (exact); four would fit too, with a parameter more."""
    beta = np.linspace(0.0, 0.5 * np.pi, 19)
    t_n = point_rule(limit_law("fourier", [0.2, 0.0, -0.03], 0.3), beta).t_n
    scored = search_limits(beta, t_n, ("fourier",))
    assert sorted(len(s.fit.table["a"]) for s in scored) == [1, 2, 3]
    assert len(scored[0].fit.table["a"]) == 3 and scored[0].fit.rms < 1e-12


def test_a_data_error_names_the_file(capsys, tmp_path):
    data = _write(tmp_path / "two.csv", {"beta": [0.0, 0.0, 1.0], "t_n": [0.3, 0.3, 0.2]})
    status, _, err = _fit(capsys, "limit", str(data), "--limit", "elliptic")
    assert status == 2
    assert err.startswith(f"fefric: error: {data}: beta = 2 distinct directions: ")


def test_out_makes_its_folder(capsys, tmp_path):
    out = tmp_path / "new" / "folder" / "law.toml"
    status, printed, _ = _fit(capsys, "wear", str(DATA / "wear_jacobs.csv"), "--out", str(out))
    assert status == 0 and out.read_text(encoding="utf-8") == printed


def _beta(n=13):
    return np.linspace(0.0, np.pi, n)


WEAR_CASES = {
    # rate ∝ t_n^30: q above 20
    "q = 30": lambda t: 1e-3 * (t / t.max()) ** 30,
    # a rate falling with t_n: q < 0
    "q = -3": lambda t: 1e-3 * t**-3,
    # gamma = rate / t_n^q above 1e30
    "gamma = 1e35": lambda t: 1e35 * t**2,
}


@pytest.mark.parametrize("rate", list(WEAR_CASES.values()), ids=list(WEAR_CASES))
def test_a_wear_law_fefric_refuses_is_never_written(capsys, tmp_path, rate):
    t_n = 0.1 + 0.05 * (1.0 - np.cos(_beta())) ** 2
    rates = rate(t_n)
    rates = rates if rates.max() <= 1e30 else rates * (1e30 / rates.max())
    data = _write(tmp_path / "wear.csv", {"beta": _beta(), "t_n": t_n, "wear_rate": rates})
    out = tmp_path / "law.toml"
    status, printed, err = _fit(capsys, "wear", str(data), "--out", str(out))
    assert status == 3 and printed == "" and not out.exists()
    assert err.count("\n") == 1
    assert f"fefric: error: {data}: cannot fit a law fefric accepts: the best fit " in err
    assert "wear." in err  # the key out of bounds


def test_a_friction_law_fefric_refuses_is_never_written(capsys, tmp_path):
    """t_n = 1e-300 in every direction: the best fit, f = 1e-300, is below the smallest
    friction coefficient fefric takes (1e-12)."""
    beta = np.linspace(0.0, 0.5 * np.pi, 7)
    data = _write(tmp_path / "tiny.csv", {"beta": beta, "t_n": np.full(7, 1e-300)})
    status, printed, err = _fit(capsys, "limit", str(data), "--limit", "fourier", "--p", "0")
    assert status == 3 and printed == ""
    assert "cannot fit a law fefric accepts" in err and "friction.a" in err


def test_every_law_printed_is_one_fefric_accepts(capsys):
    for name in ("limit_elliptic.csv", "limit_fig11.csv"):
        status, out, _ = _fit(capsys, "limit", str(DATA / name))
        assert status == 0
        law_from_table(tomllib.loads(out)["friction"])
