"""gluondiag.plant.simulate and the `gluondiag simulate` / `build-fmu` commands."""

import functools
import re
import zipfile

import numpy as np
import pytest
from fmpy.util import read_csv

from gluondiag.cli import main
from gluondiag.plant import FMUError, Scenario, simulate
from gluondiag.plant import build
from gluondiag.plant.build import default_paths
from gluondiag.plant.driver import OUTPUT_GROUPS, Cosimulation
from gluondiag.robot import actuator_torque, constant_speed, from_waypoints, motion
from gluondiag.robot.motions import MOTIONS
from plant_helpers import UNOPTIMISED_CFLAGS, vibration_rms

FMU_PATH = default_paths()[2]
GENERATION_TOOL = re.compile(rb' generationTool="[^"]*"')


@pytest.fixture(scope="module")
def short_run():
    return simulate(Scenario(motion=2, duration=0.5, faults="1=OFY,6=IF", seed=3))


def test_signals_have_the_documented_shapes_and_metadata(short_run):
    s = short_run
    assert s.t.shape == (5001,) and s.t[-1] == pytest.approx(0.5) and s.fs == 10_000.0
    for name in ("acc", "q", "qd", "tau_motor"):
        assert getattr(s, name).shape == (5001, 6)
        assert np.all(np.isfinite(getattr(s, name)))
    assert s.meta["fault_types"] == [3, 0, 0, 0, 0, 1]
    assert len(s.meta["fmu_sha256"]) == 64


def test_blocks_into_a_given_buffer_continue_the_run(short_run):
    scenario = Scenario(motion=2, duration=0.5, faults="1=OFY,6=IF", seed=3)
    with Cosimulation(scenario) as run:
        first = run.advance(2000)
        rest = np.full((3000, len(run.outputs)), np.nan)
        assert run.advance(3000, out=rest) is rest
        acc = np.vstack([run.initial, first, rest])[:, run.columns("acc")]
        for bad in (np.empty((3000, len(run.outputs))), np.empty((10, 3)),
                    np.empty((10, len(run.outputs)), dtype=np.float32),
                    np.empty((len(run.outputs), 10)).T):
            with pytest.raises(ValueError, match="out must be"):
                run.advance(10, out=bad)
    np.testing.assert_array_equal(acc, short_run.acc)  # the same samples as one block


def test_simulate_takes_the_samples_of_one_block_in_blocks_of_its_own():
    """simulate copies its groups out of blocks of SIMULATE_BLOCK samples; the last is short."""
    from gluondiag.plant.driver import SIMULATE_BLOCK

    scenario = Scenario(motion=1, duration=(2 * SIMULATE_BLOCK + 37) / 10_000, faults="2=IF")
    signals = simulate(scenario)
    with Cosimulation(scenario) as run:
        whole = np.vstack([run.initial, run.advance(2 * SIMULATE_BLOCK + 37)])
        for group in OUTPUT_GROUPS:
            assert getattr(signals, group).flags.c_contiguous
            np.testing.assert_array_equal(getattr(signals, group), whole[:, run.columns(group)])


def test_inputs_at_give_the_motion_at_its_table_rows_and_repeat_with_its_period():
    reference = motion(1, fs=1000.0)
    torque = actuator_torque(reference.q, reference.qd, reference.qdd)
    with Cosimulation(Scenario(motion=1, duration=0.01)) as run:
        for row in (0, 1234, 9999):
            inputs = run.inputs_at(row / 1000.0)
            np.testing.assert_allclose(inputs[:6], reference.q[row], rtol=0, atol=1e-12)
            np.testing.assert_allclose(inputs[12:], torque[row], rtol=1e-9, atol=1e-12)
            np.testing.assert_allclose(run.inputs_at(row / 1000.0 + reference.duration), inputs,
                                       rtol=1e-9, atol=1e-12)
        with pytest.raises(FMUError, match="finite time"):
            run.inputs_at(float("nan"))
    with pytest.raises(RuntimeError, match="closed"):
        run.inputs_at(0.0)


def test_feedforward_from_casadi_keeps_tracking_error_tiny(short_run):
    """The FMU's Newton-Euler equations and the CasADi inverse dynamics agree."""
    reference = motion(2, fs=10_000.0)
    assert np.abs(short_run.q - reference.q[:5001]).max() <= 1e-3
    assert np.abs(short_run.q - reference.q[:5001]).max() <= 1e-6


def test_same_seed_same_run_other_seed_other_noise(short_run):
    again = simulate(Scenario(motion=2, duration=0.5, faults="1=OFY,6=IF", seed=3))
    np.testing.assert_array_equal(again.acc, short_run.acc)
    other = simulate(Scenario(motion=2, duration=0.5, faults="1=OFY,6=IF", seed=4))
    assert not np.allclose(other.acc, short_run.acc)
    np.testing.assert_allclose(other.q, short_run.q, atol=1e-9)  # noise never moves the arm


def test_user_trajectories_run_through_the_table_path():
    trajectory = constant_speed(2, 0.8, 1.0, fs=1000.0)
    signals = simulate(Scenario(motion=trajectory, fs=2000.0))
    assert signals.t.shape == (2001,)
    expected = np.interp(signals.t, trajectory.t, trajectory.q[:, 1])
    assert np.abs(signals.q[:, 1] - expected).max() < 1e-6


def test_a_run_from_the_middle_of_the_cycle_plays_the_motion_from_there():
    """An embedded motion with a cycle start leaves the FMU's own tables for the rolled one."""
    start = 4.321
    signals = simulate(Scenario(motion=1, duration=0.2, cycle_start=start, fs=1000.0))
    expected = MOTIONS[1].evaluate(signals.t + start)[0]
    assert np.abs(signals.q - expected).max() < 1e-5
    from_start = simulate(Scenario(motion=1, duration=0.2, fs=1000.0))
    assert np.abs(from_start.q - expected).max() > 1e-2


def test_output_rate_sets_the_sampling():
    signals = simulate(Scenario(motion=1, duration=1.0, fs=100.0))  # the paper's 100 Hz
    assert signals.t.shape == (101,) and signals.t[1] == pytest.approx(0.01)


@pytest.mark.parametrize("scenario, message", [
    (Scenario(faults="9=IF"), "outside 1-6"),
    (Scenario(faults=(0, 0, 7, 0, 0, 0)), "fault"),
    (Scenario(faults=(0, 1)), "6 entries"),
    (Scenario(defect_width=-1e-3), "defect widths"),
    (Scenario(fault_onset=-0.5), "fault onsets must be finite and >= 0"),
    (Scenario(fault_onset=(0.0, 1.0, float("nan"), 0.0, 0.0, 0.0)), "fault onsets"),
    (Scenario(fault_onset=(1.0, 2.0)), "fault_onset must be a number or 6 numbers"),
    (Scenario(motion=3), "unknown motion"),
    (Scenario(motion=constant_speed(2, 0.8, 1.0), cycle_start=0.5), "cycle_start needs a Motion"),
    (Scenario(duration=0.1, cycle_start=12.0), "start must be in"),
    (Scenario(duration=-1.0), "duration must be positive"),
    (Scenario(fs=0.0, duration=1.0), "fs must be positive"),
    (Scenario(duration=0.1, parameters={"housings.nonsense": 1.0}), "no parameter"),
])
def test_bad_scenarios_raise_value_error(scenario, message):
    with pytest.raises(ValueError, match=message):
        simulate(scenario)


def test_fmu_refusals_surface_with_the_fmus_reason():
    with pytest.raises(FMUError, match="outside"):
        simulate(Scenario(duration=0.1, parameters={"housings.zeta": 5.0}))
    with pytest.raises(FMUError, match="multiple of fast_step"):
        simulate(Scenario(duration=0.1, parameters={"solver.fast_step": 3e-4}))


def test_cli_simulate_writes_csv_and_plot(tmp_path, capsys):
    csv, png = tmp_path / "run.csv", tmp_path / "run.png"
    assert main(["simulate", "--motion", "1", "--fault", "3=IF", "--duration", "0.3",
                 "-o", str(csv), "--plot", str(png)]) == 0
    run = read_csv(csv)
    assert run.shape == (3001,) and "acc[3]" in run.dtype.names and "tau_motor[6]" in run.dtype.names
    assert png.stat().st_size > 20_000


@pytest.mark.parametrize("argv, message", [
    (["simulate", "--fault", "2=XX", "--duration", "0.1"], "unknown fault type"),
    (["simulate", "--width", "-1", "--duration", "0.1"], "defect widths"),
])
def test_cli_simulate_bad_input_exits_1_with_a_message(argv, message, capsys):
    assert main(argv) == 1
    assert message in capsys.readouterr().err


def test_cli_build_fmu_writes_a_valid_fmu(tmp_path, capsys, monkeypatch):
    """The one build of the test run: valid, and the committed FMU's bytes but the binary and
    the generating tool's version, whose samples it gives. Compiled unoptimised (-O3 takes the
    compiler a minute more; neither contracts nor reorders, so both give the same bits)."""
    from fmpy.validation import validate_fmu

    monkeypatch.setattr(build, "_compile", functools.partial(build._compile,
                                                             cflags=UNOPTIMISED_CFLAGS))
    out = tmp_path / "rebuilt.fmu"
    assert main(["build-fmu", "-o", str(out)]) == 0
    steps = capsys.readouterr().out.splitlines()
    assert steps[0].startswith("  generating the Modelica constants (") and len(steps) == 6
    assert steps[-1].startswith(f"built {out} in ")
    assert validate_fmu(str(out)) == []
    # the samples of the committed FMU: a change of the physics in modelica/ or of the
    # generator that still compiles fails here until the FMU is rebuilt. Every joint turns
    # (a user motion) with every fault type; and an embedded motion.
    every_joint = from_waypoints([0.0, 0.3], [np.zeros(6), np.full(6, 0.3)], fs=1000.0)
    for scenario in (Scenario(motion=every_joint, faults=(1, 2, 3, 4, 5, 1), seed=3),
                     Scenario(motion=1, duration=1.0, faults=(1, 4, 0, 0, 0, 0), seed=3)):
        rebuilt, committed = simulate(scenario, fmu_path=out), simulate(scenario)
        assert vibration_rms(committed.acc, committed.fs).max() > 0.02  # impacts rang
        for group in OUTPUT_GROUPS:
            np.testing.assert_allclose(getattr(rebuilt, group), getattr(committed, group),
                                       rtol=1e-9, atol=1e-12, err_msg=group)
    # reproducible: what was generated is what the committed FMU holds (built in another
    # process, on another day); its binary gave the same samples above
    with zipfile.ZipFile(out) as rebuilt, zipfile.ZipFile(FMU_PATH) as committed:
        assert rebuilt.namelist() == committed.namelist()
        for name in rebuilt.namelist():
            ours, theirs = rebuilt.read(name), committed.read(name)
            if name == "modelDescription.xml":
                ours, theirs = (GENERATION_TOOL.sub(b"", text) for text in (ours, theirs))
            if name.startswith("resources/motion_"):   # computed here: this CPU's last bits
                np.testing.assert_allclose(*(np.frombuffer(t, "<f8") for t in (ours, theirs)),
                                           rtol=build.MOTION_TABLE_RTOL, err_msg=name)
            elif not name.startswith("binaries/"):
                assert ours == theirs, name
