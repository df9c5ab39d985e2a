"""Record, then compare, the results of every example and shipped scene (a refactoring check).

``record DIR`` runs each FE example script's ``main(size)`` into ``DIR/<name>/`` and each
``examples/scenes/*.toml`` scene into ``DIR/scenes/<name>/``; ``compare REF NEW`` reports the
largest difference of every history.csv column (wall time excluded) and of every point
field of every VTU file, relative to the column's or field's largest magnitude, and
exits 1 if one exceeds ``--tol`` (1e-12). Not a test: a change of the Newton solver
changes iteration counts, which this reports as a difference.

Run: ``.venv/bin/python benchmarks/compare_runs.py record results/ref`` on the old
commit, the same with ``results/new`` on the new one, then
``.venv/bin/python benchmarks/compare_runs.py compare results/ref results/new``.
"""

import argparse
import importlib.util
import sys
from pathlib import Path

import meshio
import numpy as np

from fefric.io.scene import load_scene
from fefric.run import run_scene

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
FE_EXAMPLES = tuple(
    sorted(p.stem for p in EXAMPLES.glob("*.py") if "import run_scene" in p.read_text())
)
IGNORED_COLUMNS = {"wall_s"}


def record(out, size):
    """Every FE example's ``main(size)`` and every shipped scene, run into ``out``."""
    for name in FE_EXAMPLES:
        spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        module.main(size=size, out_dir=out / name)
        print("recorded", name, flush=True)
    for path in sorted((EXAMPLES / "scenes").glob("*.toml")):
        run_scene(load_scene(path), out / "scenes" / path.stem)
        print("recorded", path.name, flush=True)


def _history(path):
    return np.genfromtxt(path, delimiter=",", names=True)


def _relative(a, b):
    scale = max(float(np.max(np.abs(a), initial=0.0)), 1e-300)
    return float(np.max(np.abs(a - b), initial=0.0)) / scale


def _pairs(ref, new, pattern):
    """(ref file, new file) of every file matching ``pattern`` under ``ref``; a file
    missing under ``new`` is reported and skipped."""
    for ref_file in sorted(ref.rglob(pattern)):
        new_file = new / ref_file.relative_to(ref)
        if new_file.exists():
            yield ref_file, new_file
        else:
            print(f"MISSING {new_file}")
            yield ref_file, None


def compare(ref, new, tol):
    """The largest relative difference per file; True if all are within ``tol``."""
    ok = True
    for ref_file, new_file in _pairs(ref, new, "history.csv"):
        if new_file is None:
            ok = False
            continue
        a, b = _history(ref_file), _history(new_file)
        if a.shape != b.shape or a.dtype.names != b.dtype.names:
            print(f"SHAPE {ref_file.relative_to(ref)}: {a.shape} {b.shape}")
            ok = False
            continue
        worst = max((_relative(a[c], b[c]), c) for c in a.dtype.names if c not in IGNORED_COLUMNS)
        ok &= worst[0] <= tol
        print(f"{worst[0]:9.2e} {worst[1]:18s} {ref_file.relative_to(ref)}")
    for ref_file, new_file in _pairs(ref, new, "*.vtu"):
        if new_file is None:
            ok = False
            continue
        a, b = meshio.read(ref_file), meshio.read(new_file)
        if set(a.point_data) != set(b.point_data):
            print(f"FIELDS {ref_file.relative_to(ref)}")
            ok = False
            continue
        worst = max(
            [(_relative(a.points, b.points), "points")]
            + [(_relative(a.point_data[k], b.point_data[k]), k) for k in a.point_data]
        )
        ok &= worst[0] <= tol
        if worst[0] > tol:
            print(f"{worst[0]:9.2e} {worst[1]:18s} {ref_file.relative_to(ref)}")
    n_vtu = len(list(ref.rglob("*.vtu")))
    print(f"{n_vtu} VTU files compared; {'all within' if ok else 'NOT all within'} {tol:g}")
    return ok


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    rec = sub.add_parser("record")
    rec.add_argument("out", type=Path)
    rec.add_argument("--size", default="small", choices=("small", "full"))
    cmp = sub.add_parser("compare")
    cmp.add_argument("ref", type=Path)
    cmp.add_argument("new", type=Path)
    cmp.add_argument("--tol", type=float, default=1e-12)
    args = ap.parse_args(argv)
    if args.command == "record":
        record(args.out, args.size)
        return 0
    return 0 if compare(args.ref, args.new, args.tol) else 1


if __name__ == "__main__":
    sys.exit(main())
