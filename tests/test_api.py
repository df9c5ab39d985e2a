"""The public API of ``fefric`` (``__all__``), ``fefric --version`` and the law files."""

import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import fefric
from fefric.cli import main

ROOT = Path(__file__).resolve().parents[1]


def test_version_is_the_one_in_pyproject(capsys):
    with (ROOT / "pyproject.toml").open("rb") as fh:
        version = tomllib.load(fh)["project"]["version"]
    assert fefric.__version__ == version
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    assert capsys.readouterr().out == f"fefric {version}\n"


def test_every_public_name_resolves_and_import_fefric_stays_light():
    for name in fefric.__all__:
        assert getattr(fefric, name) is not None, name
    assert set(fefric.__all__) <= set(dir(fefric))
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        fefric.nothing  # noqa: B018
    # the CLI sets OPENBLAS_NUM_THREADS before numpy is imported: `import fefric` must not
    code = "import sys, fefric, fefric.cli; print('numpy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_load_law_returns_the_friction_law_of_law_from_table_and_the_wear_law(tmp_path):
    path = tmp_path / "law.toml"
    path.write_text(
        '[friction]\nlimit = "elliptic"\nc1 = 0.4\nc2 = 0.2\ntheta = 0.3\n\n[wear]\ngamma = 0.01\n'
    )
    laws = fefric.load_law(path)
    friction, wear = laws  # a tuple
    assert laws.friction is friction and laws.wear is wear
    direct = fefric.law_from_table({"limit": "elliptic", "c1": 0.4, "c2": 0.2, "theta": 0.3})
    alpha = np.linspace(0.0, 2 * np.pi, 9)
    np.testing.assert_array_equal(friction.f(alpha), direct.f(alpha))
    assert wear.gamma == 0.01 and wear.q == 1.0
    path.write_text('[friction]\nlimit = "coulomb"\nmu = 0.3\n')
    assert fefric.load_law(path).wear is None


def test_read_history_of_a_folder_without_one_is_an_input_error(tmp_path):
    with pytest.raises(fefric.InputError, match="history.csv'?: no such file"):
        fefric.read_history(tmp_path)


def test_read_series_gives_the_fields_of_each_written_step(tmp_path):
    """The public reader of a run's fields (the examples used internal modules): the
    loaded face of a block pressed by a prescribed displacement has that displacement,
    at each written time."""
    scene = fefric.scene_from_dict(
        {
            "mesh": {"box": [1.0, 0.25], "cells": [4, 1]},
            "load": [{"steps": 2, "displacement": [0.0, -0.01]}],
        }
    )
    fefric.run_scene(scene, tmp_path)
    series = fefric.read_series(tmp_path)
    assert [t for t, _ in series] == pytest.approx([0.5, 1.0])
    for t, mesh in series:
        top = np.isclose(mesh.points[:, 1], 0.25)
        assert np.allclose(mesh.point_data["displacement"][top, 1], -0.01 * t, rtol=1e-12)


def test_the_fits_are_public_and_find_a_known_law():
    """search_limits finds the law t_n was made of (family, terms and p), fit_wear the
    rate's a3 and q (eqn 37)."""
    beta = np.linspace(0.0, 0.5 * np.pi, 19)
    law = fefric.limit_law("fourier", [0.1, 0.0, 0.035], 0.05)
    t_n = fefric.point_rule(law, beta).t_n
    best = fefric.search_limits(beta, t_n)[0].fit
    assert best.table["a"] == pytest.approx([0.1, 0.0, 0.035], abs=1e-9)
    assert best.table["p"] == pytest.approx(0.05, abs=1e-9)
    assert fefric.fit_limit(beta, t_n, terms=3, p=0.05).rms < 1e-12
    wear = fefric.fit_wear(beta, 6.72 * t_n**2.78, t_n)
    assert (wear.a3, wear.q) == pytest.approx((6.72, 2.78), rel=1e-9)
