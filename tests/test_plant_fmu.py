"""The committed FMU: built from the current sources, valid, and usable from fmpy's CLI and API."""

import ctypes
import shutil
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.util import read_csv

from gluondiag.plant import build, modelica_data
from gluondiag.plant.driver import _collecting_callbacks
from gluondiag.robot import motion
from plant_helpers import FMU_DIR, FMU_PATH, MODELICA_DIR, UNOPTIMISED_CFLAGS, vibration_rms


def fmpy_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "fmpy.cli", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


def test_committed_fmu_is_built_from_the_current_sources(committed_fmu):
    package = MODELICA_DIR / "GluonRobot"
    for name, make in modelica_data.GENERATED.items():
        assert (package / name).read_text() == make(), f"{name} is stale: run gluondiag build-fmu"
    built_from, tables_match = committed_fmu
    assert built_from == build.source_hash(MODELICA_DIR, FMU_DIR), (
        "fmu/fault_robot.fmu is stale with respect to modelica/ and its generator: "
        "run `gluondiag build-fmu`")
    assert tables_match, "the FMU's motion tables are stale: run `gluondiag build-fmu`"


def test_motion_tables_stale_by_a_changed_motion_not_by_the_cpus_last_bits(tmp_path,
                                                                           monkeypatch):
    """Another CPU's vectorised math moves the tables in the last bits (seen between AMD Zen
    generations: 2.7e-15 at most): still current. A changed robot constant or motion: stale."""
    fresh = build.motion_table

    def moved_by(relative):
        def table(motion_id):
            rows = fresh(motion_id)
            return np.concatenate([rows[:3], rows[3:] * (1 + relative)])
        return table

    assert build.motion_tables_match(FMU_PATH)
    monkeypatch.setattr(build, "motion_table", moved_by(4e-16))
    assert build.motion_tables_match(FMU_PATH)
    assert build.is_current(FMU_PATH, MODELICA_DIR, FMU_DIR)
    monkeypatch.setattr(build, "motion_table", moved_by(1e-6))
    assert not build.motion_tables_match(FMU_PATH)
    assert not build.is_current(FMU_PATH, MODELICA_DIR, FMU_DIR)
    without = tmp_path / "no_tables.fmu"
    with zipfile.ZipFile(FMU_PATH) as source, zipfile.ZipFile(without, "w") as copy:
        for name in source.namelist():
            if name != build.motion_resource(1):
                copy.writestr(name, source.read(name))
    assert not build.motion_tables_match(without)


def test_the_staleness_check_sees_a_changed_source(tmp_path):
    copy = tmp_path / "modelica"
    shutil.copytree(MODELICA_DIR, copy)
    before = build.source_hash(copy, FMU_DIR)
    model = copy / "GluonRobot" / "HousingChain.mo"
    model.write_text(model.read_text().replace(") = 0.03 \"damping", ") = 0.04 \"damping"))
    assert build.source_hash(copy, FMU_DIR) != before


def test_the_fmu_goes_stale_with_a_plant_constant_not_with_a_catalogue_entry(tmp_path,
                                                                             monkeypatch):
    from gluondiag import bearing

    copy = tmp_path / "modelica"
    shutil.copytree(MODELICA_DIR, copy)
    before = build.source_hash(copy, FMU_DIR)
    other = bearing.BallBearing(pitch_diameter_m=0.05, ball_diameter_m=0.01, n_balls=10,
                                name="test bearing")
    monkeypatch.setitem(bearing.BEARINGS, other.name, other)   # a new bearing by name
    modelica_data.write_generated(copy / "GluonRobot")
    assert build.source_hash(copy, FMU_DIR) == before
    assert all(path.parent.name == "plant" or path.suffix in (".mo", ".c")
               for path in build.source_files(copy, FMU_DIR))
    plant_bearing = bearing.BallBearing(pitch_diameter_m=39.1e-3, ball_diameter_m=7.94e-3,
                                        n_balls=9, name="6205-2RS")
    monkeypatch.setattr(bearing, "BEARING_6205_2RS", plant_bearing)   # the robot's bearing
    monkeypatch.setattr(modelica_data.bearing_constants, "__defaults__", (plant_bearing,))
    modelica_data.write_generated(copy / "GluonRobot")
    assert build.source_hash(copy, FMU_DIR) != before


def test_fmpy_validate_reports_no_problems():
    result = fmpy_cli("validate", str(FMU_PATH))
    assert result.returncode == 0, result.stderr
    assert "No problems found" in result.stdout


def test_array_variables_keep_their_declared_units():
    description = read_model_description(str(FMU_PATH))
    units = {v.name: v.unit for v in description.modelVariables}
    for j in range(1, 7):
        assert units[f"fault_onset[{j}]"] == "s" and units[f"defect_width[{j}]"] == "m"
        assert units[f"acc[{j}]"] == "m/s2" and units[f"tau_ff[{j}]"] == "N.m"


def test_every_real_parameter_input_and_output_has_a_unit():
    description = read_model_description(str(FMU_PATH))
    real = [v for v in description.modelVariables if v.type == "Real"
            and v.causality in ("parameter", "input", "output")]
    assert len(real) > 60
    assert [v.name for v in real if not v.unit] == []  # dimensionless ones declare unit="1"
    units = {v.name: v.unit for v in real}
    assert units["housings.zeta"] == units["bearings.slip"] == "1"


def test_fmpy_simulate_runs_motion_1_with_defaults(tmp_path):
    out = tmp_path / "default.csv"
    result = fmpy_cli("simulate", str(FMU_PATH), "--output-file", str(out))
    assert result.returncode == 0, result.stderr
    run = read_csv(out)
    assert run["time"][0] == 0.0 and run["time"][-1] == pytest.approx(10.0)
    reference = motion(1)
    q = np.column_stack([run[f"q[{j}]"] for j in range(1, 7)])
    expected = np.column_stack([np.interp(run["time"], reference.t, reference.q[:, j])
                                for j in range(6)])
    assert np.abs(q - expected).max() < 1e-3
    assert all(np.all(np.isfinite(run[f"acc[{j}]"])) for j in range(1, 7))


def test_fmpy_start_values_switch_a_fault_on(tmp_path):
    runs = {}
    for fault in (0, 3):
        out = tmp_path / f"fault{fault}.csv"
        result = fmpy_cli("simulate", str(FMU_PATH), "--start-values", "fault_type[3]", str(fault),
                          "motion", "1", "--start-time", "0", "--stop-time", "3",
                          "--output-interval", "1e-4", "--output-file", str(out))
        assert result.returncode == 0, result.stderr
        runs[fault] = read_csv(out)["acc[3]"]
    assert vibration_rms(runs[3][:, None], 1e4)[0] > 1.5 * vibration_rms(runs[0][:, None], 1e4)[0]


def test_fmpy_input_file_drives_the_inputs(tmp_path):
    from gluondiag.cli import main

    table = tmp_path / "torques.csv"
    assert main(["torques", "--motion", "2", "--fs", "1000", "-o", str(table)]) == 0
    out = tmp_path / "driven.csv"
    result = fmpy_cli("simulate", str(FMU_PATH), "--start-values", "motion", "0",
                      "--input-file", str(table), "--stop-time", "2", "--output-interval", "1e-4",
                      "--output-file", str(out))
    assert result.returncode == 0, result.stderr
    run = read_csv(out)
    reference = motion(2)
    q = np.column_stack([run[f"q[{j}]"] for j in range(1, 7)])
    expected = np.column_stack([np.interp(run["time"], reference.t, reference.q[:, j])
                                for j in range(6)])
    assert np.abs(q - expected).max() <= 1e-3  # inputs are held over each 0.1 ms step


@pytest.fixture
def slave(tmp_path):
    unzipdir = extract(str(FMU_PATH), unzipdir=str(tmp_path / "fmu"))
    description = read_model_description(unzipdir)
    messages = []
    fmu = FMU2Slave(guid=description.guid, unzipDirectory=unzipdir, modelIdentifier="fault_robot",
                    instanceName="test")
    fmu.instantiate(callbacks=_collecting_callbacks(messages))
    refs = {v.name: v.valueReference for v in description.modelVariables}
    yield fmu, refs, messages
    fmu.freeInstance()


def _initialise(fmu):
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()


@pytest.mark.parametrize("action, reason", [
    (lambda f, r: f.setInteger([r["fault_type[2]"]], [9]), "fault_type[2] = 9 is outside [0, 6]"),
    (lambda f, r: f.setReal([r["defect_width[1]"]], [-1e-3]), "defect_width[1] = -0.001 is outside"),
    (lambda f, r: f.setReal([r["noise_std"]], [float("nan")]), "NaN"),
    (lambda f, r: f.setReal([r["fault_onset[2]"]], [-1.0]), "fault_onset[2] = -1 is outside"),
    (lambda f, r: f.setReal([r["fault_onset[4]"]], [float("nan")]), "NaN"),
    (lambda f, r: f.setInteger([r["motion"]], [7]), "motion = 7"),
    (lambda f, r: f.doStep(0.0, 1e-4), "fmi2DoStep: not allowed in state 'instantiated'"),
    (lambda f, r: f.exitInitializationMode(), "not allowed in state 'instantiated'"),
])
def test_bad_values_and_calls_out_of_order_give_fmi2error_with_a_reason(slave, action, reason):
    fmu, refs, messages = slave
    with pytest.raises(FMICallException):
        action(fmu, refs)
    assert any(reason in m for m in messages), messages


def test_nan_input_and_late_parameter_changes_are_refused(slave):
    fmu, refs, messages = slave
    fmu.setInteger([refs["motion"]], [0])
    _initialise(fmu)
    with pytest.raises(FMICallException):
        fmu.setReal([refs["tau_ff[2]"]], [float("nan")])
    with pytest.raises(FMICallException):
        fmu.setReal([refs["noise_std"]], [0.1])
    assert any("NaN" in m for m in messages) and any("fixed after initialization" in m for m in messages)
    fmu.doStep(0.0, 1e-3)  # the refused calls changed nothing
    assert np.all(np.isfinite(fmu.getReal([refs[f"acc[{j}]"] for j in range(1, 7)])))


def test_a_diverging_run_is_an_error_not_a_nan(slave):
    fmu, refs, messages = slave
    fmu.setInteger([refs["motion"]], [0])
    _initialise(fmu)
    fmu.setReal([refs["tau_ff[6]"]], [1e300])  # a finite but absurd torque
    with pytest.raises(FMICallException):
        for k in range(200):
            fmu.doStep(k * 1e-3, 1e-3)
    assert any("not finite" in m or "diverged" in m for m in messages)
    with pytest.raises(FMICallException):  # an instance in error stays refused
        fmu.doStep(fmu.getRealStatus(2), 1e-3)


def test_wrong_guid_is_refused(tmp_path):
    unzipdir = extract(str(FMU_PATH), unzipdir=str(tmp_path / "fmu"))
    fmu = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=unzipdir,
                    modelIdentifier="fault_robot", instanceName="test")
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.instantiate(callbacks=_collecting_callbacks([]))


def _table_inputs(slave, table, dt, period, times):
    """The inputs the FMU reads at ``times`` from a user table (rows x 24: q, qd, qdd, tau)."""
    fmu, refs, messages = slave
    set_table, inputs_at = fmu.dll.gluondiag_set_table, fmu.dll.gluondiag_inputs_at
    set_table.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_double, ctypes.c_double,
                          ctypes.c_void_p]
    inputs_at.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_void_p]
    u = np.zeros(18)
    assert inputs_at(fmu.component, 0.0, u.ctypes.data) != 0  # not before initialisation
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setInteger([refs["motion"]], [0])
    table = np.ascontiguousarray(table)
    assert set_table(fmu.component, len(table), dt, period, table.ctypes.data) == 0
    fmu.exitInitializationMode()
    rows = []
    for t in times:
        assert inputs_at(fmu.component, t, u.ctypes.data) == 0
        rows.append(u.copy())
    assert inputs_at(fmu.component, float("nan"), u.ctypes.data) != 0
    assert "gluondiag_inputs_at: need a finite time" in messages[-1]
    return np.array(rows)


def test_table_torques_are_catmull_rom_one_sided_at_the_ends(slave):
    """Linear torques come back exactly, a quadratic exactly between interior rows (linear
    interpolation would miss it by c dt^2 / 4 at the midpoints)."""
    dt, rows = 1e-3, 40
    t = np.arange(rows) * dt
    table = np.zeros((rows, 24))
    table[:, 18] = 2.0 - 30.0 * t  # tau_ff[1]
    table[:, 19] = 5e4 * (t - 0.01) ** 2  # tau_ff[2]
    middles = (np.arange(rows - 1) + 0.5) * dt
    tau = _table_inputs(slave, table, dt, 0.0, middles)[:, 12:14]
    np.testing.assert_allclose(tau[:, 0], 2.0 - 30.0 * middles, rtol=0, atol=1e-12)
    np.testing.assert_allclose(tau[1:-1, 1], 5e4 * (middles[1:-1] - 0.01) ** 2, rtol=0, atol=1e-9)


def test_a_periodic_table_wraps_within_its_period(slave):
    """A table longer than its period repeats its first period: the slopes at the wrap come from
    the rows at the other end of the period, never from the rows past it."""
    dt, period, rows = 1e-3, 0.02, 50
    t = np.arange(rows) * dt
    table = np.zeros((rows, 24))
    table[:, 18] = np.sin(2 * np.pi * t / period)
    table[21:, 18] = 1e3  # past the period: never read
    times = np.linspace(0.0, 3 * period, 241)[:-1]
    tau = _table_inputs(slave, table, dt, period, times)[:, 12]
    np.testing.assert_allclose(tau, np.sin(2 * np.pi * times / period), rtol=0, atol=2e-3)
    np.testing.assert_allclose(tau[80:], np.concatenate([tau[:80], tau[:80]]), rtol=0, atol=1e-12)


def test_fmu_state_can_be_saved_and_restored(slave):
    fmu, refs, _ = slave
    _initialise(fmu)
    outputs = [refs[f"acc[{j}]"] for j in range(1, 7)]
    for k in range(50):
        fmu.doStep(k * 1e-4, 1e-4)
    state = fmu.getFMUstate()
    for k in range(50, 80):
        fmu.doStep(k * 1e-4, 1e-4)
    later = fmu.getReal(outputs)
    fmu.setFMUstate(state)
    for k in range(50, 80):
        fmu.doStep(k * 1e-4, 1e-4)
    assert fmu.getReal(outputs) == later
    fmu.freeFMUstate(state)


def _do_steps(fmu, n: int) -> np.ndarray:
    """n samples at 10 kHz through the block-stepping entry point (its lane caches)."""
    do_steps = fmu.dll.gluondiag_do_steps
    do_steps.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_int, ctypes.c_void_p]
    out = np.empty((n, 24))
    assert do_steps(fmu.component, 1e-4, n, out.ctypes.data) == 0
    return out


def _started(unzipdir, name, integers, reals=None):
    """An initialised co-simulation instance with ``integers`` and ``reals`` (name -> value) set
    in initialisation; with the value references by name and the outputs' references."""
    description = read_model_description(unzipdir)
    refs = {v.name: v.valueReference for v in description.modelVariables}
    fmu = FMU2Slave(guid=description.guid, unzipDirectory=unzipdir, modelIdentifier="fault_robot",
                    instanceName=name)
    fmu.instantiate(callbacks=_collecting_callbacks([]))
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setInteger([refs[key] for key in integers], list(integers.values()))
    if reals:
        fmu.setReal([refs[key] for key in reals], list(reals.values()))
    fmu.exitInitializationMode()
    outputs = [refs[v.name] for v in description.modelVariables if v.causality == "output"]
    return fmu, refs, outputs


def test_block_stepping_gives_the_samples_of_fmi2_do_step_and_survives_a_state_restore(tmp_path):
    runs = []
    for name in ("one by one", "in blocks"):
        unzipdir = extract(str(FMU_PATH), unzipdir=str(tmp_path / name))
        fmu, _, outputs = _started(unzipdir, name, {"fault_type[2]": 4, "fault_type[5]": 5})
        runs.append((fmu, outputs))
    (single, outputs), (blocks, _) = runs
    one_by_one = []
    for k in range(300):
        single.doStep(k * 1e-4, 1e-4)
        one_by_one.append(single.getReal(outputs))
    first = _do_steps(blocks, 53)  # to the middle of a slow segment
    state = blocks.getFMUstate()
    rest = _do_steps(blocks, 247)
    # the same up to rounding: doStep's instants t + h and the blocks' k dt differ in the last bit
    np.testing.assert_allclose(np.vstack([first, rest]), np.array(one_by_one), rtol=1e-12,
                               atol=1e-12)
    blocks.setFMUstate(state)
    np.testing.assert_array_equal(_do_steps(blocks, 247), rest)
    blocks.freeFMUstate(state)
    for fmu, _ in runs:
        fmu.terminate()
        fmu.freeInstance()


def test_an_input_set_between_steps_gives_the_samples_it_gives_after_a_state_restore(tmp_path):
    """The wrapper's caches (the slow right-hand side's time-only part, the fast forces, the
    outputs' early part) go with a state restore; with or without one, an input set at a
    communication point must give the same samples (motion 0: the inputs drive the arm)."""
    unzipdir = extract(str(FMU_PATH), unzipdir=str(tmp_path / "fmu"))
    samples = []
    for restore in (False, True):
        fmu, refs, outputs = _started(unzipdir, f"restore {restore}",
                                      {"motion": 0, "fault_type[2]": 1})
        fmu.doStep(0.0, 0.01)
        if restore:  # a restored state keeps nothing of the evaluations before it
            state = fmu.getFMUstate()
            fmu.setFMUstate(state)
            fmu.freeFMUstate(state)
        fmu.setReal([refs["tau_ff[2]"], refs["q_ref[2]"]], [5.0, 0.1])
        fmu.doStep(0.01, 0.001)
        samples.append(fmu.getReal(outputs))
        fmu.terminate()
        fmu.freeInstance()
    np.testing.assert_array_equal(samples[0], samples[1])


def test_an_input_set_at_a_communication_point_drives_the_whole_next_step(tmp_path):
    """A feed-forward torque set at t = 0, after initialisation, gives the samples of one set
    during it: the next step's every RK4 stage sees it (the arm's start state does not read
    the torque)."""
    unzipdir = extract(str(FMU_PATH), unzipdir=str(tmp_path / "fmu"))
    samples = []
    for during_initialisation in (True, False):
        fmu, refs, outputs = _started(unzipdir, str(during_initialisation), {"motion": 0},
                                      {"tau_ff[2]": 5.0} if during_initialisation else None)
        fmu.setReal([refs["tau_ff[2]"]], [5.0])
        fmu.doStep(0.0, 0.002)
        samples.append(fmu.getReal(outputs))
        fmu.terminate()
        fmu.freeInstance()
    np.testing.assert_array_equal(samples[0], samples[1])


def _copy_without(fmu, prefix: str, path):
    """A copy of an FMU without its members under ``prefix`` (e.g. ``binaries/``)."""
    with zipfile.ZipFile(fmu) as original, zipfile.ZipFile(path, "w") as copy:
        for item in original.infolist():
            if not item.filename.startswith(prefix):
                copy.writestr(item, original.read(item))
    return path


def _has_avx2() -> bool:
    try:
        return " avx2 " in open("/proc/cpuinfo").read().replace("\n", " ")
    except OSError:
        return False


@pytest.mark.skipif(not _has_avx2(), reason="the AVX2 clones run only on a processor with AVX2")
def test_the_wide_clones_give_the_bits_of_the_baseline_build(tmp_path):
    """The committed FMU runs its per-step functions as AVX-512 or AVX2 clones, the widest the
    processor runs (no fused multiply-add: the
    same IEEE operations), built with -fno-trapping-math; a baseline-only build of its sources
    without that flag gives the same samples (C without contraction or fast-math fixes every
    rounding, so any gcc at any optimisation gives these bits: it is built unoptimised, in
    seconds)."""
    from gluondiag.plant import Scenario, simulate

    sources = {name: zipfile.ZipFile(FMU_PATH).read(f"sources/{name}").decode()
               for name in ("model.c", "fmi2_cosim.c")}
    assert sources["model.c"].count("MODEL_WIDE int model_") == 8
    assert sources["fmi2_cosim.c"].count("MODEL_WIDE static void") == 5
    with zipfile.ZipFile(FMU_PATH) as archive:  # the clones are in the binary
        binary = archive.read("binaries/linux64/fault_robot.so")
        assert b"model_fast_force.avx2" in binary and b"model_fast_force.avx512f" in binary
    source_only = _copy_without(FMU_PATH, "binaries/", tmp_path / "source_only.fmu")
    plain_flags = tuple(f for f in UNOPTIMISED_CFLAGS if f != "-fno-trapping-math")
    narrow = build.recompiled(source_only, tmp_path / "narrow.fmu", ("MODEL_WIDE=",), plain_flags)
    with zipfile.ZipFile(narrow) as archive:  # a source-only FMU got a binary, without clones
        assert b"avx2" not in archive.read("binaries/linux64/fault_robot.so")
    scenario = Scenario(motion=2, duration=0.2, faults=(1, 3, 2, 4, 5, 1), seed=5)
    wide, baseline = simulate(scenario), simulate(scenario, narrow)
    for group in ("acc", "q", "qd", "tau_motor"):
        np.testing.assert_array_equal(getattr(baseline, group), getattr(wide, group))


def test_recompiled_refuses_an_fmu_without_sources(tmp_path):
    binary_only = _copy_without(FMU_PATH, "sources/", tmp_path / "binary_only.fmu")
    with pytest.raises(ValueError, match="holds no C sources"):
        build.recompiled(binary_only, tmp_path / "never.fmu")
    assert not (tmp_path / "never.fmu").exists()


@pytest.mark.skipif(shutil.which("cmake") is None, reason="fmpy compile needs cmake")
def test_fmpy_compile_rebuilds_the_binary_from_the_fmus_sources(tmp_path):
    """Another platform's user gets a binary from the FMU's own sources (fmpy's cmake route).
    Built unoptimised (a Release build takes a minute more): any optimisation gives the same
    samples (no contraction, no fast-math)."""
    from fmpy import simulate_fmu

    source_only = _copy_without(FMU_PATH, "binaries/", tmp_path / "fault_robot.fmu")
    result = fmpy_cli("compile", "--configuration", "Debug", str(source_only))
    assert result.returncode == 0, result.stderr[-2000:]
    with zipfile.ZipFile(source_only) as rebuilt:
        assert "binaries/linux64/fault_robot.so" in rebuilt.namelist()
    settings = dict(stop_time=0.3, output_interval=1e-4, start_values={"fault_type[3]": 1})
    ours, theirs = simulate_fmu(str(FMU_PATH), **settings), simulate_fmu(str(source_only), **settings)
    for name in ours.dtype.names:
        np.testing.assert_array_equal(theirs[name], ours[name])
