"""``python -m railmodel``: the ``railmodel`` command."""

import sys

from railmodel.cli import main

if __name__ == "__main__":
    sys.exit(main())
