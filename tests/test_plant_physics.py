"""The plant's physics, on constant-speed runs of joint 3 (paper Section 3, DESIGN §3)."""

import re

import hertz_helpers
import numpy as np
import pytest
from fmpy import read_model_description
from scipy.integrate import solve_ivp
from scipy.linalg import solve_continuous_lyapunov

from gluondiag import bearing
from gluondiag.features import squared_envelope_spectrum
from gluondiag.plant import FMUError, Scenario, simulate
from gluondiag.robot import GLUON_6L3, constant_speed, from_waypoints
from plant_helpers import FMU_PATH, HOUSING_BAND_HZ, MODELICA_DIR, vibration_rms

JOINT, SPEED = 3, 1.5  # rad/s: shaft frequency 23.9 Hz
POSE = np.deg2rad([0.0, 30.0, -60.0, 0.0, 30.0, 0.0])
GEAR = GLUON_6L3.links[JOINT - 1].gear_ratio
SHAFT_HZ = GEAR * SPEED / (2 * np.pi)
SETTLE = 2000  # samples dropped at the start (first impacts, filter transients)


@pytest.fixture(scope="module")
def runs():
    trajectory = constant_speed(JOINT, SPEED, 2.0, fs=1000.0, pose=POSE)
    return {fault: simulate(Scenario(motion=trajectory, faults=_faults(fault), seed=4))
            for fault in (0, 1, 3)}


def _spectrum(signals):
    return squared_envelope_spectrum(signals.acc[SETTLE:, JOINT - 1], signals.fs,
                                     band=HOUSING_BAND_HZ)


def _prominence(freqs, ses, target, tolerance=0.02):
    """Largest SES value within ±2 % of ``target``, over the median SES of 10-500 Hz."""
    window = (freqs > target * (1 - tolerance)) & (freqs < target * (1 + tolerance))
    return ses[window].max() / np.median(ses[(freqs > 10) & (freqs < 500)])


BPFO, BPFI = float(bearing.bpfo(SHAFT_HZ)), float(bearing.bpfi(SHAFT_HZ))


def test_outer_race_fault_rings_at_bpfo(runs):
    freqs, ses = _spectrum(runs[3])
    band = (freqs > 10) & (freqs < 500)
    assert abs(freqs[band][np.argmax(ses[band])] - BPFO) <= 0.02 * BPFO
    assert _prominence(freqs, ses, BPFO) > 20
    assert _prominence(freqs, ses, BPFO) > 4 * _prominence(*_spectrum(runs[0]), BPFO)


def test_inner_race_fault_rings_at_bpfi_with_shaft_sidebands(runs):
    freqs, ses = _spectrum(runs[1])
    assert _prominence(freqs, ses, BPFI) > 8
    assert _prominence(freqs, ses, BPFI) > 3 * _prominence(*_spectrum(runs[0]), BPFI)
    for sideband in (BPFI - SHAFT_HZ, BPFI + SHAFT_HZ):
        assert _prominence(freqs, ses, sideband) > 5
    assert _prominence(freqs, ses, SHAFT_HZ) > 5  # the load zone turns with the shaft


BALL = {"bearings.strike_probability": 1.0}  # the defect on the contact track in every spin
BSF2, FTF = 2 * float(bearing.bsf(SHAFT_HZ)), float(bearing.ftf(SHAFT_HZ))


@pytest.fixture(scope="module")
def ball_runs():
    """Joint 3's ball defect striking in every spin, and at the plant's default share."""
    trajectory = constant_speed(JOINT, SPEED, 2.0, fs=1000.0, pose=POSE)
    return {name: simulate(Scenario(motion=trajectory, faults=_faults(6), seed=4,
                                    parameters=parameters))
            for name, parameters in (("every spin", BALL), ("default", {}))}


def test_ball_fault_rings_at_twice_bsf_with_cage_sidebands_and_not_at_the_races(runs, ball_runs):
    freqs, ses = _spectrum(ball_runs["every spin"])
    healthy = _spectrum(runs[0])
    band = (freqs > 10) & (freqs < 500)
    assert abs(freqs[band][np.argmax(ses[band])] - BSF2) <= 0.02 * BSF2
    assert _prominence(freqs, ses, BSF2) > 3 * _prominence(*healthy, BSF2)
    for line in (BSF2 - FTF, BSF2 + FTF, FTF):  # the cage carries the ball through the load zone
        assert _prominence(freqs, ses, line) > 2 * _prominence(*healthy, line)
    for race_line in (BPFO, BPFI):
        assert _prominence(freqs, ses, race_line) < 0.5 * _prominence(freqs, ses, BSF2)


def test_a_ball_defect_off_the_track_in_most_spins_rings_weaker(ball_runs):
    """At the default strike share (about one spin in five) the 2 x BSF line sinks toward the
    background, as on real ball faults; the share is the geometry's."""
    every, default = (_prominence(*_spectrum(ball_runs[name]), BSF2)
                      for name in ("every spin", "default"))
    assert default < 0.6 * every
    start = {v.name: float(v.start) for v in read_model_description(str(FMU_PATH)).modelVariables
             if v.causality == "parameter"}
    assert start["bearings.strike_probability"] == pytest.approx(
        bearing.ball_strike_probability(bearing.DEFAULT_DEFECT_WIDTH_M))


def test_healthy_run_shows_neither(runs):
    freqs, ses = _spectrum(runs[0])
    for frequency in (BPFO, BPFI):
        assert _prominence(freqs, ses, frequency) < 8


def test_fault_is_strongest_at_its_joint_and_weaker_at_the_neighbours(runs):
    healthy = vibration_rms(runs[0].acc[SETTLE:], runs[0].fs)
    faulty = vibration_rms(runs[3].acc[SETTLE:], runs[3].fs)
    added = faulty - healthy
    j = JOINT - 1
    assert np.argmax(faulty) == j
    assert added[j] > added[j - 1] > 0 and added[j] > added[j + 1] > 0
    assert faulty[j - 1] > 1.1 * healthy[j - 1] and faulty[j + 1] > 1.1 * healthy[j + 1]


def test_impacts_stop_when_the_joint_stops():
    start = POSE.copy()
    end = POSE.copy()
    end[JOINT - 1] += 1.5
    trajectory = from_waypoints([0.0, 1.2, 2.4], [start, end, end], fs=1000.0)
    signals = simulate(Scenario(motion=trajectory, faults=_faults(3), seed=5, noise_std=0.0,
                                parameters={"bearings.background": 0.0}))
    moving = vibration_rms(signals.acc[3000:11000], signals.fs)[JOINT - 1]
    stopped = vibration_rms(signals.acc[14000:], signals.fs)[JOINT - 1]
    assert moving > 0.01 and stopped < 1e-3 * moving


def test_the_modelica_constants_give_the_papers_hertz_forces():
    """The plant's impact amplitude K δ(w)^1.5, its constants read from the Modelica source and δ
    from the geometry, is the paper's P_o = 0.4311 N, P_i = 0.7950 N (its convention)."""
    source = (MODELICA_DIR / "GluonRobot" / "Gluon6L3Data.mo").read_text()

    def constant(name):
        return float(re.search(rf"Real {name}\(.*?\) = ([^ ]+) ", source)[1])

    assert constant("ball_radius") == pytest.approx(hertz_helpers.BALL_DIAMETER / 2)
    for race, paper in (("outer", 0.4311), ("inner", 0.7950)):
        assert constant(f"{race}_race_radius") == pytest.approx(hertz_helpers.raceway_radius(race))
        widths = np.array([0.2e-3, 0.5e-3, 1e-3])
        force = constant(f"{race}_contact_stiffness") * hertz_helpers.deformation(race, widths)**1.5
        assert force[1] == pytest.approx(paper, rel=5e-3)
        assert force == pytest.approx(hertz_helpers.paper_force(race, widths), rel=0.015)


# One housing alone with its sensor axis a principal axis: a one-mass oscillator driven by the
# bearing's Y force only, every impact of the same size and the impacts periodic.
HOUSING_ALONE = {"housings.coupling": 0.0, "housings.axis_angle": 0.0, "housings.f2_ratio": 1.0,
                 "bearings.spread": 0.0, "bearings.slip": 0.0, "bearings.background": 0.0}
IMPACT_FS = 50_000.0  # the FMU's fast step
SLOW = 0.7  # rad/s: impacts 17 ms (IF) or 25 ms (OF) apart, each ringing down in ~10 ms


def unit_impact_energy() -> float:
    """∫ a² dt [m²/s³] of the FMU's joint-3 housing (its own parameters) after an impact of
    1 N: m ÿ + c ẏ + k y = 16 s² (1 − s)², s = t/τ < 1, from rest."""
    start = {v.name: float(v.start) for v in read_model_description(str(FMU_PATH)).modelVariables
             if v.causality == "parameter"}
    mass, tau = start[f"housings.mass[{JOINT}]"], start["bearings.impact_duration"]
    omega = 2 * np.pi * start[f"housings.f1[{JOINT}]"]
    k, c = mass * omega**2, 2 * start["housings.zeta"] * mass * omega
    system = np.array([[0.0, 1.0], [-k / mass, -c / mass]])

    def during_pulse(t, state):  # y, v and the running integral of a²
        s = t / tau
        a = (16 * s**2 * (1 - s) ** 2 - k * state[0] - c * state[1]) / mass
        return [state[1], a, a * a]

    pulse = solve_ivp(during_pulse, (0.0, tau), [0.0, 0.0, 0.0], method="DOP853", rtol=1e-11,
                      atol=1e-30).y[:, -1]
    # the free ringing after it: ∫ (C x)² dt = x' W x with A'W + WA = −C'C
    output = system[1:]
    gramian = solve_continuous_lyapunov(system.T, -output.T @ output)
    return pulse[2] + pulse[:2] @ gramian @ pulse[:2]


def measured_impact_force(code: int, width: float) -> float:
    """Joint 3's impact force [N] read off the FMU's accelerometer: each impact's vibration
    energy over that of a 1 N impact. An inner-race impact is weighted by the load zone and
    turned with the shaft, ½(1 + cos θ) cos θ on Y, θ the shaft angle up to a fitted phase."""
    trajectory = constant_speed(JOINT, SLOW, 1.0, fs=1000.0, pose=POSE)
    faulty, healthy = (simulate(Scenario(motion=trajectory, faults=_faults(c), defect_width=width,
                                         noise_std=0.0, seed=4, fs=IMPACT_FS,
                                         parameters=HOUSING_ALONE)) for c in (code, 0))
    vibration = faulty.acc[:, JOINT - 1] - healthy.acc[:, JOINT - 1]  # less the rigid body's
    rate = (bearing.bpfi if code == 1 else bearing.bpfo)(GEAR * SLOW / (2 * np.pi))  # [Hz]
    starts = _impact_starts(vibration, IMPACT_FS / rate)
    energy = np.add.reduceat(vibration**2, starts)[:-1] / IMPACT_FS  # whole impacts only
    amplitude = np.sqrt(energy / unit_impact_energy())[:, None]
    if code == 1:
        theta = GEAR * faulty.q[starts[:-1], JOINT - 1][:, None] + np.linspace(0, 2 * np.pi, 3600)
        weight = np.abs(0.5 * (1 + np.cos(theta)) * np.cos(theta))
    else:
        weight = np.ones_like(amplitude)
    scale = (amplitude * weight).sum(0) / (weight**2).sum(0)  # least squares at each phase
    return float(scale[np.argmin(((amplitude - scale * weight) ** 2).sum(0))])


def _impact_starts(vibration, nominal_period: float) -> np.ndarray:
    """Sample indices just before every impact, quiet ones too: the loud impacts' onsets
    fitted by a period and a phase."""
    loud = np.abs(vibration) > 0.05 * np.abs(vibration).max()
    rises = np.flatnonzero(loud & ~np.roll(loud, 1))
    onsets = rises[np.diff(rises, prepend=-len(vibration)) > nominal_period / 3]
    period, first = np.polyfit(np.round((onsets - onsets[0]) / nominal_period), onsets, 1)
    starts = np.round(first % period + period * np.arange(len(vibration) // period) - 5)
    return starts[(starts >= 0) & (starts < len(vibration))].astype(int)


@pytest.mark.parametrize("code, width, paper", [(3, 0.5e-3, 0.4311), (1, 0.5e-3, 0.7950),
                                                (3, 1e-3, None)])
def test_the_fmus_impacts_carry_the_hertz_force(code, width, paper):
    """The FMU's own output: the impact force its accelerometer shows is the paper's at
    0.5 mm, and the independent Hertz solution's (paper convention) at 1 mm."""
    race = "inner" if code == 1 else "outer"
    expected = paper or hertz_helpers.paper_force(race, width)
    assert measured_impact_force(code, width) == pytest.approx(expected,
                                                               rel=0.01 if paper else 0.015)


def _faults(code: int) -> tuple:
    faults = [0] * 6
    faults[JOINT - 1] = code
    return tuple(faults)


def test_a_payload_loads_the_motors_and_their_bearings_impacts():
    """The FMU's payload: the motor torques carry its share (the feed-forward knows it, so the
    arm tracks as well), and a defect's impacts grow by the bearing's load over the bare arm's
    reference load, 1 + |payload share of the motor torque| / reference (the plant's model,
    computed here from gluondiag.robot and the generated constants)."""
    from gluondiag.plant.modelica_data import reference_motor_torque
    from gluondiag.robot.dynamics import payload_torque

    joint, mass = 2, 0.5
    trajectory = constant_speed(joint, 0.6, 1.5, fs=1000.0, pose=np.zeros(6))
    faults = [0] * 6
    faults[joint - 1] = 3
    runs = {(m, f): simulate(Scenario(motion=trajectory, payload_kg=m, seed=7,
                                      faults=tuple(faults) if f else (0,) * 6))
            for m in (0.0, mass) for f in (False, True)}
    bare, loaded = runs[0.0, False], runs[mass, False]
    q, qd = loaded.q[::10], loaded.qd[::10]
    share = mass * payload_torque(q, qd, np.zeros_like(q)) / GLUON_6L3.gear_ratio
    np.testing.assert_allclose((loaded.tau_motor - bare.tau_motor)[::10][200:, joint - 1],
                               share[200:, joint - 1], rtol=0.05, atol=2e-4)
    assert np.abs(loaded.q - bare.q).max() < 1e-4
    impacts = {m: runs[m, True].acc[:, joint - 1] - runs[m, False].acc[:, joint - 1]
               for m in (0.0, mass)}
    measured = vibration_rms(impacts[mass][2000:, None], loaded.fs)[0] / \
        vibration_rms(impacts[0.0][2000:, None], bare.fs)[0]
    factor = 1 + np.abs(share[200:, joint - 1]) / reference_motor_torque()[joint - 1]
    assert factor.mean() > 1.2                     # the payload loads this bearing markedly
    assert measured == pytest.approx(np.sqrt(np.mean(factor**2)), rel=0.03)
    with pytest.raises(FMUError, match="payload"):
        simulate(Scenario(motion=trajectory, payload_kg=9.0, duration=0.1))
