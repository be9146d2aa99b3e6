"""scikit-learn transformers for vibration windows shaped (n_windows, n_steps, n_channels).

- :class:`WaveletPacketEnergy`: wavelet-packet band energies and energy entropy per channel.
- :class:`CWTScalogram`: ``|CWT|`` images of one channel, (n, 1 or 3, H, W) float32.
- :class:`EnvelopeDemodulator`: band-pass, Hilbert envelope, decimation; and
  :func:`squared_envelope_spectrum` for spectra that show BPFO/BPFI peaks.
- :class:`EnvelopeSpectrumFeatures`: squared-envelope-spectrum band levels.
- :class:`OrderTrackingFeatures`: computed order tracking, per-joint bearing-order line levels
  of windows that carry the joint angles.
- :class:`BandEnergyProfile`: sorted log band energies of time segments per channel.
- :class:`SequenceScaler`: per-channel standardisation.
- :class:`SelectChannels`: keeps some channels.
"""

from .energy_profile import BandEnergyProfile
from .envelope import EnvelopeDemodulator, squared_envelope_spectrum
from .envelope_spectrum import EnvelopeSpectrumFeatures
from .order_tracking import OrderTrackingFeatures
from .scalogram import CWTScalogram
from .sequence import SelectChannels, SequenceScaler
from .wavelet_packet import WaveletPacketEnergy

__all__ = [
    "BandEnergyProfile",
    "CWTScalogram",
    "EnvelopeDemodulator",
    "EnvelopeSpectrumFeatures",
    "OrderTrackingFeatures",
    "SelectChannels",
    "SequenceScaler",
    "WaveletPacketEnergy",
    "squared_envelope_spectrum",
]
