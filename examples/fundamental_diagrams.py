"""Figs 7, 9 and 10 of Mróz & Stupkiewicz (1994): the fundamental diagrams (a)–(f).

Fig. 7: elliptic f (42)₁, m = c2/c1 = ½, potential (42)₂ with p = 0, 0.5, 1.
Fig. 9: superelliptic f (58), n = 4, m = ½, potential (42)₂ with p = 0, 0.5, 1.
Fig. 10: Fourier f = 2 + 0.5 cos 4α (70), g = f^p with admissible p ≤ 3/16 (ERRATA §3.5).

Run ``python examples/fundamental_diagrams.py`` to write results/diagrams/fig7.png, …
"""

from pathlib import Path

from fefric.laws import law_from_table
from fefric.laws.diagrams import diagram_comparison, diagram_table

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


def main(n_beta=361, q_values=(0.5, 1, 2)):
    """The diagram tables of every law of Figs 7, 9, 10: {fig: [(label, law, table)]}."""
    results = {}
    for name, (_, tables) in FIGURES.items():
        rows = []
        for table in tables:
            law = law_from_table(table)
            rows.append((f"p = {table['p']:g}", law, diagram_table(law, q_values, n_beta)))
        results[name] = rows
    return results


if __name__ == "__main__":
    out = Path("results/diagrams")
    for name, rows in main().items():
        title = FIGURES[name][0]
        labels = [label for label, _, _ in rows]
        diagram_comparison([law for _, law, _ in rows], labels, out / f"{name}.png", title=title)
        print(f"wrote {out / name}.png")
