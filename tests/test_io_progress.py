"""Progress output: a bar in place on a terminal, one line per step otherwise."""

import io

from fefric.io.progress import Progress


class FakeClock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


class Tty(io.StringIO):
    def isatty(self):
        return True


def test_one_line_per_step_when_not_a_terminal():
    out, clock = io.StringIO(), FakeClock()
    p = Progress(4, stream=out, clock=clock)
    for step in (1, 2):
        clock.t += 10.0
        p.update(step, time=0.25 * step, iterations=3, residual=1e-11)
    p.close()
    lines = out.getvalue().splitlines()
    assert len(lines) == 2
    assert lines[0] == "step 1/4  t = 0.25  Newton 3  residual 1.00e-11  ETA 0:00:30"
    assert lines[1].endswith("ETA 0:00:20") and "\r" not in out.getvalue()


def test_bar_updated_in_place_on_a_terminal():
    out, clock = Tty(), FakeClock()
    with Progress(10, stream=out, clock=clock) as p:
        clock.t = 5.0
        p.update(5, time=0.5, iterations=2)
        p.message("step 6 cut to 1/2")
        p.update(6, time=0.6, iterations=4)
    text = out.getvalue()
    assert text.count("\n") == 2  # the message line and the bar's end
    assert text.startswith("\r[############............] step 5/10")
    assert "step 6 cut to 1/2\n" in text and "Newton 4" in text and text.endswith("\n")


def test_eta_counts_only_this_session_on_resume():
    out, clock = io.StringIO(), FakeClock()
    p = Progress(100, stream=out, clock=clock, start_step=90)
    clock.t = 2.0
    p.update(91, time=9.1, iterations=1)
    assert out.getvalue().strip().endswith("ETA 0:00:18")


def test_quiet_prints_nothing():
    out = Tty()
    p = Progress(3, quiet=True, stream=out)
    p.update(1, time=0.1, iterations=2)
    p.message("hello")
    p.close()
    assert out.getvalue() == ""
