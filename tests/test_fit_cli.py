"""``fefric fit`` and ``fefric diagrams`` from the user's side: the documented columns and
defaults, the shipped sample data (made from known laws), the laws t_n(β) cannot tell
apart, and the wear exponent of a law file."""

import csv
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

from fefric.cli import build_parser, main
from fefric.laws import law_from_table, point_rule

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "examples" / "data"
README = (ROOT / "README.md").read_text(encoding="utf-8")


def _load_make_data():
    import importlib.util

    spec = importlib.util.spec_from_file_location("make_data", DATA / "make_data.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _columns(path):
    with open(path, newline="", encoding="utf-8") as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    return {name: np.array([float(r[i]) for r in rows[1:]]) for i, name in enumerate(rows[0])}


def _fitted(capsys):
    """The TOML that ``fefric fit`` printed, and its comment lines."""
    out = capsys.readouterr().out
    return tomllib.loads(out), [line for line in out.splitlines() if line.startswith("#")]


def test_sample_data_is_what_its_script_makes(tmp_path):
    made = _load_make_data().write_all(tmp_path)
    assert [p.name for p in made] == ["limit_elliptic.csv", "limit_fig11.csv", "wear_jacobs.csv"]
    for path in made:
        assert path.read_bytes() == (DATA / path.name).read_bytes()


def test_elliptic_data_lists_the_laws_it_cannot_tell_apart(capsys):
    """The t_n(β) of the elliptic law c1 = 0.4, c2 = 0.2, p = ½ is fitted exactly by the
    elliptic, the superelliptic (n = 2) and a Fourier law with p = 0: the output says so,
    and each law it names reproduces the data."""
    data = _columns(DATA / "limit_elliptic.csv")
    assert main(["fit", "limit", str(DATA / "limit_elliptic.csv")]) == 0
    fitted, comments = _fitted(capsys)
    assert "t_n(beta) alone does not tell these laws apart" in comments[1]
    others = [tomllib.loads("t = " + re.sub(r"\s+\(rms .*\)$", "", c[4:]))["t"]
              for c in comments[2:]]  # fmt: skip
    tables = [fitted["friction"], *others]
    assert sorted(t["limit"] for t in tables) == ["elliptic", "fourier", "superelliptic"]
    fourier = next(t for t in tables if t["limit"] == "fourier")
    assert fourier["p"] == pytest.approx(0.0, abs=1e-9)  # no deviation of T from the slip
    for table in tables:
        t_n = point_rule(law_from_table(table), data["beta"]).t_n
        np.testing.assert_allclose(t_n, data["t_n"], rtol=0, atol=1e-9)


def test_fig11_data_recovers_eqn_71(capsys, tmp_path):
    out = tmp_path / "law.toml"
    args = ["fit", "limit", str(DATA / "limit_fig11.csv"), "--limit", "fourier", "--terms", "3"]
    assert main([*args, "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert out.read_text(encoding="utf-8") == printed  # the file is what was printed
    fitted = tomllib.loads(printed)["friction"]
    np.testing.assert_allclose(fitted["a"], [0.1, 0.0, 0.035], rtol=0, atol=1e-8)
    assert fitted["p"] == pytest.approx(0.05, abs=1e-8)
    assert "equally well" not in printed  # one family asked for: no alternatives


def test_wear_data_recovers_eqn_37(capsys):
    assert main(["fit", "wear", str(DATA / "wear_jacobs.csv")]) == 0
    fitted, _ = _fitted(capsys)
    assert fitted["wear"]["gamma"] == pytest.approx(6.72, rel=1e-9)
    assert fitted["wear"]["q"] == pytest.approx(2.78, rel=1e-9)


def _subparser(*names):
    parser = build_parser()
    for name in names:
        action = next(a for a in parser._actions if getattr(a, "choices", None))
        parser = action.choices[name]
    return parser


def test_columns_and_defaults_are_documented():
    """The CSV columns in --help and the README; the README's --terms: searched."""
    limit, wear = _subparser("fit", "limit"), _subparser("fit", "wear")
    assert "columns beta,t_n" in limit.format_help().replace("\n", " ")
    assert "columns beta,t_n,wear_rate" in wear.format_help().replace("\n", " ")
    assert "`beta,t_n`" in README and "`beta,t_n,wear_rate`" in README
    assert limit.get_default("terms") is None
    readme = " ".join(README.split())
    assert "[--terms N]" in readme and "default: searched, 1 to 10;" in readme
    assert "(default: searched, 1 to 10)" in " ".join(limit.format_help().split())


def test_diagrams_use_the_law_files_wear_exponent(tmp_path):
    law = tmp_path / "law.toml"
    law.write_text(
        '[friction]\nlimit = "elliptic"\nc1 = 0.4\nc2 = 0.2\n[wear]\ngamma = 0.01\nq = 3.0\n'
    )
    assert main(["diagrams", str(law), "--out", str(tmp_path / "d"), "--n-beta", "37"]) == 0
    table = _columns(tmp_path / "d" / "diagrams.csv")
    assert [k for k in table if k.startswith("j_")] == ["j_3"]
    np.testing.assert_allclose(table["j_3"], table["d"] ** 3, rtol=1e-14)  # eqn (35)
    args = ["diagrams", str(law), "--out", str(tmp_path / "e"), "--q", "1,2"]
    assert main([*args, "--n-beta", "5"]) == 0
    assert [k for k in _columns(tmp_path / "e" / "diagrams.csv") if k.startswith("j_")] == [
        "j_1",
        "j_2",
    ]


def test_diagrams_at_the_largest_angle_allowed(tmp_path):
    """|β| up to 1000 rad keeps δ = α − β: the same rule as at β mod 2π."""
    law = tmp_path / "law.toml"
    law.write_text('[friction]\nlimit = "elliptic"\nc1 = 0.4\nc2 = 0.2\n')
    beta = 1000.0
    assert main(["diagrams", str(law), "--out", str(tmp_path / "d"), "--beta", f"{beta}"]) == 0
    row = _columns(tmp_path / "d" / "diagrams.csv")
    rule = point_rule(law_from_table(tomllib.loads(law.read_text())["friction"]),
                      np.array([beta % (2 * np.pi)]))  # fmt: skip
    assert row["t_n"][0] == pytest.approx(float(rule.t_n[0]), rel=1e-10)
    assert row["delta"][0] == pytest.approx(float(rule.delta[0]), abs=1e-10)
