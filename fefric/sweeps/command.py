"""``fefric sweep SWEEP.toml --out DIR [--scheduler ADDRESS] [--workers N] [--resume]``.

Exit status: 0 when every variant ran, 2 for a bad sweep file or variant (nothing
started), 3 when some variants failed (the others finished), 130 after an interrupt
(the finished variants are kept; ``--resume`` continues).
"""

import shlex
import sys

from .cluster import DaskUnavailable
from .execute import run_sweep
from .folders import SUMMARY_NAME
from .spec import read_sweep

__all__ = ["command"]

EXIT_FAILED = 3
EXIT_INTERRUPT = 130


def _resume_command(args):
    parts = ["fefric", "sweep", args.sweep, "--out", args.out]
    if args.scheduler:
        parts += ["--scheduler", args.scheduler]
    return " ".join(shlex.quote(p) for p in parts + ["--resume"])


def command(args):
    """Run ``fefric sweep`` with the parsed ``args``; return the exit status."""
    spec = read_sweep(args.sweep)
    try:
        outcome = run_sweep(
            spec,
            args.out,
            scheduler=args.scheduler,
            workers=args.workers,
            resume=args.resume,
            quiet=args.quiet,
        )
    except DaskUnavailable as err:
        print(f"fefric: error: {err}", file=sys.stderr)
        return 1
    total = len(outcome.rows)
    summary = outcome.out_dir / SUMMARY_NAME
    if outcome.interrupted and not summary.exists():  # before the folder was prepared
        print("fefric: interrupted before the sweep started; nothing written", file=sys.stderr)
        return EXIT_INTERRUPT
    if outcome.interrupted:
        print(
            f"fefric: interrupted; {outcome.finished} of {total} variants finished in "
            f"{outcome.out_dir} ({summary.name}); continue with: {_resume_command(args)}",
            file=sys.stderr,
        )
        return EXIT_INTERRUPT
    if outcome.failed:
        print(
            f"fefric: {len(outcome.failed)} of {total} variants failed (the others "
            f"finished); summary in {summary}",
            file=sys.stderr,
        )
        for row in outcome.failed:
            print(f"  {row['variant']}: {row['message']}", file=sys.stderr)
        return EXIT_FAILED
    if not args.quiet:
        print(
            f"fefric: {total} variants finished in {outcome.wall_s:.1f} s; summary in {summary}",
            file=sys.stderr,
        )
    return 0
