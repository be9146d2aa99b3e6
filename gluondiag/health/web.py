"""The fleet page: a local web app (Flask) over a health store.

``gluondiag serve --store URL`` runs it. The page (``static/fleet.html``) lists the fleet's
robots and joints, each joint's state, alarm level and remaining life, and draws a joint's width
trend with its interval and the order spectrum of its last window; it asks the JSON API again every few seconds, so it follows a monitor
that writes meanwhile. Flask, because it is a maintained WSGI framework that needs no build
step: one page and two JSON routes, the store read through SQLAlchemy on each request.

Routes: ``/`` (the page), ``/api/fleet`` (every robot's joints), ``/api/joint/ROBOT/J`` (one
joint's verdicts, trend and the order spectrum of its last window). A store that cannot be read gives its error in the JSON, and the
page shows it, rather than failing.
"""

from __future__ import annotations

import math
from importlib import resources

import numpy as np

from .store import HealthStore, StoreError, UnknownRobotError
from .trend import DEFAULT_FAILURE_WIDTH_M
from .verdicts import NOT_FAULTY, attribute_to_neighbours, column_trend, joint_columns


def create_app(store, failure_width_m: float = DEFAULT_FAILURE_WIDTH_M):
    """The Flask app of the fleet page over ``store`` (a SQLite file or SQLAlchemy URL)."""
    from flask import Flask, jsonify

    app = Flask(__name__)
    page = resources.files(__package__).joinpath("static", "fleet.html").read_text("utf-8")

    def reading(read):
        try:
            with HealthStore(store, create=False) as health:
                return jsonify(read(health))
        except UnknownRobotError as exc:
            return jsonify({"error": str(exc)}), 404
        except (StoreError, ValueError) as exc:
            return jsonify({"error": str(exc)}), 200

    @app.get("/")
    def fleet_page():
        return page

    @app.get("/api/fleet")
    def fleet():
        return reading(lambda health: {"error": None, "failure_width_mm":
                                       1e3 * failure_width_m, "robots": fleet_summary(
                                           health, failure_width_m)})

    @app.get("/api/joint/<robot>/<int:joint>")
    def joint(robot: str, joint: int):
        return reading(lambda health: {"error": None, "spectrum": _spectrum(
            health.spectrum(robot, joint)), **joint_series(joint_columns(
                attribute_to_neighbours(health.columns(robot)), joint), failure_width_m)})

    return app


def fleet_summary(health: HealthStore, failure_width_m: float) -> list[dict]:
    """Each robot's joints: latest state, verdicts, and the trend (alarm, width, life)."""
    robots = []
    for robot in health.robots():
        columns = attribute_to_neighbours(health.columns(robot))
        joints = []
        for joint in np.unique(columns["joint"]):
            own = joint_columns(columns, joint)
            joints.append({"joint": int(joint), "state": str(own["state"][-1]),
                           "verdicts": len(own["hours"]), **_trend(own, failure_width_m)})
        hours = columns["hours"]
        robots.append({"name": robot, "hours": float(hours[-1]) if hours.size else 0.0,
                       "joints": joints})
    return robots


def joint_series(columns: dict, failure_width_m: float) -> dict:
    """One joint's verdicts (:meth:`HealthStore.columns`, after
    :func:`~gluondiag.health.verdicts.attribute_to_neighbours`) as series for a chart, with
    its trend."""
    faulty = ~np.isin(columns["state"], NOT_FAULTY)
    hours = columns["hours"]
    return {"hours": hours[faulty].tolist(),
            **{key: [_number(value) for value in columns[name][faulty]] for key, name in (
                ("width_mm", "width_mm"), ("low_mm", "width_low_mm"),
                ("high_mm", "width_high_mm"))},
            "first_hours": float(hours[0]) if hours.size else 0.0,
            "last_hours": float(hours[-1]) if hours.size else 0.0,
            "failure_width_mm": 1e3 * failure_width_m, **_trend(columns, failure_width_m)}


def _trend(columns: dict, failure_width_m: float) -> dict:
    try:
        trend = column_trend(columns, failure_width_m=failure_width_m)
    except ValueError as exc:  # nothing observed, or no false-alarm rate recorded
        return {"alarm": "unknown", "note": str(exc)}
    return {"alarm": trend.alarm, "onset_hours": _number(trend.onset_hours),
            "rate_per_hour": _number(trend.rate_per_hour),
            "fit_width_mm": _number(1e3 * trend.width_m), "life_hours": _number(trend.life_hours),
            "life_low_hours": _number(trend.life_interval_hours[0]),
            "life_high_hours": _number(trend.life_interval_hours[1])}


def _spectrum(stored) -> dict | None:
    """A stored spectrum for the page, with the bearing's lines to mark."""
    from ..bearing import bearing_orders

    if stored is None:
        return None
    hours, orders, level = stored
    lines = {name: float(order) for name, order in bearing_orders().items()
             if name in ("bpfo", "bpfi", "2bsf")}
    return {"hours": hours, "orders": orders, "level_db": level, "lines": lines}


def _number(value) -> float | None:
    """JSON has no NaN or infinity: None stands for either."""
    value = float(value)
    return value if math.isfinite(value) else None
