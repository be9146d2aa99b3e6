"""Shared pieces of the dataset tests: the tiny sf arguments and a byte-for-byte comparison."""

import json
from pathlib import Path

TINY_SF = dict(preset="sf", scale="tiny", progress=False)


def assert_same_dataset(path_a, path_b):
    """The arrays of two stored datasets are the same bytes and their meta are equal."""
    for name in ("X", "y", "y_label", "groups"):
        assert Path(path_a, f"{name}.npy").read_bytes() == Path(path_b, f"{name}.npy").read_bytes()
    meta_a, meta_b = (json.loads(Path(p, "meta.json").read_text()) for p in (path_a, path_b))
    assert meta_a == meta_b
