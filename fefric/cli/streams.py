"""The command line's output streams, robust to the environment they write into.

- Text the locale cannot encode is escaped instead of raising (an ASCII locale:
  ``fefric --help`` prints "Mróz", ``fefric plot --out pictures_é`` prints its folder):
  the bytes of a name the locale could not decode (argv, paths: surrogate escapes) are
  written back as they came, other characters as ``\\xf3``.
- Output into a closed pipe is dropped (``fefric run S 2>&1 | head -1``): the run goes
  on to its end and keeps its results; its messages go to ``/dev/null`` from the first
  write that fails.
"""

import codecs
import os
import sys

__all__ = ["robust_streams"]

_ESCAPE = "fefric.escape"


def _escape(err):
    """Encoding error handler: surrogate escapes back to their bytes, else ``\\x..``."""
    text = err.object[err.start : err.end]
    if all(0xDC80 <= ord(c) <= 0xDCFF for c in text):
        return bytes(ord(c) - 0xDC00 for c in text), err.end
    return codecs.backslashreplace_errors(err)


codecs.register_error(_ESCAPE, _escape)


class _PipeSafe:
    """A text stream whose writes into a closed pipe are dropped, with the stream's
    file descriptor sent to /dev/null (so that later writes, and the interpreter's last
    flush, succeed); everything else is the stream's."""

    def __init__(self, stream):
        self._stream = stream

    def write(self, text):
        try:
            return self._stream.write(text)
        except BrokenPipeError:
            self._to_devnull()
            return len(text)

    def flush(self):
        try:
            self._stream.flush()
        except BrokenPipeError:
            self._to_devnull()

    def _to_devnull(self):
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, self._stream.fileno())
        finally:
            os.close(devnull)

    def __getattr__(self, name):
        return getattr(self._stream, name)


def robust_streams():
    """Make ``sys.stdout`` and ``sys.stderr`` escape what the locale cannot encode and
    drop what a closed pipe cannot take (module docstring). For the ``fefric`` command
    (a process of its own), not for a library's caller."""
    for name in ("stdout", "stderr"):
        stream = getattr(sys, name)
        if stream is None or isinstance(stream, _PipeSafe):
            continue
        if hasattr(stream, "reconfigure"):
            stream.reconfigure(errors=_ESCAPE)
        setattr(sys, name, _PipeSafe(stream))
