"""The skorch classifiers: LSTM, RNN and 1-D CNN on sequences, DCNN on scalogram images."""

from __future__ import annotations

import importlib.util

import numpy as np
import torch
from sklearn.utils.validation import check_array, validate_data

from gluondiag.validation import validate_windows

from ._base import NetClassifier, fill_docstring
from .backbones import TorchvisionBackbone
from .batchnorm import BATCHNORM_STATISTICS, PreciseBatchNorm
from .modules import CNN1DModule, DenseNet121Module, DenseNetModule, LSTMModule, RNNModule

# The paper's Table 4 (LSTM) and Table 7 (DCNN); the loss is the cross-entropy in both.
LSTM_PAPER_SETTINGS = {
    "module__hidden_size": 500,
    "optimizer": torch.optim.Adam,
    "lr": 0.01,
    "max_epochs": 20,
    "batch_size": 50,
    "validation_fraction": 0.1,
}
DCNN_PAPER_SETTINGS = {
    "optimizer": torch.optim.Adam,
    "lr": 0.001,
    "max_epochs": 15,
    "batch_size": 20,
    "validation_fraction": 0.1,
}
# Recurrent nets clip the gradient norm here: without it, Adam at lr 0.01 on short test
# runs met exploding gradients (a loss of 0.25 jumping to 2) in about one run in three.
RECURRENT_GRADIENT_CLIP_NORM = 1.0
# module__ parameters of the built-in DenseNetModule, unused by a backbone.
_DENSENET_PARAMS = ("growth_rate", "block_layers", "compression", "bottleneck", "stem")
# Smallest image height and width: the built-in DenseNet (three blocks by default) shrinks
# images 8-fold, leaving 2x2 maps here.
MIN_IMAGE_SIZE = 16


class _SequenceClassifier(NetClassifier):
    """Classifiers of windows shaped (n_windows, n_steps, n_channels)."""

    def _validate_X(self, X, *, reset: bool) -> np.ndarray:
        return validate_windows(self, X, reset=reset).astype(np.float32, copy=False)


class _RecurrentClassifier(_SequenceClassifier):
    """Sequence classifiers whose gradient norm is clipped (callback "gradient_clipping")."""

    _gradient_clip_norm = RECURRENT_GRADIENT_CLIP_NORM
    _paper_settings = LSTM_PAPER_SETTINGS


class LSTMClassifier(_RecurrentClassifier):
    """LSTM classifier of multi-channel vibration windows (the paper's stage 1).

    An LSTM runs over the time steps of each window; its output at the last step goes
    through a linear layer to class logits (:class:`LSTMModule`). Small defaults train in
    seconds; ``LSTMClassifier.paper()`` gives the paper's settings (500 units, Adam,
    lr 0.01, 20 epochs, batches of 50, validation 0.1).

    Parameters
    ----------
    module : torch.nn.Module class or None, default=None
        None: :class:`LSTMModule`, whose ``hidden_size`` (32), ``num_layers`` (1) and
        ``dropout`` (0) are set by ``module__hidden_size`` etc. Another class must accept
        ``n_channels`` and ``n_classes`` (filled from the data) and return logits.
    lr : float, default=0.01
        Learning rate.
    <training parameters>

    Attributes
    ----------
    <fitted attributes>

    Notes
    -----
    ``X`` is (n_windows, n_steps, n_channels) float, with the steps and channels of
    ``fit`` at prediction. Inputs are not standardised here: put a
    :class:`~gluondiag.features.SequenceScaler` in front (as the pipeline does).

    The gradient norm is clipped at 1 (skorch callback "gradient_clipping"): without it,
    Adam at lr 0.01 often hit exploding gradients on short runs. Change it with
    ``callbacks__gradient_clipping__gradient_clip_value``, or drop it with
    ``callbacks__gradient_clipping=None`` (the paper's Keras runs did not clip).

    Examples
    --------
    >>> import numpy as np
    >>> from gluondiag.nets import LSTMClassifier
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(60, 20, 2)).astype(np.float32)
    >>> y = np.where(X[:, -1, 0] > 0, "SF1", "Norm")
    >>> clf = LSTMClassifier(max_epochs=3, random_state=0).fit(X, y)
    >>> clf.classes_.tolist()
    ['Norm', 'SF1']
    >>> clf.predict_proba(X[:4]).shape
    (4, 2)
    >>> LSTMClassifier.paper().get_params()["module__hidden_size"]
    500
    """

    __doc__ = fill_docstring(__doc__)
    _default_module = LSTMModule


class RNNClassifier(_RecurrentClassifier):
    """Simple-RNN classifier of multi-channel vibration windows (the paper's comparison).

    A tanh RNN runs over the time steps of each window; its output at the last step goes
    through a linear layer to class logits (:class:`RNNModule`). ``RNNClassifier.paper()``
    uses the LSTM's settings (500 units, Adam, lr 0.01, 20 epochs, batches of 50,
    validation 0.1): the paper gives none of its own for the RNN.

    Parameters
    ----------
    module : torch.nn.Module class or None, default=None
        None: :class:`RNNModule`, whose ``hidden_size`` (32), ``num_layers`` (1) and
        ``dropout`` (0) are set by ``module__hidden_size`` etc. Another class must accept
        ``n_channels`` and ``n_classes`` (filled from the data) and return logits.
    lr : float, default=0.01
        Learning rate.
    <training parameters>

    Attributes
    ----------
    <fitted attributes>

    Notes
    -----
    ``X`` is (n_windows, n_steps, n_channels) float, with the steps and channels of
    ``fit`` at prediction. Inputs are not standardised here: put a
    :class:`~gluondiag.features.SequenceScaler` in front (as the pipeline does).

    The gradient norm is clipped at 1 (skorch callback "gradient_clipping"): without it,
    Adam at lr 0.01 often hit exploding gradients on short runs. Change it with
    ``callbacks__gradient_clipping__gradient_clip_value``, or drop it with
    ``callbacks__gradient_clipping=None`` (the paper's Keras runs did not clip).

    Examples
    --------
    >>> import numpy as np
    >>> from gluondiag.nets import RNNClassifier
    >>> X = np.random.default_rng(0).normal(size=(60, 20, 2)).astype(np.float32)
    >>> y = (X[:, -1, 0] > 0).astype(int)
    >>> RNNClassifier(max_epochs=3, random_state=0).fit(X, y).predict(X[:3]).shape
    (3,)
    """

    __doc__ = fill_docstring(__doc__)
    _default_module = RNNModule


class CNN1DClassifier(_SequenceClassifier):
    """1-D CNN classifier of vibration windows (the paper's two-layer "CNN" comparison).

    Two Conv1d -> ReLU -> max-pool stages, global average pooling over time and a linear
    layer (:class:`CNN1DModule`). ``CNN1DClassifier.paper()`` uses the DCNN's settings
    (Adam, lr 0.001, 15 epochs, batches of 20, validation 0.1), the stage it was compared
    in: the paper gives none of its own for the CNN.

    Parameters
    ----------
    module : torch.nn.Module class or None, default=None
        None: :class:`CNN1DModule`, whose ``channels`` ((16, 32)) and ``kernel_size`` (7)
        are set by ``module__channels`` etc. Another class must accept ``n_channels`` and
        ``n_classes`` (filled from the data) and return logits.
    lr : float, default=0.01
        Learning rate.
    <training parameters>

    Attributes
    ----------
    <fitted attributes>

    Notes
    -----
    ``X`` is (n_windows, n_steps, n_channels) float, with the steps and channels of
    ``fit`` at prediction. Inputs are not standardised here: put a
    :class:`~gluondiag.features.SequenceScaler` in front (as the pipeline does).

    Examples
    --------
    >>> import numpy as np
    >>> from gluondiag.nets import CNN1DClassifier
    >>> X = np.random.default_rng(0).normal(size=(60, 64, 1)).astype(np.float32)
    >>> y = np.repeat(["JF0", "JF1"], 30)
    >>> clf = CNN1DClassifier(max_epochs=2, random_state=0).fit(X, y)
    >>> clf.predict(X[:2]).dtype.kind, clf.classes_.tolist()
    ('U', ['JF0', 'JF1'])
    """

    __doc__ = fill_docstring(__doc__)
    _default_module = CNN1DModule
    _paper_settings = DCNN_PAPER_SETTINGS


class DCNNClassifier(NetClassifier):
    """2-D CNN classifier of scalogram images (the paper's stage 2).

    By default a compact DenseNet (:class:`DenseNetModule`) trained from scratch; with
    ``backbone`` a torchvision network (the paper fine-tuned DenseNet121) with its input
    channels and classifier head adapted (:class:`TorchvisionBackbone`).
    ``DCNNClassifier.paper()`` gives the paper's training settings (Adam, lr 0.001,
    15 epochs, batches of 20, validation 0.1); its network is
    ``DCNNClassifier.paper(backbone="densenet121", weights_path=...)``.

    Parameters
    ----------
    module : torch.nn.Module class or None, default=None
        None: :class:`DenseNetModule` (``module__growth_rate`` (12),
        ``module__block_layers`` ((4, 4, 4)), ``module__compression`` (0.5)), or
        :class:`TorchvisionBackbone` with ``backbone``. Another class must accept
        ``n_channels`` and ``n_classes`` (filled from the data) and return logits.
    backbone : str or None, default=None
        A ``torchvision.models`` name ("densenet121", "resnet50", "mobilenet_v3_small",
        ...), which needs torchvision (an ImportError in ``fit`` says so otherwise), except
        "densenet121" without ``weights_path``: where torchvision is not importable it is
        our own :class:`DenseNet121Module` (the same architecture, trained from scratch).
        The built-in DenseNet's ``module__`` parameters (``growth_rate``, ``block_layers``,
        ...) do not apply to a backbone and are left out.
    weights_path : str or path-like or None, default=None
        With ``backbone``: a local state-dict file of the unmodified torchvision network
        (e.g. ImageNet weights) to start from. Nothing is downloaded.
    lr : float, default=0.001
        Learning rate.
    batchnorm_statistics : {"running", "precise"}, default="running"
        The BatchNorm statistics used in prediction. ``running``: PyTorch's running averages
        from training. ``precise``: recomputed after training over the images given to
        ``fit``, with the final weights (callback "batchnorm_statistics",
        :class:`~gluondiag.nets.batchnorm.PreciseBatchNorm`): one more pass, without
        gradients. What it changed, measured:
        ``gluondiag.catalogue.PAPER_BUDGET_ADDITIONS``.
    <training parameters>

    Attributes
    ----------
    <fitted attributes>

    Notes
    -----
    ``X`` is (n_images, n_channels, height, width) float, e.g. the output of
    :class:`~gluondiag.features.CWTScalogram` (1 or 3 channels, values in [0, 1]); height
    and width at least 16. The channel count at prediction must be that of ``fit``.

    Examples
    --------
    >>> import numpy as np
    >>> from gluondiag.nets import DCNNClassifier
    >>> X = np.random.default_rng(0).uniform(size=(40, 1, 32, 32)).astype(np.float32)
    >>> y = np.repeat(["JF1", "JF2"], 20)
    >>> clf = DCNNClassifier(max_epochs=1, module__block_layers=(2, 2), random_state=0)
    >>> clf.fit(X, y).predict_proba(X[:3]).shape
    (3, 2)
    >>> DCNNClassifier.paper().get_params()["batch_size"]
    20
    """

    __doc__ = fill_docstring(__doc__)
    _default_module = DenseNetModule
    _paper_settings = DCNN_PAPER_SETTINGS

    def __init__(self, module=None, *, backbone=None, weights_path=None, lr=0.001,
                 batchnorm_statistics="running", **kwargs):
        super().__init__(module, lr=lr, **kwargs)
        self.backbone = backbone
        self.weights_path = weights_path
        self.batchnorm_statistics = batchnorm_statistics

    def _check_training_parameters(self) -> None:
        super()._check_training_parameters()
        statistics = self.batchnorm_statistics
        if not (isinstance(statistics, str) and statistics in BATCHNORM_STATISTICS):
            raise ValueError(f"batchnorm_statistics must be one of {BATCHNORM_STATISTICS}, "
                             f"got {statistics!r}")

    @property
    def _default_callbacks(self):
        callbacks = super()._default_callbacks
        # str first: skorch rebuilds the callbacks on set_params, whatever value it was given
        if isinstance(self.batchnorm_statistics, str) and self.batchnorm_statistics == "precise":
            # last, after early stopping has restored its best weights
            callbacks.append(("batchnorm_statistics", PreciseBatchNorm()))
        return callbacks

    def _module_class(self):
        if self.backbone is None:
            if self.weights_path is not None:
                raise ValueError("weights_path needs a backbone (a torchvision network name)")
            return super()._module_class()
        if self.module is not None:
            raise ValueError("give either module or backbone, not both")
        if self._own_densenet121():
            return DenseNet121Module
        return TorchvisionBackbone

    def _module_arguments(self) -> dict:
        if self.backbone is None or self._own_densenet121():
            return {}
        return {"name": self.backbone, "weights_path": self.weights_path}

    def _module_params(self) -> dict:
        # with a backbone, the built-in DenseNet's module__ parameters (make_typer sets
        # growth_rate and block_layers) do not apply
        params = super()._module_params()
        if self.backbone is None:
            return params
        return {key: value for key, value in params.items() if key not in _DENSENET_PARAMS}

    def _own_densenet121(self) -> bool:
        """Whether the backbone is our DenseNet-121: asked for, untrained, no torchvision."""
        if self.backbone != "densenet121" or self.weights_path is not None:
            return False
        return importlib.util.find_spec("torchvision") is None

    def _validate_X(self, X, *, reset: bool) -> np.ndarray:
        return _validate_images(self, X, reset=reset)


def _validate_images(estimator, X, *, reset: bool) -> np.ndarray:
    """Check a batch of images and return it as float32 (n_images, n_channels, height, width).

    Finite, non-empty, 4-D, at least ``MIN_IMAGE_SIZE`` pixels high and wide; sets
    (``reset``) or compares ``estimator.n_channels_in_`` and scikit-learn's
    ``n_features_in_`` (which for images is the channel count, ``X.shape[1]``).
    """
    name = type(estimator).__name__
    X = check_array(X, allow_nd=True, dtype=np.float32, estimator=estimator)
    if X.ndim != 4:
        raise ValueError(
            f"{name} expected 4-D (n_images, n_channels, height, width) images, got a "
            f"{X.ndim}-D array of shape {X.shape}"
        )
    n_channels, height, width = X.shape[1:]
    if reset:
        estimator.n_channels_in_ = n_channels
    elif n_channels != estimator.n_channels_in_:
        raise ValueError(
            f"X has {n_channels} channels, but {name} was fitted with "
            f"{estimator.n_channels_in_} channels"
        )
    if min(height, width) < MIN_IMAGE_SIZE:
        raise ValueError(
            f"{name} needs images of at least {MIN_IMAGE_SIZE}x{MIN_IMAGE_SIZE} pixels, "
            f"got {height}x{width}"
        )
    return validate_data(estimator, X, reset=reset, skip_check_array=True)
