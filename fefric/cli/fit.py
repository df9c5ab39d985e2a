"""``fefric fit limit DATA.csv`` (Fig. 11) and ``fefric fit wear DATA.csv`` (eqn 37): a
law fitted to measured data, printed as TOML (and written to ``--out``)."""

from pathlib import Path

from fefric.cli.options import add_debug, as_number
from fefric.errors import FitError, InputError
from fefric.validate import ANGLE_MAX, MAX_FIT_TERMS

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
        default=None,
        help=f"fourier: number of harmonics a0, a1, ... (default: searched, 1 to {MAX_FIT_TERMS})",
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
    prints the fitted table as TOML (and writes it to ``--out``). Exit status 3 (a
    :class:`~fefric.errors.FitError`) when the best fit is not a law fefric accepts."""
    from fefric.io.folder import output_file
    from fefric.io.output import atomic_write

    out = None
    if args.out:
        out = output_file(args.out, "--out")
    fit = _limit if args.what == "limit" else _wear
    try:
        text = fit(args)
    except InputError as err:  # the data's fault: name the file
        raise (err if err.file else err.in_file(args.data)) from None
    if out is not None:
        atomic_write(out, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))
    print(text, end="")
    return 0


def _limit(args):
    """The text of ``fit limit``: the best law and, as comments, its rms, how much of
    the data it explains, and the laws that fit as well with no more parameters."""
    from fefric.io.measured import read_columns
    from fefric.laws.fit_search import POOR_FIT, explained, search_limits
    from fefric.laws.fitting import LIMITS, equally_good
    from fefric.validate import FRICTION_RANGE, choice, integer, number

    terms = None
    if args.terms is not None:
        terms = integer(as_number(args.terms), "--terms", low=1, high=MAX_FIT_TERMS)
    p = None if args.p is None else number(as_number(args.p), "--p", low=0.0, high=1.0)
    families = (choice(args.limit, "--limit", LIMITS),) if args.limit else LIMITS
    bounds = {"beta": (-ANGLE_MAX, ANGLE_MAX), "t_n": (0.0, FRICTION_RANGE[1])}
    columns = read_columns(args.data, ("beta", "t_n"), bounds=bounds)
    t_n = columns["t_n"]
    scored = search_limits(columns["beta"], t_n, families, terms, p)
    best = scored[0]
    fit = best.fit
    _check_friction(fit.table, args.data)
    lines = [f"rms of t_n = {fit.rms:.3g}"]
    share = explained(fit.rms, t_n)
    if share < POOR_FIT:
        searched = args.limit is None and args.terms is None
        lines.append(
            f"this fit explains little of the data: {max(share, 0.0):.0%} of the variance of "
            f"t_n (rms {fit.rms:.3g} against a spread of {t_n.std():.3g}); "
            + ("no family searched does better" if searched else "try without --limit, --terms")
        )
    # each other family's best (not the same family with other terms)
    families_best = {s.fit.table["limit"]: s.fit for s in reversed(scored)}
    rivals = [f for name, f in families_best.items() if name != fit.table["limit"]]
    others = equally_good([fit, *sorted(rivals, key=lambda f: f.rms)], t_n)
    if others:
        lines.append("t_n(beta) alone does not tell these laws apart; they fit equally well:")
        lines += [f"  {_inline(o.table)}  (rms {o.rms:.3g})" for o in others]
    lines += _scene_warning(fit.table)
    return _text(args.data, lines, {"friction": fit.table})


def _wear(args):
    """The text of ``fit wear``: γ and q of eqn (37), and the rms as a comment."""
    from fefric.io.measured import read_columns
    from fefric.laws.fitting import fit_wear
    from fefric.laws.wear import wear_from_table
    from fefric.validate import FRICTION_RANGE, MAGNITUDE

    bounds = {
        "beta": (-ANGLE_MAX, ANGLE_MAX),
        "t_n": (0.0, FRICTION_RANGE[1]),
        "wear_rate": (0.0, MAGNITUDE),
    }
    columns = read_columns(args.data, ("beta", "t_n", "wear_rate"), bounds=bounds)
    fit = fit_wear(columns["beta"], columns["wear_rate"], columns["t_n"])
    try:
        wear_from_table(fit.table)
    except InputError as err:
        raise FitError(_refused(args.data, fit.table, err)) from None
    comment = f"wear_rate = gamma * t_n^q (eqn 37, gamma per unit N v), rms = {fit.rms:.3g}"
    return _text(args.data, [comment], {"wear": fit.table})


def _refused(data, table, err):
    return (
        f"{data}: cannot fit a law fefric accepts: the best fit {_inline(table)} is "
        f"outside its bounds ({err})"
    )


def _check_friction(table, data):
    """The fitted table as a law file's ``[friction]``; FitError where it is refused."""
    from fefric.laws import law_from_table

    try:
        law_from_table(table)
    except InputError as err:
        raise FitError(_refused(data, table, err)) from None


def _scene_warning(table):
    """A comment where a scene refuses the law (its contact checks are stricter than a
    law file's: the anisotropy, the corners of a superellipse)."""
    from fefric.io.scene import scene_from_dict

    try:
        load = [{"steps": 1, "displacement": [0.0, 0.0]}]
        scene_from_dict(
            {"mesh": {"box": [1.0, 1.0], "cells": [1, 1]}, "friction": table, "load": load}
        )
    except InputError as err:
        return [f"fefric run refuses this law in a scene: {err}"]
    return []


def _text(data, comments, table):
    from fefric.io.toml_writer import dumps

    head = f"# fitted to {data}: {comments[0]}\n"
    return head + "".join(f"# {line}\n" for line in comments[1:]) + dumps(table)


def _inline(table):
    """A law table as a TOML inline table, ``{limit = "fourier", a = [0.3, 0.1], ...}``."""
    from fefric.io.toml_writer import inline_table

    return inline_table(table)
