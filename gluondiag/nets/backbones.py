"""torchvision image classifiers as DCNN backbones (optional: needs torchvision).

The paper fine-tuned ImageNet networks (DenseNet121 chosen; ResNet50, MobileNet and others
compared). Here a backbone is built untrained from ``torchvision.models``, optionally loaded
from a local state-dict file (nothing is ever downloaded), its first convolution adapted to
the image channels and its last linear layer replaced for the classes.
"""

from __future__ import annotations

import importlib

import torch
from torch import nn


class TorchvisionBackbone(nn.Module):
    """A ``torchvision.models`` network with its input channels and classifier head adapted.

    Shapes: input (batch, n_channels, height, width) -> logits (batch, n_classes).

    Parameters
    ----------
    n_channels : int
        Image channels. A first convolution made for another count is replaced by one for
        ``n_channels``, initialised from the old kernels averaged over their input channels
        (scaled so a gray image gives the response of the same image in RGB).
    n_classes : int
        Number of classes: the network's last ``nn.Linear`` is replaced by a fresh one with
        this many outputs.
    name : str
        A name ``torchvision.models.get_model`` knows, e.g. "densenet121", "resnet50",
        "mobilenet_v3_small", "efficientnet_b0". Networks whose forward returns auxiliary
        outputs while training (GoogLeNet, Inception v3) are not supported.
    weights_path : str or path-like or None, default=None
        Local file with a state dict for the unmodified torchvision network (1000 ImageNet
        classes, 3 input channels), as written by ``torch.save(model.state_dict(), path)``,
        loaded before the adaptation: transfer learning without downloads. None: random
        initialisation.

    Raises
    ------
    ImportError
        When torchvision is not installed (or cannot be imported beside this torch).

    Examples
    --------
    With torchvision installed (``tests/test_nets.py`` runs this where it is), a ResNet-18 for
    one-channel images and six classes::

        net = TorchvisionBackbone(1, 6, name="resnet18")
        net(torch.zeros(2, 1, 64, 64)).shape  # torch.Size([2, 6])
    """

    def __init__(self, n_channels, n_classes, name, weights_path=None):
        super().__init__()
        models = _torchvision_models(name)
        if name not in models.list_models():
            raise ValueError(
                f"torchvision has no model {name!r}; some that work: densenet121, resnet18, "
                "resnet50, mobilenet_v3_small, efficientnet_b0"
            )
        net = models.get_model(name, weights=None)
        if weights_path is not None:
            net.load_state_dict(torch.load(weights_path, map_location="cpu", weights_only=True))
        _adapt_input_channels(net, n_channels)
        _replace_head(net, n_classes)
        self.net = net

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(x)


def _torchvision_models(name: str):
    """``torchvision.models``, or an ImportError saying what needs it and what to do."""
    try:
        return importlib.import_module("torchvision.models")
    except Exception as exc:  # torchvision built for another torch fails with RuntimeError
        raise ImportError(
            f"backbone={name!r} needs torchvision, which could not be imported ({exc}). "
            "Install a torchvision build that matches the installed torch, or use "
            "backbone=None for the built-in DenseNetModule."
        ) from exc


def _adapt_input_channels(net: nn.Module, n_channels: int) -> None:
    """Replace ``net``'s first ``nn.Conv2d`` by one taking ``n_channels`` (in place).

    The new kernels are the old ones averaged over input channels, times
    ``old_in_channels / n_channels``: an image repeated on every channel gives the old
    network's response. Nothing changes when the count already matches.
    """
    name, conv = _first(net, nn.Conv2d)
    if conv.in_channels == n_channels:
        return
    if conv.groups != 1:
        raise ValueError(f"cannot adapt the grouped first convolution {name!r} of the backbone")
    new = nn.Conv2d(
        n_channels,
        conv.out_channels,
        conv.kernel_size,
        stride=conv.stride,
        padding=conv.padding,
        dilation=conv.dilation,
        bias=conv.bias is not None,
        padding_mode=conv.padding_mode,
    )
    with torch.no_grad():
        mean = conv.weight.mean(dim=1, keepdim=True)
        new.weight.copy_(mean.expand_as(new.weight) * (conv.in_channels / n_channels))
        if conv.bias is not None:
            new.bias.copy_(conv.bias)
    net.set_submodule(name, new)


def _replace_head(net: nn.Module, n_classes: int) -> None:
    """Replace ``net``'s last ``nn.Linear`` by a new, randomly initialised one with
    ``n_classes`` outputs (in place)."""
    name, linear = _first(net, nn.Linear, last=True)
    net.set_submodule(name, nn.Linear(linear.in_features, n_classes, bias=linear.bias is not None))


def _first(net: nn.Module, kind: type[nn.Module], last: bool = False) -> tuple[str, nn.Module]:
    """Name and module of the first (or last) submodule of type ``kind`` in ``net``."""
    found = [(name, module) for name, module in net.named_modules() if isinstance(module, kind)]
    if not found:
        raise ValueError(f"the backbone has no {kind.__name__} layer to adapt")
    return found[-1] if last else found[0]
