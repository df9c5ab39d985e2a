"""The five fundamental diagrams of a friction law, eqns (35), (38)–(41), Figs 7, 9, 10.

``diagram_table`` evaluates the rule on slip directions β; ``write_diagrams`` writes the
table as CSV (full precision) and draws panels (a)–(f) of the paper's figures:

(a) polar limit curve f(α) and potential g(α); (b) polar v̄(β) = 1/d̃(β), eqn (41);
(c) t_n and t_t against β, eqn (31); (d) δ = α − β against α, eqn (29);
(e) polar d̃(β) = t_n(β), eqn (40); (f) polar wear function j(β) = d̃^q, eqn (35).

The pictures show every angle in degrees; the CSV holds radians.
Columns (docs/CONVENTIONS.md): α on the 2π branch of β, δ = α − β ∈ (−π/2, π/2), d = t_n,
vbar = 1/d, g as scaled in :mod:`fefric.laws.potentials`.
"""

from pathlib import Path

import numpy as np

from ..errors import InputError
from .rule import point_rule
from .wear import WearLaw

__all__ = [
    "COLUMNS",
    "diagram_table",
    "diagram_figure",
    "write_diagrams",
    "write_table",
    "diagram_comparison",
    "law_title",
    "wear_column",
]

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
    for q in q_values:  # j = d̃^q, eqn (35), of a wear law of exponent q
        table[wear_column(q)] = WearLaw(gamma=1.0, q=q).wear_function(rule.d)
    return table


def write_table(table, path):
    """Write a diagram table as CSV, every float round-trip exact (``repr``)."""
    names = list(table)
    columns = [table[k] for k in names]
    lines = [",".join(names)]
    for row in zip(*columns, strict=True):
        lines.append(",".join(repr(float(x)) for x in row))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def law_title(table):
    """A one-line name of a law table, e.g. ``elliptic limit (c1 = 0.4, c2 = 0.2),
    elliptic potential (p = 0.5), θ = 0.5 rad``, for the title of its diagrams."""

    def values(keys):
        shown = [
            f"{k} = {table[k]:g}" if isinstance(table[k], float | int) else f"{k} = {table[k]}"
            for k in keys
        ]
        return f" ({', '.join(shown)})" if shown else ""

    limit_keys = [k for k in table if k not in ("limit", "potential", "p", "theta")]
    text = f"{table.get('limit', '?')} limit{values(limit_keys)}"
    default = "asperity" if table.get("limit") == "asperity" else "associated"
    potential = table.get("potential", default)
    text += f", {potential} potential{values([k for k in ('p',) if k in table])}"
    if table.get("theta", 0.0):
        text += f", θ = {table['theta']:g} rad"
    return text


#: the panels: (key, polar, title)
_PANELS = (
    ("a", True, "(a) limit curve f(α), potential g(α)"),
    ("b", True, "(b) constant dissipation v̄(β) = 1/d̃"),
    ("c", False, "(c) force components t_n(β), t_t(β)"),
    ("d", False, "(d) force − slip angle δ(α)"),
    ("e", True, "(e) dissipation d̃(β) = t_n(β)"),
    ("f", True, "(f) wear function j(β) = d̃^q"),
)
_DEGREE_TICKS = np.arange(0, 361, 90)
_STYLES = ("-", "--", ":", "-.")


def _figure():
    """The six panels. Every angle is shown in degrees (the polar panels and the axes of
    (c), (d)); the CSV and the inputs are in radians."""
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    fig = Figure(figsize=(13, 8.5), layout="constrained")
    axes = {}
    for i, (key, polar, title) in enumerate(_PANELS):
        ax = fig.add_subplot(2, 3, i + 1, projection="polar" if polar else None)
        ax.set_title(title, fontsize=10)
        ax.tick_params(labelsize=7)
        if polar:  # a few radial labels, between the usual lobes of the curves
            ax.yaxis.set_major_locator(MaxNLocator(4))
            ax.set_rlabel_position(112.5)
        axes[key] = ax
    axes["c"].set(xlabel="slip direction β [°]", ylabel="t_n, t_t = T·e / N")
    axes["d"].set(xlabel="force direction α [°]", ylabel="δ = α − β [°]")
    for key in ("c", "d"):
        axes[key].set_xticks(_DEGREE_TICKS)
        axes[key].set_xlim(0, 360)
        axes[key].grid(True, lw=0.3)
        axes[key].axhline(0.0, color="0.5", lw=0.5)
    return fig, axes


def _draw(axes, law, table, q_values, color, n_alpha=721):
    alpha = np.linspace(0.0, 2.0 * np.pi, n_alpha)
    beta = table["beta"]
    alpha_wrapped = np.mod(table["alpha"], 2.0 * np.pi)  # (d) over one turn of α
    order = np.argsort(alpha_wrapped)
    axes["a"].plot(alpha, law.f(alpha), color=color)
    axes["a"].plot(alpha, law.g(alpha), color=color, ls="--")
    axes["b"].plot(beta, table["vbar"], color=color)
    axes["c"].plot(np.degrees(beta), table["t_n"], color=color)
    axes["c"].plot(np.degrees(beta), table["t_t"], color=color, ls="--")
    axes["d"].plot(np.degrees(alpha_wrapped[order]), np.degrees(table["delta"][order]), color=color)
    axes["e"].plot(beta, table["d"], color=color)
    for i, q in enumerate(q_values):
        axes["f"].plot(beta, table[wear_column(q)], color=color, ls=_STYLES[i % len(_STYLES)])


def _style_legends(axes, q_values):
    """What the line styles mean, beside the panels that use them (outside the axes, so
    that no legend covers a tick label)."""
    from matplotlib.lines import Line2D

    def proxies(styles, labels):
        return [
            Line2D([], [], color="k", ls=s, label=t) for s, t in zip(styles, labels, strict=True)
        ]

    outside = {"loc": "upper left", "bbox_to_anchor": (1.02, 1.0), "fontsize": 7}
    axes["a"].legend(handles=proxies(("-", "--"), ("f", "g")), **outside)
    axes["c"].legend(handles=proxies(("-", "--"), ("t_n", "t_t")), **outside)
    labels = [f"q = {q:g}" for q in q_values]
    styles = [_STYLES[i % len(_STYLES)] for i in range(len(q_values))]
    axes["f"].legend(handles=proxies(styles, labels), **outside)


def diagram_figure(laws, labels=None, q_values=(0.5, 1, 2), n_beta=361, title=None):
    """The figure of panels (a)–(f) for one or several laws (one colour per law, named
    in a legend below the panels). Returns ``(figure, axes, tables)``."""
    from matplotlib.lines import Line2D

    laws = list(laws)
    labels = [None] * len(laws) if labels is None else list(labels)
    if len(laws) != len(labels):
        raise ValueError(f"{len(laws)} laws but {len(labels)} labels")
    q_values = _check_q(q_values)
    fig, axes = _figure()
    tables = []
    for i, law in enumerate(laws):
        table = diagram_table(law, q_values, n_beta=n_beta)
        _draw(axes, law, table, q_values, f"C{i % 10}")
        tables.append(table)
    _style_legends(axes, q_values)
    if any(label is not None for label in labels):
        handles = [
            Line2D([], [], color=f"C{i % 10}", label=label) for i, label in enumerate(labels)
        ]
        fig.legend(handles=handles, loc="outside lower center", ncols=len(handles))
    if title:
        fig.suptitle(title)
    return fig, axes, tables


def write_diagrams(law, out_dir, q_values=(0.5, 1, 2), n_beta=361, beta=None, title=None):
    """Write ``out_dir/diagrams.csv`` and ``out_dir/diagrams.png`` (panels (a)–(f)).

    The CSV holds the columns of :func:`diagram_table` (angles in radians) with every
    float written round-trip exact (``repr``); the picture shows angles in degrees and
    ``title`` (e.g. :func:`law_title` of the law's table) above the panels. Returns the
    table.
    """
    table = diagram_table(law, q_values, n_beta=n_beta, beta=beta)
    out_dir = Path(out_dir)
    write_table(table, out_dir / "diagrams.csv")
    fig, _, _ = diagram_figure([law], q_values=q_values, n_beta=n_beta, title=title)
    fig.savefig(out_dir / "diagrams.png", dpi=100)
    return table


def diagram_comparison(laws, labels, out_png, q_values=(0.5, 1, 2), n_beta=361, title=None):
    """Overlay the diagrams of several laws (e.g. several p, as in Figs 7, 9, 10).

    Returns the list of tables (one per law).
    """
    fig, _, tables = diagram_figure(laws, labels, q_values, n_beta, title)
    out_png = Path(out_png)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out_png, dpi=100)
    return tables
