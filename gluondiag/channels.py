"""Channel layouts of windows: which signals a window's channels hold, and in which order.

A layout is a tuple of signal names, those of the FMU's outputs and of
:class:`~gluondiag.plant.Signals`: ``acc[j]`` (joint j's accelerometer [m/s²]) and ``q[j]``
(joint j's angle [rad], what its encoder gives), j = 1-6. Datasets record their layout in
``meta.json`` and artifacts in their manifest; estimators that read angles take it as a
parameter and check it in ``fit``, and inference cuts a run's signals in the model's layout.

- :data:`ACCELEROMETERS`: the six accelerometers, the paper's windows.
- :data:`WITH_ANGLES`: the six accelerometers, then the six joint angles.

Examples
--------
>>> check_layout(("acc[1]", "q[1]"))
('acc[1]', 'q[1]')
>>> has_angles(WITH_ANGLES), has_angles(ACCELEROMETERS)
(True, False)
>>> require(WITH_ANGLES, ["q[2]", "acc[2]"], "joint 2's order tracking")
[7, 1]
"""

from __future__ import annotations

import re

import numpy as np

from .labels import N_JOINTS


def unit_channels(n_units: int) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The accelerometers and the angles of units (joints, shafts) 1-``n_units``.

    Examples
    --------
    >>> unit_channels(2)
    (('acc[1]', 'acc[2]'), ('q[1]', 'q[2]'))
    """
    return (tuple(f"acc[{unit}]" for unit in range(1, n_units + 1)),
            tuple(f"q[{unit}]" for unit in range(1, n_units + 1)))


SIGNALS = ("acc", "q")
"""Signal kinds a window may carry: accelerometers and joint angles."""
ACCELEROMETERS, ANGLES = unit_channels(N_JOINTS)
WITH_ANGLES = ACCELEROMETERS + ANGLES
_NAME = re.compile(r"^(acc|q)\[([1-9][0-9]*)\]$")


def check_layout(channels, n_units: int = N_JOINTS) -> tuple[str, ...]:
    """``channels`` as a tuple of signal names, or a ValueError naming what is wrong.

    Every name must be ``acc[j]`` or ``q[j]`` with j in 1-``n_units`` (the arm's 6 joints, or
    the shafts of another machine), each at most once.
    """
    if isinstance(channels, str):
        channels = (channels,)
    try:
        layout = tuple(str(name).strip() for name in channels)
    except TypeError:
        raise ValueError(f"a channel layout is a sequence of signal names such as "
                         f"{ACCELEROMETERS[:2]}, got {channels!r}") from None
    if not layout:
        raise ValueError("a channel layout needs at least one channel")
    unknown = [name for name in layout if not _known(name, n_units)]
    if unknown:
        raise ValueError(f"unknown channel(s) {', '.join(unknown)}: channels are acc[j] "
                         f"(accelerometers) and q[j] (joint angles), j = 1-{n_units}")
    repeated = sorted({name for name in layout if layout.count(name) > 1})
    if repeated:
        raise ValueError(f"channel(s) {', '.join(repeated)} appear more than once")
    return layout


def has_angles(channels) -> bool:
    """Whether the layout carries every joint angle ``q[1]`` … ``q[6]``."""
    return set(ANGLES) <= set(check_layout(channels))


def require(channels, names, purpose: str, n_units: int = N_JOINTS) -> list[int]:
    """Positions of ``names`` in ``channels``, or a ValueError saying that ``purpose`` needs them.

    Examples
    --------
    >>> require(ACCELEROMETERS, ANGLES[:1], "order tracking")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: order tracking needs channel(s) q[1], which the windows (acc[1], ..., acc[6]) lack
    """
    layout = check_layout(channels, n_units)
    missing = [name for name in names if name not in layout]
    if missing:
        raise ValueError(f"{purpose} needs channel(s) {', '.join(missing)}, which the windows "
                         f"({', '.join(layout)}) lack")
    return [layout.index(name) for name in names]


def signal_columns(signals, channels) -> np.ndarray:
    """A run's signals as columns (n, len(channels)) in the layout ``channels``.

    Parameters
    ----------
    signals : object with arrays ``acc`` and (for ``q[j]`` channels) ``q``, each (n, 6)
        E.g. :class:`gluondiag.plant.Signals`.
    channels : sequence of str

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> run = SimpleNamespace(acc=np.ones((3, 6)), q=np.zeros((3, 6)))
    >>> signal_columns(run, ("acc[2]", "q[2]")).tolist()
    [[1.0, 0.0], [1.0, 0.0], [1.0, 0.0]]
    """
    layout = check_layout(channels)
    columns = []
    for name in layout:
        kind, joint = _NAME.match(name).groups()
        values = getattr(signals, kind, None)
        if values is None:
            raise ValueError(f"the signals carry no {kind!r} for channel {name}")
        columns.append(np.asarray(values)[:, int(joint) - 1])
    return np.column_stack(columns)


def _known(name: str, n_units: int) -> bool:
    match = _NAME.match(name)
    return bool(match) and 1 <= int(match.group(2)) <= n_units
