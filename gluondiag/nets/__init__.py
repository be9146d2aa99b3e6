"""skorch neural-network classifiers that behave as scikit-learn estimators.

- :class:`LSTMClassifier`, :class:`RNNClassifier`, :class:`CNN1DClassifier`: windows
  shaped (n_windows, n_steps, n_channels).
- :class:`DCNNClassifier`: scalogram images shaped (n_images, n_channels, height, width),
  a compact DenseNet or an optional torchvision backbone.

Each takes any hashable class labels, runs on CPU or GPU (``device``), is seedable
(``random_state``) and has the paper's settings one call away (``.paper()``). The torch
modules behind them (:class:`LSTMModule`, :class:`RNNModule`, :class:`CNN1DModule`,
:class:`DenseNetModule`, :class:`DenseNet121Module`, :class:`TorchvisionBackbone`) are
exported for reuse.
"""

from .backbones import TorchvisionBackbone
from .classifiers import CNN1DClassifier, DCNNClassifier, LSTMClassifier, RNNClassifier
from .modules import CNN1DModule, DenseNet121Module, DenseNetModule, LSTMModule, RNNModule

__all__ = [
    "CNN1DClassifier",
    "CNN1DModule",
    "DCNNClassifier",
    "DenseNet121Module",
    "DenseNetModule",
    "LSTMClassifier",
    "LSTMModule",
    "RNNClassifier",
    "RNNModule",
    "TorchvisionBackbone",
]
