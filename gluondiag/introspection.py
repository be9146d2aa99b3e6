"""What a fitted estimator says about itself: its class, classes and input (steps, channels,
layout, sampling rate) and what it is made of, as far as it has them.

:mod:`gluondiag.persist` writes :func:`describe` into an artifact's manifest, and
:mod:`gluondiag.inference` reads the input an estimator expects from the same functions.
"""

from __future__ import annotations

from numbers import Real

import numpy as np

CLASS_ATTRIBUTES = ("classes_", "stage1_classes_", "stage2_classes_")
SHAPE_ATTRIBUTES = ("n_features_in_", "n_channels_in_")


def describe(estimator) -> dict:
    """Class, classes, input shape and sampling rate of an estimator, as far as it has them."""
    cls = type(estimator)
    description = {"class": f"{cls.__module__}.{cls.__qualname__}"}
    for name in CLASS_ATTRIBUTES + SHAPE_ATTRIBUTES:
        value = fitted_attribute(estimator, name)
        if value is not None:
            description[name] = _jsonable(value)
    description["fs"] = sampling_rate(estimator)
    layout = channel_layout(estimator)
    if layout is not None:
        description["channels"] = layout
    if _components(estimator) or _pipeline_steps(estimator):
        description["outline"] = outline(estimator)
    return description


def outline(estimator, depth: int = 0) -> str:
    """What an estimator is made of, in one line: a pipeline's steps in order (``a → b``) and a
    composite's parts (parameters and fitted attributes that are estimators), nested.

    >>> from sklearn.pipeline import make_pipeline
    >>> from sklearn.preprocessing import StandardScaler
    >>> from sklearn.svm import SVC
    >>> outline(make_pipeline(StandardScaler(), SVC()))
    'Pipeline(standardscaler: StandardScaler → svc: SVC)'
    """
    name = type(estimator).__name__
    if depth > 4:
        return name
    steps = _pipeline_steps(estimator)
    if steps:
        inner = " → ".join(f"{key}: {outline(step, depth + 1)}" for key, step in steps)
        return f"{name}({inner})"
    parts = _components(estimator)
    if not parts:
        return name
    return f"{name}({', '.join(f'{key}={outline(part, depth + 1)}' for key, part in parts)})"


def _pipeline_steps(estimator) -> list:
    steps = getattr(estimator, "steps", None)
    pairs = isinstance(steps, list) and all(isinstance(s, tuple) and len(s) == 2 for s in steps)
    if pairs and steps:
        return steps
    return []


def _components(estimator) -> list:
    """(name, estimator) of the parameters and fitted attributes that are estimators."""
    is_estimator = lambda value: hasattr(value, "fit") and not isinstance(value, type)  # noqa: E731
    try:
        params = estimator.get_params(deep=False)
    except (AttributeError, TypeError):
        return []
    parts = [(key, value) for key, value in params.items() if is_estimator(value)]
    fitted = [(key, value) for key, value in vars(estimator).items()
              if key.endswith("_") and not key.startswith("_") and is_estimator(value)]
    return parts + fitted


def fitted_attribute(estimator, name):
    """``estimator.name``, else that of a pipeline's first step (where the input is seen)."""
    try:
        return getattr(estimator, name)
    except AttributeError:
        pass
    steps = getattr(estimator, "steps", None)
    return getattr(steps[0][1], name, None) if steps else None


def sampling_rate(estimator):
    """The ``fs`` parameter of the estimator or, failing that, of a nested one (or None)."""
    try:
        params = estimator.get_params(deep=True)
    except (AttributeError, TypeError):
        return None
    candidates = [params.get("fs")] + [v for k, v in params.items() if k.endswith("__fs")]
    return next((float(fs) for fs in candidates if isinstance(fs, Real)), None)


def channel_layout(estimator):
    """The estimator's ``channels`` parameter (the window layout it reads, a list of signal
    names such as ``acc[1]``, ``q[1]``), or None where it has none."""
    try:
        layout = estimator.get_params(deep=False).get("channels")
    except (AttributeError, TypeError):
        return None
    if isinstance(layout, (list, tuple)) and layout and all(isinstance(c, str) for c in layout):
        return list(layout)
    return None


def _jsonable(value):
    """``value`` with NumPy arrays and scalars made JSON types; other objects as text."""
    if isinstance(value, np.ndarray):
        return [_jsonable(item) for item in value.tolist()]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (list, tuple)):
        return [_jsonable(item) for item in value]
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return str(value)
