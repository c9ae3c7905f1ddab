"""``python -m pytest_wpgen`` is the ``wpgen`` command."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
