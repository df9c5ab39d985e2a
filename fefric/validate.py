"""Checks of input values (scene and law tables, command-line options); each failure is
one :class:`fefric.errors.InputError` line naming the key, the value and what is allowed.

Every function takes the dotted ``key`` of the value (``contact.penalty_normal``,
``load[2].steps``) so that the message names it. This is the only place where input
values are checked: the scene schema (:mod:`fefric.io.scene`), the law tables
(:mod:`fefric.laws.table`, :mod:`fefric.laws.wear`) and the command line use it.
"""

import difflib
import math
import re
import tomllib
from pathlib import Path

from fefric.errors import InputError

__all__ = [
    "TomlSyntaxError",
    "read_toml",
    "Shown",
    "MISSING",
    "check_keys",
    "check_table",
    "required",
    "number",
    "positive",
    "integer",
    "choice",
    "string",
    "vector",
    "number_list",
    "scale",
    "coordinate",
    "angle",
    "MAGNITUDE",
    "FRICTION_RANGE",
    "SUPERELLIPSE_N",
    "SUPERELLIPSE_POWER",
    "WEAR_Q_MAX",
    "PENALTY_RANGE",
    "ANGLE_MAX",
    "MAX_STEPS",
    "MAX_VARIANTS",
    "MAX_CUTS",
    "MAX_ITERATIONS",
    "MAX_AUGMENTATIONS",
    "MAX_ACCELERATE",
    "MAX_TURNS",
    "MAX_CYCLES",
    "MIN_CYCLE_TOLERANCE",
    "CYCLE_TOLERANCE_FACTOR",
    "MAX_BETA_POINTS",
    "MAX_Q_VALUES",
    "MAX_FIT_TERMS",
    "MAX_DATA_ROWS",
    "MAX_BLAS_THREADS",
    "CONTACT_ANISOTROPY_MIN",
    "CONTACT_SUPERELLIPSE_N_MIN",
]

# --- the bounds of the inputs (README, "Limits") ---------------------------------------
#: Dimensional numbers (lengths, coordinates, displacements, E, forces, velocities,
#: durations, γ) are at most this in magnitude, and a positive scale (a length of the box,
#: E, a duration) at least its inverse. Within these bounds the products the solver forms
#: (penalty × E/h × area, forces × displacements, squared residual norms) stay far from
#: the overflow of doubles (1.8e308); the solution scales exactly with E and the lengths.
MAGNITUDE = 1e30
#: Friction coefficients (μ, c1, c2, a Fourier law's values f(α)); dimensionless. Tiny
#: ones are allowed: a law scaled by 1e-9 is friction "off" (tests/test_wear_closed_form).
FRICTION_RANGE = (1e-12, 1e3)
#: The superellipse's exponent n (eqn 58); also c^-n <= SUPERELLIPSE_POWER for c1, c2.
SUPERELLIPSE_N = (1.0, 50.0)
SUPERELLIPSE_POWER = 1e150
#: The wear exponent q (eqn 35): d̃^q stays finite.
WEAR_Q_MAX = 20.0
#: Contact penalties, in units of E/h.
PENALTY_RANGE = (1e-6, 1e12)
#: Angles (θ, β) in radians: larger ones lose the digits of δ = α − β (the ulp of 1e3 is
#: 1e-13).
ANGLE_MAX = 1e3
#: Load steps of a run (its schedule is built before the first step; its time and
#: memory at this cap: BENCHMARKS.md, "Input caps and resume").
MAX_STEPS = 100_000
#: Step halvings: 2^-30 of a step is below the resolution of its time.
MAX_CUTS = 30
#: Newton iterations per attempt, augmented-Lagrangian updates per step.
MAX_ITERATIONS = 500
MAX_AUGMENTATIONS = 500
#: Cycle jumping's factor (each computed cycle's wear counts this many times at most).
MAX_ACCELERATE = 1e6
#: Turns of one ``arc`` or ``counterface`` segment.
MAX_TURNS = 1e6
#: Cycles a run represents (``cycles.count``): with a tolerance only the jumps' cycles
#: are computed; a wear depth added 1e12 times stays far from overflow.
MAX_CYCLES = 10**12
#: ``cycles.tolerance`` at least this, and this many times ``solver.tolerance``: the wear
#: added per cycle is known to the Newton's accuracy only.
MIN_CYCLE_TOLERANCE = 1e-8
CYCLE_TOLERANCE_FACTOR = 1e4
#: ``fefric diagrams``: sliding directions, wear exponents.
MAX_BETA_POINTS = 100_000
#: variants of a sweep (each is validated as a scene before anything runs: 0.2 ms each)
MAX_VARIANTS = 100_000
MAX_Q_VALUES = 8
#: ``fefric fit limit``: Fourier harmonics, data rows.
MAX_FIT_TERMS = 10
MAX_DATA_ROWS = 10_000
#: ``--blas-threads``.
MAX_BLAS_THREADS = 1024
#: Scenes only, what the contact return map converges on (tests/test_cli_errors.py runs
#: the edges): the anisotropy min f / max f (elliptic: c2/c1), and the superellipse's n
#: where the slip direction is the normal of f (associated, power potentials: its
#: corners, n → 1, stall the return map's brackets).
CONTACT_ANISOTROPY_MIN = 0.01
CONTACT_SUPERELLIPSE_N_MIN = 1.05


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


#: the value shown for a required key that is absent
MISSING = Shown("missing")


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

    The message suggests the closest valid key (``difflib.get_close_matches``), or
    lists the allowed keys in their given order.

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
        hint = f"did you mean '{close[0]}'?" if close else "allowed: " + ", ".join(allowed)
        raise InputError(dotted, _shown(value), f"{what}; {hint}")


def check_table(value, key):
    """Return ``value`` if it is a table (dict), else raise InputError."""
    if not isinstance(value, dict):
        raise InputError(key, _shown(value), "must be a table")
    return value


def required(table, key, prefix, allowed="required"):
    """``table[key]``; its absence raises InputError ``<prefix>.<key> = missing``."""
    if key not in table:
        raise InputError(f"{prefix}.{key}", MISSING, allowed)
    return table[key]


def _interval(low, high, low_open, high_open):
    """The text of an allowed range, e.g. ``must be in [0, 1)`` or ``must be > 0``."""
    if low is not None and high is not None:
        lb, hb = ("(" if low_open else "["), (")" if high_open else "]")
        return f"must be in {lb}{low:g}, {high:g}{hb}"
    if low is not None:
        return f"must be {'>' if low_open else '>='} {low:g}"
    return f"must be {'<' if high_open else '<='} {high:g}"


def number(value, key, low=None, high=None, low_open=False, high_open=False):
    """Return ``value`` as a finite float in the given range; a bool or a string is not a
    number.

    >>> number(2, "material.E")
    2.0
    >>> number("1.0", "material.E")
    Traceback (most recent call last):
    ...
    fefric.errors.InputError: material.E = '1.0': must be a number
    >>> number(0.0, "material.E", low=0.0, low_open=True)
    Traceback (most recent call last):
    ...
    fefric.errors.InputError: material.E = 0.0: must be > 0
    """
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(key, _shown(value), "must be a number")
    x = float(value)
    if not math.isfinite(x):
        raise InputError(key, value, "must be a finite number")
    low_ok = low is None or (x > low if low_open else x >= low)
    high_ok = high is None or (x < high if high_open else x <= high)
    if not (low_ok and high_ok):
        raise InputError(key, value, _interval(low, high, low_open, high_open))
    return x


def positive(value, key):
    """Return ``value`` as a float > 0."""
    return number(value, key, low=0.0, low_open=True)


def scale(value, key):
    """Return ``value`` as a positive dimensional number within :data:`MAGNITUDE`.

    >>> scale(1e307, "material.E")
    Traceback (most recent call last):
    ...
    fefric.errors.InputError: material.E = 1e+307: must be in [1e-30, 1e+30]
    """
    return number(value, key, low=1.0 / MAGNITUDE, high=MAGNITUDE)


def coordinate(value, key):
    """Return ``value`` as a dimensional number of magnitude at most :data:`MAGNITUDE`."""
    return number(value, key, low=-MAGNITUDE, high=MAGNITUDE)


def angle(value, key):
    """Return ``value`` as an angle in radians, of magnitude at most :data:`ANGLE_MAX`."""
    return number(value, key, low=-ANGLE_MAX, high=ANGLE_MAX)


def integer(value, key, low=None, high=None):
    """Return ``value`` as an int (in [``low``, ``high``] where given); 2.0 is accepted,
    1.5 is not.

    >>> integer(1.5, "load[0].steps", low=1)
    Traceback (most recent call last):
    ...
    fefric.errors.InputError: load[0].steps = 1.5: must be an integer >= 1
    >>> integer(1e9, "solver.max_iterations", low=1, high=500)
    Traceback (most recent call last):
    ...
    fefric.errors.InputError: solver.max_iterations = 1000000000.0: must be an integer in \
[1, 500]
    """
    if low is not None and high is not None:
        allowed = f"must be an integer in [{low}, {high}]"
    elif high is not None:
        allowed = f"must be an integer <= {high}"
    else:
        allowed = "must be an integer" + (f" >= {low}" if low is not None else "")
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(key, _shown(value), allowed)
    if isinstance(value, float) and not (math.isfinite(value) and value.is_integer()):
        raise InputError(key, value, allowed)
    n = int(value)
    if (low is not None and n < low) or (high is not None and n > high):
        raise InputError(key, value, allowed)
    return n


def choice(value, key, options, aliases=None, context=""):
    """Return ``value`` if it is one of the strings ``options``.

    ``aliases`` maps other names to an option, for the "did you mean" hint;
    ``context`` is appended to the allowed options (e.g. ``" for a 3D mesh"``).

    >>> choice("hex8", "mesh.element", ("hex1", "tet1"), aliases={"hex8": "hex1"})
    Traceback (most recent call last):
    ...
    fefric.errors.InputError: mesh.element = 'hex8': must be one of 'hex1', 'tet1'; did you \
mean 'hex1'?
    """
    if isinstance(value, str) and value in options:
        return value
    allowed = "must be one of " + ", ".join(repr(o) for o in options) + context
    if isinstance(value, str):
        close = [aliases[value]] if aliases and aliases.get(value) in options else []
        close = close or difflib.get_close_matches(value, list(options), n=1, cutoff=0.6)
        if close:
            allowed += f"; did you mean '{close[0]}'?"
    raise InputError(key, _shown(value), allowed)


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


def number_list(text, key, positive=False):
    """The comma-separated numbers of a command-line option, as a tuple of floats.

    >>> number_list("0.5, 1,2", "--q", positive=True)
    (0.5, 1.0, 2.0)
    >>> number_list("1,x", "--beta")
    Traceback (most recent call last):
    ...
    fefric.errors.InputError: --beta = '1,x': must be comma-separated numbers
    """
    try:
        values = tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError:
        values = None
    ok = values and all(math.isfinite(v) and (v > 0 or not positive) for v in values)
    if not ok:
        allowed = "must be comma-separated " + ("numbers > 0" if positive else "numbers")
        raise InputError(key, text, allowed)
    return values


class TomlSyntaxError(InputError):
    """A TOML syntax error, one line with the file, line, column and the line's text."""

    def __init__(self, message, line_text=None, file=None):
        self.message, self.line_text = message, line_text
        super().__init__("(syntax)", Shown(line_text or ""), message, file=file)

    def _text(self):
        where = f"{self.file}: " if self.file else ""
        near = f": {self.line_text.strip()!r}" if self.line_text else ""
        return f"{where}TOML syntax error: {self.message}{near}"

    def in_file(self, file):
        """The same error, attributed to ``file``."""
        return TomlSyntaxError(self.message, self.line_text, file=file)


def read_toml(path):
    """Read a TOML file (a scene or a law file); a missing file or a syntax error raises
    InputError. The syntax error's message carries tomllib's ``(at line L, column C)``.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("file", str(path), "no such file") from None
    except (OSError, UnicodeDecodeError) as err:
        raise InputError("file", str(path), f"cannot be read: {err}") from None
    try:
        return tomllib.loads(text)
    except RecursionError:  # tomllib recurses once per level of arrays and tables
        raise InputError(
            "file", str(path), "nests arrays or tables too deeply to be read (a few hundred levels)"
        ) from None
    except tomllib.TOMLDecodeError as err:
        match = re.search(r"at line (\d+)", str(err))
        lines = text.splitlines()
        line = None
        if match and 1 <= int(match.group(1)) <= len(lines):
            line = lines[int(match.group(1)) - 1]
        raise TomlSyntaxError(str(err), line, file=str(path)) from None
