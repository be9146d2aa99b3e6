"""The scikit-learn contract of the skorch classifiers: labels, input checks, splits, seeding."""

from __future__ import annotations

from contextlib import contextmanager
from numbers import Integral, Real

import numpy as np
import torch
from sklearn.exceptions import NotFittedError
from sklearn.metrics import accuracy_score
from sklearn.model_selection import GroupShuffleSplit
from sklearn.preprocessing import LabelEncoder
from sklearn.utils import check_random_state
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import (
    check_array,
    check_consistent_length,
    check_is_fitted,
    column_or_1d,
)
from skorch import NeuralNetClassifier
from skorch.callbacks import Callback, EarlyStopping, EpochScoring, GradientNormClipping
from skorch.dataset import ValidSplit
from torch.utils.data import Subset

from gluondiag.validation import check_positive_int

from .warmup import LinearWarmup

# What a fit trains, kept from the best of n_init initialisations.
_TRAINED_ATTRIBUTES = ("module_", "criterion_", "optimizer_", "history_", "callbacks_")
_N_INIT_NEEDS_VALIDATION = ("n_init > 1 keeps the fit with the lowest validation loss: set "
                            "validation_fraction > 0 (or a train_split that holds samples out)")
# Patience for early_stopping=True: skorch's EarlyStopping default.
DEFAULT_PATIENCE = 5

# Shared by the classifiers' docstrings (each inserts it with fill_docstring).
TRAINING_PARAMETERS = """\
    criterion : torch loss class, default=torch.nn.CrossEntropyLoss
        Loss on the module's logits; ``predict_proba`` applies the softmax.
    optimizer : torch optimizer class, default=torch.optim.Adam
        Its other arguments go through ``optimizer__`` parameters, e.g.
        ``optimizer__weight_decay``.
    max_epochs : int, default=10
        Passes over the training data (fewer with ``early_stopping``).
    batch_size : int, default=32
        Samples per mini-batch, in training and in prediction.
    validation_fraction : float, default=0.0
        Share of the training samples held out to report ``valid_loss`` and ``valid_acc``
        after every epoch; 0 trains on all of them. Without ``groups`` in ``fit`` the split
        is by sample (stratified by class): overlapping windows of one run land on both
        sides, so these scores are optimistic. ``fit(X, y, groups=runs)`` holds out whole
        runs instead (about that share of them), as the held-out scores should be.
    early_stopping : bool or int, default=False
        An int n stops training once the validation loss has not improved for n epochs
        and restores the best epoch's weights (skorch's ``EarlyStopping``, callback name
        "early_stopping"); True means n = 5. Needs a validation split.
    warmup_epochs : int, default=0
        Epochs over which the learning rate rises linearly to ``lr``, batch by batch
        (callback "warmup", :class:`~gluondiag.nets.warmup.LinearWarmup`); 0: ``lr`` from
        the first batch.
    n_init : int, default=1
        Initialisations to train from; the fit with the lowest validation loss is kept, as
        scikit-learn's ``KMeans`` keeps its best run. Each has its own initial weights and
        batch order (seeds derived from ``random_state``; the first is the fit n_init=1
        gives), all share one validation split, which this needs. ``fit`` takes about
        n_init times as long; ``partial_fit`` restarts only on its first call.
    random_state : int, RandomState instance or None, default=None
        Seeds the weight initialisation, the shuffling and the validation split; torch's
        global generator is restored afterwards. The same int gives the same model on CPU
        (CUDA kernels may differ in the last bits). None: torch's and numpy's global
        generators, as they are.
    classes : array-like or None, default=None
        All class labels, for training data that may not show every one; None: the
        labels found in ``y``.
    train_split : callable or None, default=None
        A skorch train/validation split used instead of ``validation_fraction``, e.g.
        ``skorch.helper.predefined_split``; it sees the encoded targets 0 … K-1.
    device : str, default="cpu"
        Torch device: "cpu", "cuda", "cuda:1", ...
    verbose : int, default=0
        1 prints a line after every epoch: its losses and scores, its time and the time
        left for the remaining epochs (plain text, no colours).
    iterator_train__shuffle : bool, default=True
        Whether each epoch visits the training samples in a new random order.
    **kwargs
        Other skorch parameters, by prefix: ``module__*`` (the module's arguments),
        ``optimizer__*``, ``callbacks`` and ``callbacks__*`` (e.g.
        ``callbacks__early_stopping__patience``), ``iterator_train__*``,
        ``iterator_valid__*``, ``warm_start``, ``compile``."""

FITTED_ATTRIBUTES = """\
    classes_ : ndarray of shape (n_classes,)
        The class labels, sorted; ``predict`` returns them.
    label_encoder_ : sklearn.preprocessing.LabelEncoder
        Maps the labels to the targets 0 … K-1 the module is trained on.
    n_channels_in_ : int
        Input channels seen in ``fit``.
    n_features_in_ : int
        scikit-learn's ``X.shape[1]`` in ``fit``: time steps of windows, channels of images.
    module_ : torch.nn.Module
        The trained module.
    history_ : skorch.History
        Losses and scores per epoch and batch.
    init_validation_losses_ : ndarray of shape (n_init,) or None
        The validation loss of each initialisation's fitted module (the kept one has the
        smallest); None without a validation split."""


def fill_docstring(doc: str) -> str:
    """Insert the shared parameter and attribute sections into a classifier docstring."""
    return doc.replace("    <training parameters>", TRAINING_PARAMETERS).replace(
        "    <fitted attributes>", FITTED_ATTRIBUTES
    )


class NetClassifier(NeuralNetClassifier):
    """A skorch classifier that follows scikit-learn's estimator contract.

    It adds what skorch leaves to the user: any hashable labels (encoded in ``fit``,
    decoded in ``predict``), input checks, a validation split from
    ``validation_fraction``, early stopping by one argument, and seeding. Subclasses set
    ``_default_module`` (the module class used when ``module`` is None),
    ``_paper_settings`` (the arguments of ``paper()``), ``_validate_X`` (the input check)
    and optionally ``_gradient_clip_norm``.
    """

    _default_module: type[torch.nn.Module]
    _paper_settings: dict = {}
    # A gradient-norm limit for the "gradient_clipping" callback; None: no such callback.
    _gradient_clip_norm: float | None = None

    def __init__(
        self,
        module=None,
        *,
        criterion=torch.nn.CrossEntropyLoss,
        optimizer=torch.optim.Adam,
        lr=0.01,
        max_epochs=10,
        batch_size=32,
        validation_fraction=0.0,
        early_stopping=False,
        warmup_epochs=0,
        n_init=1,
        random_state=None,
        classes=None,
        train_split=None,
        device="cpu",
        verbose=0,
        iterator_train__shuffle=True,  # skorch's DataLoader default is not to shuffle
        **kwargs,
    ):
        super().__init__(
            module,
            criterion=criterion,
            optimizer=optimizer,
            lr=lr,
            max_epochs=max_epochs,
            batch_size=batch_size,
            classes=classes,
            train_split=train_split,
            device=device,
            verbose=verbose,
            iterator_train__shuffle=iterator_train__shuffle,
            **kwargs,
        )
        self.validation_fraction = validation_fraction
        self.early_stopping = early_stopping
        self.warmup_epochs = warmup_epochs
        self.n_init = n_init
        self.random_state = random_state

    def _get_param_names(self):
        # skorch takes every attribute without a trailing underscore for a parameter,
        # its private bookkeeping (_params_to_validate) included.
        return [name for name in super()._get_param_names() if not name.startswith("_")]

    @classmethod
    def paper(cls, **overrides):
        """A classifier with the paper's settings; keyword arguments override them.

        Parameters
        ----------
        **overrides
            Constructor arguments that replace or add to the preset, e.g. ``device="cuda"``.

        Returns
        -------
        classifier : NetClassifier
            An unfitted instance of ``cls``.
        """
        return cls(**{**cls._paper_settings, **overrides})

    # --- training -------------------------------------------------------------------------

    def fit(self, X, y, groups=None):
        """Train a new module on ``X`` and labels ``y`` (continue it with ``warm_start``).

        Parameters
        ----------
        X : array-like
            Training inputs, shaped as the class documents.
        y : array-like of shape (n_samples,)
            Class labels, any hashable values (e.g. "SF1" or 3).
        groups : array-like of shape (n_samples,), optional
            The run (or any unit of independence) of each sample: the validation split
            (``validation_fraction``) then holds out whole runs, which
            ``validation_groups_`` lists. In a Pipeline: ``pipe.fit(X, y, <step>__groups=runs)``.

        Returns
        -------
        self
        """
        return self._train(X, y, reset=not (self.warm_start and self.initialized_), classes=None,
                           groups=groups)

    def partial_fit(self, X, y, classes=None):
        """Train for ``max_epochs`` more on ``X`` and ``y``; the first call starts a module.

        Parameters
        ----------
        X : array-like
            Training inputs, shaped as in the first call.
        y : array-like of shape (n_samples,)
            Class labels, among ``classes_`` after the first call.
        classes : array-like or None, default=None
            All class labels, used on the first call (default: the ``classes`` parameter,
            else the labels in ``y``).

        Returns
        -------
        self
        """
        return self._train(X, y, reset=not self.initialized_, classes=classes)

    def _train(self, X, y, *, reset, classes, groups=None):
        # Labels are checked before X, so that a bad y is reported as such.
        y = self._encode_labels(_check_targets(self, y), reset=reset, classes=classes)
        X = self._validate_X(X, reset=reset)
        check_consistent_length(X, y)
        self._check_training_parameters()
        self._split_groups = self._check_groups(groups, len(y))
        self._split = {}  # the split of this call, shared by its initialisations
        self.validation_groups_ = None
        try:
            if reset:
                self._fit_initialisations(X, y)
            else:
                with _seeded_torch(self.random_state, self.device):
                    super().partial_fit(X, y)
        finally:
            del self._split_groups, self._split  # properties of this call, not of the model
        return self

    def _fit_initialisations(self, X, y) -> None:
        """Train a new module from each of ``n_init`` initialisations; keep the one with the
        lowest validation loss."""
        losses, kept = [], None
        for random_state in _initialisation_states(self.random_state, self.n_init):
            self.history_ = None  # a new History, so that the kept fit's is not cleared
            with _seeded_torch(random_state, self.device):  # the loader draws a seed too
                self.initialize()
                super().partial_fit(X, y)
                valid = self._split.get("datasets", (None, None))[1]
                if valid is None:
                    if self.n_init > 1:
                        raise ValueError(_N_INIT_NEEDS_VALIDATION)
                    self.init_validation_losses_ = None
                    return
                losses.append(self._validation_loss(valid))
            if kept is None or losses[-1] < min(losses[:-1]):
                kept = {name: getattr(self, name) for name in _TRAINED_ATTRIBUTES}
        for name, value in kept.items():
            setattr(self, name, value)
        self.init_validation_losses_ = np.array(losses)

    def _validation_loss(self, dataset) -> float:
        """Mean loss of the current module over ``dataset`` (the loss skorch's valid_loss
        reports, for the module as training left it)."""
        total, count = 0.0, 0
        for batch in self.get_iterator(dataset, training=False):
            n = len(batch[1])
            total += float(self.validation_step(batch)["loss"]) * n
            count += n
        return total / count

    def _check_groups(self, groups, n_samples: int):
        if groups is None:
            return None
        if self.train_split is not None or not self.validation_fraction:
            raise ValueError("groups sets the runs of the validation split: set "
                             "validation_fraction > 0 (and no train_split)")
        groups = column_or_1d(groups)
        if len(groups) != n_samples:
            raise ValueError(f"groups has {len(groups)} entries for {n_samples} samples")
        if np.unique(groups).size < 2:
            raise ValueError("groups holds one run: a validation split by run needs at least two")
        return groups

    def _encode_labels(self, y: np.ndarray, *, reset: bool, classes) -> np.ndarray:
        """``y`` as int64 targets 0 … K-1; with ``reset``, learn the labels first."""
        if reset:
            known = self.classes if classes is None else classes
            encoder = LabelEncoder().fit(y if known is None else column_or_1d(known))
            if len(encoder.classes_) < 2:
                raise ValueError(
                    f"{type(self).__name__} needs at least two classes, got "
                    f"{encoder.classes_.tolist()}"
                )
            self.label_encoder_ = encoder
        unknown = ~np.isin(y, self.classes_)
        if unknown.any():
            raise ValueError(
                f"y has labels {np.unique(y[unknown]).tolist()} that are not among the "
                f"classes {self.classes_.tolist()}"
            )
        return self.label_encoder_.transform(y).astype(np.int64)

    def _check_training_parameters(self) -> None:
        fraction = self.validation_fraction
        if isinstance(fraction, bool) or not isinstance(fraction, Real) or not 0 <= fraction < 1:
            raise ValueError(f"validation_fraction must be a number in [0, 1), got {fraction!r}")
        check_positive_int("warmup_epochs", self.warmup_epochs, minimum=0)
        if check_positive_int("n_init", self.n_init) > 1 and fraction == 0 and \
                self.train_split is None:
            raise ValueError(_N_INIT_NEEDS_VALIDATION)
        if self.early_stopping is False:
            return
        if self.early_stopping is not True:
            check_positive_int("early_stopping", self.early_stopping)
        if fraction == 0 and self.train_split is None:
            raise ValueError(
                "early_stopping needs a validation split: set validation_fraction > 0, "
                "e.g. 0.1"
            )

    def get_split_datasets(self, X, y=None, **fit_params):
        """Split off ``validation_fraction``, of whole runs where ``fit`` had ``groups``, else
        stratified by class (skorch hook; see ``train_split``); within one ``fit``, the same
        split for every initialisation."""
        split = getattr(self, "_split", {})
        if "datasets" not in split:
            split["datasets"] = self._split_datasets(X, y, **fit_params)
        return split["datasets"]

    def _split_datasets(self, X, y, **fit_params):
        if self.train_split is not None or not self.validation_fraction:
            return super().get_split_datasets(X, y, **fit_params)
        groups = getattr(self, "_split_groups", None)
        if groups is not None:
            splitter = GroupShuffleSplit(n_splits=1, test_size=self.validation_fraction,
                                         random_state=self.random_state)
            train, valid = next(splitter.split(np.zeros(len(groups)), groups=groups))
            self.validation_groups_ = np.unique(groups[valid])
            dataset = self.get_dataset(X, y)
            return Subset(dataset, train), Subset(dataset, valid)
        split = ValidSplit(
            self.validation_fraction, stratified=True, random_state=self.random_state
        )
        return split(self.get_dataset(X, y), y, **fit_params)

    @property
    def _default_callbacks(self):
        # skorch's valid_acc scorer would compare predict's decoded labels with encoded
        # targets; the replacement compares class indices.
        replaced = {"valid_acc": _encoded_accuracy_scoring, "print_log": EpochLog}
        callbacks = [(name, replaced[name]() if name in replaced else callback)
                     for name, callback in super()._default_callbacks]
        if self._gradient_clip_norm is not None:
            clipping = GradientNormClipping(gradient_clip_value=self._gradient_clip_norm)
            callbacks.append(("gradient_clipping", clipping))
        if _is_positive_int(self.warmup_epochs):
            callbacks.append(("warmup", LinearWarmup(self.warmup_epochs)))
        if self.early_stopping is not False:
            patience = DEFAULT_PATIENCE if self.early_stopping is True else self.early_stopping
            callbacks.append(("early_stopping", EarlyStopping(patience=patience, load_best=True)))
        return callbacks

    def initialize_module(self):
        """Build the module for the channels and classes seen in ``fit`` (skorch hook)."""
        if not hasattr(self, "label_encoder_"):
            raise NotFittedError(
                f"{type(self).__name__} sizes its module from the data: call fit(X, y) "
                "rather than initialize()"
            )
        kwargs = {
            "n_channels": self.n_channels_in_,
            "n_classes": len(self.classes_),
            **self._module_arguments(),
            **self._module_params(),
        }
        self.module_ = self.initialized_instance(self._module_class(), kwargs)
        return self

    def _module_class(self):
        return self._default_module if self.module is None else self.module

    def _module_arguments(self) -> dict:
        """Module arguments the classifier's own parameters imply (besides the data's)."""
        return {}

    def _module_params(self) -> dict:
        """The ``module__`` parameters given to the module."""
        return self.get_params_for("module")

    # --- prediction -----------------------------------------------------------------------

    @property
    def classes_(self) -> np.ndarray:
        """The class labels, sorted (learned in ``fit``)."""
        return self.label_encoder_.classes_

    def predict_proba(self, X):
        """Class probabilities.

        Parameters
        ----------
        X : array-like
            Inputs shaped as in ``fit``.

        Returns
        -------
        proba : ndarray of shape (n_samples, n_classes), float32
            Columns follow ``classes_``.
        """
        check_is_fitted(self)
        return super().predict_proba(self._validate_X(X, reset=False))

    def predict(self, X):
        """Class labels.

        Parameters
        ----------
        X : array-like
            Inputs shaped as in ``fit``.

        Returns
        -------
        labels : ndarray of shape (n_samples,)
            Elements of ``classes_``.
        """
        indices = super().predict(X)
        return self.classes_[indices]

    def _validate_X(self, X, *, reset: bool) -> np.ndarray:
        """Check ``X``, set (``reset``) or compare ``n_channels_in_``, return it as float32."""
        raise NotImplementedError


def _is_positive_int(value) -> bool:
    """Whether ``value`` is an int above 0 (not a bool): skorch builds the callbacks on
    ``set_params`` too, before ``fit`` checks the parameters."""
    return isinstance(value, Integral) and not isinstance(value, bool) and value > 0


def _initialisation_states(random_state, n_init: int) -> list:
    """The torch seeding of each of ``n_init`` initialisations: an int gives itself, then ints
    derived from it; an instance or None is drawn from anew by each."""
    if not isinstance(random_state, Integral):
        return [random_state] * n_init
    derived = np.random.SeedSequence(int(random_state)).generate_state(n_init - 1)
    return [random_state, *(int(seed) for seed in derived)]


def _check_targets(estimator, y) -> np.ndarray:
    """``y`` as a 1-D array of class labels, or a ValueError (None, empty, NaN, continuous,
    multi-output, mixed label types)."""
    if y is None:
        raise ValueError(
            f"{type(estimator).__name__} requires y to be passed, but the target y is None"
        )
    y = column_or_1d(check_array(y, ensure_2d=False, dtype=None, input_name="y"), warn=True)
    try:
        check_classification_targets(y)
    except TypeError as exc:  # labels that cannot be sorted, such as "SF1" beside None
        raise ValueError(f"class labels must be of one sortable type: {exc}") from exc
    return y


def _encoded_accuracy(net, X, y) -> float:
    """Accuracy of ``net`` on skorch's validation data, whose targets ``y`` are encoded."""
    return accuracy_score(y, NeuralNetClassifier.predict_proba(net, X).argmax(axis=1))


class EpochLog(Callback):
    """One plain line per epoch (with ``verbose``): losses, scores, its time, the time left.

    Replaces skorch's coloured table, so that piped output and logs carry no escape codes.
    """

    def on_epoch_end(self, net, **kwargs):
        if not net.verbose:
            return
        history = net.history
        epoch, total = history[-1, "epoch"], net.max_epochs
        scores = [f"{key} {history[-1, key]:.4f}" for key in
                  ("train_loss", "valid_loss", "valid_acc") if key in history[-1]]
        seconds = history[-1, "dur"]
        left = (total - epoch) * float(np.mean(history[:, "dur"]))
        ending = f"about {left:.0f} s left" if epoch < total else "done"
        print(f"  epoch {epoch}/{total}: {', '.join(scores)} ({seconds:.1f} s; {ending})",
              flush=True)


def _encoded_accuracy_scoring() -> EpochScoring:
    return EpochScoring(_encoded_accuracy, name="valid_acc", lower_is_better=False)


@contextmanager
def _seeded_torch(random_state, device):
    """Run the block with torch's generators seeded from ``random_state``, then restore them.

    ``None`` leaves torch's global generators as they are. Only the generators of the
    CPU and, for a CUDA ``device``, of the GPUs are saved and restored.
    """
    if random_state is None:
        yield
        return
    seed = check_random_state(random_state).randint(np.iinfo(np.int32).max)
    cuda = device is not None and torch.device(device).type == "cuda"
    with torch.random.fork_rng(devices=list(range(torch.cuda.device_count())) if cuda else []):
        torch.manual_seed(seed)
        yield
