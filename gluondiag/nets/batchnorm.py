"""BatchNorm statistics recomputed after training ("precise BatchNorm").

During training a BatchNorm layer normalises with the statistics of each batch and keeps an
exponential running average of them for prediction. That average mixes statistics of weights
the optimiser has since left; a net whose logits hang on small differences of its features
then predicts with statistics that no longer fit it. Recomputed once with the final weights,
over the training inputs, the statistics are those training normalised with (Wu & Johnson,
"Rethinking 'Batch' in BatchNorm", 2021).
"""

from __future__ import annotations

import torch
from skorch.callbacks import Callback
from skorch.dataset import unpack_data
from torch import nn

BATCHNORM_STATISTICS = ("running", "precise")
"""``running``: PyTorch's running averages from training; ``precise``: recomputed after it."""


def batchnorm_layers(module: nn.Module) -> list[nn.modules.batchnorm._BatchNorm]:
    """The BatchNorm layers of ``module`` that keep running statistics."""
    return [layer for layer in module.modules()
            if isinstance(layer, nn.modules.batchnorm._BatchNorm) and layer.track_running_stats]


class PreciseBatchNorm(Callback):
    """At the end of training, recompute every BatchNorm layer's statistics over the inputs
    given to ``fit``, with the final weights, as an equal-weight average over its batches.

    Only the BatchNorm layers run in training mode for this pass (other layers, dropout
    among them, in evaluation mode); no gradient is taken and no weight changes.
    """

    def on_train_end(self, net, X=None, y=None, **kwargs):
        layers = batchnorm_layers(net.module_)
        if not layers or X is None:
            return
        was_training = net.module_.training
        momenta = [layer.momentum for layer in layers]
        net.module_.eval()
        for layer in layers:
            layer.reset_running_stats()
            layer.momentum = None  # a cumulative average over the batches of this pass
            layer.train()
        try:
            with torch.no_grad():
                for batch in net.get_iterator(net.get_dataset(X), training=False):
                    net.infer(unpack_data(batch)[0])
        finally:
            for layer, momentum in zip(layers, momenta):
                layer.momentum = momentum
            net.module_.train(was_training)
