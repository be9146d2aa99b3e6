"""Experiments: the paper's comparisons on our plant (``reproduce``) and the quick demo.

The scale names are spelled out here, not imported from :mod:`gluondiag.data` (whose import
simulates nothing but loads the plant driver), so that ``gluondiag --help`` stays fast; a test
checks they match ``gluondiag.data.SCALES``.
"""

REPRODUCE_SCALES = ("tiny", "small", "paper")
"""Scales of ``gluondiag reproduce``: :data:`gluondiag.data.SCALES`."""
DEMO_SCALES = REPRODUCE_SCALES[:2]
"""Scales ``gluondiag demo`` runs at."""
