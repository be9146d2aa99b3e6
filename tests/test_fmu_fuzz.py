"""Robustness of the FMU through fmpy's FMU2Slave: a seeded fuzz of parameters, inputs, state
and call order, and the memory of instantiate/reset/terminate/free cycles.

Both run in a child process, so that a crash fails the test instead of ending the test run: the
child is this file run as a script (``python tests/test_fmu_fuzz.py fuzz 500 0`` or
``python tests/test_fmu_fuzz.py cycles 200``), which prints its tally as JSON.

Every call must return fmi2OK, or fmi2Error with a message logged under the caller's instance
name (fmpy raises FMICallException on the error); outputs read after an OK step are finite.
"""

from __future__ import annotations

import ctypes
import json
import math
import subprocess
import sys
import tempfile
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

N_CASES = 2_000
SLOW_CASES = 50_000
SPECIAL = (math.nan, math.inf, -math.inf, 0.0, -0.0, -1.0, 1e300, -1e300, 5e-324)
TABLE_COLS = 24  # q, qd, qdd, tau_ff of each joint
CHILD_TIMEOUT_S = 300


def run_child(*args, timeout=CHILD_TIMEOUT_S) -> dict:
    with tempfile.NamedTemporaryFile("r", suffix=".case") as progress:
        try:
            result = subprocess.run([sys.executable, __file__, *map(str, args), progress.name],
                                    capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            pytest.fail(f"the child hung in case {Path(progress.name).read_text()!r}")
        where = Path(progress.name).read_text()
    assert result.returncode == 0, (
        f"the child died (exit {result.returncode}) in case {where}:\n{result.stderr[-3000:]}")
    return json.loads(result.stdout.splitlines()[-1])


def test_fuzzed_calls_return_ok_or_a_logged_error_and_never_crash():
    tally = run_child("fuzz", N_CASES, 20261213)
    assert tally["cases"] == N_CASES
    assert tally["ok"] > 5 * N_CASES and tally["error"] > 2 * N_CASES  # both sides exercised
    assert tally["steps_ok"] > N_CASES // 2 and tally["step_errors"] > N_CASES // 2
    print(f"fuzz: {tally}")


@pytest.mark.slow
def test_fuzz_long():
    tally = run_child("fuzz", SLOW_CASES, 7, timeout=3600)
    assert tally["cases"] == SLOW_CASES


def test_instance_cycles_leak_no_memory():
    tally = run_child("cycles", 200)
    growth_kib = tally["rss_after_kib"] - tally["rss_before_kib"]
    print(f"RSS over 200 cycles: {tally['rss_before_kib']} -> {tally['rss_after_kib']} KiB")
    assert growth_kib < 256, tally  # a leaked motion table alone would be 1.9 MB a cycle


# --- the child --------------------------------------------------------------------------------


class Harness:
    """The extracted FMU, its variables, and FMI callbacks that log (instance, message)."""

    def __init__(self, workdir: str):
        from fmpy import extract, read_model_description

        from gluondiag.plant.build import default_paths

        self.unzipdir = extract(str(default_paths()[2]), unzipdir=workdir)
        self.description = read_model_description(self.unzipdir)
        variables = self.description.modelVariables
        self.parameters = [v for v in variables if v.causality == "parameter"]
        self.inputs = [v.valueReference for v in variables if v.causality == "input"]
        self.outputs = [v.valueReference for v in variables if v.causality == "output"]
        self.log: list[tuple[str, str]] = []

    def slave(self, name: str):
        from fmpy import calloc, free
        from fmpy.fmi2 import (
            FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions, fmi2CallbackLoggerTYPE,
        )
        from fmpy.logging import addLoggerProxy

        slave = FMU2Slave(guid=self.description.guid, unzipDirectory=self.unzipdir,
                          modelIdentifier="fault_robot", instanceName=name)
        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(
            lambda env, instance, status, category, message: self.log.append(
                (instance.decode(errors="replace"), message.decode(errors="replace"))))
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(ctypes.byref(callbacks))
        slave.instantiate(callbacks=callbacks)
        slave.keep_alive = callbacks
        return slave


def draw_real(rng, typical: float) -> float:
    """Mostly plausible values around ``typical``, sometimes wild ones or non-finite ones."""
    r = rng.random()
    if r < 0.55:
        return typical * rng.choice([0.5, 1.0, 1.0, 2.0])
    if r < 0.8:
        return float(rng.choice([-1, 1]) * 10 ** rng.uniform(-8, 8))
    return float(rng.choice(SPECIAL))


def draw_parameter(rng, variable):
    if variable.type == "Integer":
        low, high = int(variable.min or 0), int(variable.max or 5)
        return int(rng.choice([rng.integers(low, high + 1), low - 1, high + 1,
                               -(2**31), 2**31 - 1]))
    start = float(variable.start)
    if variable.name.startswith("solver."):  # steps far below the default only take forever
        return float(rng.choice([start, 2 * start, start / 2, 1.5 * start, 0.0, -start,
                                 math.nan, math.inf]))
    if rng.random() < 0.15 and variable.min is not None:
        return float(variable.min)
    if rng.random() < 0.1 and variable.max is not None:
        return float(variable.max)
    return draw_real(rng, start if start else 1e-3)


def draw_step(rng) -> float:
    return float(rng.choice([1e-5, 1e-4, 1e-4, 1e-3, 2e-3, 1.3e-4, 0.0, -1e-3, math.nan,
                             math.inf, 1e-12]))


class Case:
    """One instance's life: a seeded sequence of FMI calls, most in a sensible order."""

    def __init__(self, harness: Harness, rng, tally: Counter):
        self.h, self.rng, self.tally = harness, rng, tally
        self.name = f"fuzz-{rng.integers(10**9)}"

    def run(self) -> None:
        slave = self.h.slave(self.name)
        rng = self.rng
        try:
            if rng.random() < 0.9:
                self.call("setup", slave.setupExperiment,
                          startTime=float(rng.choice([0.0, 0.0, 1.5, -2.0, 1e12, math.nan])))
            self.set_values(slave, rng.integers(0, 6))
            if rng.random() < 0.9:
                self.call("enter", slave.enterInitializationMode)
            self.set_values(slave, rng.integers(0, 3))
            if rng.random() < 0.2:
                self.set_table(slave)
            if rng.random() < 0.95:
                self.call("exit", slave.exitInitializationMode)
            for _ in range(rng.integers(2, 9)):
                self.act(slave)
            if rng.random() < 0.7:
                self.call("terminate", slave.terminate)
        finally:
            slave.freeInstance()
        strangers = {instance for instance, _ in self.h.log} - {self.name}
        assert not strangers, f"messages logged under other instance names: {strangers}"
        self.h.log.clear()
        self.tally["cases"] += 1

    def call(self, what: str, function, *args, **kwargs):
        from fmpy.fmi1 import FMICallException

        logged = len(self.h.log)
        try:
            result = function(*args, **kwargs)
        except FMICallException:
            assert len(self.h.log) > logged, f"{what}: fmi2Error without a logged message"
            self.tally["error"] += 1
            return None
        self.tally["ok"] += 1
        return True if result is None else result

    def custom(self, what: str, status: int) -> bool:
        """Account for a status returned by one of the FMU's own entry points."""
        if status:
            assert self.h.log, f"{what}: status {status} without a logged message"
            self.tally["error"] += 1
        else:
            self.tally["ok"] += 1
        return not status

    def set_values(self, slave, count: int) -> None:
        for _ in range(count):
            variable = self.h.parameters[self.rng.integers(len(self.h.parameters))]
            value = draw_parameter(self.rng, variable)
            setter = slave.setInteger if variable.type == "Integer" else slave.setReal
            self.call(f"set {variable.name}={value}", setter, [variable.valueReference], [value])

    def set_table(self, slave) -> None:
        rng = self.rng
        rows = int(rng.choice([0, 1, 2, 50]))
        data = rng.normal(scale=float(rng.choice([0.1, 1.0, 1e6])), size=(max(rows, 1), TABLE_COLS))
        if rng.random() < 0.2:
            data[rng.integers(len(data)), rng.integers(TABLE_COLS)] = rng.choice(SPECIAL[:3])
        dt, period = float(rng.choice([1e-3, 0.0, -1.0, math.nan])), float(rng.choice([0.0, 0.02, 1.0]))
        function = slave.dll.gluondiag_set_table
        function.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_double, ctypes.c_double,
                             ctypes.c_void_p]
        data = np.ascontiguousarray(data)
        self.custom("set_table", function(slave.component, rows, dt, period, data.ctypes.data))

    def act(self, slave) -> None:
        rng, r = self.rng, self.rng.random()
        if r < 0.35:
            h, now = draw_step(rng), slave.getRealStatus(2)  # fmi2LastSuccessfulTime
            t = now if rng.random() < 0.9 else float(rng.choice([now + 1.0, -1.0]))
            if self.call(f"doStep({t}, {h})", slave.doStep, t, h):
                self.tally["steps_ok"] += 1
                self.check_outputs(slave.getReal(self.h.outputs), "doStep")
            else:
                self.tally["step_errors"] += 1
        elif r < 0.55:
            self.do_steps(slave)
        elif r < 0.7:
            vr = self.h.inputs[rng.integers(len(self.h.inputs))]
            self.call("set input", slave.setReal, [vr], [draw_real(rng, 1.0)])
        elif r < 0.8:
            self.state_round_trip(slave)
        elif r < 0.87:
            self.call("reset", slave.reset)
        elif r < 0.94:
            values = self.call("getReal", slave.getReal, self.h.outputs)
            if values is not None:
                assert all(math.isfinite(v) for v in values), values
        else:  # calls out of order, or of what the model does not have
            self.call("enter again", slave.enterInitializationMode)
            self.call("getReal of unknown reference", slave.getReal, [10**6])

    def do_steps(self, slave) -> None:
        rng = self.rng
        dt = float(rng.choice([1e-4, 1e-4, 5e-5, 1e-3, 0.0, -1.0, math.nan, math.inf]))
        n = int(rng.choice([0, 1, 10, 100, -1]))
        out = np.full((max(n, 0), len(self.h.outputs)), np.nan)
        function = slave.dll.gluondiag_do_steps
        function.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_int, ctypes.c_void_p]
        self.h.log.clear()
        if self.custom("do_steps", function(slave.component, dt, n, out.ctypes.data)):
            self.tally["steps_ok"] += 1
            self.check_outputs(out.ravel(), "do_steps")
        else:
            self.tally["step_errors"] += 1

    def state_round_trip(self, slave) -> None:
        """Save the state, maybe damage its serialised bytes, and set it back."""
        state = self.call("getFMUstate", slave.getFMUstate)
        if state is None:
            return
        if self.rng.random() < 0.5:
            data = bytearray(slave.serializeFMUstate(state))
            for _ in range(self.rng.integers(1, 8)):
                data[self.rng.integers(len(data))] = int(self.rng.integers(256))
            state = self.call("deSerialize", slave.deSerializeFMUstate, bytes(data), state)
        if state is not None:
            self.call("setFMUstate", slave.setFMUstate, state)
            slave.freeFMUstate(state)

    def check_outputs(self, values, what: str) -> None:
        finite = np.isfinite(np.asarray(values, dtype=float))
        assert finite.all(), f"{what} returned OK with non-finite outputs"
        self.tally["outputs_checked"] += finite.size


def fuzz(n_cases: int, seed: int, progress: Path) -> Counter:
    rng, tally = np.random.default_rng(seed), Counter()
    with tempfile.TemporaryDirectory() as workdir:
        harness = Harness(workdir)
        for case in range(n_cases):
            progress.write_text(str(case))
            Case(harness, rng, tally).run()
    return tally


def rss_kib() -> int:
    fields = dict(line.split(":", 1) for line in Path("/proc/self/status").read_text().splitlines())
    return int(fields["VmRSS"].split()[0])


def cycles(n_cycles: int, progress: Path) -> dict:
    """Instantiate, run motion 1, reset, run motion 2, terminate and free, ``n_cycles`` times.

    One loaded library serves all cycles: loading one (a new FMU2Slave) costs fmpy about
    2 KiB of Python memory that it never gives back, which is not the FMU's.
    """
    with tempfile.TemporaryDirectory() as workdir:
        harness = Harness(workdir)
        motion = next(v.valueReference for v in harness.parameters if v.name == "motion")
        slave = harness.slave("cycles")
        steps = slave.dll.gluondiag_do_steps
        steps.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_int, ctypes.c_void_p]
        buffer = np.empty((100, len(harness.outputs)))

        def cycle() -> None:
            for run in (1, 2):  # the embedded motions, a reset between them
                if run == 2:
                    slave.reset()
                slave.setupExperiment(startTime=0.0)
                slave.setInteger([motion], [run])
                slave.enterInitializationMode()
                slave.exitInitializationMode()
                assert steps(slave.component, 1e-4, len(buffer), buffer.ctypes.data) == 0
                state = slave.getFMUstate()
                slave.setFMUstate(state)
                slave.freeFMUstate(state)
            slave.terminate()
            slave.fmi2FreeInstance(slave.component)
            slave.instantiate(callbacks=slave.keep_alive)

        for _ in range(20):  # warm-up: allocator pools, lazily loaded code
            cycle()
        before = rss_kib()
        for k in range(n_cycles):
            progress.write_text(str(k))
            cycle()
        after = rss_kib()
        slave.freeInstance()
    return {"cycles": n_cycles, "rss_before_kib": before, "rss_after_kib": after}


if __name__ == "__main__":
    mode, *numbers, progress_path = sys.argv[1:]
    if mode == "fuzz":
        print(json.dumps(fuzz(*map(int, numbers), Path(progress_path))))
    else:
        print(json.dumps(cycles(int(numbers[0]), Path(progress_path))))
