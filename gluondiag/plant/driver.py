"""Run the FMU through fmpy: ``simulate(Scenario(...)) -> Signals``.

The FMU is instantiated with fmpy's ``FMU2Slave``; parameters go through the FMI API, and the
samples are taken by the FMU's block-stepping entry point ``gluondiag_do_steps`` in one call
(the standard ``fmi2DoStep`` path costs a Python round trip per sample). User motions are
handed over as a table (``gluondiag_set_table``), so they run as fast as the embedded ones.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import tempfile
import warnings
from dataclasses import dataclass, field, fields
from functools import lru_cache
from pathlib import Path

import numpy as np

from .. import labels
from ..labels import N_JOINTS
from ..bearing import DEFAULT_DEFECT_WIDTH_M
from ..robot import GLUON_6L3, Trajectory, actuator_torque
from ..robot.compiled import cache_dir
from ..robot.motions import MOTIONS, Motion
from .build import default_paths
from .codegen import DEFAULT_FAST_STEP_S

OUTPUT_GROUPS = ("acc", "q", "qd", "tau_motor")
SIMULATE_BLOCK = 1000  # samples taken per call of the FMU by simulate
TABLE_RATE_HZ = 1000.0  # rate of the motion table a Motion is handed over as (as the embedded ones)


@dataclass(frozen=True)
class Scenario:
    """One simulated run.

    Parameters
    ----------
    motion : int, Motion or Trajectory
        1 or 2 (the embedded 10 s cycles, repeated), a program ``Motion`` (e.g.
        ``gluondiag.robot.random_program(seed)``; a cyclic one repeats) or your own
        ``Trajectory`` (a periodic one repeats, another holds its last pose); feed-forward
        torques are computed for it by CasADi inverse dynamics.
    duration : float, optional
        Simulated time [s]; default: ``cycles`` periods of the motion.
    cycles : int
        Cycles of the motion when ``duration`` is not given.
    speed_override : float
        The controller's speed override in (0, 1]: the motion played at this share of its
        programmed speed (its cycle takes 1 / ``speed_override`` times as long).
    payload_kg : float
        Mass [kg] carried at the tool centre (``GLUON_6L3.tool_centre``; rated
        ``GLUON_6L3.rated_payload``), the FMU's ``payload``: it loads the arm and the motor
        bearings, and the feed-forward torques carry it (the controller knows its payload).
    faults : sequence of 6 ints or str
        Fault type per joint (0 Norm, 1 IF, 2 OF-Z, 3 OF-Y, 4 IF+OF, 5 OF+OF), or a spec such as
        ``"3=IF"`` or ``"2=OFY,3=JF1"``.
    defect_width : float or sequence of 6 floats
        Defect width [m] per joint.
    fault_onset : float or sequence of 6 floats
        Time [s] from which each joint's defect is present (its impacts begin); 0: from the
        start. A joint is healthy before its onset whatever its fault type.
    noise_std : float
        Accelerometer noise [m/s²] (rms).
    seed : int
        Seed of slip, impact amplitudes, background vibration and noise, 0 to 2**17 - 1.
    cycle_start : float
        Time [s] into the motion's cycle, as played, at which the run begins (a cyclic Motion
        or an embedded motion): a window from the middle of a program, as a monitor samples it.
    fs : float
        Output rate [Hz]. Rates whose interval is a multiple of half the FMU's fast step
        (10 µs: 100 Hz, 1 kHz, 10 kHz, 20 kHz, 50 kHz ...) run at full speed; others need a
        partial step per sample and are much slower (a warning says so).
    parameters : dict
        Further FMU parameters by name, e.g. ``{"housings.zeta": 0.05}``.
    """

    motion: int | Motion | Trajectory = 1
    duration: float | None = None
    cycles: int = 1
    speed_override: float = 1.0
    payload_kg: float = 0.0
    faults: tuple | str = (0,) * N_JOINTS
    defect_width: float | tuple = DEFAULT_DEFECT_WIDTH_M
    fault_onset: float | tuple = 0.0
    noise_std: float = 0.02
    seed: int = 0
    cycle_start: float = 0.0
    fs: float = 10_000.0
    parameters: dict = field(default_factory=dict)

    def fault_vector(self) -> np.ndarray:
        if isinstance(self.faults, str):
            return labels.parse_fault_spec(self.faults)
        faults = np.asarray(self.faults)
        if faults.shape != (N_JOINTS,):
            raise ValueError(f"faults must have {N_JOINTS} entries, got shape {faults.shape}")
        labels.faults_to_mask(faults)  # checks every code is a fault type 0-5
        return faults.astype(int)

    def widths(self) -> np.ndarray:
        widths = _per_joint(self.defect_width, "defect_width")
        if not np.all(np.isfinite(widths)) or np.any(widths < 0):
            raise ValueError(f"defect widths must be finite and >= 0 m, got {widths}")
        return widths

    def onsets(self) -> np.ndarray:
        onsets = _per_joint(self.fault_onset, "fault_onset")
        if not np.all(np.isfinite(onsets)) or np.any(onsets < 0):
            raise ValueError(f"fault onsets must be finite and >= 0 s, got {onsets}")
        return onsets

    def program(self) -> Motion | Trajectory | int:
        """What the plant plays: the embedded motion's id (at full speed without a payload,
        whose tables the FMU holds), or the Motion or Trajectory at the speed override."""
        motion = self.motion
        if isinstance(motion, Trajectory) and self.cycle_start:
            raise ValueError("cycle_start needs a Motion: a Trajectory begins at its first sample")
        if isinstance(motion, (Motion, Trajectory)):
            return motion.at_speed(self.speed_override)
        if isinstance(motion, bool) or not isinstance(motion, (int, np.integer)):
            raise ValueError(f"unknown motion {motion!r}: use 1, 2, a Motion or a Trajectory")
        if self.speed_override == 1.0 and self.payload_kg == 0.0 and not self.cycle_start:
            return int(motion)  # the FMU checks its motion parameter itself
        return self._embedded(motion).at_speed(self.speed_override)

    def period(self) -> float:
        """Length [s] of one cycle as played (at the speed override)."""
        program = self.program()
        if isinstance(program, Trajectory):
            return program.duration
        return (program if isinstance(program, Motion) else self._embedded(program)).period

    @staticmethod
    def _embedded(motion: int) -> Motion:
        if motion not in MOTIONS:
            raise ValueError(f"unknown motion {motion!r}: use 1, 2, a Motion or a Trajectory")
        return MOTIONS[motion]

    def total_duration(self) -> float:
        duration = self.duration if self.duration is not None else self.cycles * self.period()
        if not np.isfinite(duration) or duration <= 0:
            raise ValueError(f"duration must be positive, got {duration}")
        return float(duration)


def _per_joint(value, name: str) -> np.ndarray:
    """A scalar or 6 values as a (6,) float array."""
    try:
        return np.broadcast_to(np.asarray(value, dtype=float), (N_JOINTS,))
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number or {N_JOINTS} numbers, got {value!r}") from None


@dataclass(frozen=True)
class Signals:
    """A simulated run: t (n,) [s]; acc [m/s²], q [rad], qd [rad/s], tau_motor [N·m], each (n, 6)."""

    t: np.ndarray
    acc: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    tau_motor: np.ndarray
    fs: float
    meta: dict


@lru_cache(maxsize=4)
def _unzipped(fmu_path: str, digest: str) -> str:
    """The FMU extracted once per content into the gluondiag cache, shared by all processes."""
    from fmpy import extract

    target = cache_dir() / "fmu" / digest[:20]
    if not (target / "modelDescription.xml").exists():
        target.parent.mkdir(parents=True, exist_ok=True)
        staging = tempfile.mkdtemp(dir=target.parent, prefix=".extract_")
        extract(fmu_path, unzipdir=staging)
        try:
            os.rename(staging, target)  # atomic; another process may have won the race
        except OSError:
            shutil.rmtree(staging, ignore_errors=True)
    return str(target)


def _file_digest(path: Path) -> str:
    stat = os.stat(path)
    return _digest_of(str(Path(path).resolve()), stat.st_mtime_ns, stat.st_size)


@lru_cache(maxsize=16)
def _digest_of(path: str, mtime_ns: int, size: int) -> str:
    """SHA-256 of a file, read again whenever its time stamp or size changes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


@lru_cache(maxsize=4)
def _description(unzipdir: str):
    from fmpy import read_model_description

    return read_model_description(unzipdir)


def parameter_range(name: str, fmu_path: Path | None = None) -> tuple[float, float]:
    """The interval the FMU's model description declares for parameter ``name`` (from the
    Modelica source's ``min``/``max``; -inf/inf where it declares none).

    >>> parameter_range("payload")
    (0.0, 5.0)
    """
    variable = _declared(name, fmu_path)
    bound = (lambda value, default: default if value is None else float(value))
    return bound(variable.min, -np.inf), bound(variable.max, np.inf)


def parameter_start(name: str, fmu_path: Path | None = None) -> float:
    """The value parameter ``name`` takes unless a scenario sets it (its declared start).

    >>> parameter_start("housings.zeta")
    0.03
    """
    return float(_declared(name, fmu_path).start)


def _declared(name: str, fmu_path: Path | None):
    """The model description's variable of parameter ``name``."""
    fmu_path = Path(fmu_path or default_paths()[2])
    description = _description(_unzipped(str(fmu_path), _file_digest(fmu_path)))
    for variable in description.modelVariables:
        if variable.name == name and variable.causality == "parameter":
            return variable
    raise ValueError(f"the FMU has no parameter {name!r}")


def _as_trajectory(program: Motion | Trajectory, start: float = 0.0) -> Trajectory:
    """A program as the table the FMU reads: a Motion sampled over one period from ``start``
    [s] at close to ``TABLE_RATE_HZ``, a whole number of steps per period (so that a cyclic
    one wraps)."""
    if isinstance(program, Trajectory):
        return program
    steps = max(2, round(program.period * TABLE_RATE_HZ))
    return program.sample(fs=steps / program.period, start=start)


def _trajectory_table(trajectory: Trajectory, payload_kg: float = 0.0) -> tuple[np.ndarray, float]:
    tau = actuator_torque(trajectory.q, trajectory.qd, trajectory.qdd, payload_kg=payload_kg)
    table = np.ascontiguousarray(np.hstack([trajectory.q, trajectory.qd, trajectory.qdd, tau]))
    return table, 1.0 / trajectory.fs


class FMUError(RuntimeError):
    """The FMU refused a call; the message carries its logged reason."""


class Cosimulation:
    """One initialised FMU instance of a scenario, advanced block by block.

    ``simulate`` runs a whole scenario in one block; a live consumer (``gluondiag.monitor``)
    asks for one block per update. Each block is taken by ``gluondiag_do_steps``. Use it as a
    context manager, or call ``close``.

    Parameters
    ----------
    scenario : Scenario
        The run; its duration is not enforced here (the caller decides how far to go).
    fmu_path : path-like, optional
        The FMU (default ``fmu/fault_robot.fmu``).

    Attributes
    ----------
    fs : float
        Output rate [Hz].
    initial : ndarray of shape (n_outputs,)
        The outputs at t = 0.
    outputs : list of str
        Output names, the columns of ``initial`` and of ``advance``'s blocks.
    digest : str
        SHA-256 of the FMU file.
    n_samples : int
        Samples taken after t = 0 so far; the time is ``n_samples / fs``.
    """

    def __init__(self, scenario: Scenario, fmu_path: Path | None = None):
        from fmpy.fmi2 import FMU2Slave

        fmu_path = Path(fmu_path or default_paths()[2])
        faults, widths, onsets = scenario.fault_vector(), scenario.widths(), scenario.onsets()
        self.fs = float(scenario.fs)
        if not np.isfinite(self.fs) or self.fs <= 0:
            raise ValueError(f"fs must be positive, got {self.fs}")
        _warn_if_off_grid(self.fs, scenario.parameters)
        self.digest = _file_digest(fmu_path)
        unzipdir = _unzipped(str(fmu_path), self.digest)
        description = _description(unzipdir)
        refs = {v.name: v for v in description.modelVariables}
        self._messages: list[str] = []
        self._slave = FMU2Slave(guid=description.guid, unzipDirectory=unzipdir,
                                modelIdentifier=description.coSimulation.modelIdentifier,
                                instanceName="gluondiag")
        self._slave.instantiate(callbacks=_collecting_callbacks(self._messages))
        self._stepping = False
        try:
            values = {f"fault_type[{j + 1}]": int(faults[j]) for j in range(N_JOINTS)}
            values |= {f"defect_width[{j + 1}]": float(widths[j]) for j in range(N_JOINTS)}
            values |= {f"fault_onset[{j + 1}]": float(onsets[j]) for j in range(N_JOINTS)}
            values |= {"noise_std": float(scenario.noise_std), "seed": int(scenario.seed),
                       "payload": float(scenario.payload_kg), "sensors.noise_rate": self.fs,
                       **scenario.parameters}
            program = scenario.program()
            values["motion"] = program if isinstance(program, int) else 0
            self._call(self._slave.setupExperiment, startTime=0.0)
            self._call(self._slave.enterInitializationMode)
            for name, value in values.items():
                if name not in refs:
                    raise ValueError(f"the FMU has no parameter {name!r}")
                variable = refs[name]
                if variable.type == "Integer":
                    self._call(self._slave.setInteger, [variable.valueReference], [int(value)])
                else:
                    self._call(self._slave.setReal, [variable.valueReference], [float(value)])
            if not isinstance(program, int):
                self._set_table(_as_trajectory(program, scenario.cycle_start),
                                scenario.payload_kg)
            self._call(self._slave.exitInitializationMode)
            outputs = [v for v in description.modelVariables if v.causality == "output"]
            self.outputs = [v.name for v in outputs]
            self.initial = np.asarray(self._slave.getReal([v.valueReference for v in outputs]))
        except BaseException:
            self._slave.freeInstance()
            raise
        self._stepping = True
        self.n_samples = 0
        self._do_steps = self._slave.dll.gluondiag_do_steps
        self._do_steps.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_int, ctypes.c_void_p]
        self._inputs_at = self._slave.dll.gluondiag_inputs_at
        self._inputs_at.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_void_p]

    def columns(self, group: str) -> list[int]:
        """Output columns of ``group[1]`` ... ``group[6]`` (a name of ``OUTPUT_GROUPS``)."""
        return [self.outputs.index(f"{group}[{j}]") for j in range(1, N_JOINTS + 1)]

    def advance(self, n: int, out: np.ndarray | None = None) -> np.ndarray:
        """The next ``n`` output samples, shape (n, n_outputs), written into ``out`` if given
        (a C-contiguous float64 array of that shape); raises FMUError if refused."""
        if not self._stepping:
            raise RuntimeError("the co-simulation is closed or has failed")
        shape = (n, len(self.outputs))
        if out is not None and (out.shape != shape or out.dtype != np.float64
                                or not out.flags.c_contiguous or not out.flags.writeable):
            raise ValueError(f"out must be a writeable C-contiguous float64 array of shape {shape}")
        block = np.empty(shape) if out is None else out
        status = self._do_steps(self._slave.component, 1.0 / self.fs, n, block.ctypes.data)
        if status != 0:
            self._stepping = False
            _status(status, self._messages)
        self.n_samples += n
        return block

    def inputs_at(self, time: float) -> np.ndarray:
        """What the plant reads at ``time`` from its motion: the references and feed-forward
        torques ``q_ref[1..6], qd_ref[1..6], tau_ff[1..6]`` (shape (18,)), interpolated from
        its motion table as the integrator sees them; raises FMUError if refused."""
        if not self._stepping:
            raise RuntimeError("the co-simulation is closed or has failed")
        inputs = np.zeros(3 * N_JOINTS)
        _status(self._inputs_at(self._slave.component, float(time), inputs.ctypes.data),
                self._messages)
        return inputs

    def close(self) -> None:
        """Terminate (if it is still running well) and free the FMU instance."""
        if self._slave is None:
            return
        try:
            if self._stepping:
                self._stepping = False
                self._call(self._slave.terminate)
        finally:
            self._slave.freeInstance()
            self._slave = None

    def __enter__(self) -> Cosimulation:
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()

    def _set_table(self, trajectory: Trajectory, payload_kg: float) -> None:
        table, dt = _trajectory_table(trajectory, payload_kg)
        set_table = self._slave.dll.gluondiag_set_table
        set_table.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_double, ctypes.c_double,
                              ctypes.c_void_p]
        period = trajectory.duration if trajectory.is_periodic() else 0.0
        _status(set_table(self._slave.component, len(table), dt, period, table.ctypes.data),
                self._messages)

    def _call(self, call, *args, **kwargs):
        return _checked(call, self._messages, *args, **kwargs)


def simulate(scenario: Scenario, fmu_path: Path | None = None) -> Signals:
    """Simulate one scenario with the FMU (default ``fmu/fault_robot.fmu``)."""
    duration = scenario.total_duration()
    with Cosimulation(scenario, fmu_path) as run:
        n_samples = int(round(duration * run.fs))
        columns = {g: run.columns(g) for g in OUTPUT_GROUPS}
        groups = {g: np.empty((n_samples + 1, N_JOINTS)) for g in OUTPUT_GROUPS}
        for g, c in columns.items():
            groups[g][0] = run.initial[c]
        # blocks small enough to stay in cache while their columns go to the groups
        block = np.empty((min(SIMULATE_BLOCK, n_samples), len(run.outputs)))
        for start in range(0, n_samples, SIMULATE_BLOCK):
            m = min(SIMULATE_BLOCK, n_samples - start)
            run.advance(m, out=block[:m])
            for g, c in columns.items():
                groups[g][1 + start:1 + start + m] = block[:m, c]
    meta = {"scenario": _describe(scenario), "fault_types": scenario.fault_vector().tolist(),
            "defect_width_m": scenario.widths().tolist(),
            "fault_onset_s": scenario.onsets().tolist(), "fmu_sha256": run.digest, "fs": run.fs}
    return Signals(t=np.arange(n_samples + 1) / run.fs, **groups, fs=run.fs, meta=meta)


def _warn_if_off_grid(fs: float, parameters: dict) -> None:
    step = float(parameters.get("solver.fast_step", DEFAULT_FAST_STEP_S))
    ratio = 2.0 / (fs * step)
    if abs(ratio - round(ratio)) > 1e-6:
        warnings.warn(f"the output interval 1/{fs:g} s is not a multiple of half the FMU's fast "
                      f"step ({step:g} s): every sample needs a partial step, which is much slower",
                      stacklevel=3)


def _describe(scenario: Scenario) -> dict:
    described = {f.name: getattr(scenario, f.name) for f in fields(scenario)
                 if f.name != "motion"}
    motion = scenario.motion
    described["motion"] = (motion.describe() if isinstance(motion, Motion)
                           else "user trajectory" if isinstance(motion, Trajectory) else motion)
    described["faults"] = scenario.fault_vector().tolist()
    return described


def _collecting_callbacks(messages: list[str]):
    """FMI callbacks whose logger appends each (formatted) message to ``messages``."""
    from ctypes import byref

    from fmpy import calloc, free
    from fmpy.fmi2 import (
        fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
        fmi2CallbackLoggerTYPE,
    )
    from fmpy.logging import addLoggerProxy

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(
        lambda env, name, status, category, message: messages.append(
            message.decode(errors="replace")))
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(callbacks))
    return callbacks


def _status(status: int, messages: list[str]) -> None:
    if status != 0:
        raise FMUError(messages[-1] if messages else f"FMU call failed with status {status}")


def _checked(call, messages, *args, **kwargs):
    from fmpy.fmi1 import FMICallException

    try:
        return call(*args, **kwargs)
    except FMICallException as exc:
        raise FMUError(messages[-1] if messages else str(exc)) from exc
