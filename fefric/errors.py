"""Errors that fefric reports to the user as one line (no traceback).

They carry their parts as data (``InputError.key``, ``ConvergenceError.last_step``), so
that the command line builds its messages from fields instead of parsing text.
"""

__all__ = ["InputError", "ConvergenceError", "FitError", "RunInterrupted"]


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
        value = repr(str(self.value)) if isinstance(self.value, str) else f"{self.value}"
        return f"{where}{self.key} = {value}: {self.allowed}"

    def in_file(self, file):
        """The same error, attributed to ``file``."""
        return InputError(self.key, self.value, self.allowed, file=file)


class ConvergenceError(RuntimeError):
    """Newton (with all step cuts) failed.

    ``last_step`` is the last converged step (0: none) and ``out_dir`` the folder that
    keeps the results up to it, once :func:`fefric.run.run_scene` has set them.
    """

    def __init__(self, message, last_step=None, out_dir=None):
        super().__init__(message)
        self.last_step, self.out_dir = last_step, out_dir


class FitError(RuntimeError):
    """Measured data that no law fefric accepts fits (its best fit lies outside the
    bounds of a law file, or of a scene): the command line's exit status 3."""


class RunInterrupted(KeyboardInterrupt):
    """A run stopped by Ctrl-C or SIGTERM; the results up to ``last_step`` (0: none)
    are kept in ``out_dir``."""

    def __init__(self, last_step, out_dir):
        super().__init__(f"interrupted after step {last_step}")
        self.last_step, self.out_dir = last_step, out_dir
