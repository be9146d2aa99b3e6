"""The models the experiments compare, by name, at a training budget.

Stage 1 (which joints are faulty; windows of all six channels): the paper's LSTM and simple
RNN, its shallow baselines BPNN, SVM and NBC on wavelet-packet energies, and our band-energy
profile (``make_baseline("profile")``). Stage 2 (the
fault type of one joint; windows of its channel): the paper's DCNN on CWT scalograms, its
two-layer 1-D CNN, the same shallow baselines, and the envelope-spectrum baseline it did not
try. In both stages the ``Memoriser`` learns nothing but training samples: its score is what
overlapping windows alone buy (:mod:`~gluondiag.leakage`). The recurrent nets
and the 1-D CNN read the envelope front end of :func:`~gluondiag.pipeline.make_locator` (see
there); the paper fed them normalised raw samples.

Budgets: ``tiny`` (2 epochs, to exercise the code), ``small`` (the nets' small defaults:
32 recurrent units, a compact DenseNet, 10 epochs) and ``paper`` (the paper's settings,
Tables 4 and 7: 500 LSTM units, 20 epochs, batch 50; DCNN 15 epochs, batch 20, Adam;
with ``PAPER_BUDGET_ADDITIONS``: an LSTM warm-up and the better of two LSTM
initialisations, a larger compact DenseNet in place of the paper's DenseNet121, and its
BatchNorm statistics recomputed).

Windows that carry the joint angles (a ``channels`` layout with ``q[j]``): the catalogue's
models read only their accelerometers, as the paper's did; :func:`make_diagnoser` picks the
per-joint order-tracking diagnoser for them.
"""

from __future__ import annotations

from sklearn.pipeline import Pipeline

from . import channels as layouts
from .bearing import RESONANCE_BAND_HZ
from .features import SelectChannels
from .pipeline import impact_band, make_baseline, make_locator, make_typer
from .pipeline.evidence import DEFAULT_FALSE_ALARM_RATE

BUDGETS = ("tiny", "small", "paper")
MEMORISER = "Memoriser"
"""The leakage probe (:class:`~gluondiag.leakage.SampleMemoriser`), in both stages."""
STAGE1_MODELS = ("LSTM", "RNN", "BPNN", "SVM", "NBC", "Profile", MEMORISER)
STAGE2_MODELS = ("DCNN", "CNN", "BPNN", "SVM", "NBC", "Envelope", MEMORISER)
_TINY_EPOCHS = 2
JOINT = "Joint"
"""Name of the per-joint order-tracking diagnoser (:class:`~gluondiag.pipeline.JointDiagnoser`)."""
PAPER_PAIR = {"locator": "LSTM", "typer": "DCNN"}
# What the paper budget adds to the paper's settings (Tables 4 and 7), measured under its
# protocol at the small scale (2026-12-17, 2 cores):
# - the LSTM warms its learning rate up over its first five of 20 epochs. At lr 0.01 from
#   the first batch a 500-unit LSTM left the useful range in its first epoch in 3 of 6 fits
#   on mf (both motions, seeds 0-2): training loss at or above ln 7 throughout, chance on
#   the test split (0.29-0.36). Warmed up over two epochs those three scored 0.971, 0.993
#   and 0.636 (the last with loss spikes after the warm-up), over five the last 0.986;
# - and it trains from two initialisations (``n_init``), keeping the one with the lower
#   loss on its validation split (the paper's 0.1). Warmed up, single fits still drew
#   blanks: 5 of 20 (sf and mf, both motions, seeds 0-2 and their second initialisations;
#   2026-12-18) scored 0.314-0.929, a fit that had begun to learn thrown back as the rate
#   rose. Their validation losses (0.18-1.53, the others' 0.0003-0.13) gave each away: of
#   the ten pairs, the kept fit scored 0.986-1.000 in all ten;
# - the DCNN is a larger compact DenseNet (three blocks of four layers, growth 12: 31 s a
#   fit here, where the paper's DenseNet121, Table 8's, takes 165 s) whose BatchNorm
#   statistics are recomputed after training. The small typer's net (blocks of two, growth 8) still lost
#   0.4 of training loss at its 15th epoch and scored 0.625-0.975 on jf-sf (6 of 10 fits,
#   both motions, seeds 0-4, below 0.95); the larger one with PyTorch's running statistics
#   0.583-1.000 (7 of 20 fits on jf-sf and jf-mf below 0.95), with recomputed ones
#   0.958-1.000 in all 20.
PAPER_BUDGET_ADDITIONS = {
    "LSTMClassifier": {"warmup_epochs": 5, "n_init": 2},
    "DCNNClassifier": {"module__growth_rate": 12, "module__block_layers": (4, 4, 4),
                       "batchnorm_statistics": "precise"},
}
"""What the paper budget adds to a net's paper settings, by the net's class name in
:mod:`gluondiag.nets` (by name, so that the catalogue imports torch only for a net)."""
PHYSICS_PAIR = {"locator": "Profile", "typer": "Envelope"}
SEQUENCE_STEPS = 1000  # the recurrent nets read the envelope decimated to about this many steps
# At 100 Hz the envelope of the aliased band changes over tenths of a second: a 10 s window's
# envelope is decimated to about this many steps: ten times fewer recurrent steps, from which
# the paper's 500-unit LSTM learns its fixed-condition task (`benchmarks/bench_paper_lstm.py`,
# sf, motion 1, 2026-12-18: 1.000 on a random split by window, 1.000 on a time block, 0.986 on
# new runs at the paper budget; 1.000, 0.943, 0.993 with the paper's settings alone; WPT + SVM
# 1.000, 1.000, 0.964), where from 1000 standardised raw steps an LSTM of 64 units did not
# (0.21 on the random split, training 0.80; an earlier session, 2-core Xeon).
ALIASED_SEQUENCE_STEPS = 100


def __getattr__(name: str):
    if name == "PAPER_SETTINGS_ALONE":   # reads the LSTM's defaults: torch, only when asked
        return paper_settings_alone()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def paper_settings_alone() -> dict:
    """``set_params`` of the paper budget's LSTM that take it back to the paper's settings
    alone: the defaults of what ``PAPER_BUDGET_ADDITIONS`` adds (no warm-up, one
    initialisation). Also as ``PAPER_SETTINGS_ALONE``."""
    from .nets import LSTMClassifier

    defaults = LSTMClassifier().get_params()
    return {f"lstm__{name}": defaults[name] for name in PAPER_BUDGET_ADDITIONS["LSTMClassifier"]}


def _net_settings(net_class, budget: str, seed: int) -> dict:
    if budget == "paper":
        return {**net_class._paper_settings,
                **PAPER_BUDGET_ADDITIONS.get(net_class.__name__, {}), "random_state": seed}
    settings = {"random_state": seed}
    if budget == "tiny":
        settings["max_epochs"] = _TINY_EPOCHS
    return settings


def _sequence_net(net_class, step: str, fs: float, n_steps, budget: str, seed: int) -> Pipeline:
    """Envelope front end and scaling of :func:`make_locator`, then ``net_class``; a long
    window's envelope is decimated to about ``SEQUENCE_STEPS`` steps (``ALIASED_SEQUENCE_STEPS``
    at rates that alias the resonance band)."""
    locator = make_locator(fs=fs)
    envelope = locator.named_steps["envelope"]
    if n_steps is not None:
        steps = SEQUENCE_STEPS if envelope.decimate > 1 else ALIASED_SEQUENCE_STEPS
        envelope.set_params(decimate=max(1, n_steps // steps))
    steps = locator.steps[:-1] + [(step, net_class(**_net_settings(net_class, budget, seed)))]
    return Pipeline(steps)


def _prefixed(step: str, settings: dict) -> dict:
    return {f"{step}__{name}": value for name, value in settings.items()}


def _baseline(name: str, fs: float, seed: int) -> Pipeline:
    if name == MEMORISER:
        from .leakage import SampleMemoriser

        return Pipeline([("memoriser", SampleMemoriser())])
    if name in ("Envelope", "Profile"):
        return make_baseline(name.lower(), features__band=impact_band(fs), features__fs=fs)
    params = {"classifier__random_state": seed} if name in ("BPNN", "SVM") else {}
    return make_baseline(name.lower(), **params)


def make_model(stage: int, name: str, *, fs: float, n_steps: int | None = None,
               budget: str = "small", seed: int = 0, channels=None):
    """An unfitted classifier of windows for ``stage`` called ``name``.

    Parameters
    ----------
    stage : {1, 2}
        1: windows (n, n_steps, 6) → stage-1 labels (``Norm``, ``SF1``...); 2: windows
        (n, n_steps, 1) of one joint → fault labels (``JF0``-``JF5``).
    name : str
        One of ``STAGE1_MODELS`` or ``STAGE2_MODELS``.
    fs : float
        Sampling rate of the windows [Hz].
    n_steps : int or None, default=None
        Window length [samples]; sets the envelope decimation of the sequence nets.
    budget : {"tiny", "small", "paper"}, default="small"
        Training budget of the nets (ignored by the shallow baselines).
    seed : int, default=0
        Seed of the nets' initialisation and shuffling, and of SVM and BPNN.
    channels : sequence of str or None, default=None
        The windows' layout; where it holds more than accelerometers, a first step
        ``accelerometers`` (:class:`~gluondiag.features.SelectChannels`) keeps only those.

    Returns
    -------
    estimator : sklearn.pipeline.Pipeline
        ``fit(X, y)`` with string labels, ``predict``, ``score``.
    """
    names = {1: STAGE1_MODELS, 2: STAGE2_MODELS}.get(stage)
    if names is None:
        raise ValueError(f"stage must be 1 or 2, got {stage!r}")
    if name not in names:
        raise ValueError(f"unknown stage-{stage} model {name!r}; use one of {names}")
    if budget not in BUDGETS:
        raise ValueError(f"unknown budget {budget!r}; use one of {BUDGETS}")
    model = _model(name, fs, n_steps, budget, seed)
    layout = None if channels is None else layouts.check_layout(channels)
    accelerometers = [c for c in (layout or ()) if c.startswith("acc[")]
    if layout is None or len(accelerometers) == len(layout):
        return model
    keep = SelectChannels([layout.index(c) for c in accelerometers])
    return Pipeline([("accelerometers", keep), *model.steps])


def _model(name: str, fs: float, n_steps, budget: str, seed: int) -> Pipeline:
    if name in ("LSTM", "RNN", "CNN", "DCNN"):
        from . import nets   # torch, imported only for a net

    if name == "LSTM":
        return _sequence_net(nets.LSTMClassifier, "lstm", fs, n_steps, budget, seed)
    if name == "RNN":
        return _sequence_net(nets.RNNClassifier, "rnn", fs, n_steps, budget, seed)
    if name == "CNN":
        return _sequence_net(nets.CNN1DClassifier, "cnn", fs, n_steps, budget, seed)
    if name == "DCNN":
        return make_typer(fs=fs, **_prefixed("dcnn", _net_settings(nets.DCNNClassifier, budget,
                                                                   seed)))
    return _baseline(name, fs, seed)


def make_two_stage(*, fs: float, n_steps: int | None = None, budget: str = "small",
                   seed: int = 0, mode: str = "paper", locator: str = PAPER_PAIR["locator"],
                   typer: str = PAPER_PAIR["typer"], channels=None):
    """A :class:`~gluondiag.pipeline.TwoStageDiagnoser` of two catalogue models at ``budget``.

    The default is the paper's pair (LSTM, then DCNN on scalograms); ``PHYSICS_PAIR``
    (band-energy profile, then envelope spectrum) reads whole-cycle 10 kHz windows without the
    angles (see ``gluondiag reproduce``). With a ``channels`` layout both stages read its
    accelerometers.
    """
    from .pipeline import TwoStageDiagnoser

    return TwoStageDiagnoser(
        locator=make_model(1, locator, fs=fs, n_steps=n_steps, budget=budget, seed=seed),
        typer=make_model(2, typer, fs=fs, n_steps=n_steps, budget=budget, seed=seed),
        mode=mode, fs=fs, channels=channels,
    )


def reads_angles(fs: float, channels) -> bool:
    """Whether windows of this rate and layout suit the per-joint order-tracking diagnoser:
    they carry every joint angle and resolve the resonance band (10 kHz, not 100 Hz)."""
    return channels is not None and layouts.has_angles(channels) and \
        RESONANCE_BAND_HZ[1] < fs / 2


def make_diagnoser(*, fs: float, channels=None, false_alarm_rate: float = DEFAULT_FALSE_ALARM_RATE,
                   **two_stage):
    """The default per-joint diagnoser of windows of rate ``fs`` in layout ``channels``.

    Windows that carry the joint angles at a rate that resolves the resonance band: the
    order-tracking :class:`~gluondiag.pipeline.JointDiagnoser` at ``false_alarm_rate``.
    Others: the paper's pair, :func:`make_two_stage` (``two_stage`` are its arguments).
    """
    if reads_angles(fs, channels):
        from .pipeline import JointDiagnoser

        return JointDiagnoser(fs=fs, channels=tuple(channels), false_alarm_rate=false_alarm_rate)
    return make_two_stage(fs=fs, channels=channels, **two_stage)
