"""The five fundamental diagrams of a friction law, eqns (35), (38)–(41), Figs 7, 9, 10.

``diagram_table`` evaluates the rule on slip directions β; ``write_diagrams`` writes the
table as CSV (full precision) and draws panels (a)–(f) of the paper's figures:

(a) polar limit curve f(α) and potential g(α); (b) polar v̄(β) = 1/d̃(β), eqn (41);
(c) t_n and t_t against β, eqn (31); (d) δ = α − β against α, eqn (29);
(e) polar d̃(β) = t_n(β), eqn (40); (f) polar wear function j(β) = d̃^q, eqn (35).

Columns (ERRATA §4): α on the 2π branch of β, δ = α − β ∈ (−π/2, π/2), d = t_n,
vbar = 1/d, g as scaled in :mod:`fefric.laws.potentials`.
"""

from pathlib import Path

import numpy as np

from ..errors import InputError
from .rule import point_rule

__all__ = ["COLUMNS", "diagram_table", "write_diagrams", "diagram_comparison", "wear_column"]

COLUMNS = ("beta", "alpha", "f", "g", "t_n", "t_t", "delta", "d", "vbar")


def wear_column(q):
    """Name of the wear-function column for exponent q, e.g. ``j_0.5``."""
    return f"j_{q:g}"


def _beta_grid(n_beta, beta):
    if beta is not None:
        return np.asarray(beta, dtype=float).reshape(-1)
    if int(n_beta) != n_beta or n_beta < 2:
        raise InputError("n_beta", n_beta, "must be an integer >= 2")
    return np.linspace(0.0, 2.0 * np.pi, int(n_beta))


def _check_q(q_values):
    q_values = tuple(float(q) for q in q_values)
    for q in q_values:
        if not np.isfinite(q) or q <= 0.0:
            raise InputError("q", q, "must be > 0 (eqn 35)")
    return q_values


def diagram_table(law, q_values=(0.5, 1, 2), n_beta=361, beta=None):
    """The diagram columns of ``law`` at slip directions β.

    β is a uniform grid of ``n_beta`` points on [0, 2π] (both ends) unless ``beta`` is
    given. Returns a dict of 1-D arrays with keys ``COLUMNS`` then ``j_<q>`` per q.

    >>> from fefric.laws import law_from_table
    >>> law = law_from_table({"limit": "elliptic", "c1": 0.4, "c2": 0.2})
    >>> table = diagram_table(law, (1, 2), n_beta=5)
    >>> list(table)[-2:], float(table["t_n"][0]), float(table["j_2"][0])
    (['j_1', 'j_2'], 0.4, 0.16000000000000003)
    """
    q_values = _check_q(q_values)
    beta = _beta_grid(n_beta, beta)
    rule = point_rule(law, beta)
    table = {name: np.asarray(getattr(rule, name), dtype=float) for name in COLUMNS}
    for q in q_values:
        table[wear_column(q)] = rule.wear_function(q)
    return table


def _write_csv(table, path):
    names = list(table)
    columns = [table[k] for k in names]
    lines = [",".join(names)]
    for row in zip(*columns, strict=True):
        lines.append(",".join(repr(float(x)) for x in row))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def _figure():
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 8), layout="constrained")
    axes = {
        "a": fig.add_subplot(2, 3, 1, projection="polar"),
        "b": fig.add_subplot(2, 3, 2, projection="polar"),
        "c": fig.add_subplot(2, 3, 3),
        "d": fig.add_subplot(2, 3, 4),
        "e": fig.add_subplot(2, 3, 5, projection="polar"),
        "f": fig.add_subplot(2, 3, 6, projection="polar"),
    }
    titles = {
        "a": "(a) limit curve f(α), potential g(α)",
        "b": "(b) constant dissipation v̄(β)",
        "c": "(c) t_n(β), t_t(β)",
        "d": "(d) δ(α)",
        "e": "(e) dissipation d̃(β)",
        "f": "(f) wear function j(β)",
    }
    for key, ax in axes.items():
        ax.set_title(titles[key], fontsize=10)
        ax.tick_params(labelsize=7)
    axes["c"].set_xlabel("β [rad]")
    axes["d"].set_xlabel("α [rad]")
    axes["d"].set_ylabel("δ [rad]")
    return fig, axes


def _draw(axes, law, table, q_values, color, label, n_alpha=721):
    alpha = np.linspace(0.0, 2.0 * np.pi, n_alpha)
    beta = table["beta"]
    order = np.argsort(table["alpha"])
    tag = f" {label}" if label else ""
    axes["a"].plot(alpha, law.f(alpha), color=color, label=f"f{tag}")
    axes["a"].plot(alpha, law.g(alpha), color=color, ls="--", label=f"g{tag}")
    axes["b"].plot(beta, table["vbar"], color=color, label=label)
    axes["c"].plot(beta, table["t_n"], color=color, label=f"t_n{tag}")
    axes["c"].plot(beta, table["t_t"], color=color, ls="--", label=f"t_t{tag}")
    axes["d"].plot(table["alpha"][order], table["delta"][order], color=color, label=label)
    axes["e"].plot(beta, table["d"], color=color, label=label)
    styles = ("-", "--", ":", "-.")
    for i, q in enumerate(q_values):
        name = wear_column(q)
        axes["f"].plot(beta, table[name], color=color, ls=styles[i % 4], label=f"q = {q:g}{tag}")


def _save(fig, axes, out_png):
    for ax in axes.values():
        handles, _ = ax.get_legend_handles_labels()
        if handles:
            ax.legend(fontsize=7, loc="best")
    out_png = Path(out_png)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out_png, dpi=110)


def write_diagrams(law, out_dir, q_values=(0.5, 1, 2), n_beta=361, beta=None):
    """Write ``out_dir/diagrams.csv`` and ``out_dir/diagrams.png`` (panels (a)–(f)).

    The CSV holds the columns of :func:`diagram_table` with every float written
    round-trip exact (``repr``). Returns the table.
    """
    table = diagram_table(law, q_values, n_beta=n_beta, beta=beta)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    _write_csv(table, out_dir / "diagrams.csv")
    fig, axes = _figure()
    _draw(axes, law, table, _check_q(q_values), "C0", "")
    _save(fig, axes, out_dir / "diagrams.png")
    return table


def diagram_comparison(laws, labels, out_png, q_values=(0.5, 1, 2), n_beta=361, title=None):
    """Overlay the diagrams of several laws (e.g. several p, as in Figs 7, 9, 10).

    Returns the list of tables (one per law).
    """
    laws, labels = list(laws), list(labels)
    if len(laws) != len(labels):
        raise ValueError(f"{len(laws)} laws but {len(labels)} labels")
    q_values = _check_q(q_values)
    fig, axes = _figure()
    if title:
        fig.suptitle(title)
    tables = []
    for i, (law, label) in enumerate(zip(laws, labels, strict=True)):
        table = diagram_table(law, q_values, n_beta=n_beta)
        _draw(axes, law, table, q_values, f"C{i % 10}", label)
        tables.append(table)
    _save(fig, axes, out_png)
    return tables
