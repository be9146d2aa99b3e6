"""``python -m gluondiag.cli``."""

import sys

from . import main

sys.exit(main())
