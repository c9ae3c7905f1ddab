"""``python -m wpgen_experiments experiment|report ...`` (the same as ``wpgen experiment|report``)."""

import sys

from .commands import main

if __name__ == "__main__":
    sys.exit(main())
