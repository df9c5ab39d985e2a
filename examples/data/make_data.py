"""The sample data of ``fefric fit`` (README, "Fitting laws to measurements"), made from
known laws, so that a fit can be checked against the law it should recover:

- ``limit_elliptic.csv`` (``beta,t_n``): t_n(β), eqn (31), of the elliptic law of the
  built-in scene, c1 = 0.4, c2 = 0.2 with the elliptic potential p = 0.5 (eqn 42), at
  19 directions on [0, π/2]. For p = ½ this t_n(β) is also exactly a Fourier f with
  p = 0: ``fefric fit limit`` lists both.
- ``limit_fig11.csv`` (``beta,t_n``): the Fourier law of eqn (71), f = a1 + a2 cos 4α
  (a = [0.1, 0, 0.035]) with g = f^p, p = 0.05 (the range of Fig. 11), at 19 directions
  on [0, π/2]; ``fefric fit limit --limit fourier --terms 3`` recovers it.
- ``wear_jacobs.csv`` (``beta,t_n,wear_rate``): Jacobs et al.'s eqn (37), t_n =
  a1 + a2 (1 − cos β)³, wear_rate = a3 t_n^q with their constants a1 = 0.111, a2 = 0.018,
  a3 = 6.72, q = 2.78, at 13 directions on [0, π]; ``fefric fit wear`` recovers a3, q.

Run ``python examples/data/make_data.py`` to write them here (or into the folder given).
"""

import sys
from pathlib import Path

import numpy as np

from fefric.laws import jacobs_model, law_from_table, point_rule

HERE = Path(__file__).resolve().parent

ELLIPTIC = {"limit": "elliptic", "c1": 0.4, "c2": 0.2, "potential": "elliptic", "p": 0.5}
FIG11 = {"limit": "fourier", "a": [0.1, 0.0, 0.035], "potential": "power", "p": 0.05}
JACOBS = {"a1": 0.111, "a2": 0.018, "a3": 6.72, "q": 2.78}


def _write(path, header, columns, comment):
    lines = [f"# {line}" for line in comment] + [",".join(header)]
    lines += [",".join(repr(float(x)) for x in row) for row in zip(*columns, strict=True)]
    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")


def limit_data(table, n=19):
    """(β, t_n) of the law ``table`` at ``n`` directions on [0, π/2]."""
    beta = np.linspace(0.0, 0.5 * np.pi, n)
    return beta, point_rule(law_from_table(table), beta).t_n


def wear_data(n=13):
    """(β, t_n, wear rate) of eqn (37) at ``n`` directions on [0, π]."""
    beta = np.linspace(0.0, np.pi, n)
    t_n, rate = jacobs_model(beta, JACOBS["a1"], JACOBS["a2"], JACOBS["a3"], JACOBS["q"])
    return beta, t_n, rate


def write_all(folder=HERE):
    """Write the three files into ``folder``; returns their paths."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    made = "made by examples/data/make_data.py from"
    paths = [folder / "limit_elliptic.csv", folder / "limit_fig11.csv", folder / "wear_jacobs.csv"]
    _write(paths[0], ("beta", "t_n"), limit_data(ELLIPTIC), [f"{made} [friction] {ELLIPTIC}"])
    _write(paths[1], ("beta", "t_n"), limit_data(FIG11), [f"{made} [friction] {FIG11}"])
    _write(
        paths[2],
        ("beta", "t_n", "wear_rate"),
        wear_data(),
        [f"{made} eqn (37), {JACOBS}"],
    )
    return paths


if __name__ == "__main__":
    for path in write_all(sys.argv[1] if len(sys.argv) > 1 else HERE):
        print(path)
