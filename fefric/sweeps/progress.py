"""Progress of a sweep over its variants: a bar on a terminal, one line per finished
variant otherwise.

>>> import io
>>> out = io.StringIO()
>>> p = SweepProgress(3, stream=out, clock=iter(range(0, 100, 10)).__next__)
>>> p.finished({"variant": "v000", "status": "ok", "wall_s": 9.5, "worker": "w1"}, running=2)
>>> p.finished({"variant": "v001", "status": "failed", "message": "step 3: no convergence",
...             "wall_s": 1.0, "worker": "w2"}, running=1)
>>> print(out.getvalue(), end="")
v000 ok  9.5 s on w1  [1/3 done, 0 failed, 2 running, ETA 0:00:20]
v001 failed (step 3: no convergence)  1.0 s on w2  [2/3 done, 1 failed, 1 running, ETA 0:00:10]
"""

import sys
import time as _time

from fefric.io.progress import format_duration

__all__ = ["SweepProgress"]


class SweepProgress:
    """Report finished variants of a sweep.

    Parameters
    ----------
    total : variants of the sweep; skipped : those finished before (``--resume``)
    quiet : print nothing but messages of errors
    stream : where to print (default ``sys.stderr``); a bar if ``stream.isatty()``
    clock : seconds since some origin (default ``time.monotonic``)
    """

    width = 24

    def __init__(self, total, skipped=0, quiet=False, stream=None, clock=None):
        self.total, self.skipped, self.quiet = int(total), int(skipped), quiet
        self.stream = sys.stderr if stream is None else stream
        self.clock = clock or _time.monotonic
        self.t0 = self.clock()
        self.done, self.failed, self.running = self.skipped, 0, 0
        self._bar_open = False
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
        """Seconds to the end, from this session's finished variants per second."""
        done = self.done - self.skipped
        if done <= 0:
            return None
        return (self.clock() - self.t0) / done * (self.total - self.done)

    def _status(self):
        eta = self.eta()
        return (
            f"{self.done}/{self.total} done, {self.failed} failed, {self.running} running, "
            f"ETA {format_duration(eta) if eta is not None else '?'}"
        )

    def _bar(self):
        filled = round(self.width * self.done / max(self.total, 1))
        bar = "#" * filled + "." * (self.width - filled)
        self.stream.write(f"\r[{bar}] {self._status()}\x1b[K")
        self.stream.flush()
        self._bar_open = True

    def tick(self, running):
        """Redraw the bar (a terminal only) with the number of running variants."""
        self.running = running
        if self.tty and not self.quiet:
            self._bar()

    def finished(self, row, running):
        """A variant finished (its summary row); ``running`` variants are still running."""
        self.done += 1
        self.failed += row["status"] != "ok"
        self.running = running
        if self.quiet:
            return
        if self.tty:
            if row["status"] != "ok":
                self.message(f"{row['variant']} failed: {row.get('message', '')}")
            self._bar()
            return
        status = row["status"] if row["status"] == "ok" else f"failed ({row.get('message')})"
        self.stream.write(
            f"{row['variant']} {status}  {row['wall_s']:.1f} s on {row['worker']}  "
            f"[{self._status()}]\n"
        )
        self.stream.flush()

    def message(self, text):
        """A line of its own, not overwritten by the bar."""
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
