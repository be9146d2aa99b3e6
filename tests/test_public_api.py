"""The public names: each package's ``__all__`` is what a user can import from it."""

from __future__ import annotations

import importlib
import pkgutil
import subprocess
import sys

import pytest

import gluondiag
from gluondiag._lazy import lazy_attributes

PACKAGES = sorted(info.name for info in pkgutil.walk_packages(gluondiag.__path__, "gluondiag.")
                  if info.ispkg and not any(part.startswith("_") for part in info.name.split(".")))


@pytest.mark.parametrize("package", PACKAGES)
def test_every_name_in_all_imports_from_its_package_and_dir_lists_it(package):
    module = importlib.import_module(package)
    names = module.__all__
    assert len(set(names)) == len(names), f"{package}.__all__ repeats a name"
    for name in names:
        value = getattr(module, name)
        assert not name.startswith("_")
        assert name in dir(module)
        assert getattr(value, "__module__", package).startswith(package), \
            f"{package}.{name} comes from {value.__module__}"


def test_a_lazy_package_imports_a_name_where_first_used_and_not_before():
    # a fresh interpreter: the features package alone does not import its transformers' modules
    code = ("import sys, gluondiag.features as f; "
            "before = 'gluondiag.features.wavelet_packet' in sys.modules; "
            "f.WaveletPacketEnergy; "
            "print(before, 'gluondiag.features.wavelet_packet' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True)
    assert done.stdout.split() == ["False", "True"]


def test_the_arm_diagnoser_and_the_command_line_import_without_torch():
    """torch costs seconds to import, in the command and in every worker: only a net needs it."""
    code = ("import sys; from gluondiag import catalogue, cli; import gluondiag.experiments.demo; "
            "catalogue.make_diagnoser(fs=1e4, channels=[f'acc[{j}]' for j in range(1, 7)] "
            "+ [f'q[{j}]' for j in range(1, 7)]); before = 'torch' in sys.modules; "
            "catalogue.make_model(1, 'LSTM', fs=1e4); "
            "print(before, 'torch' in sys.modules, catalogue.PAPER_SETTINGS_ALONE)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True)
    assert done.stdout.split(maxsplit=2) == ["False", "True",
                                              "{'lstm__warmup_epochs': 0, 'lstm__n_init': 1}\n"]


def test_lazy_attributes_take_one_table_and_refuse_a_name_listed_twice():
    getattr_, dir_, names = lazy_attributes("gluondiag.features", {
        "sequence": ("SequenceScaler", "SelectChannels")})
    assert names == ["SelectChannels", "SequenceScaler"]
    assert getattr_("SequenceScaler").__name__ == "SequenceScaler"
    with pytest.raises(AttributeError, match="has no attribute 'Nope'"):
        getattr_("Nope")
    with pytest.raises(ValueError, match="listed under two submodules"):
        lazy_attributes("gluondiag.features", {"sequence": ("SequenceScaler",),
                                               "envelope": ("SequenceScaler",)})


def test_the_order_analysis_core_keeps_its_old_names_for_one_release():
    import gluondiag.features.order_tracking as order_tracking
    from gluondiag import orders

    with pytest.warns(DeprecationWarning, match="order_tracking.band_power moved to "
                                                "gluondiag.orders.band_power in 0.9.2"):
        assert order_tracking.band_power is orders.band_power
    with pytest.raises(AttributeError, match="no attribute 'band_powers'"):
        order_tracking.band_powers
