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
