"""Small checks for values read from TOML tables; each failure is one InputError line.

Every function takes the dotted ``key`` of the value (``contact.penalty_normal``,
``load[2].steps``) so that the message names it.
"""

import difflib
import math

from fefric.errors import InputError

__all__ = [
    "Shown",
    "check_keys",
    "check_table",
    "number",
    "positive",
    "integer",
    "choice",
    "string",
    "vector",
]


class Shown:
    """A value printed as given text in an InputError (e.g. ``{...}`` for a table).

    >>> str(InputError("meshh", Shown("{...}"), "unknown table"))
    'meshh = {...}: unknown table'
    """

    def __init__(self, text):
        self.text = text

    def __str__(self):
        return self.text

    __repr__ = __str__


def _shown(value):
    """A short rendering of ``value`` for messages (tables become ``{...}``)."""
    if isinstance(value, bool):
        return Shown("true" if value else "false")  # as written in TOML
    if isinstance(value, dict):
        return Shown("{...}")
    if isinstance(value, list) and any(isinstance(v, dict) for v in value):
        return Shown("[{...}]")
    return value


def check_keys(table, allowed, prefix):
    """Raise InputError for the first key of ``table`` not in ``allowed``.

    The message suggests the closest valid key (``difflib.get_close_matches``).

    >>> check_keys({"penalty_normall": 100}, ["penalty_normal", "method"], "contact")
    Traceback (most recent call last):
    ...
    fefric.errors.InputError: contact.penalty_normall = 100: unknown key; did you mean \
'penalty_normal'?
    """
    for key, value in table.items():
        if key in allowed:
            continue
        dotted = f"{prefix}.{key}" if prefix else key
        close = difflib.get_close_matches(key, list(allowed), n=1, cutoff=0.6)
        what = "unknown table" if isinstance(value, dict) else "unknown key"
        if close:
            hint = f"did you mean '{close[0]}'?"
        else:
            hint = "allowed: " + ", ".join(sorted(allowed))
        raise InputError(dotted, _shown(value), f"{what}; {hint}")


def check_table(value, key):
    """Return ``value`` if it is a table (dict), else raise InputError."""
    if not isinstance(value, dict):
        raise InputError(key, _shown(value), "must be a table")
    return value


def number(value, key, finite=True):
    """Return ``value`` as float; a bool or a string is not a number.

    >>> number(2, "material.E")
    2.0
    >>> number("1.0", "material.E")
    Traceback (most recent call last):
    ...
    fefric.errors.InputError: material.E = '1.0': must be a number
    """
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(key, _shown(value), "must be a number")
    x = float(value)
    if finite and not math.isfinite(x):
        raise InputError(key, value, "must be a finite number")
    return x


def positive(value, key):
    """Return ``value`` as a float > 0."""
    x = number(value, key)
    if not x > 0:
        raise InputError(key, value, "must be > 0")
    return x


def integer(value, key, low=None):
    """Return ``value`` as an int (>= ``low`` if given); 2.0 is accepted, 1.5 is not.

    >>> integer(1.5, "load[0].steps", low=1)
    Traceback (most recent call last):
    ...
    fefric.errors.InputError: load[0].steps = 1.5: must be an integer >= 1
    """
    allowed = "must be an integer" + (f" >= {low}" if low is not None else "")
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(key, _shown(value), allowed)
    if isinstance(value, float) and not (math.isfinite(value) and value.is_integer()):
        raise InputError(key, value, allowed)
    n = int(value)
    if low is not None and n < low:
        raise InputError(key, value, allowed)
    return n


def choice(value, key, options, aliases=None, context=""):
    """Return ``value`` if it is one of the strings ``options``.

    ``aliases`` maps other common names to an option, for the "did you mean" hint;
    ``context`` is appended to the allowed options (e.g. ``" for a 3D mesh"``).
    """
    if not isinstance(value, str) or value not in options:
        allowed = "must be one of " + ", ".join(repr(o) for o in options) + context
        if isinstance(value, str):
            close = [aliases[value]] if aliases and aliases.get(value) in options else []
            close = close or difflib.get_close_matches(value, list(options), n=1, cutoff=0.6)
            if close:
                allowed += f"; did you mean '{close[0]}'?"
        raise InputError(key, _shown(value), allowed)
    return value


def string(value, key):
    """Return ``value`` if it is a non-empty string."""
    if not isinstance(value, str) or not value:
        raise InputError(key, _shown(value), "must be a non-empty string")
    return value


def vector(value, key, length=None, lengths=None, item=number, what=None):
    """Return a tuple from the list ``value`` of a given length, each entry via ``item``.

    ``length`` is one allowed length, ``lengths`` a tuple of them. Entries are checked
    with ``item(entry, f"{key}[{i}]")``; ``what`` names them in the message.

    >>> vector([1, 2], "plane.normal", length=3)
    Traceback (most recent call last):
    ...
    fefric.errors.InputError: plane.normal = [1, 2]: must be a list of 3 numbers
    """
    if lengths is None:
        lengths = (length,) if length is not None else None
    if what is None:
        what = "numbers" if item is number else "entries"
    if lengths is None:
        allowed = f"must be a list of {what}"
    else:
        allowed = f"must be a list of {' or '.join(str(n) for n in lengths)} {what}"
    if not isinstance(value, list | tuple) or (lengths is not None and len(value) not in lengths):
        raise InputError(key, _shown(value), allowed)
    return tuple(item(v, f"{key}[{i}]") for i, v in enumerate(value))
