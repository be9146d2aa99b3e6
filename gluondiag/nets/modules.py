"""Torch modules behind the classifiers: each maps a batch of inputs to class logits.

Every module takes ``n_channels`` (input channels) and ``n_classes`` (outputs) first; the
classifiers fill both from the data in ``fit``. The remaining arguments are the architecture,
set through the classifiers' ``module__`` parameters (e.g. ``module__hidden_size=500``).
The modules return logits: the classifiers train them with ``torch.nn.CrossEntropyLoss`` and
apply the softmax in ``predict_proba``.
"""

from __future__ import annotations

import torch
from torch import nn


class _RecurrentModule(nn.Module):
    """A recurrent layer over time; its output at the last step feeds a linear layer.

    Subclasses name the layer in ``_layer`` (``nn.LSTM``, ``nn.RNN``).
    """

    _layer: type[nn.Module]

    def __init__(self, n_channels, n_classes, hidden_size=32, num_layers=1, dropout=0.0,
                 init="keras"):
        super().__init__()
        self.recurrent = self._layer(
            n_channels, hidden_size, num_layers=num_layers, dropout=dropout, batch_first=True
        )
        self.head = nn.Linear(hidden_size, n_classes)
        if init == "keras":
            self._keras_init()
        elif init != "torch":
            raise ValueError(f"init must be 'keras' or 'torch', got {init!r}")

    def _keras_init(self) -> None:
        """Keras's defaults (the paper's framework): Glorot-uniform input and output weights,
        orthogonal recurrent weights per gate, zero biases, and for an LSTM a forget-gate bias
        of 1 (Jozefowicz et al. 2015), so that memory spans the window from the start."""
        gates = self.recurrent.weight_hh_l0.shape[0] // self.recurrent.hidden_size
        for name, weight in self.recurrent.named_parameters():
            if name.startswith("weight_hh"):
                for gate in weight.data.chunk(gates, dim=0):
                    nn.init.orthogonal_(gate)
            elif name.startswith("weight_ih"):
                nn.init.xavier_uniform_(weight.data)
            else:
                nn.init.zeros_(weight.data)
                if name.startswith("bias_ih") and isinstance(self.recurrent, nn.LSTM):
                    size = self.recurrent.hidden_size  # gate order: input, forget, cell, output
                    weight.data[size:2 * size] = 1.0
        nn.init.xavier_uniform_(self.head.weight)
        nn.init.zeros_(self.head.bias)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        outputs, _ = self.recurrent(x)
        return self.head(outputs[:, -1])


class LSTMModule(_RecurrentModule):
    """LSTM over time, then a linear layer on the last step's output (the paper's stage-1 net).

    Shapes: input (batch, n_steps, n_channels) -> logits (batch, n_classes).

    Parameters
    ----------
    n_channels : int
        Input channels (one per sensor).
    n_classes : int
        Number of classes (output logits).
    hidden_size : int, default=32
        LSTM units; the paper used 500.
    num_layers : int, default=1
        Stacked LSTM layers.
    dropout : float, default=0.0
        Dropout between stacked layers (needs ``num_layers > 1``).
    init : {"keras", "torch"}, default="keras"
        ``keras``: the initialisation of the paper's framework (Glorot-uniform input
        weights, orthogonal recurrent weights, forget-gate bias 1); ``torch``: PyTorch's
        uniform defaults.

    Notes
    -----
    PyTorch's LSTM has two bias vectors where Keras (the paper's framework) has one: it holds
    ``4 * hidden_size`` parameters more than a Keras LSTM of the same size.

    Examples
    --------
    >>> import torch
    >>> from gluondiag.nets import LSTMModule
    >>> LSTMModule(n_channels=6, n_classes=7)(torch.zeros(2, 100, 6)).shape
    torch.Size([2, 7])
    """

    _layer = nn.LSTM


class RNNModule(_RecurrentModule):
    """Simple (Elman, tanh) RNN over time, then a linear layer on the last step's output.

    Shapes: input (batch, n_steps, n_channels) -> logits (batch, n_classes).

    Parameters
    ----------
    n_channels : int
        Input channels (one per sensor).
    n_classes : int
        Number of classes (output logits).
    hidden_size : int, default=32
        Recurrent units.
    num_layers : int, default=1
        Stacked RNN layers.
    dropout : float, default=0.0
        Dropout between stacked layers (needs ``num_layers > 1``).
    init : {"keras", "torch"}, default="keras"
        ``keras``: Glorot-uniform input weights, orthogonal recurrent weights, zero biases
        (Keras's defaults); ``torch``: PyTorch's uniform defaults.

    Examples
    --------
    >>> import torch
    >>> from gluondiag.nets import RNNModule
    >>> RNNModule(n_channels=6, n_classes=7)(torch.zeros(2, 100, 6)).shape
    torch.Size([2, 7])
    """

    _layer = nn.RNN


class CNN1DModule(nn.Module):
    """Two 1-D convolution stages, global average pooling and a linear layer (the paper's "CNN").

    Each stage is Conv1d (same padding) -> ReLU -> MaxPool1d(2). Shapes: input
    (batch, n_steps, n_channels) -> logits (batch, n_classes); any ``n_steps`` >= 1.

    Parameters
    ----------
    n_channels : int
        Input channels (one per sensor).
    n_classes : int
        Number of classes (output logits).
    channels : tuple of int, default=(16, 32)
        Output channels of each convolution stage; its length is the number of stages.
    kernel_size : int, default=7
        Convolution kernel length [samples], odd.

    Examples
    --------
    >>> import torch
    >>> from gluondiag.nets import CNN1DModule
    >>> CNN1DModule(n_channels=1, n_classes=6)(torch.zeros(2, 1000, 1)).shape
    torch.Size([2, 6])
    """

    def __init__(self, n_channels, n_classes, channels=(16, 32), kernel_size=7):
        super().__init__()
        widths = (n_channels, *channels)
        self.features = nn.Sequential(
            *(
                layer
                for c_in, c_out in zip(widths[:-1], widths[1:])
                for layer in (
                    nn.Conv1d(c_in, c_out, kernel_size, padding=kernel_size // 2),
                    nn.ReLU(),
                    nn.MaxPool1d(2, ceil_mode=True),
                )
            )
        )
        self.head = nn.Linear(widths[-1], n_classes)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        features = self.features(x.transpose(1, 2))  # (batch, channels, steps) for Conv1d
        return self.head(features.mean(dim=2))


class _DenseLayer(nn.Module):
    """BatchNorm -> ReLU -> 3x3 conv giving ``growth_rate`` maps, concatenated to the input;
    with ``bottleneck`` first BatchNorm -> ReLU -> 1x1 conv to ``bottleneck * growth_rate``
    maps (DenseNet-B)."""

    def __init__(self, in_channels: int, growth_rate: int, bottleneck: int = 0):
        super().__init__()
        layers: list[nn.Module] = []
        if bottleneck:
            width = bottleneck * growth_rate
            layers += [nn.BatchNorm2d(in_channels), nn.ReLU(),
                       nn.Conv2d(in_channels, width, 1, bias=False)]
            in_channels = width
        self.body = nn.Sequential(
            *layers,
            nn.BatchNorm2d(in_channels),
            nn.ReLU(),
            nn.Conv2d(in_channels, growth_rate, 3, padding=1, bias=False),
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.cat([x, self.body(x)], dim=1)


def _transition(in_channels: int, out_channels: int) -> nn.Sequential:
    """BatchNorm -> ReLU -> 1x1 conv -> 2x2 average pool: fewer maps, half the size."""
    return nn.Sequential(
        nn.BatchNorm2d(in_channels),
        nn.ReLU(),
        nn.Conv2d(in_channels, out_channels, 1, bias=False),
        nn.AvgPool2d(2),
    )


class DenseNetModule(nn.Module):
    """A compact DenseNet for scalogram images: dense blocks, transitions, global pooling.

    A stride-2 3x3 stem, then dense blocks (each layer adds ``growth_rate`` feature maps and
    sees all earlier ones), with a transition (1x1 conv, ``compression``, 2x2 average pool)
    between blocks, then BatchNorm -> ReLU -> global average pool -> linear. Shapes: input
    (batch, n_channels, height, width) -> logits (batch, n_classes); with the default three
    blocks any height and width >= 16 works (the maps are 1/8 of the image at the end).
    :class:`DenseNet121Module` is the ImageNet DenseNet-121 built from the same parts.

    Parameters
    ----------
    n_channels : int
        Image channels: 1 (gray scalograms) or 3 (RGB).
    n_classes : int
        Number of classes (output logits).
    growth_rate : int, default=12
        Feature maps each dense layer adds.
    block_layers : tuple of int, default=(4, 4, 4)
        Dense layers per block; its length is the number of blocks.
    compression : float, default=0.5
        Fraction of feature maps a transition keeps.
    bottleneck : int, default=0
        0: plain dense layers; k: each layer first reduces to ``k * growth_rate`` maps with a
        1x1 conv (DenseNet-B; DenseNet-121 has 4).
    stem : {"compact", "imagenet"}, default="compact"
        ``compact``: one stride-2 3x3 conv to ``2 * growth_rate`` maps. ``imagenet``: a
        stride-2 7x7 conv to ``2 * growth_rate`` maps, BatchNorm, ReLU and a stride-2 3x3 max
        pool (the maps are 1/4 of the image before the first block).

    Examples
    --------
    >>> import torch
    >>> from gluondiag.nets import DenseNetModule
    >>> DenseNetModule(n_channels=3, n_classes=6)(torch.zeros(2, 3, 140, 140)).shape
    torch.Size([2, 6])
    """

    def __init__(
        self, n_channels, n_classes, growth_rate=12, block_layers=(4, 4, 4), compression=0.5,
        bottleneck=0, stem="compact",
    ):
        super().__init__()
        width = 2 * growth_rate
        if stem == "compact":
            layers: list[nn.Module] = [nn.Conv2d(n_channels, width, 3, stride=2, padding=1,
                                                 bias=False)]
        elif stem == "imagenet":
            layers = [nn.Conv2d(n_channels, width, 7, stride=2, padding=3, bias=False),
                      nn.BatchNorm2d(width), nn.ReLU(), nn.MaxPool2d(3, stride=2, padding=1)]
        else:
            raise ValueError(f"stem must be 'compact' or 'imagenet', got {stem!r}")
        for block, n_layers in enumerate(block_layers):
            for _ in range(n_layers):
                layers.append(_DenseLayer(width, growth_rate, bottleneck))
                width += growth_rate
            if block < len(block_layers) - 1:
                reduced = max(1, int(width * compression))
                layers.append(_transition(width, reduced))
                width = reduced
        layers += [nn.BatchNorm2d(width), nn.ReLU(), nn.AdaptiveAvgPool2d(1), nn.Flatten()]
        self.features = nn.Sequential(*layers)
        self.head = nn.Linear(width, n_classes)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.head(self.features(x))


class DenseNet121Module(DenseNetModule):
    """DenseNet-121 (Huang et al. 2017), the network of the paper's Table 8, in our own code.

    Blocks of 6, 12, 24 and 16 bottleneck layers (1x1 conv to 128 maps, 3x3 conv adding 32),
    transitions halving the maps, the ImageNet stem (7x7 conv to 64 maps, 3x3 max pool):
    6.96 M parameters for 3 input channels and 6 classes (7.98 M with ImageNet's 1000).
    Any height and width >= 32 works (the maps are 1/32 of the image at the end). It trains
    from scratch; ImageNet weights need torchvision's network (:class:`TorchvisionBackbone`).

    Examples
    --------
    >>> import torch
    >>> from gluondiag.nets import DenseNet121Module
    >>> net = DenseNet121Module(n_channels=3, n_classes=1000)
    >>> sum(p.numel() for p in net.parameters())
    7978856
    """

    def __init__(self, n_channels, n_classes):
        super().__init__(n_channels, n_classes, growth_rate=32, block_layers=(6, 12, 24, 16),
                         compression=0.5, bottleneck=4, stem="imagenet")
