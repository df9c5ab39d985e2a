"""What the subcommands' parsers share: the ``--debug`` flag and options read as numbers."""

import argparse

__all__ = ["add_debug", "as_number"]


def add_debug(parser):
    """``--debug`` on a subcommand too (after it: ``fefric run --debug``)."""
    parser.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks of errors"
    )


def as_number(text):
    """An option's text as an int or float where it reads as one (else unchanged)."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text
