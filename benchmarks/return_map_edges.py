"""Where the contact return map stops converging: sharp and thin limit curves.

For each law, ``contact.friction_response`` is called on trials in 3600 directions α at
1.001, 1.01, 1.5, 10 and 1000 times the limit f(α), and at those multiples of max f (p = 1,
law axes at θ = 0.5); a trial fails when no admissible slip direction is bracketed
(``FloatingPointError``). The scene bounds of ``fefric/validate.py`` (the
superellipse's n where the slip direction is the normal of f, the anisotropy
min f / max f) are set from this table.

    python benchmarks/return_map_edges.py
"""

import numpy as np
from _common import table, write_csv

from fefric.contact.return_map import friction_response
from fefric.laws import law_from_table

SCALES = (1.001, 1.01, 1.5, 10.0, 1e3)
DIRECTIONS = 3600


def _count(law, trials):
    """Failed trials of ``trials`` (nc, 2), in chunks that are split where one fails."""
    try:
        friction_response(trials, np.ones(len(trials)), np.ones(len(trials), bool), law)
        return 0
    except FloatingPointError:
        if len(trials) == 1:
            return 1
    half = len(trials) // 2
    return _count(law, trials[:half]) + _count(law, trials[half:])


def _failures(law):
    """Failed trials of both families: scale × f(α) e_α (beyond the limit by a factor)
    and scale × max f e_α (a circle, far outside a thin curve's narrow directions)."""
    alpha = np.linspace(0.0, 2.0 * np.pi, DIRECTIONS, endpoint=False)
    unit = np.stack([np.cos(alpha), np.sin(alpha)], axis=1)
    f = law.f(alpha)[:, None]
    return tuple(sum(_count(law, scale * size * unit) for scale in SCALES) for size in (f, f.max()))


SUPERELLIPSE = {"limit": "superelliptic", "c1": 0.4, "c2": 0.2}


def _cases():
    for potential in ({"potential": "associated"}, {"potential": "elliptic", "p": 0.5}):
        for n in (1.05, 1.02, 1.01, 1.001, 1.0):
            yield {**SUPERELLIPSE, "n": n, **potential}
    # g = f^p: the associated law at p = 1; blunt corners at the p ≤ 1/4 a rhombus admits
    for p, ns in ((1.0, (1.01, 1.0)), (0.25, (1.05, 1.01, 1.0))):
        for n in ns:
            yield {**SUPERELLIPSE, "n": n, "potential": "power", "p": p}
    for potential in ({"potential": "associated"}, {"potential": "elliptic", "p": 0.5}):
        for m in (0.01, 0.003, 0.001, 1e-4):
            yield {"limit": "elliptic", "c1": 0.4, "c2": 0.4 * m, **potential}


def main():
    rows = []
    for t in _cases():
        law = law_from_table({**t, "theta": 0.5})
        failed = _failures(law)
        shape = f"n = {t['n']:g}" if "n" in t else f"c2/c1 = {t['c2'] / t['c1']:g}"
        rows.append(
            {
                "limit": t["limit"],
                "shape": shape,
                "potential": t["potential"] + (f" p={t['p']:g}" if "p" in t else ""),
                "failed, × f(α)": failed[0],
                "failed, × max f": failed[1],
                "trials (each)": DIRECTIONS * len(SCALES),
            }
        )
        print(rows[-1], flush=True)
    columns = ["limit", "shape", "potential", "failed, × f(α)", "failed, × max f", "trials (each)"]
    table(rows, columns, "return map failures (no admissible slip direction bracketed)")
    write_csv("return_map_edges.csv", rows, columns)


if __name__ == "__main__":
    main()
