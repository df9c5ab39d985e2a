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

from fefric.io.progress import ProgressBar, format_duration

__all__ = ["SweepProgress"]


class SweepProgress(ProgressBar):
    """Report finished variants of a sweep.

    Parameters
    ----------
    total : variants of the sweep; skipped : those finished before (``--resume``)
    quiet : print nothing but messages of errors
    stream : where to print (default ``sys.stderr``); a bar if ``stream.isatty()``
    clock : seconds since some origin (default ``time.monotonic``)
    """

    def __init__(self, total, skipped=0, quiet=False, stream=None, clock=None):
        super().__init__(total, skipped, quiet, stream, clock)
        self.failed, self.running = 0, 0

    def _status(self):
        eta = self.eta()
        return (
            f"{self.done}/{self.total} done, {self.failed} failed, {self.running} running, "
            f"ETA {format_duration(eta) if eta is not None else '?'}"
        )

    def tick(self, running):
        """Redraw the bar (a terminal only) with the number of running variants."""
        self.running = running
        if self.tty and not self.quiet:
            self._bar(self._status())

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
            self._bar(self._status())
            return
        status = row["status"] if row["status"] == "ok" else f"failed ({row.get('message')})"
        self.stream.write(
            f"{row['variant']} {status}  {row['wall_s']:.1f} s on {row['worker']}  "
            f"[{self._status()}]\n"
        )
        self.stream.flush()
