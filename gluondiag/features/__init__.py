"""scikit-learn transformers for vibration windows shaped (n_windows, n_steps, n_channels).

- :class:`WaveletPacketEnergy`: wavelet-packet band energies and energy entropy per channel.
- :class:`CWTScalogram`: ``|CWT|`` images of one channel, (n, 1 or 3, H, W) float32.
- :class:`EnvelopeDemodulator`: band-pass, Hilbert envelope, decimation; and
  :func:`squared_envelope_spectrum` for spectra that show BPFO/BPFI peaks.
- :class:`EnvelopeSpectrumFeatures`: squared-envelope-spectrum band levels.
- :class:`OrderTrackingFeatures`: computed order tracking, per-joint bearing-order line levels
  of windows that carry the joint angles.
- :func:`kurtogram`, :func:`kurtogram_band`, :func:`resonance_band`: spectral kurtosis on the
  fast kurtogram's grid of bands, and the most impulsive band.
- :class:`BandEnergyProfile`: sorted log band energies of time segments per channel.
- :class:`SequenceScaler`: per-channel standardisation.
- :class:`SelectChannels`: keeps some channels.
"""

from .._lazy import lazy_attributes

# each transformer is imported where first used (scipy.signal only where asked for)
__getattr__, __dir__, __all__ = lazy_attributes(__name__, {
    "energy_profile": ("BandEnergyProfile",),
    "envelope": ("EnvelopeDemodulator", "squared_envelope_spectrum"),
    "envelope_spectrum": ("EnvelopeSpectrumFeatures",),
    "order_tracking": ("OrderTrackingFeatures",),
    "scalogram": ("CWTScalogram",),
    "sequence": ("SelectChannels", "SequenceScaler"),
    "spectral_kurtosis": ("kurtogram", "kurtogram_band", "resonance_band"),
    "wavelet_packet": ("WaveletPacketEnergy",),
})
