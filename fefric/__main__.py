"""``python -m fefric``: the command line (see :mod:`fefric.cli`)."""

import sys

from fefric.cli import main

if __name__ == "__main__":
    sys.exit(main())
