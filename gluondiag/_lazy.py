"""Package attributes imported where first used, so that one light estimator does not pull in
the heavy ones (torch for the nets, scipy.signal for the wavelet and envelope features)."""

from __future__ import annotations

from importlib import import_module


def lazy_attributes(package: str, where: dict[str, str]):
    """A module's ``__getattr__`` and ``__dir__``: ``name`` is imported from the submodule
    ``where[name]`` of ``package`` the first time it is asked for, and kept; ``dir()`` lists
    it before that."""
    namespace = import_module(package).__dict__

    def __getattr__(name: str):
        if name not in where:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(import_module(f".{where[name]}", package), name)
        namespace[name] = value
        return value

    def __dir__():
        return sorted(set(namespace) | set(where))

    return __getattr__, __dir__
