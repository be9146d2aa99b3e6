"""Experiments: the paper's comparisons on our plant (``reproduce``) and the quick demo.

The scale and protocol names are spelled out here, not imported from :mod:`gluondiag.data`
(whose import simulates nothing but loads the plant driver), so that ``gluondiag --help``
stays fast; a test checks they match ``gluondiag.data.SCALES`` and ``gluondiag.data.PROTOCOLS``.
"""

REPRODUCE_SCALES = ("tiny", "small", "paper")
"""Scales of ``gluondiag reproduce``: :data:`gluondiag.data.SCALES`."""
DEMO_SCALES = REPRODUCE_SCALES[:2]
"""Scales ``gluondiag demo`` runs at."""
PROTOCOLS = ("ours", "paper")
"""Protocols of datasets and ``gluondiag reproduce``: :data:`gluondiag.data.PROTOCOLS`."""

__all__ = ["DEMO_SCALES", "PROTOCOLS", "REPRODUCE_SCALES"]
