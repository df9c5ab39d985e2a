"""``python -m fefric.cli``: the command line (as ``python -m fefric``)."""

import sys

from fefric.cli import main

if __name__ == "__main__":
    sys.exit(main())
