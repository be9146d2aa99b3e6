"""A fleet in simulation: robots playing their programs for days, some with a spall that starts
at a random time and grows, sampled and judged as a monitor would, written to a health store.

:func:`draw_fleet` draws the robots (:func:`~gluondiag.health.history.draw_history`), and
:func:`simulate_fleet` simulates one window per sampled time of each (joblib, or a Dask cluster
through :func:`gluondiag.data.cluster.dask_backend`), judges it with the diagnoser and stores
the six verdicts at the robot's operating hours, and each robot's last window's order spectra.
"""

from __future__ import annotations

from contextlib import nullcontext
from dataclasses import replace

import numpy as np

from .history import JointHistory, draw_history
from .spectra import joint_order_spectra
from .store import HealthStore
from .verdicts import joint_verdicts


def draw_fleet(n_robots: int, days: float, *, failing: float = 0.3, every_hours: float = 4.0,
               seed: int = 0, prefix: str = "robot") -> list[JointHistory]:
    """``n_robots`` robots of ``days`` days of operation; a share ``failing`` of them has a
    spall that starts in the first half of their days and grows (to the failure width, or as
    far as it gets by the end)."""
    if n_robots < 1 or not np.isfinite(days) or days <= 0:
        raise ValueError(f"need at least one robot and a positive number of days, got "
                         f"{n_robots} and {days}")
    if not 0 <= failing <= 1:
        raise ValueError(f"failing must be a share in [0, 1], got {failing}")
    rng = np.random.default_rng(seed)
    hours = 24.0 * days
    plans = []
    for k in range(n_robots):
        healthy = rng.random() >= failing
        plan = draw_history(rng, f"{prefix}-{k + 1:02d}", healthy=healthy,
                            every_hours=every_hours, healthy_hours=hours,
                            start_hours=(0.0, hours / 2))
        plans.append(plan if healthy else replace(plan, end_hours=min(plan.end_hours, hours)))
    return plans


def simulate_fleet(model, plans, store, *, seed: int = 0, n_jobs=None,
                   scheduler: str | None = None, progress: bool = False) -> int:
    """Simulate, judge and store every sampled window of ``plans``; the number of windows.

    Parameters
    ----------
    model : JointDiagnoser
        Fitted; its windows' length and rate set the windows simulated.
    plans : sequence of JointHistory
    store : HealthStore or str or path-like
    seed : int
        The first window's FMU seed; the others follow it.
    n_jobs : int or None
        Parallel simulations (joblib).
    scheduler : str or None
        A Dask scheduler whose workers run them instead.
    """
    from ..data.cluster import dask_backend
    from ..data.scenarios import FMU_SEED_PERIOD
    from ..experiments.held_out import judge_runs
    from ..inference import input_spec

    spec = input_spec(model)
    seeds = iter(range(seed % FMU_SEED_PERIOD, seed % FMU_SEED_PERIOD + FMU_SEED_PERIOD))
    runs = [plan.scenarios(spec.n_steps / spec.fs, spec.fs, seeds=seeds) for plan in plans]
    with dask_backend(scheduler) if scheduler else nullcontext():
        evidences = iter(judge_runs(model, [run for plan in runs for run in plan],
                                    n_jobs=-1 if scheduler else n_jobs, progress=progress))
    health = store if isinstance(store, HealthStore) else HealthStore(store)
    try:
        for plan, scenarios in zip(plans, runs):
            for hours in plan.sample_hours():
                verdict = model.verdict(next(evidences))
                health.add(joint_verdicts(verdict.codes, verdict, plan.robot, float(hours),
                                          model.false_alarm_rate))
            if scenarios and hasattr(getattr(model, "features_", None), "angles_"):
                health.set_spectra(plan.robot, float(plan.sample_hours()[-1]),
                                   joint_order_spectra(_window(scenarios[-1], spec),
                                                       model.features_))
    finally:
        if health is not store:
            health.close()
    return sum(len(plan) for plan in runs)


def _window(scenario, spec):
    """The window of ``scenario`` as the model reads it (simulated again: the last one's
    spectrum is all the page shows, not worth keeping every window's)."""
    from ..inference import cut_windows
    from ..plant import simulate

    signals = simulate(scenario)
    return cut_windows(signals.acc, signals.fs, spec, stride=spec.n_steps, q=signals.q)[0]
