"""A store of joint verdicts over time: SQLite by default, any SQLAlchemy URL for a plant.

One row per robot, joint and operating time. The schema (``docs/guide/health.md``)::

    meta(key TEXT PRIMARY KEY, value TEXT)          -- schema_version, created_by
    robots(id INTEGER PRIMARY KEY, name TEXT UNIQUE, created TEXT)
    verdicts(id INTEGER PRIMARY KEY, robot_id INTEGER REFERENCES robots, joint INTEGER,
             hours REAL, recorded TEXT, state TEXT, p_faulty REAL, width_mm REAL,
             width_low_mm REAL, width_high_mm REAL, windows INTEGER, false_alarm_rate REAL,
             evidence TEXT)                          -- evidence: JSON
    spectra(robot_id INTEGER REFERENCES robots, joint INTEGER, hours REAL, orders TEXT,
            level_db TEXT, PRIMARY KEY (robot_id, joint))  -- the latest window's; JSON lists

Each :meth:`HealthStore.add` is one transaction: a writer killed mid-write loses at most the
verdicts in flight, never the store (SQLite's journal; WAL mode, so that a reader such as
``gluondiag history`` or another tool may read while a monitor writes). A store of another
schema version is upgraded by :data:`MIGRATIONS` when older and refused when newer.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from .. import __version__
from ..labels import N_JOINTS

SCHEMA_VERSION = 2
"""The schema this release writes: 1 had no ``spectra`` table."""
TREND_COLUMNS = ("joint", "hours", "state", "width_mm", "width_low_mm", "width_high_mm",
                 "false_alarm_rate")
"""The columns :meth:`HealthStore.columns` reads."""
MIGRATIONS: dict = {1: lambda connection, tables: tables["spectra"].create(connection)}
"""``{version: function(connection, tables)}`` upgrading a store from that version to the
next."""


class StoreError(ValueError):
    """A store that cannot be opened: not a store, corrupt, or of an unknown schema."""


class UnknownRobotError(StoreError):
    """A robot the store holds nothing of."""


@dataclass(frozen=True)
class Verdict:
    """One joint's verdict at an operating time, as stored.

    Attributes
    ----------
    robot : str
    joint : int
        1 to 6.
    hours : float
        Operating time at the end of the diagnosed window [h].
    state : str
        A fault type's short name (``Norm``, ``IF``, ``OFZ`` ... ``BF``), ``Fault?`` (faulty,
        type not told) or ``n/o`` (not observable).
    p_faulty : float
        Probability of a defect (NaN where the model gives none).
    width_mm, width_low_mm, width_high_mm : float
        Width estimate and its interval [mm] (NaN where not faulty).
    windows : int
        Windows whose evidence the verdict combines.
    false_alarm_rate : float
        The model's false-alarm rate per healthy verdict (what the onset rule relies on).
    evidence : dict
        Anything else worth keeping (JSON).
    recorded : str
        UTC time the verdict was written (ISO 8601).
    """

    robot: str
    joint: int
    hours: float
    state: str
    p_faulty: float = math.nan
    width_mm: float = math.nan
    width_low_mm: float = math.nan
    width_high_mm: float = math.nan
    windows: int = 1
    false_alarm_rate: float = math.nan
    evidence: dict | None = None
    recorded: str = ""

    @property
    def faulty(self) -> bool:
        """A defect found (not Norm, not unobservable)."""
        return self.state not in ("Norm", "n/o")


def store_url(store) -> str:
    """A SQLAlchemy URL for ``store``: a URL as it is, a path as a SQLite file."""
    text = os.fspath(store)
    return text if "://" in text else f"sqlite:///{Path(text).expanduser().resolve()}"


class HealthStore:
    """Verdicts of a fleet's joints over time (module docstring).

    Parameters
    ----------
    store : str or path-like
        A SQLite file (created if absent and ``create``) or a SQLAlchemy URL
        (``postgresql+psycopg://user@host/db``).
    create : bool, default=True
        Create the store where it does not exist; False to read an existing one only.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "health.db"
    >>> with HealthStore(path) as store:
    ...     store.add([Verdict("r1", 3, 12.0, "IF", p_faulty=0.98, width_mm=0.41)])
    ...     [(v.joint, v.state, v.width_mm) for v in store.history("r1")]
    [(3, 'IF', 0.41)]
    """

    def __init__(self, store, create: bool = True):
        import sqlalchemy as sa

        self.url = store_url(store)
        sqlite = self.url.startswith("sqlite")
        if sqlite and not create and not Path(self.url.split(":///", 1)[1]).exists():
            raise StoreError(f"no store at {os.fspath(store)}")
        try:
            self._engine = sa.create_engine(self.url)
        except (sa.exc.ArgumentError, ImportError) as exc:
            raise StoreError(f"cannot open store {self.url}: {exc}") from None
        if sqlite:
            sa.event.listen(self._engine, "connect", _sqlite_pragmas)
        self._tables = _tables(sa.MetaData())
        try:
            with self._engine.begin() as connection:
                self._open(connection, create)
        except sa.exc.DatabaseError as exc:
            self._engine.dispose()
            raise StoreError(f"cannot read the health store {os.fspath(store)} "
                             f"({type(exc.orig).__name__}: {exc.orig})") from None
        except StoreError:
            self._engine.dispose()
            raise

    def _open(self, connection, create: bool) -> None:
        import sqlalchemy as sa

        names = set(sa.inspect(connection).get_table_names())
        meta = self._tables["meta"]
        if not names:
            if not create:
                raise StoreError(f"{self.url} holds no health store")
            self._tables["meta"].metadata.create_all(connection)
            connection.execute(meta.insert(), [
                {"key": "schema_version", "value": str(SCHEMA_VERSION)},
                {"key": "created_by", "value": f"gluondiag {__version__}"}])
            return
        if "meta" not in names:
            raise StoreError(f"{self.url} is a database, but not a gluondiag health store "
                             f"(tables: {', '.join(sorted(names))})")
        row = connection.execute(sa.select(meta.c.value).where(
            meta.c.key == "schema_version")).first()
        version = int(row[0]) if row is not None and str(row[0]).isdigit() else None
        if version is None:
            raise StoreError(f"{self.url} records no schema version")
        if version > SCHEMA_VERSION:
            raise StoreError(f"{self.url} has schema version {version}, newer than this "
                             f"gluondiag {__version__} reads ({SCHEMA_VERSION}): upgrade gluondiag")
        for old in range(version, SCHEMA_VERSION):
            MIGRATIONS[old](connection, self._tables)
        connection.execute(meta.update().where(meta.c.key == "schema_version").values(
            value=str(SCHEMA_VERSION)))

    def close(self) -> None:
        """Release the connections."""
        self._engine.dispose()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def add(self, verdicts) -> None:
        """Write ``verdicts`` (an iterable of :class:`Verdict`) in one transaction."""
        import sqlalchemy as sa

        rows = [_checked(verdict) for verdict in verdicts]
        if not rows:
            return
        robots, table = self._tables["robots"], self._tables["verdicts"]
        with self._engine.begin() as connection:
            ids = {}
            for name in sorted({row["robot"] for row in rows}):
                found = connection.execute(sa.select(robots.c.id).where(
                    robots.c.name == name)).scalar()
                if found is None:
                    found = connection.execute(robots.insert().values(
                        name=name, created=_now())).inserted_primary_key[0]
                ids[name] = found
            connection.execute(table.insert(), [
                {**{key: value for key, value in row.items() if key != "robot"},
                 "robot_id": ids[row["robot"]]} for row in rows])

    def set_spectra(self, robot: str, hours: float, spectra: dict) -> None:
        """Keep ``spectra`` (``{joint: (orders, level_db)}``, e.g. from
        :func:`~gluondiag.health.spectra.joint_order_spectra`) as the robot's latest, at
        ``hours``, in one transaction (the robot must have verdicts)."""
        import sqlalchemy as sa

        robots, table = self._tables["robots"], self._tables["spectra"]
        with self._engine.begin() as connection:
            robot_id = connection.execute(sa.select(robots.c.id).where(
                robots.c.name == robot)).scalar()
            if robot_id is None:
                raise UnknownRobotError(f"no robot {robot!r} in the store: store its verdicts "
                                        f"first")
            for joint, (orders, level) in spectra.items():
                connection.execute(table.delete().where(
                    (table.c.robot_id == robot_id) & (table.c.joint == _checked_joint(joint))))
                connection.execute(table.insert().values(
                    robot_id=robot_id, joint=int(joint), hours=float(hours),
                    orders=json.dumps([round(float(v), 4) for v in orders]),
                    level_db=json.dumps([round(float(v), 2) for v in level])))

    def spectrum(self, robot: str, joint: int):
        """The latest order spectrum of ``robot``'s ``joint``: (hours, orders, level_db), or
        None if none is stored."""
        import sqlalchemy as sa

        table = self._tables["spectra"]
        query = self._robot_query(sa.select(table.c.hours, table.c.orders, table.c.level_db),
                                  robot, joint, table)
        with self._engine.connect() as connection:
            row = connection.execute(query).first()
        return None if row is None else (row[0], json.loads(row[1]), json.loads(row[2]))

    def robots(self) -> list[str]:
        """The robots in the store, by name."""
        import sqlalchemy as sa

        robots = self._tables["robots"]
        with self._engine.connect() as connection:
            return [row[0] for row in connection.execute(
                sa.select(robots.c.name).order_by(robots.c.name))]

    def history(self, robot: str, joint: int | None = None) -> list[Verdict]:
        """``robot``'s verdicts (of one ``joint``, or all), in operating-time order."""
        import sqlalchemy as sa

        robots, table = self._tables["robots"], self._tables["verdicts"]
        query = self._robot_query(sa.select(table, robots.c.name), robot, joint)
        with self._engine.connect() as connection:
            return [_verdict(row._mapping) for row in connection.execute(query)]

    def columns(self, robot: str, joint: int | None = None) -> dict:
        """``robot``'s verdicts as arrays by column (:data:`TREND_COLUMNS`: what a trend
        reads), in operating-time order: far cheaper than :meth:`history` for a long one."""
        import sqlalchemy as sa

        table = self._tables["verdicts"]
        query = self._robot_query(sa.select(*[table.c[name] for name in TREND_COLUMNS]),
                                  robot, joint)
        with self._engine.connect() as connection:
            rows = connection.execute(query).all()
        values = list(zip(*rows)) if rows else [()] * len(TREND_COLUMNS)
        return {name: (np.asarray(column, dtype=object) if name == "state" else
                       np.asarray(column, dtype=float if name != "joint" else int))
                for name, column in zip(TREND_COLUMNS, values)}

    def _robot_query(self, query, robot: str, joint: int | None, table=None):
        """``query`` of a table (the verdicts by default) narrowed to ``robot`` (and
        ``joint``), in operating-time order."""
        robots = self._tables["robots"]
        table = self._tables["verdicts"] if table is None else table
        if robot not in self.robots():
            known = ", ".join(self.robots()) or "none"
            raise UnknownRobotError(f"no robot {robot!r} in the store (robots: {known})")
        query = (query.select_from(table.join(robots)).where(robots.c.name == robot)
                 .order_by(table.c.hours, table.c.joint))
        return query if joint is None else query.where(table.c.joint == _checked_joint(joint))

    def last_hours(self, robot: str) -> float:
        """The operating time of ``robot``'s latest verdict (0 for a robot not yet stored)."""
        import sqlalchemy as sa

        robots, table = self._tables["robots"], self._tables["verdicts"]
        query = (sa.select(sa.func.max(table.c.hours)).select_from(table.join(robots))
                 .where(robots.c.name == robot))
        with self._engine.connect() as connection:
            latest = connection.execute(query).scalar()
        return 0.0 if latest is None else float(latest)


def _tables(metadata) -> dict:
    import sqlalchemy as sa

    meta = sa.Table("meta", metadata, sa.Column("key", sa.String(64), primary_key=True),
                    sa.Column("value", sa.Text, nullable=False))
    robots = sa.Table("robots", metadata, sa.Column("id", sa.Integer, primary_key=True),
                      sa.Column("name", sa.String(200), unique=True, nullable=False),
                      sa.Column("created", sa.String(40), nullable=False))
    verdicts = sa.Table(
        "verdicts", metadata, sa.Column("id", sa.Integer, primary_key=True),
        sa.Column("robot_id", sa.Integer, sa.ForeignKey("robots.id"), nullable=False),
        sa.Column("joint", sa.Integer, nullable=False),
        sa.Column("hours", sa.Float, nullable=False),
        sa.Column("recorded", sa.String(40), nullable=False),
        sa.Column("state", sa.String(16), nullable=False),
        *[sa.Column(name, sa.Float) for name in ("p_faulty", "width_mm", "width_low_mm",
                                                 "width_high_mm", "false_alarm_rate")],
        sa.Column("windows", sa.Integer, nullable=False),
        sa.Column("evidence", sa.Text),
        sa.Index("by_robot_joint_time", "robot_id", "joint", "hours"))
    spectra = sa.Table(
        "spectra", metadata,
        sa.Column("robot_id", sa.Integer, sa.ForeignKey("robots.id"), primary_key=True),
        sa.Column("joint", sa.Integer, primary_key=True),
        sa.Column("hours", sa.Float, nullable=False),
        sa.Column("orders", sa.Text, nullable=False), sa.Column("level_db", sa.Text,
                                                                 nullable=False))
    return {"meta": meta, "robots": robots, "verdicts": verdicts, "spectra": spectra}


def _sqlite_pragmas(connection, _record) -> None:
    cursor = connection.cursor()
    cursor.execute("PRAGMA journal_mode=WAL")
    cursor.execute("PRAGMA foreign_keys=ON")
    cursor.close()


def _checked_joint(joint) -> int:
    if isinstance(joint, bool) or int(joint) != joint or not 1 <= int(joint) <= N_JOINTS:
        raise ValueError(f"joint must be 1 to {N_JOINTS}, got {joint!r}")
    return int(joint)


def _checked(verdict: Verdict) -> dict:
    """A verdict as a row, refusing what the store cannot hold."""
    from ..labels import PLANT_FAULT_TYPES, VERDICT_NAMES

    states = {fault.short for fault in PLANT_FAULT_TYPES} | set(VERDICT_NAMES.values())
    if not isinstance(verdict.robot, str) or not verdict.robot.strip():
        raise ValueError(f"a verdict needs a robot name, got {verdict.robot!r}")
    if verdict.state not in states:
        raise ValueError(f"unknown state {verdict.state!r}: one of {sorted(states)}")
    if not np.isfinite(verdict.hours) or verdict.hours < 0:
        raise ValueError(f"hours must be finite and >= 0, got {verdict.hours}")
    numbers = {name: _nullable(getattr(verdict, name)) for name in
               ("p_faulty", "width_mm", "width_low_mm", "width_high_mm", "false_alarm_rate")}
    return {"robot": verdict.robot, "joint": _checked_joint(verdict.joint),
            "hours": float(verdict.hours), "recorded": verdict.recorded or _now(),
            "state": verdict.state, "windows": int(verdict.windows),
            "evidence": json.dumps(verdict.evidence) if verdict.evidence else None, **numbers}


def _nullable(value) -> float | None:
    value = float(value)
    if np.isinf(value):
        raise ValueError(f"a verdict's numbers must be finite or NaN, got {value}")
    return None if np.isnan(value) else value


def _verdict(row) -> Verdict:
    numbers = {name: math.nan if row[name] is None else float(row[name]) for name in
               ("p_faulty", "width_mm", "width_low_mm", "width_high_mm", "false_alarm_rate")}
    return Verdict(robot=row["name"], joint=int(row["joint"]), hours=float(row["hours"]),
                   state=row["state"], windows=int(row["windows"]), recorded=row["recorded"],
                   evidence=json.loads(row["evidence"]) if row["evidence"] else None, **numbers)


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")
