"""Package attributes imported where first used, so that one light estimator does not pull in
the heavy ones (torch for the nets, scipy.signal for the wavelet and envelope features); and
the old names of attributes that moved, for one release."""

from __future__ import annotations

import warnings
from importlib import import_module


def lazy_attributes(package: str, names_by_module: dict[str, tuple[str, ...]]):
    """A package's ``__getattr__``, ``__dir__`` and ``__all__`` from one table: each name in
    ``names_by_module[submodule]`` is imported from that submodule of ``package`` the first
    time it is asked for, and kept; ``dir()`` lists it before that; ``__all__`` is every name
    of the table, sorted (so the public names cannot drift from what can be imported)."""
    where = {name: module for module, names in names_by_module.items() for name in names}
    if len(where) != sum(len(names) for names in names_by_module.values()):
        raise ValueError(f"{package}: a name is listed under two submodules")
    namespace = import_module(package).__dict__

    def __getattr__(name: str):
        if name not in where:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(import_module(f".{where[name]}", package), name)
        namespace[name] = value
        return value

    def __dir__():
        return sorted(set(namespace) | set(where))

    return __getattr__, __dir__, sorted(where)


def moved_attributes(module: str, homes: dict[str, tuple[str, ...]], since: str, until: str):
    """A module's ``__getattr__`` for names that moved out of it in release ``since``: each name
    in ``homes[new_module]`` is taken from there with a ``DeprecationWarning`` that says where
    it lives now and that the old name goes in ``until``."""
    home = {name: new for new, names in homes.items() for name in names}

    def __getattr__(name: str):
        if name not in home:
            raise AttributeError(f"module {module!r} has no attribute {name!r}")
        warnings.warn(f"{module}.{name} moved to {home[name]}.{name} in {since}; the old name "
                      f"goes in {until}", DeprecationWarning, stacklevel=2)
        return getattr(import_module(home[name]), name)

    return __getattr__
