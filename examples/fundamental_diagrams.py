"""Figs 7, 9 and 10 of Mróz & Stupkiewicz (1994): the fundamental diagrams (a)–(f).

Fig. 7: elliptic f (42)₁, m = c2/c1 = ½, potential (42)₂ with p = 0, 0.5, 1.
Fig. 9: superelliptic f (58), n = 4, m = ½, potential (42)₂ with p = 0, 0.5, 1.
Fig. 10: Fourier f = 2 + 0.5 cos 4α (70), g = f^p with admissible p ≤ 3/16 (ERRATA §3.5).

Run ``python examples/fundamental_diagrams.py [small|full]`` (``full``: 1441 sliding
directions instead of 361) to write results/examples/fundamental_diagrams/SIZE/fig7.png, fig9.png,
fig10.png and the tables as CSV.
"""

from pathlib import Path

from fefric.laws import law_from_table
from fefric.laws.diagrams import diagram_comparison, diagram_table, write_table

#: the example's own folders, OUT / size (never a shipped scene's results/NAME/)
OUT = Path(__file__).resolve().parents[1] / "results" / "examples" / "fundamental_diagrams"
SIZES = {"small": 361, "full": 1441}

C1, C2 = 0.4, 0.2
FIGURES = {
    "fig7": (
        "Fig. 7: elliptic, m = 1/2",
        [
            {"limit": "elliptic", "c1": C1, "c2": C2, "potential": "elliptic", "p": p}
            for p in (0.0, 0.5, 1.0)
        ],
    ),
    "fig9": (
        "Fig. 9: superelliptic, n = 4, m = 1/2",
        [
            {"limit": "superelliptic", "c1": C1, "c2": C2, "n": 4.0, "potential": "elliptic"}
            | {"p": p}
            for p in (0.0, 0.5, 1.0)
        ],
    ),
    "fig10": (
        "Fig. 10: f = 2 + 0.5 cos 4α, g = f^p",
        [
            {"limit": "fourier", "a": [2.0, 0.0, 0.5], "potential": "power", "p": p}
            for p in (0.0, 0.1, 3.0 / 16.0)
        ],
    ),
}


def main(size="small", out_dir=None, n_beta=None, q_values=(0.5, 1, 2)):
    """The diagram tables of every law of Figs 7, 9, 10: {fig: [(label, law, table)]}.

    ``n_beta`` (sliding directions on [0, 2π]) overrides the size's. With ``out_dir``
    the pictures and tables are written there (:func:`plot`).
    """
    n_beta = SIZES[size] if n_beta is None else n_beta
    results = {}
    for name, (_, tables) in FIGURES.items():
        rows = []
        for table in tables:
            law = law_from_table(table)
            rows.append((f"p = {table['p']:g}", law, diagram_table(law, q_values, n_beta)))
        results[name] = rows
    if out_dir is not None:
        plot(results, out_dir)
    return results


def plot(results, out_dir):
    """fig7.png, fig9.png, fig10.png and one CSV per law in ``out_dir``."""
    out_dir = Path(out_dir)
    pictures = []
    for name, rows in results.items():
        title = FIGURES[name][0]
        labels = [label for label, _, _ in rows]
        laws = [law for _, law, _ in rows]
        n_beta = len(rows[0][2]["beta"])
        pictures.append(out_dir / f"{name}.png")
        diagram_comparison(laws, labels, pictures[-1], title=title, n_beta=n_beta)
        for label, _, table in rows:
            write_table(table, out_dir / f"{name}_{label.replace(' = ', '')}.csv")
    return pictures


if __name__ == "__main__":
    from _common import report, shown, size_from_argv

    size = size_from_argv("fundamental_diagrams")
    main(size, OUT / size)
    pictures = [OUT / size / f"{name}.png" for name in FIGURES]
    report(
        [
            f"{', '.join(shown(p) for p in pictures)}: panels (a)–(f) of Figs 7, 9, 10 with "
            "one colour per p; angles in degrees",
            "(c): t_n (solid) and t_t (dashed), the force components along and across the "
            "slip per unit normal force; (d): δ = α − β, the angle from slip to force",
            f"{shown(OUT / size)}/fig*_p*.csv: the diagram columns of each law (angles in radians)",
        ]
    )
