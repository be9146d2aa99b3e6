"""Dataset presets: the paper's label sets, two samplings and three scales.

A :class:`Preset` says which labels a dataset holds, how a run of each label gets its per-joint
fault types and which accelerometer channels are kept. A :class:`Sampling` says at what rate the
windows are taken, how long they are, their stride and the longest run simulated for them. A
scale (``tiny``, ``small``, ``paper``) says how many windows of each label go to training and to
testing.

Presets (paper Tables 3 and 6):

===========  =======================================  ========================  ==========
preset       labels                                   fault types               channels
===========  =======================================  ========================  ==========
``sf``       Norm, SF1-SF6                            JF1-JF5 drawn per joint   acc[1..6]
``mf``       Norm, MF1-MF6                            JF1-JF5 drawn per joint   acc[1..6]
``all``      Norm, SF1-SF6, MF1-MF6 (all of Table 3)  JF1-JF5 drawn per joint   acc[1..6]
``jf-sf``    JF0-JF5 at joint 2                       the label                 acc[2]
``jf-mf``    JF0-JF5 at joint 2, joint 3 faulty       the label; JF1-JF5 at 3   acc[2]
===========  =======================================  ========================  ==========

Scales, (train, test) windows per label: ``tiny`` (2, 1); ``small`` (100, 20) for stage 1 and
(50, 20) for stage 2; ``paper`` (1000, 200) and (500, 100), the paper's sizes per motion. A run
is the unit of independence (its windows overlap and share its defect width, noise level and
seed), so each label's windows of a split are spread evenly over at least ``RUNS_PER_LABEL``
runs (train, test): ``tiny`` (2, 1), ``small`` (20, 20), ``paper`` (100, 20), more where a run
cannot hold them (a run holds at most ``max_run_s`` of signal, one window at least); each run is
simulated just long enough for its windows. ``small`` thus tests on 20 runs of one window per
label and trains on 20 runs of five.

Channels: each preset's accelerometers, then (``angles=True`` in ``make_dataset``, the
default) the same joints' angles ``q[j]``, what the encoders give (:mod:`gluondiag.channels`).

Samplings:

- ``physical``: 10 kHz, windows of 10 000 samples (1 s), stride 2 500 (0.25 s), runs of up to
  10.75 s (40 windows, about one cycle). The bearing impacts ring in the kHz band, so the
  windows keep it. One second holds several impacts of a defect whenever its joint turns at
  10 deg/s or faster (BPFO = 3.58 N|q̇|/2π: 5 impacts a second at the gear ratio N = 50 of
  joint 6, 10 at the N = 100 of joints 1-3), which is most of a move. A joint that holds still
  makes no impacts, so a window taken while the faulty joint rests looks healthy; every joint
  of motions 1 and 2 moves within the first 5 s of the cycle (``tiny`` runs, 1-1.25 s, see
  only the joints that move first).
- ``cycle``: 10 kHz, windows of 100 000 samples (one 10 s cycle), stride 10 000 (1 s), runs
  of up to three cycles (21 windows): the resonance band and every joint's moves in each
  window, at 2.4 MB per six-channel window (ten times ``physical``).
- ``paper``: the paper's 100 Hz point sampling (its simulator wrote every 0.01 s, with no
  anti-alias filter), windows of 1000 points (one 10 s cycle), stride 100 points (1 s), runs of
  up to three cycles (21 windows). The FMU is run at 2 kHz output with its sensor noise drawn
  at 100 Hz and every 20th sample is kept: these samples are the FMU's 100 Hz output (equal to
  ~1e-12 relative), made about 4 times faster (see ``SAMPLINGS``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import labels
from .windows import check_samples

SCALES = ("tiny", "small", "paper")
SPLITS = ("train", "test")
MIXED_SPLIT = "train+test"
"""The split of a run whose windows go to both splits (the ``paper`` protocol)."""

# (train, test) windows per label. Paper scale is the paper's: 1000 + 200 windows per label and
# motion for stage 1, 500 + 100 for stage 2; small trains on a tenth; tiny only exercises the code.
STAGE1_WINDOWS = {"tiny": (2, 1), "small": (100, 20), "paper": (1000, 200)}
STAGE2_WINDOWS = {"tiny": (2, 1), "small": (50, 20), "paper": (500, 100)}
# (train, test) runs per label at least: scores rest on runs, not on overlapping windows.
RUNS_PER_LABEL = {"tiny": (2, 1), "small": (20, 20), "paper": (100, 20)}


@dataclass(frozen=True)
class Preset:
    """A label set, how each label's runs draw their faults, and the channels kept.

    Parameters
    ----------
    name : str
    description : str
    labels : tuple of str
        Stage-1 names of Table 3 (``fault_joint`` None) or fault types ``JF0``-``JF5``.
    channels : tuple of int
        Joints (1-based) whose accelerometers (and angles, see ``layout``) make the window's
        channels.
    windows : dict
        Scale name -> (train, test) windows per label.
    fault_joint : int or None
        Stage 2: the joint (1-based) whose fault type the label names. Stage 1 (None): the
        label names the faulty joints, each of which draws its type from JF1-JF5.
    companion_joints : tuple of int
        Stage 2: joints that are faulty in every run, each with a type drawn from JF1-JF5.
    """

    name: str
    description: str
    labels: tuple[str, ...]
    channels: tuple[int, ...]
    windows: dict = field(repr=False)
    fault_joint: int | None = None
    companion_joints: tuple[int, ...] = ()

    @property
    def stage(self) -> int:
        return 1 if self.fault_joint is None else 2

    def select_labels(self, names=None) -> tuple[str, ...]:
        """The labels named in ``names`` (case-insensitive), in preset order; all if None."""
        if names is None:
            return self.labels
        if isinstance(names, str):
            names = [names]
        known = {label.upper(): label for label in self.labels}
        chosen = set()
        for name in names:
            key = str(name).strip().upper()
            if key not in known:
                raise ValueError(
                    f"unknown label {name!r} for preset {self.name!r}; use some of {self.labels}"
                )
            chosen.add(known[key])
        if not chosen:
            raise ValueError("labels must name at least one label")
        return tuple(label for label in self.labels if label in chosen)

    def windows_per_label(self, scale: str) -> tuple[int, int]:
        """(train, test) windows per label at ``scale``."""
        if scale not in self.windows:
            raise ValueError(f"unknown scale {scale!r}; use one of {SCALES}")
        return self.windows[scale]

    def runs_per_label(self, scale: str) -> tuple[int, int]:
        """(train, test) runs per label at ``scale``, at least (``RUNS_PER_LABEL``)."""
        self.windows_per_label(scale)
        return RUNS_PER_LABEL[scale]

    def layout(self, angles: bool = True) -> tuple[str, ...]:
        """Channel names of the windows: the accelerometers, then (``angles``) the angles."""
        kinds = ("acc", "q") if angles else ("acc",)
        return tuple(f"{kind}[{joint}]" for kind in kinds for joint in self.channels)

    def fault_vector(self, label: str, rng: np.random.Generator,
                     types=None) -> np.ndarray:
        """Fault codes (6,) of one run of ``label``; the types the label does not name are
        drawn from ``rng``: uniformly from JF1-JF5, or from the codes ``types``."""
        drawn = (rng.integers(1, labels.N_FAULT_TYPES, size=labels.N_JOINTS) if types is None
                 else rng.choice(np.asarray(types, dtype=int), size=labels.N_JOINTS))
        if self.fault_joint is None:
            return np.where(labels.label_to_mask(label), drawn, 0)
        faults = np.zeros(labels.N_JOINTS, dtype=int)
        companions = np.asarray(self.companion_joints, dtype=int) - 1
        faults[companions] = drawn[companions]
        faults[self.fault_joint - 1] = labels.fault_code(label)
        return faults



def fault_type_codes(names) -> list[int]:
    """The distinct codes 1-6, sorted, of fault-type names or codes (``"IF"``, ``"JF6"``, 3):
    the types to draw for faulty joints; a ValueError for none, a healthy or an unknown one.

    Examples
    --------
    >>> fault_type_codes(["BF", "if", 1])
    [1, 6]
    """
    codes = [int(labels.fault_code(str(name))) for name in names]
    if not codes or 0 in codes:
        raise ValueError(f"fault_types must name faults (JF1-JF{labels.N_PLANT_FAULT_TYPES - 1}), "
                         f"got {list(names)}")
    return sorted(set(codes))

_ALL_JOINTS = tuple(range(1, labels.N_JOINTS + 1))

PRESETS: dict[str, Preset] = {
    preset.name: preset
    for preset in (
        Preset("sf", "stage 1, single faults: Norm and SF1-SF6 (Table 3), all six channels",
               labels.SF_LABELS, _ALL_JOINTS, STAGE1_WINDOWS),
        Preset("mf", "stage 1, multiple faults: Norm and MF1-MF6 (Table 3), all six channels",
               labels.MF_LABELS, _ALL_JOINTS, STAGE1_WINDOWS),
        Preset("all", "stage 1, single and multiple faults: every label of Table 3, all six "
               "channels", labels.ALL_LABELS, _ALL_JOINTS, STAGE1_WINDOWS),
        Preset("jf-sf", "stage 2, joint 2 alone faulty: JF0-JF5 (Table 6), channel of joint 2",
               labels.FAULT_LABELS, (2,), STAGE2_WINDOWS, fault_joint=2),
        Preset("jf-mf", "stage 2, JF0-JF5 at joint 2 with joint 3 faulty too (JF1-JF5), "
               "channel of joint 2", labels.FAULT_LABELS, (2,), STAGE2_WINDOWS,
               fault_joint=2, companion_joints=(3,)),
    )
}


@dataclass(frozen=True)
class Sampling:
    """How windows are cut from a run.

    Parameters
    ----------
    name : str
    fs : float
        Rate of the windows [Hz].
    window : int
        Window length [samples].
    stride : int
        Start-to-start distance of consecutive windows of a run [samples] (overlap sampling
        when smaller than ``window``).
    max_run_s : float
        Longest simulated run [s]; a label needs more runs when its windows do not fit in one.
    simulation_fs : float
        Output rate of the FMU [Hz], a multiple of ``fs``; every ``simulation_fs / fs``-th
        sample is kept (point sampling). The sensor noise is drawn at ``fs``.
    """

    name: str
    fs: float
    window: int
    stride: int
    max_run_s: float
    simulation_fs: float

    def __post_init__(self):
        for what in ("fs", "max_run_s", "simulation_fs"):
            value = getattr(self, what)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{what} must be positive, got {value}")
        for what in ("window", "stride"):
            check_samples(what, getattr(self, what))
        ratio = self.simulation_fs / self.fs
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(
                f"simulation_fs ({self.simulation_fs:g} Hz) must be a multiple of fs "
                f"({self.fs:g} Hz)"
            )
        if self.window > self.max_run_samples:
            raise ValueError(
                f"a window of {self.window} samples ({self.window / self.fs:g} s) is longer than "
                f"the longest run, {self.max_run_samples} samples ({self.max_run_s:g} s)"
            )

    @property
    def window_s(self) -> float:
        """Length of a window [s]."""
        return self.window / self.fs

    @property
    def decimation(self) -> int:
        """Simulated samples per kept sample."""
        return int(round(self.simulation_fs / self.fs))

    @property
    def max_run_samples(self) -> int:
        """Samples of the longest run (both ends included)."""
        return math.floor(self.max_run_s * self.fs + 1e-9) + 1

    def simulation_settings(self) -> dict:
        """``Scenario`` fields that simulate for this sampling: the FMU's output rate, and the
        sensor noise drawn at the kept rate; ``Scenario(..., **sampling.simulation_settings())``."""
        return {"fs": self.simulation_fs, "parameters": {"sensors.noise_rate": self.fs}}

    def as_dict(self) -> dict:
        return {"name": self.name, "fs": self.fs, "window": self.window, "stride": self.stride,
                "max_run_s": self.max_run_s, "simulation_fs": self.simulation_fs}


SAMPLINGS: dict[str, Sampling] = {
    "physical": Sampling("physical", fs=10_000.0, window=10_000, stride=2_500, max_run_s=10.75,
                         simulation_fs=10_000.0),
    # A whole motion cycle at the full rate: every joint moves in every window.
    "cycle": Sampling("cycle", fs=10_000.0, window=100_000, stride=10_000, max_run_s=29.99,
                      simulation_fs=10_000.0),
    # The FMU recomputes a matrix exponential at every misaligned fast step; at output
    # intervals far above its 20 us step that happens every slow step after t of about 8 s,
    # which makes 100 Hz output of 10 s runs four times slower than 2 kHz output.
    "paper": Sampling("paper", fs=100.0, window=1_000, stride=100, max_run_s=29.99,
                      simulation_fs=2_000.0),
}


def get_preset(name: str) -> Preset:
    """The preset called ``name`` (see ``PRESETS``)."""
    if name not in PRESETS:
        raise ValueError(f"unknown preset {name!r}; use one of {tuple(PRESETS)}")
    return PRESETS[name]


def get_sampling(name: str, window: int | None = None, stride: int | None = None,
                 max_run_s: float | None = None) -> Sampling:
    """The sampling called ``name`` (see ``SAMPLINGS``), with its window, stride or run length
    replaced where given."""
    if name not in SAMPLINGS:
        raise ValueError(f"unknown sampling {name!r}; use one of {tuple(SAMPLINGS)}")
    base = SAMPLINGS[name]
    return Sampling(
        base.name, base.fs,
        window=base.window if window is None else window,
        stride=base.stride if stride is None else stride,
        max_run_s=base.max_run_s if max_run_s is None else float(max_run_s),
        simulation_fs=base.simulation_fs,
    )
