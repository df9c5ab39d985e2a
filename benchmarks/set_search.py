"""The contact-set search of a one-step press, iteration by iteration, under refinement.

(a) Hertz. The 2D half cylinder of ``meshes/make_meshes.py`` (R = 1, E = 1, ν = 0.3; the graded
mesh refined uniformly by ``scale``: node spacing h = 0.01 · scale near the apex) is
pressed by the dead load of the Hertz half-width a = 0.1 in one step from the
unloaded state (frictionless, penalty contact). At every Newton iterate the contact
half-width b (the outermost closed node) is recorded; the table gives the excess
(b² − a²)/a² per iterate and its ratio from one iterate to the next.

On a strip of half-width b > a the Hertz pressure is
p(x) = (E*/2R) (a² + b² − 2x²) / (2 √(b² − x²)), which vanishes at x² = (a² + b²)/2:
an active-set (semismooth) Newton that opens the nodes that pull halves b² − a² per
correction, so from a first iterate far outside (the load on the apex alone) a
one-step press needs about log2 of (b₁² − a²)/(2 a h) corrections to find the set.

The same press in two steps, to a fraction of P and then to P (``--fractions``): the
second starts inside the set; its first correction lands outside it unless the step is
small, and the excess then halves as from zero.

(b) The 3D block with friction (the default scene's law, hex1, n × n × n/2 cells) pressed
by a prescribed displacement in one step from the unloaded state: the number of slipping
nodes at every iterate (the slip zone grows inwards from the edges).

    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/set_search.py \
        [--scales 2,1,0.5,0.25] [--penalties 1e2,1e3,1e4] [--fractions 0.1,0.25,0.5,0.8] \
        [--cells 8,16,24,32]
"""

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np
from _common import A_HERTZ, block_scene, hertz_scene, machine, scene, table, write_csv

import fefric.run as fefric_run
from fefric.contact.return_map import SLIP
from fefric.solve.model import build_model
from fefric.solve.stepping import StepOptions

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "meshes"))
from make_meshes import half_cylinder_2d  # noqa: E402

H_MIN = 0.01  # the node spacing of make_meshes.half_cylinder_2d at the apex, at scale 1


def _statuses(d):
    """The run's Newton iterations per step, its model and the contact status of every
    Newton iterate (through the Newton loop's observer)."""
    statuses = []

    def record(iteration):
        if iteration.response is not None:
            statuses.append(iteration.response.status.copy())

    s = scene(d)
    with tempfile.TemporaryDirectory() as tmp:
        options = StepOptions(observer=record)
        summary = fefric_run.run_scene(s, Path(tmp) / "out", write=False, options=options)
    return summary.newton_iterations, build_model(s), statuses


def press(mesh, penalty, segments):
    """Iterations per step and the half-width b at every iterate of the press of
    ``segments`` (steps, fraction of the Hertz load)."""
    iterations, model, statuses = _statuses(hertz_scene(mesh, penalty, segments))
    x = np.abs(model.block.points[model.block.contact_nodes, 0])
    widths = [x[status != 0].max(initial=0.0) for status in statuses]
    return iterations, widths


def block_press(n):
    d = block_scene((n, n, n // 2), 1, 1)
    d["load"] = d["load"][:1]
    iterations, model, statuses = _statuses(d)
    slipping = [int(np.count_nonzero(status == SLIP)) for status in statuses]
    return iterations[0], slipping, len(model.block.contact_nodes)


def refinement_table(scales, penalties):
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for scale in scales:
            mesh = half_cylinder_2d(Path(tmp) / f"half_cylinder_{scale}.msh", scale=scale)
            for penalty in penalties:
                iterations, widths = press(mesh, penalty, [(1, 1.0)])
                iterations_4, _ = press(mesh, penalty, [(4, 1.0)])
                excess = [(b**2 - A_HERTZ**2) / A_HERTZ**2 for b in widths[1:]]
                outside = [e for e in excess if e > 0]
                ratios = [e1 / e0 for e0, e1 in zip(outside[:-1], outside[1:], strict=True)]
                rows.append(
                    dict(
                        scale=scale,
                        a_over_h=A_HERTZ / (H_MIN * scale),
                        penalty=penalty,
                        iterations=iterations[0],
                        excess_per_iterate=" ".join(f"{e:.3f}" for e in excess),
                        ratios=" ".join(f"{r:.2f}" for r in ratios),
                        steps_4=" ".join(str(i) for i in iterations_4),
                    )
                )
    cols = ["scale", "a_over_h", "penalty", "iterations", "excess_per_iterate", "ratios", "steps_4"]
    table(
        rows,
        cols,
        "one-step Hertz press: (b² − a²)/a² at each iterate from the first correction on",
    )
    write_csv("set_search_hertz.csv", rows, cols)


def from_inside_table(fractions):
    rows = []
    mesh = Path(__file__).resolve().parent.parent / "meshes" / "half_cylinder_2d.msh"
    for first in fractions:
        iterations, widths = press(mesh, 1e3, [(1, first), (1, 1.0)])
        second = widths[iterations[0] + 1 :]  # the iterates of the step from first · P to P
        rows.append(
            dict(
                first=first,
                iterations=" ".join(str(i) for i in iterations),
                b_over_a_from_first=" ".join(f"{b / A_HERTZ:.3f}" for b in second),
            )
        )
    cols = ["first", "iterations", "b_over_a_from_first"]
    table(rows, cols, "half_cylinder_2d.msh pressed to first · P, then to P: b/a per iterate")
    write_csv("set_search_from_inside.csv", rows, cols)


def block_table(cells):
    rows = []
    for n in cells:
        iterations, slipping, nodes = block_press(n)
        rows.append(
            dict(
                cells=f"{n}x{n}x{n // 2}",
                contact_nodes=nodes,
                iterations=iterations,
                slipping_per_iterate=" ".join(str(s) for s in slipping),
            )
        )
    cols = ["cells", "contact_nodes", "iterations", "slipping_per_iterate"]
    table(rows, cols, "3D block pressed in one step with friction: slipping nodes per iterate")
    write_csv("set_search_block.csv", rows, cols)


def _numbers(text, kind=float):
    return [kind(v) for v in text.split(",")]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scales", default="2,1,0.5,0.25")
    ap.add_argument("--penalties", default="1e2,1e3,1e4")
    ap.add_argument("--fractions", default="0.1,0.25,0.5,0.8")
    ap.add_argument("--cells", default="8,16,24,32")
    args = ap.parse_args()
    print(machine())
    refinement_table(_numbers(args.scales), _numbers(args.penalties))
    from_inside_table(_numbers(args.fractions))
    block_table(_numbers(args.cells, int))


if __name__ == "__main__":
    main()
