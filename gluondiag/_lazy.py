"""Package attributes imported where first used, so that one light estimator does not pull in
the heavy ones (torch for the nets, scipy.signal for the wavelet and envelope features)."""

from __future__ import annotations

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
