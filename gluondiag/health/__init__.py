"""Health over time: spalls that grow (:class:`SpallGrowth`, :func:`joint_duty`), a store of
each joint's verdicts (:class:`HealthStore`: SQLite, or any SQLAlchemy URL), and each joint's
trend from them (:func:`joint_trend`: onset at a stated false-onset rate, growth, remaining life
with its interval, alarm level)."""

from .._lazy import lazy_attributes

__getattr__, __dir__, __all__ = lazy_attributes(__name__, {
    "growth": ("JointDuty", "SpallGrowth", "joint_duty"),
    "store": ("HealthStore", "StoreError", "Verdict"),
    "trend": ("ALARM_LEVELS", "OnsetRule", "Trend", "joint_trend", "onset_rule"),
    "verdicts": ("stored_trend", "update_verdicts"),
})
