"""What every example script shares when it runs as a script: its size argument and
its results folder. (Imported under ``if __name__ == "__main__":`` only, so that the
tests import the examples without it.)"""

import sys
from pathlib import Path

SIZES = ("small", "full")


def size_from_argv(name, argv=None):
    """The size of ``python examples/NAME.py [small|full]`` (default ``small``)."""
    argv = sys.argv[1:] if argv is None else argv
    size = argv[0] if argv else "small"
    if len(argv) > 1 or size not in SIZES:
        sys.exit(f"usage: python examples/{name}.py [small|full]   (got {' '.join(argv)!r})")
    return size


def shown(path):
    """A path as the user typed it from the repository root, where possible."""
    path = Path(path).resolve()
    try:
        return str(path.relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def report(lines):
    """Print the "what to look at" block an example ends with."""
    print("\nWhat to look at:")
    for line in lines:
        print(f"  - {line}")
