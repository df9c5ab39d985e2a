"""Progress of a run: a bar updated in place on a terminal, one line per step otherwise.

>>> import io
>>> out = io.StringIO()
>>> p = Progress(2, stream=out, clock=iter(range(10)).__next__)
>>> p.update(1, time=0.5, iterations=3)
>>> p.update(2, time=1.0, iterations=2)
>>> p.close()
>>> print(out.getvalue(), end="")
step 1/2  t = 0.5  Newton 3  ETA 0:00:01
step 2/2  t = 1  Newton 2  ETA 0:00:00
"""

import sys
import time as _time

__all__ = ["Progress", "ProgressBar", "format_duration"]


def format_duration(seconds):
    """``h:mm:ss`` of a number of seconds.

    >>> format_duration(3725.2)
    '1:02:05'
    """
    s = int(round(max(0.0, seconds)))
    return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}"


class ProgressBar:
    """A count of ``total`` things done: a bar redrawn in place on a terminal, lines of
    their own otherwise (subclasses say what a line holds).

    Parameters
    ----------
    total : things of the whole job; done : those done before this session (a resume)
    quiet : print nothing
    stream : where to print (default ``sys.stderr``); a bar if ``stream.isatty()``
    clock : seconds since some origin (default ``time.monotonic``; tests pass their own)
    """

    width = 24

    def __init__(self, total, done=0, quiet=False, stream=None, clock=None):
        self.total, self.start, self.done = int(total), int(done), int(done)
        self.quiet = quiet
        self.stream = sys.stderr if stream is None else stream
        self.clock = clock or _time.monotonic
        self.t0 = self.clock()
        self._bar_open = False
        self.cycles = None  # (represented, count) of a run with [cycles]
        try:
            self.tty = bool(self.stream.isatty())
        except (AttributeError, ValueError):
            self.tty = False

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def eta(self):
        """Estimated seconds to the end from the mean time per thing of this session."""
        done = self.done - self.start
        if done <= 0:
            return None
        return (self.clock() - self.t0) / done * (self.total - self.done)

    def _bar(self, text):
        cycles = self.cycles
        if cycles is not None:  # the cycles represented, not the steps computed
            filled = round(self.width * min(cycles[0] / max(cycles[1], 1), 1.0))
        else:
            filled = round(self.width * self.done / max(self.total, 1))
        bar = "#" * filled + "." * (self.width - filled)
        self.stream.write(f"\r[{bar}] {text}\x1b[K")
        self.stream.flush()
        self._bar_open = True

    def message(self, text):
        """A line of its own (a step cut, a warning), not overwritten by the bar."""
        if self.quiet:
            return
        if self._bar_open:
            self.stream.write("\r\x1b[K")
        self.stream.write(text + "\n")
        self._bar_open = False
        self.stream.flush()

    def close(self):
        """End the bar's line."""
        if self._bar_open and not self.quiet:
            self.stream.write("\n")
            self.stream.flush()
        self._bar_open = False


class Progress(ProgressBar):
    """Report converged steps of a run.

    Parameters
    ----------
    total_steps : int
        Steps of the whole run.
    quiet : bool
        Print nothing.
    stream : file
        Where to print (default ``sys.stderr``); a bar if ``stream.isatty()``.
    start_step : int
        Steps already done (on resume); the ETA uses only the steps of this session.
    clock : callable
        Seconds since some origin (default ``time.monotonic``; tests pass their own).
    """

    def __init__(self, total_steps, quiet=False, stream=None, start_step=0, clock=None):
        super().__init__(total_steps, start_step, quiet, stream, clock)

    def update(self, step, time, iterations, residual=None, total=None, cycles=None):
        """A step converged: its number (1-based), time, Newton iterations, residual;
        ``total``: the run's steps as now estimated (a plan that chooses its steps as it
        goes), else unchanged; ``cycles``: (represented, count) of a run with [cycles],
        which the bar then counts.

        >>> import io
        >>> out = io.StringIO()
        >>> p = Progress(10, stream=out, clock=iter(range(10)).__next__)
        >>> p.update(4, time=2.0, iterations=1, cycles=(250.0, 1000))
        >>> print(out.getvalue(), end="")
        step 4/10  cycle 250/1000  t = 2  Newton 1  ETA 0:00:02
        """
        self.done = int(step)
        if total is not None:
            self.total = int(total)
        self.cycles = cycles
        if self.quiet:
            return
        eta = self.eta()
        counted = "" if cycles is None else f"  cycle {cycles[0]:.6g}/{cycles[1]}"
        text = f"step {self.done}/{self.total}{counted}  t = {time:.6g}  Newton {iterations}"
        if residual is not None:
            text += f"  residual {residual:.2e}"
        text += f"  ETA {format_duration(eta) if eta is not None else '?'}"
        if self.tty:
            self._bar(text)
        else:
            self.stream.write(text + "\n")
            self.stream.flush()
