"""``fefric fit limit DATA.csv`` (Fig. 11) and ``fefric fit wear DATA.csv`` (eqn 37): a
law fitted to measured data, printed as TOML (and written to ``--out``)."""

from pathlib import Path

from fefric.cli.options import add_debug, as_number
from fefric.validate import ANGLE_MAX, MAX_FIT_TERMS, integer

__all__ = ["add_parser", "command"]


def add_parser(sub):
    """The ``fit`` subcommand's arguments (``fit limit``, ``fit wear``)."""
    fit = sub.add_parser("fit", help="fit a law to measured data")
    fit_sub = fit.add_subparsers(dest="what", metavar="WHAT", required=True)
    limit = fit_sub.add_parser(
        "limit",
        help="fit a limit function f(alpha) and p to measured t_n(beta)",
        description="DATA.csv has a header row with the columns beta,t_n: the sliding "
        "direction (rad, in the law's axes) and t_n = T_n/N along it (eqn 31); lines "
        "starting with # are comments. Without --limit every family is fitted and the "
        "equally good ones are listed: t_n(beta) alone often cannot tell them apart.",
    )
    limit.add_argument("data", metavar="DATA.csv")
    limit.add_argument(
        "--limit",
        default=None,
        help="limit function family: fourier, elliptic or superelliptic (default: all)",
    )
    limit.add_argument(
        "--terms",
        default="2",
        help=f"fourier: number of harmonics a0, a1, ... (default 2, at most {MAX_FIT_TERMS})",
    )
    limit.add_argument(
        "--p", default=None, help="potential parameter p in [0, 1] (default: fitted)"
    )
    limit.add_argument("--out", metavar="FILE", default=None, help="write the law as TOML")
    add_debug(limit)
    wear = fit_sub.add_parser(
        "wear",
        help="fit the wear law of eqn (37) to measured wear rates",
        description="DATA.csv has a header row with the columns beta,t_n,wear_rate: the "
        "sliding direction (rad), t_n = T_n/N and the wear rate (per unit N v); lines "
        "starting with # are comments. Fits wear_rate = gamma t_n^q (eqn 37).",
    )
    wear.add_argument("data", metavar="DATA.csv")
    wear.add_argument("--out", metavar="FILE", default=None, help="write the law as TOML")
    add_debug(wear)


def command(args):
    """``fefric fit limit DATA.csv`` (Fig. 11) or ``fefric fit wear DATA.csv`` (eqn 37):
    prints the fitted table as TOML (and writes it to ``--out``)."""
    from fefric.io.folder import output_file
    from fefric.io.measured import read_columns
    from fefric.io.output import atomic_write
    from fefric.io.toml_writer import dumps
    from fefric.laws.fitting import LIMITS, equally_good, fit_limit, fit_wear
    from fefric.validate import FRICTION_RANGE, MAGNITUDE, choice, number

    out = output_file(args.out, "--out") if args.out else None
    angle_bounds = {"beta": (-ANGLE_MAX, ANGLE_MAX), "t_n": (0.0, FRICTION_RANGE[1])}
    if args.what == "limit":
        terms = integer(as_number(args.terms), "--terms", low=1, high=MAX_FIT_TERMS)
        p = None if args.p is None else number(as_number(args.p), "--p", low=0.0, high=1.0)
        families = (choice(args.limit, "--limit", LIMITS),) if args.limit else LIMITS
        columns = read_columns(args.data, ("beta", "t_n"), bounds=angle_bounds)
        fits = [fit_limit(columns["beta"], columns["t_n"], f, terms, p) for f in families]
        fits.sort(key=lambda fit: fit.rms)
        fit, others = fits[0], equally_good(fits, columns["t_n"])
        comment = f"rms of t_n = {fit.rms:.3g}"
        if others:
            comment += (
                "\n# t_n(beta) alone does not tell these laws apart; they fit equally well:\n"
                + "\n".join(f"#   {_inline(o.table)}  (rms {o.rms:.3g})" for o in others)
            )
        table = {"friction": fit.table}
    else:
        bounds = {**angle_bounds, "wear_rate": (0.0, MAGNITUDE)}
        columns = read_columns(args.data, ("beta", "t_n", "wear_rate"), bounds=bounds)
        fit = fit_wear(columns["beta"], columns["wear_rate"], columns["t_n"])
        comment = f"wear_rate = gamma * t_n^q (eqn 37, gamma per unit N v), rms = {fit.rms:.3g}"
        table = {"wear": fit.table}
    text = f"# fitted to {args.data}: {comment}\n" + dumps(table)
    if out is not None:
        atomic_write(out, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))
    print(text, end="")
    return 0


def _inline(table):
    """A law table as a TOML inline table, ``{limit = "fourier", a = [0.3, 0.1], ...}``."""
    from fefric.io.toml_writer import dumps

    body = dumps({"t": table}).splitlines()[1:]
    return "{" + ", ".join(line for line in body if line.strip()) + "}"
