"""Health over time: spalls that grow (:class:`SpallGrowth`, :func:`joint_duty`), run-to-failure
histories in simulation (:func:`draw_history`), a store of each joint's verdicts (:class:`HealthStore`: SQLite, or any SQLAlchemy URL), and each joint's
trend from them (:func:`joint_trend`: onset at a stated false-onset rate, growth, remaining life
with its interval, alarm level)."""

from .._lazy import lazy_attributes

__getattr__, __dir__, __all__ = lazy_attributes(__name__, {
    "fleet": ("draw_fleet", "simulate_fleet"),
    "growth": ("JointDuty", "SpallGrowth", "joint_duty"),
    "history": ("JointHistory", "draw_history"),
    "store": ("HealthStore", "StoreError", "UnknownRobotError", "Verdict"),
    "trend": ("ALARM_LEVELS", "OnsetRule", "Trend", "joint_trend", "onset_rule"),
    "verdicts": ("HEARD", "UNJUDGED", "attribute_to_neighbours", "column_trend",
                 "joint_columns", "joint_verdicts", "update_verdicts"),
    "web": ("create_app", "fleet_summary", "joint_series"),
})
