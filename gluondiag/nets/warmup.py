"""A linear learning-rate warm-up for the skorch classifiers.

Adam's first steps move every weight by about the learning rate whatever its gradient, and a
wide layer sums those moves: at lr 0.01 a 500-unit LSTM can leave its useful range in its
first few updates and not come back within the epochs of a small training set. Raising the
rate from a small fraction of it over the first epochs lets the moment estimates settle
first (Goyal et al. 2017; Liu et al., "On the variance of the adaptive learning rate", 2020).
"""

from __future__ import annotations

import math

from skorch.callbacks import Callback


class LinearWarmup(Callback):
    """Raise the learning rate linearly over the training batches of the first ``epochs``
    epochs, from ``lr / n`` at the first of those n batches to ``lr`` at the last, then leave
    it to the optimiser (and to any other scheduler).

    The count starts with the module (``initialize``): ``partial_fit`` and ``warm_start``
    continue a schedule, they do not warm up again.

    Parameters
    ----------
    epochs : int
        Epochs of the warm-up, at least 1.
    """

    def __init__(self, epochs: int):
        self.epochs = epochs

    def initialize(self):
        self.updates_ = 0
        self.total_updates_ = None
        return self

    def on_epoch_begin(self, net, dataset_train=None, **kwargs):
        if self.total_updates_ is None:
            size = len(dataset_train)
            batch_size = net.get_params_for("iterator_train").get("batch_size", net.batch_size)
            batches = math.ceil(size / (size if batch_size == -1 else batch_size))
            self.total_updates_ = self.epochs * max(1, batches)

    def on_batch_begin(self, net, batch=None, training=False, **kwargs):
        if not training or self.updates_ >= self.total_updates_:
            return
        self.updates_ += 1
        for group in net.optimizer_.param_groups:
            group["lr"] = net.lr * self.updates_ / self.total_updates_
