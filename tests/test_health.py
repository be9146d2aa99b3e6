"""gluondiag.health: the spall growth law, the trend (onset, growth, remaining life, alarm), the
health store and `gluondiag history`."""

from __future__ import annotations

import math
import os
import sqlite3
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from scipy import stats
from scipy.integrate import solve_ivp

from gluondiag import cli
from gluondiag.health.growth import SpallGrowth, joint_duty
from gluondiag.health.history import draw_history
from gluondiag.health.verdicts import (HEARD, attribute_to_neighbours, column_trend,
                                       joint_columns)
from gluondiag.health.store import SCHEMA_VERSION, HealthStore, StoreError, Verdict
from gluondiag.health.trend import (OnsetRule, crossing_interval, find_onset, fit_growth,
                                    joint_trend, onset_rule)
from gluondiag.robot import motion

# --- growth ----------------------------------------------------------------------------------


@pytest.mark.parametrize("beta", [1.0, 1.5, 0.5])
def test_the_growth_law_solves_its_rate_equation(beta):
    """The closed form against the rate equation integrated numerically, at twice the load."""
    law = SpallGrowth(rate=0.08, initial_width_m=0.1e-3, width_exponent=beta)
    load = 1.3
    solved = solve_ivp(lambda n, w: 0.08 * load ** 3 * 1e-3 * (w / 1e-3) ** beta, (0, 12),
                       [0.1e-3], t_eval=[3.0, 12.0], rtol=1e-10, atol=1e-15)
    assert law.width_m([3.0, 12.0], load) == pytest.approx(solved.y[0], rel=1e-6)
    assert law.cycles_to(float(solved.y[0][-1]), load) == pytest.approx(12e6, rel=1e-6)


def test_the_rate_grows_with_the_cube_of_the_load_and_past_one_diverges():
    law = SpallGrowth(rate=0.05, initial_width_m=0.2e-3)
    assert law.cycles_to(0.6e-3, 1.0) / law.cycles_to(0.6e-3, 2.0) == pytest.approx(8.0)
    fast = SpallGrowth(rate=0.05, initial_width_m=0.2e-3, width_exponent=2.0)
    assert np.isinf(fast.width_m(1e3)) and fast.cycles_to(0.1e-3) == 0.0


@pytest.mark.parametrize("fields, message", [
    ({"rate": 0.0}, "rate must be positive"), ({"initial_width_m": -1e-4}, "initial_width_m"),
    ({"load_exponent": -1.0}, "load_exponent"), ({"width_exponent": math.nan}, "width_exponent")])
def test_a_growth_law_refuses_bad_parameters(fields, message):
    with pytest.raises(ValueError, match=message):
        SpallGrowth(**{"rate": 0.05, "initial_width_m": 1e-4, **fields})


def test_a_programs_duty_follows_its_speed_and_its_load():
    """Motion 1 is the reference load; a payload loads the arm's joints more; a program played
    at half speed turns the motors half as often per hour."""
    reference, loaded = joint_duty(motion(1)), joint_duty(motion(1), payload_kg=3.0)
    assert reference.load_ratio == pytest.approx(np.ones(6), rel=1e-3)
    assert np.all(loaded.load_ratio[1:3] > 1.2)
    assert joint_duty(motion(1).at_speed(0.5)).revolutions_per_hour == pytest.approx(
        reference.revolutions_per_hour / 2, rel=1e-6)
    assert reference.mcycles_per_hour(6, "inner race") > reference.mcycles_per_hour(
        6, "outer race") > 0
    with pytest.raises(ValueError, match="location must be one of"):
        reference.mcycles_per_hour(6, "cage")


def test_a_historys_windows_fall_anywhere_in_its_programs_cycle():
    """A monitor samples a program at any phase: the windows' cycle starts are uniform over
    the cycle, the same on every call, and the width grows from window to window."""
    plan = draw_history(np.random.default_rng(5), "r1", every_hours=2.0)
    runs, again = plan.scenarios(10.0), plan.scenarios(10.0)
    period = plan.program().period
    starts = np.array([run.cycle_start for run in runs])
    assert len(runs) > 40 and np.all((starts >= 0) & (starts < period))
    assert starts.tolist() == [run.cycle_start for run in again]
    assert stats.kstest(starts / period, "uniform").pvalue > 0.01
    widths = [max(run.defect_width) for run in runs]
    assert np.all(np.diff(widths) >= 0) and widths[-1] >= 0.7e-3


# --- trend -----------------------------------------------------------------------------------


def test_the_onset_rule_holds_its_false_onsets_on_healthy_joints():
    """Healthy verdicts at 2 % false alarms, hourly: the rule's onsets per day stay under the
    bound it states (counted over 400 000 simulated verdicts), and a stricter bound needs a
    larger k."""
    rule = onset_rule(0.02, 24.0, 2e-2, n=8)
    rng = np.random.default_rng(0)
    faulty = rng.random(2_000_000) < 0.02
    counts = np.convolve(faulty, np.ones(rule.n, dtype=int))[:len(faulty)]
    fires = np.flatnonzero((counts >= rule.k) & faulty)  # where a new verdict completes k
    assert rule.k == 3  # the bound expects 124 such verdicts here
    assert 0.7 <= len(fires) / (len(faulty) / 24.0) / rule.false_onsets_per_day <= 1.15
    assert onset_rule(0.02, 24.0, 1e-6, n=8).k > rule.k
    with pytest.raises(ValueError, match="ask for a longer n"):
        onset_rule(0.3, 24.0, 1e-6, n=3)
    with pytest.raises(ValueError, match="false_alarm_rate must be below 1"):
        onset_rule(1.0, 24.0, 1e-3)


def test_the_onset_is_the_first_faulty_verdict_of_the_run_that_fires():
    rule = OnsetRule(k=3, n=5, false_onsets_per_day=0.0)
    assert find_onset([1, 0, 0, 0, 0, 1, 0, 1, 1, 1], rule) == 5
    assert find_onset([1, 0, 0, 1, 0, 0, 1], rule) is None


def _history(rng, rate=0.004, start=0.2e-3, hours=np.arange(0.0, 300.0, 2.0), noise=0.08,
             bias=0.0):
    """Width estimates of an exponentially growing spall (relative noise, a shared bias)."""
    true = start * np.exp(rate * hours)
    return true, true * np.exp(bias + noise * rng.standard_normal(len(hours)))


@pytest.mark.parametrize("bias_sd", [0.0, 0.1])
def test_the_life_interval_covers_the_true_crossing_as_often_as_it_says(bias_sd):
    """400 histories whose estimates scatter by 8 % (and share a bias of ``bias_sd``), without
    intervals (they weigh alike): the 80 % interval of the time the width reaches 0.7 mm holds
    the true time on 0.74-0.86 of them."""
    rng = np.random.default_rng(1)
    hours = np.arange(0.0, 200.0, 4.0)
    covered = []
    for _ in range(400):
        rate = rng.uniform(0.003, 0.006)
        _, estimates = _history(rng, rate=rate, hours=hours,
                                bias=bias_sd * rng.standard_normal())
        fit = fit_growth(hours, estimates)
        _, low, high = crossing_interval(fit, 0.7e-3, 0.8, bias_sd=bias_sd)
        covered.append(low <= math.log(0.7e-3 / 0.2e-3) / rate <= high)
    assert 0.74 <= np.mean(covered) <= 0.86


def test_estimates_weigh_by_their_intervals():
    """An error constant in metres (0.03 mm), each estimate with its interval: the weighted fit
    covers the true crossing at its 80 % (0.74-0.86), the unweighted one less often or wider."""
    rng = np.random.default_rng(4)
    hours = np.arange(0.0, 150.0, 3.0)
    covered, widths = {True: [], False: []}, {True: [], False: []}
    for _ in range(400):
        rate = rng.uniform(0.006, 0.009)
        true = 0.2e-3 * np.exp(rate * hours)
        estimates = true + 0.03e-3 * rng.standard_normal(len(hours))
        intervals = np.column_stack([estimates - 0.05e-3, estimates + 0.05e-3])
        for weighted in (True, False):
            fit = fit_growth(hours, estimates, intervals if weighted else None)
            _, low, high = crossing_interval(fit, 0.7e-3, 0.8)
            covered[weighted].append(low <= math.log(0.7e-3 / 0.2e-3) / rate <= high)
            widths[weighted].append(high - low)
    assert 0.74 <= np.mean(covered[True]) <= 0.86
    assert (np.mean(covered[False]) < 0.74
            or np.median(widths[False]) > 1.2 * np.median(widths[True]))


def test_a_healthy_joint_stays_ok_and_a_growing_spall_goes_watch_plan_act():
    rng = np.random.default_rng(2)
    hours = np.arange(0.0, 400.0, 1.0)
    healthy = joint_trend(hours, rng.random(hours.size) < 0.01, np.full(hours.size, np.nan),
                          false_alarm_rate=0.01)
    assert healthy.alarm == "ok" and math.isnan(healthy.onset_hours)
    true, estimates = _history(rng, rate=0.01, start=0.05e-3, hours=hours)
    faulty = true > 0.3e-3  # found from 0.3 mm on (crossed at 179 h)
    levels = {}
    for end in (185, 200, 230, 250):  # 5 estimates: the growth is not yet significant
        trend = joint_trend(hours[:end], faulty[:end], np.where(faulty, estimates, np.nan)[:end],
                            false_alarm_rate=0.01, plan_hours=30, act_hours=15)
        levels[end] = trend.alarm
    assert levels == {185: "watch", 200: "watch", 230: "plan", 250: "act"}
    assert trend.onset_hours == pytest.approx(179.0, abs=1.0)
    assert trend.rate_per_hour == pytest.approx(0.01, rel=0.1)
    truth = math.log(0.7e-3 / 0.05e-3) / 0.01 - hours[249]
    low, high = trend.life_interval_hours
    assert low <= truth <= high and high - low < 40


def test_a_width_already_past_failure_acts_whatever_the_trend():
    hours = np.arange(10.0)
    intervals = np.r_[np.full((5, 2), np.nan), np.tile([0.75e-3, 0.85e-3], (5, 1))]
    trend = joint_trend(hours, np.r_[np.zeros(5), np.ones(5)] > 0,
                        np.r_[np.full(5, np.nan), np.full(5, 0.8e-3)], intervals,
                        false_alarm_rate=0.01)
    assert trend.alarm == "act"


@pytest.mark.parametrize("call, message", [
    (lambda: joint_trend([], [], [], false_alarm_rate=0.01), "no verdicts"),
    (lambda: joint_trend([1.0, 0.0], [0, 0], [np.nan] * 2, false_alarm_rate=0.01),
     "non-decreasing"),
    (lambda: joint_trend([0.0], [0, 0], [np.nan], false_alarm_rate=0.01), "one length"),
    (lambda: joint_trend([0.0], [0], [np.nan], false_alarm_rate=0.01, coverage=1.0),
     "coverage"),
    (lambda: joint_trend([0.0], [0], [np.nan], false_alarm_rate=-1), "false_alarm_rate")])
def test_a_trend_refuses_bad_input(call, message):
    with pytest.raises(ValueError, match=message):
        call()


# --- store -----------------------------------------------------------------------------------


def verdict(robot="cell-1", joint=3, hours=1.0, state="IF", **fields):
    return Verdict(robot=robot, joint=joint, hours=hours, state=state, **fields)


def test_the_store_keeps_each_robots_verdicts_in_time_order(tmp_path):
    path = tmp_path / "health.db"
    with HealthStore(path) as store:
        store.add([verdict(hours=2.0, width_mm=0.4, width_low_mm=0.3, width_high_mm=0.5,
                           p_faulty=0.97, false_alarm_rate=0.01, evidence={"statistic": 3.2}),
                   verdict(joint=1, hours=2.0, state="Norm"), verdict(hours=1.0, state="Norm")])
        store.add([verdict(robot="cell-2", joint=6, hours=5.0, state="OFZ")])
    with HealthStore(path, create=False) as store:  # reopened: nothing lost
        assert store.robots() == ["cell-1", "cell-2"]
        history = store.history("cell-1")
        assert [(v.hours, v.joint, v.state) for v in history] == [
            (1.0, 3, "Norm"), (2.0, 1, "Norm"), (2.0, 3, "IF")]
        last = history[-1]
        assert (last.width_mm, last.p_faulty, last.evidence) == (0.4, 0.97, {"statistic": 3.2})
        assert math.isnan(history[0].width_mm) and last.faulty and not history[0].faulty
        assert [v.joint for v in store.history("cell-1", joint=3)] == [3, 3]
        assert store.last_hours("cell-2") == 5.0 and store.last_hours("new") == 0.0
        with pytest.raises(StoreError, match=r"no robot 'cell-9' in the store \(robots: cell-1"):
            store.history("cell-9")


def test_another_tool_reads_the_documented_schema(tmp_path):
    """The sqlite3 command line (another tool) lists the tables and reads a verdict."""
    path = tmp_path / "health.db"
    with HealthStore(path) as store:
        store.add([verdict(width_mm=0.42)])
    query = ("SELECT r.name, v.joint, v.state, v.width_mm FROM verdicts v JOIN robots r "
             "ON r.id = v.robot_id; SELECT value FROM meta WHERE key = 'schema_version';")
    done = subprocess.run(["sqlite3", str(path), query], capture_output=True, text=True,
                          check=True)
    assert done.stdout.split() == ["cell-1|3|IF|0.42", str(SCHEMA_VERSION)]


@pytest.mark.parametrize("bad, message", [
    (verdict(state="XX"), "unknown state 'XX'"), (verdict(joint=7), "joint must be 1 to 6"),
    (verdict(hours=math.inf), "hours must be finite"), (verdict(robot=" "), "a robot name"),
    (verdict(width_mm=math.inf), "finite or NaN")])
def test_the_store_refuses_a_bad_verdict_and_keeps_the_others(tmp_path, bad, message):
    with HealthStore(tmp_path / "h.db") as store:
        store.add([verdict()])
        with pytest.raises(ValueError, match=message):
            store.add([verdict(hours=2.0), bad])
        assert len(store.history("cell-1")) == 1  # the batch is refused whole


def test_a_store_of_a_newer_schema_another_database_or_a_corrupt_file_is_refused(tmp_path):
    newer = tmp_path / "newer.db"
    with HealthStore(newer):
        pass
    with sqlite3.connect(newer) as connection:
        connection.execute("UPDATE meta SET value = '99' WHERE key = 'schema_version'")
    with pytest.raises(StoreError, match="schema version 99, newer than this gluondiag"):
        HealthStore(newer)
    other = tmp_path / "other.db"
    with sqlite3.connect(other) as connection:
        connection.execute("CREATE TABLE parts (id INTEGER)")
    with pytest.raises(StoreError, match=r"not a gluondiag health store \(tables: parts\)"):
        HealthStore(other)
    corrupt = tmp_path / "corrupt.db"
    corrupt.write_bytes(b"this is not a database" * 100)
    with pytest.raises(StoreError, match="cannot read the health store .*corrupt.db"):
        HealthStore(corrupt)
    with pytest.raises(StoreError, match="no store at"):
        HealthStore(tmp_path / "none.db", create=False)
    with pytest.raises(StoreError, match="cannot open store"):
        HealthStore("nosuchdialect://somewhere/db")


def test_a_store_of_schema_1_is_upgraded_and_keeps_its_verdicts(tmp_path):
    path = tmp_path / "old.db"
    with HealthStore(path) as store:
        store.add([verdict(width_mm=0.3)])
    with sqlite3.connect(path) as connection:  # as 0.9.6's first step wrote it
        connection.execute("DROP TABLE spectra")
        connection.execute("UPDATE meta SET value = '1' WHERE key = 'schema_version'")
    with HealthStore(path) as store:
        assert store.history("cell-1")[0].width_mm == 0.3
        store.set_spectra("cell-1", 1.0, {3: ([1.0, 2.0], [-3.0, -4.5])})
        assert store.spectrum("cell-1", 3) == (1.0, [1.0, 2.0], [-3.0, -4.5])
    with sqlite3.connect(path) as connection:
        assert connection.execute("SELECT value FROM meta WHERE key = 'schema_version'"
                                  ).fetchone() == (str(SCHEMA_VERSION),)


def test_a_joints_latest_spectrum_replaces_the_one_before(tmp_path):
    with HealthStore(tmp_path / "h.db") as store:
        store.add([verdict()])
        store.set_spectra("cell-1", 1.0, {3: ([1.0], [0.0]), 4: ([1.0], [5.0])})
        store.set_spectra("cell-1", 2.0, {3: ([1.0, 1.05], [2.0, 1.0])})
        assert store.spectrum("cell-1", 3) == (2.0, [1.0, 1.05], [2.0, 1.0])
        assert store.spectrum("cell-1", 4) == (1.0, [1.0], [5.0])
        assert store.spectrum("cell-1", 5) is None
        with pytest.raises(StoreError, match="store its verdicts first"):
            store.set_spectra("cell-2", 1.0, {1: ([1.0], [0.0])})


def test_a_windows_order_spectrum_shows_the_outer_races_line():
    """Joint 3 turning at constant speed with an outer-race defect: its spectrum peaks at BPFO
    (3.585 orders), 20 dB over its median; the healthy run's 10 dB less."""
    from gluondiag.bearing import bearing_orders
    from gluondiag.features import OrderTrackingFeatures
    from gluondiag.health.spectra import joint_order_spectra
    from gluondiag.plant import Scenario, simulate
    from gluondiag.robot import constant_speed

    pose = np.deg2rad([0.0, 30.0, -60.0, 0.0, 30.0, 0.0])
    program = constant_speed(3, 1.5, 2.0, fs=1000.0, pose=pose)
    bpfo = bearing_orders()["bpfo"]
    rises = []
    for faults in ("3=OFZ", "Norm"):
        run = simulate(Scenario(motion=program, faults=faults, seed=4))
        window = np.column_stack([run.acc, run.q]).astype(np.float32)
        tracker = OrderTrackingFeatures(fs=run.fs).fit(window[None])
        orders, level = joint_order_spectra(window, tracker)[3]
        near = np.abs(orders - bpfo) < 0.1
        rises.append(level[near].max() - np.median(level))
    assert rises[0] > 20.0 and rises[1] < rises[0] - 10.0


POSTGRES_URL = os.environ.get("GLUONDIAG_TEST_POSTGRES_URL")


@pytest.mark.skipif(POSTGRES_URL is None, reason="no PostgreSQL server given: set "
                    "GLUONDIAG_TEST_POSTGRES_URL=postgresql+psycopg://USER@HOST:PORT/DB (a "
                    "database the test may empty) to run it")
def test_a_postgresql_store_keeps_verdicts_spectra_and_its_schema():
    import sqlalchemy as sa

    engine = sa.create_engine(POSTGRES_URL)
    with engine.begin() as connection:  # a database of the test's own
        for table in ("spectra", "verdicts", "robots", "meta"):
            connection.execute(sa.text(f"DROP TABLE IF EXISTS {table}"))
    engine.dispose()
    with HealthStore(POSTGRES_URL) as store:
        store.add([verdict(hours=float(h), width_mm=0.3 + 0.01 * h, width_low_mm=0.25,
                           width_high_mm=0.4, false_alarm_rate=0.01) for h in range(20)])
        store.set_spectra("cell-1", 19.0, {3: ([1.0, 2.0], [0.5, -1.5])})
    with HealthStore(POSTGRES_URL, create=False) as store:
        history = store.history("cell-1", joint=3)
        assert [v.hours for v in history] == [float(h) for h in range(20)]
        assert store.spectrum("cell-1", 3) == (19.0, [1.0, 2.0], [0.5, -1.5])
        assert store.columns("cell-1")["width_mm"][-1] == pytest.approx(0.49)
    engine = sa.create_engine(POSTGRES_URL)
    with engine.begin() as connection:
        connection.execute(sa.text("UPDATE meta SET value = '99' WHERE key = 'schema_version'"))
    engine.dispose()
    with pytest.raises(StoreError, match="schema version 99"):
        HealthStore(POSTGRES_URL)


WRITER = textwrap.dedent("""
    import sys
    from gluondiag.health.store import HealthStore, Verdict
    store = HealthStore(sys.argv[1])
    for k in range(100_000):
        store.add([Verdict("r", joint, float(k), "Norm") for joint in range(1, 7)])
        print(k, flush=True)
""")


def test_a_monitor_killed_mid_write_loses_at_most_the_verdicts_in_flight(tmp_path):
    path = tmp_path / "h.db"
    writer = subprocess.Popen([sys.executable, "-c", WRITER, str(path)], stdout=subprocess.PIPE,
                              text=True)
    confirmed = [writer.stdout.readline() for _ in range(40)]
    with HealthStore(path, create=False) as reader:  # a reader while the writer writes
        assert len(reader.history("r")) >= 6 * 40
    writer.kill()
    writer.wait()
    done = int(confirmed[-1]) + 1 + sum(1 for _ in writer.stdout)
    with HealthStore(path, create=False) as store:
        history = store.history("r")
    assert len(history) % 6 == 0 and done * 6 <= len(history) <= (done + 1) * 6
    with sqlite3.connect(path) as connection:
        assert connection.execute("PRAGMA integrity_check").fetchone() == ("ok",)


def test_a_faulty_verdict_beside_a_wider_fault_in_the_same_window_is_heard():
    """Only a neighbour (j - 1, j + 1) faulty in the same window with a wider estimate
    explains a fault; the heard verdicts leave the joint's trend."""
    rows = [(3, 1.0, "OFZ", 0.5), (4, 1.0, "OFZ", 0.3), (6, 1.0, "IF", 0.2),  # 4 heard
            (3, 2.0, "OFZ", 0.3), (4, 2.0, "OFZ", 0.3),  # equal: neither
            (3, 3.0, "Norm", math.nan), (4, 3.0, "IF", 0.2), (5, 3.0, "OF+OF", 0.6),  # 4 heard
            (2, 4.0, "IF", 0.6), (4, 4.0, "IF", 0.2), (5, 5.0, "IF", 0.7), (4, 6.0, "IF", 0.2),
            (1, 7.0, "IF", math.nan), (2, 7.0, "OFZ", 0.5)]  # no width: never heard
    columns = {"joint": np.array([r[0] for r in rows]), "hours": np.array([r[1] for r in rows]),
               "state": np.array([r[2] for r in rows], dtype=object),
               "width_mm": np.array([r[3] for r in rows]),
               "width_low_mm": np.full(len(rows), math.nan),
               "width_high_mm": np.full(len(rows), math.nan),
               "false_alarm_rate": np.full(len(rows), 1e-3)}
    attributed = attribute_to_neighbours(columns)
    heard = [(int(j), float(h)) for j, h, state in zip(columns["joint"], columns["hours"],
                                                       attributed["state"]) if state == HEARD]
    assert heard == [(4, 1.0), (4, 3.0)]
    assert list(columns["state"]).count(HEARD) == 0  # the stored verdicts are not changed
    assert column_trend(joint_columns(columns, 4), n=2).onset_hours == 1.0
    assert column_trend(joint_columns(attributed, 4), n=2).onset_hours == 2.0


# --- the command line ------------------------------------------------------------------------


def test_history_prints_each_joints_trend_and_alarm(tmp_path, capsys):
    path = tmp_path / "health.db"
    rng = np.random.default_rng(3)
    hours = np.arange(0.0, 200.0, 1.0)  # the width reaches 0.7 mm at 264 h
    true, estimates = _history(rng, rate=0.01, start=0.05e-3, hours=hours)
    with HealthStore(path) as store:
        for h, w, e in zip(hours, true, estimates):
            found = w > 0.3e-3
            store.add([verdict(joint=2, hours=h, state="IF" if found else "Norm",
                               width_mm=1e3 * e if found else math.nan,
                               width_low_mm=0.8e3 * e if found else math.nan,
                               width_high_mm=1.2e3 * e if found else math.nan,
                               false_alarm_rate=0.01),
                       verdict(joint=5, hours=h, state="Norm", false_alarm_rate=0.01),
                       # joint 3 hears joint 2's spall in two windows of three, sized narrower
                       verdict(joint=3, hours=h, state="OFZ" if found and h % 3 else "Norm",
                               width_mm=0.6e3 * e, width_low_mm=0.5e3 * e,
                               width_high_mm=0.7e3 * e, false_alarm_rate=0.01)])
    assert cli.main(["history", "--store", str(path), "--plan-hours", "100", "--act-hours",
                     "20"]) == 0
    out = capsys.readouterr().out
    rows = {line.split()[0]: line.split() for line in out.splitlines() if line.startswith("J")}
    assert set(rows) == {"J2", "J3", "J5"}
    assert rows["J2"][2] == "IF" and rows["J2"][-1] == "plan" and rows["J5"][-1] == "ok"
    assert rows["J3"][-1] == "ok"
    assert "robot cell-1: 600 verdicts to 199.0 operating hours" in out
    low, high = (float(x) for x in rows["J2"][-2].split("–"))
    assert low <= 264 - 199 <= high
    assert cli.main(["history", "--store", str(path), "--joint", "5", "--verdicts"]) == 0
    assert len(capsys.readouterr().out.splitlines()) == 4 + 200


def test_history_of_an_empty_store_says_so_and_of_an_unknown_robot_names_the_known(
        tmp_path, capsys):
    with HealthStore(tmp_path / "h.db") as store:
        assert cli.main(["history", "--store", str(tmp_path / "h.db")]) == 0
        assert "no verdicts stored yet" in capsys.readouterr().out
        store.add([verdict()])
    assert cli.main(["history", "--store", str(tmp_path / "h.db"), "--robot", "cell-2"]) == 1
    assert capsys.readouterr().err.splitlines() == [
        "gluondiag history: error: no robot 'cell-2' in the store (robots: cell-1)"]
