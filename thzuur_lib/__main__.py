"""``python -m thzuur_lib``: see :mod:`thzuur_lib.cli`."""
import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
