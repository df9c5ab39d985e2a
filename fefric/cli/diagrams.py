"""``fefric diagrams LAW.toml --out DIR``: the fundamental diagrams of a friction law
(CSV and PNG, panels (a)-(f))."""

import sys
from pathlib import Path

from fefric.cli.options import add_debug, as_number
from fefric.errors import InputError
from fefric.validate import (
    ANGLE_MAX,
    MAX_BETA_POINTS,
    MAX_Q_VALUES,
    WEAR_Q_MAX,
    integer,
    number_list,
)

__all__ = ["add_parser", "command"]


def add_parser(sub):
    """The ``diagrams`` subcommand's arguments."""
    diagrams = sub.add_parser(
        "diagrams",
        help="the fundamental diagrams of a friction law",
        description="Write DIR/diagrams.csv (columns beta, alpha, f, g, t_n, t_t, delta, d, "
        "vbar, j_<q>...; angles in radians) and DIR/diagrams.png, panels (a)-(f).",
    )
    diagrams.add_argument("law", metavar="LAW.toml", help="a [friction] table (or a scene)")
    diagrams.add_argument("--out", metavar="DIR", required=True)
    diagrams.add_argument(
        "--q",
        default=None,
        help="wear exponents q, comma-separated (default: the law file's [wear] q, else 0.5,1,2)",
    )
    diagrams.add_argument(
        "--n-beta", default="361", help=f"number of sliding directions (2..{MAX_BETA_POINTS})"
    )
    diagrams.add_argument(
        "--beta", default=None, help="the sliding directions, rad (comma-separated), instead"
    )
    add_debug(diagrams)


def command(args):
    """Write the diagrams of the law of ``args``; return the exit status."""
    from fefric.io.folder import make_folder
    from fefric.laws import law_from_table, wear_from_table
    from fefric.laws.diagrams import write_diagrams
    from fefric.validate import check_table, read_toml

    doc = read_toml(args.law)
    n_beta = integer(as_number(args.n_beta), "--n-beta", low=2, high=MAX_BETA_POINTS)
    beta = _angles(args.beta, "--beta") if args.beta is not None else None
    try:
        if "friction" in doc:
            table = check_table(doc["friction"], "friction")
        else:
            table = doc  # a bare [friction] table's keys
        law = law_from_table(table, key="friction")
        wear = wear_from_table(doc["wear"]) if "wear" in doc else None
    except InputError as err:
        raise err.in_file(args.law) if err.file is None else err from None
    if args.q is not None:
        q_values = number_list(args.q, "--q", positive=True)
        for q in q_values:
            if q > WEAR_Q_MAX:
                raise InputError("--q", args.q, f"each q must be in (0, {WEAR_Q_MAX:g}]")
        if len(q_values) > MAX_Q_VALUES:
            raise InputError("--q", args.q, f"at most {MAX_Q_VALUES} values")
    else:
        q_values = (wear.q,) if wear is not None else (0.5, 1.0, 2.0)
    out = Path(args.out)
    make_folder(out, "--out")
    from fefric.laws.diagrams import law_title

    title = f"{Path(args.law).name}: {law_title(table)}"
    write_diagrams(law, out, q_values, n_beta=n_beta, beta=beta, title=title)
    print(f"fefric: wrote {out / 'diagrams.csv'} and {out / 'diagrams.png'}", file=sys.stderr)
    return 0


def _angles(text, key):
    """Comma-separated angles in radians (at most MAX_BETA_POINTS, |angle| <= ANGLE_MAX)."""
    values = number_list(text, key)
    if len(values) > MAX_BETA_POINTS:
        raise InputError(key, f"{len(values)} values", f"at most {MAX_BETA_POINTS}")
    for v in values:
        if abs(v) > ANGLE_MAX:
            raise InputError(key, v, f"angles must be in [-{ANGLE_MAX:g}, {ANGLE_MAX:g}] rad")
    return values
