"""Every FE example and shipped scene, run on the three paths: the condensed
(factor-once, GMRES with a kept dense factorization, inexact corrections near
convergence, interior skipped between outputs), the sparse (GMRES with a kept sparse
factorization) and the full reference path (the whole system factorized every
iteration) give the same history and the same last fields to 1e-10 of each column's
scale. No timings here (benchmarks/examples_newton.py)."""

from pathlib import Path

import meshio
import numpy as np
import pytest
from example_loader import EXAMPLES, load_example

import fefric.run
from fefric.io.output import step_file
from fefric.io.scene import load_scene

#: the example scripts that run FE scenes (the others are single-point rules)
FE_EXAMPLES = tuple(
    sorted(p.stem for p in EXAMPLES.glob("*.py") if "import run_scene" in p.read_text())
)
RTOL = 1e-10
FORCES = ("Fx", "Fy", "Fz", "Fn", "Ft1", "Ft2")
DISPLACEMENTS = ("approach", "delta1", "delta2")  # the loaded face's mean displacement
#: the 3D curved bodies: minutes on the full path (their runs take seconds on the others)
SLOW_EXAMPLES = ("hertz_3d", "mindlin_3d", "fretting_3d")


class _ThreePaths:
    """Stands in for ``run_scene``: runs the scene on the condensed path where the caller
    asked, and on the sparse and full paths into twin folders; returns the condensed
    summary."""

    def __init__(self, root):
        self.root = Path(root)
        self.pairs = []

    def __call__(self, scene, out_dir, *args, **kwargs):
        kwargs.pop("solver", None)
        out_dir = Path(out_dir)
        run = len(self.pairs) // 2
        fast = fefric.run.run_scene(scene, out_dir, *args, solver="condensed", **kwargs)
        for kind in ("sparse", "full"):
            twin = self.root / kind / f"run{run}"
            reference = fefric.run.run_scene(scene, twin, *args, solver=kind, **kwargs)
            assert fast.steps == reference.steps
            self.pairs.append((out_dir, twin, fast.steps, scene.material.E))
        return fast


def _column(rows, key):
    return np.array([float(r[key]) for r in rows])


def _smallest_edge(mesh):
    """The shortest edge of the mesh's cells (the corner nodes' distances, pairwise)."""
    smallest = np.inf
    for block in mesh.cells:
        x = mesh.points[block.data]
        for i in range(x.shape[1]):
            for j in range(i + 1, x.shape[1]):
                smallest = min(smallest, np.linalg.norm(x[:, i] - x[:, j], axis=1).min())
    return smallest


def _field_scale(name, value, mesh, young):
    """The scale a field's agreement is measured on: its largest value, and for the
    stress and its von Mises norm, gradients of the displacement, at least E max|u| /
    h_min, the stress that the displacement's scale makes over the smallest edge. The
    displacements agree to RTOL of max|u| (checked beside), so their gradients can
    only be held to RTOL of that: 50 to 100 times the largest stress of the curved
    bodies, whose elements at the contact are small and whose tops move far."""
    scale = max(np.abs(value).max(), 1e-300)
    if name in ("stress", "von_mises"):
        displacement = np.abs(mesh.point_data["displacement"]).max()
        scale = max(scale, young * displacement / _smallest_edge(mesh))
    return scale


def _assert_same_runs(pairs):
    import csv

    assert pairs, "the example ran no scene"
    for fast, full, steps, young in pairs:
        histories = []
        for folder in (fast, full):
            with open(folder / "history.csv", newline="") as f:
                histories.append(list(csv.DictReader(f)))
        a, b = histories
        assert len(a) == len(b) == steps
        # the force columns share one scale (a component that vanishes, Fy in 2D or a
        # frictionless Ft, is rounding of the others), and so do the loaded face's
        # displacements
        force = max(np.abs(_column(r, k)).max() for r in (a, b) for k in FORCES)
        shift = max(np.abs(_column(r, k)).max() for r in (a, b) for k in DISPLACEMENTS)
        for key in a[0]:
            if key in ("wall_s", "residual", "newton_iterations"):
                continue  # time; rounding; the inexact corrections may save an iteration
            x, y = _column(a, key), _column(b, key)
            scale = max(np.abs(x).max(), np.abs(y).max(), 1e-300)
            scale = force if key in FORCES else shift if key in DISPLACEMENTS else scale
            assert np.abs(x - y).max() <= RTOL * scale, (fast, key, np.abs(x - y).max() / scale)
        last = step_file(steps)
        if (fast / last).exists():
            mesh = meshio.read(fast / last)
            fa, fb = mesh.point_data, meshio.read(full / last).point_data
            assert set(fa) == set(fb)
            for name, value in fa.items():
                scale = _field_scale(name, value, mesh, young)
                assert np.abs(value - fb[name]).max() <= RTOL * scale, (fast, name)


def test_every_fe_example_is_found():
    assert len(FE_EXAMPLES) >= 7 and {"hertz_2d", "wear_punch_3d"} <= set(FE_EXAMPLES)


@pytest.mark.parametrize(
    "name",
    [pytest.param(n, marks=pytest.mark.slow) if n in SLOW_EXAMPLES else n for n in FE_EXAMPLES],
)
def test_example_runs_agree_on_the_three_paths(name, tmp_path):
    module = load_example(name)
    paths = _ThreePaths(tmp_path)
    module.run_scene = paths  # the examples import run_scene by name
    module.main(size="small", out_dir=tmp_path / "fast")
    _assert_same_runs(paths.pairs)


@pytest.mark.parametrize("path", sorted((EXAMPLES / "scenes").glob("*.toml")), ids=lambda p: p.stem)
def test_shipped_scene_agrees_on_the_three_paths(path, tmp_path):
    paths = _ThreePaths(tmp_path)
    paths(load_scene(path), tmp_path / "fast")
    _assert_same_runs(paths.pairs)
