"""The order spectrum of a window's joints, as the fleet page shows a joint's last window.

Each joint's own accelerometer, band power (the diagnoser's resonance band and frames) averaged
into equal steps of its motor's angle and transformed over orders (the functional core of
:mod:`gluondiag.orders`): the bearing's lines stand at fixed orders whatever the program's
speed. Banded to :data:`DISPLAY_BAND_ORDERS` for the page.
"""

from __future__ import annotations

import numpy as np

from ..labels import N_JOINTS
from ..orders import angle_domain, banded_order_spectrum, shaft_band_power, shaft_motion

DISPLAY_BAND_ORDERS = 0.05
"""Width of the bands the stored spectrum averages [orders]."""


def joint_order_spectra(window, tracker) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """``{joint: (orders, level)}`` of one window (n_steps, n_channels, in the layout the
    fitted order tracker ``tracker`` reads), the level in dB re 1 (m/s²)⁴ per order; joints
    whose shaft does not turn are left out."""
    window = np.asarray(window, dtype=np.float32)
    if window.ndim != 2:
        raise ValueError(f"a window is (n_steps, n_channels), got shape {window.shape}")
    power, revolutions = shaft_band_power(window[None], tracker.fs, tracker.band, tracker.frame,
                                          tracker.hop, tracker.accelerometers_, tracker.angles_,
                                          tracker.gear_ratio_)
    spectra = {}
    for joint in range(min(N_JOINTS, len(tracker.angles_))):
        _, moving, turned = shaft_motion(revolutions[0, :, joint], tracker.fs, tracker.hop,
                                         tracker.min_speed)
        if turned < 2.0:  # no order resolution to speak of
            continue
        envelope = angle_domain(power[0, :, joint].sum(axis=1)[:, None], revolutions[0, :, joint],
                                moving, tracker.samples_per_rev)
        orders, bands, _ = banded_order_spectrum(envelope, tracker.samples_per_rev,
                                                 DISPLAY_BAND_ORDERS)
        spectra[joint + 1] = (orders, 10.0 * np.log10(np.maximum(bands[:, 0], 1e-30)))
    return spectra
