"""``python -m phasefield``: the command line, as the ``phasefield`` command."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
