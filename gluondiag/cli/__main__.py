"""``python -m gluondiag.cli``."""

import sys

from . import main

if __name__ == "__main__":  # importing it (the documentation's autosummary does) runs nothing
    sys.exit(main())
