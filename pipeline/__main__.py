"""``python -m pipeline [overrides] [--multirun]``: see :mod:`pipeline.cli`."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
