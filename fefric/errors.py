"""Errors that fefric reports to the user as one line (no traceback)."""

__all__ = ["InputError", "ConvergenceError", "check_range"]


class InputError(ValueError):
    """A bad input value: names the key, the value and what is allowed.

    >>> str(InputError("friction.p", 1.4, "must be in [0, 1]"))
    'friction.p = 1.4: must be in [0, 1]'
    >>> str(InputError("friction.p", 1.4, "must be in [0, 1]", file="law.toml"))
    'law.toml: friction.p = 1.4: must be in [0, 1]'
    """

    def __init__(self, key, value, allowed, file=None):
        self.key, self.value, self.allowed, self.file = key, value, allowed, file
        super().__init__(self._text())

    def _text(self):
        where = f"{self.file}: " if self.file else ""
        value = f"{self.value!r}" if isinstance(self.value, str) else f"{self.value}"
        return f"{where}{self.key} = {value}: {self.allowed}"

    def in_file(self, file):
        """The same error, attributed to ``file``."""
        return InputError(self.key, self.value, self.allowed, file=file)


class ConvergenceError(RuntimeError):
    """Newton (with all step cuts) failed; the converged steps are kept."""


def check_range(key, value, low=None, high=None, low_open=False, high_open=False):
    """Raise InputError unless ``low (<|<=) value (<|<=) high``; return float(value).

    >>> check_range("material.E", 2.0, 0.0, low_open=True)
    2.0
    >>> check_range("material.E", 0.0, 0.0, low_open=True)
    Traceback (most recent call last):
    ...
    fefric.errors.InputError: material.E = 0.0: must be > 0
    """
    import math

    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(key, value, "must be a number") from None
    if isinstance(value, bool) or not math.isfinite(x):
        raise InputError(key, value, "must be a finite number")
    lo_ok = low is None or (x > low if low_open else x >= low)
    hi_ok = high is None or (x < high if high_open else x <= high)
    if lo_ok and hi_ok:
        return x
    if low is not None and high is not None:
        lb, hb = ("(" if low_open else "["), (")" if high_open else "]")
        raise InputError(key, value, f"must be in {lb}{low:g}, {high:g}{hb}")
    if low is not None:
        raise InputError(key, value, f"must be {'>' if low_open else '>='} {low:g}")
    raise InputError(key, value, f"must be {'<' if high_open else '<='} {high:g}")
