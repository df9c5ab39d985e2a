"""The half-space boundary-element model of ``benchmarks/mindlin_energy.py`` (issue 21):
its FFT influence operator is the dense Cerruti matrix, its Mindlin mode (traction and
slip along the load) reproduces Mindlin–Deresiewicz's closed form to the grid's error,
and at ν = 0 the exact Coulomb mode is the Mindlin mode (the x and y problems decouple).
"""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def me():
    """benchmarks/mindlin_energy.py as a module: loaded with benchmarks/ first on the path
    and its own ``_common`` (examples/ has one of the same name), both put back after."""
    saved_path, saved_common = list(sys.path), sys.modules.pop("_common", None)
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        path = ROOT / "benchmarks" / "mindlin_energy.py"
        spec = importlib.util.spec_from_file_location("mindlin_energy_under_test", path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    finally:
        sys.path[:] = saved_path
        sys.modules.pop("_common", None)
        if saved_common is not None:
            sys.modules["_common"] = saved_common
    return module


def test_fft_operator_is_the_dense_influence_matrix(me):
    grid = me.Grid(12)
    Cxx, Cxy, Cyy = me.influence(grid.X, grid.Y, grid.d, 0.45, 1.0)
    C = np.block([[Cxx, Cxy], [Cxy, Cyy]])
    t = np.random.default_rng(1).standard_normal((2, len(grid.p)))
    u = me.Operator(grid, 0.45, 1.0, 2)(t)
    assert np.abs(u.ravel() - C @ t.ravel()).max() < 1e-12 * np.abs(C @ t.ravel()).max()
    # the Hertz-shaped traction q0 √(1 − r²/a²): u_x = π q0 (2 − ν) a / (8 G) at the centre
    disc = me.Grid(64)
    ux = me.Operator(disc, 0.45, 1.0, 1)(disc.p[None, :])[0]
    centre = np.argmin(np.hypot(disc.X, disc.Y))
    assert ux[centre] == pytest.approx(np.pi * (2 - 0.45) / 8, rel=1e-3)


def test_mindlin_mode_reproduces_the_closed_form(me):
    """At 12 cells per contact radius the x-only model is within 1.4 % (x = 0.8) and 3.5 %
    (x = 0.5) of W_MD, above it (measured: +1.35 %, +3.45 %; +0.5 %, +2.0 % at 20
    cells per radius), and its Q–δ loop has W's area."""
    for x, above in ((0.8, 0.014), (0.5, 0.035)):
        r = me.bem_cycle(0.45, x, 24, "mindlin", steps=16)
        assert 0.0 < r["W_error"] < above
        assert r["loop"] == pytest.approx(r["W"], rel=2e-3)


def test_exact_mode_at_zero_poisson_ratio_is_mindlins(me):
    exact = me.bem_cycle(0.0, 0.5, 16, "exact", steps=8)
    mindlin = me.bem_cycle(0.0, 0.5, 16, "mindlin", steps=8)
    assert exact["W"] == pytest.approx(mindlin["W"], rel=1e-6)
    assert exact["dev_mean_deg"] < 1e-6
