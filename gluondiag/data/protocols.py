"""Protocols: how a dataset's runs vary and how its windows are split.

- ``ours`` (the default): each label's windows come from many runs, each with its own defect
  widths (0.3-0.7 mm), fault types (JF1-JF5 drawn per faulty joint), noise level
  (0.01-0.05 m/s²) and seed; every window of a run goes to the same split (a split by run).
- ``paper``: the paper's. Per label one long run at fixed conditions (``PAPER_CONDITIONS``:
  defect width 0.5 mm, inner-race faults, noise 0.02 m/s²), windows cut from it with 99 %
  overlap (stride a hundredth of the window), and a random split by window in the scale's
  proportions (5:1): test windows overlap training windows of the same run.

The protocol is recorded in a dataset's ``meta["protocol"]`` and in the manifest of every
model trained on it; scores under one protocol say nothing about the other.
"""

from __future__ import annotations

from dataclasses import dataclass

from .. import labels
from ..bearing import DEFAULT_DEFECT_WIDTH_M

PROTOCOLS = ("ours", "paper")
DEFAULT_PROTOCOL = PROTOCOLS[0]


@dataclass(frozen=True)
class PaperConditions:
    """The fixed conditions of the paper's simulations (one run per label).

    Parameters
    ----------
    defect_width_m : float
        Defect width of every faulty joint [m].
    fault_type : int
        Fault code (Table 6) of every faulty joint whose type the label does not name.
    noise_std : float
        Accelerometer noise [m/s²].
    overlap : float
        Shared fraction of consecutive windows; the stride is ``window * (1 - overlap)``.
    """

    defect_width_m: float = DEFAULT_DEFECT_WIDTH_M
    fault_type: int = labels.fault_code("JF1")
    noise_std: float = 0.02
    overlap: float = 0.99

    def stride(self, window: int) -> int:
        """Stride [samples] of windows of ``window`` samples (at least one)."""
        return max(1, round(window * (1.0 - self.overlap)))


PAPER_CONDITIONS = PaperConditions()


def check_protocol(protocol: str) -> str:
    """``protocol`` if it is one of ``PROTOCOLS``, else a ValueError."""
    if protocol not in PROTOCOLS:
        raise ValueError(f"unknown protocol {protocol!r}; use one of {PROTOCOLS}")
    return protocol
