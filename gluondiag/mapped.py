"""Windows of a memory-mapped file read without mapping them into this process.

A stored dataset's windows (``Dataset.X``) are memory-mapped. Indexing them maps the pages
read, and the pages stay in the process for as long as the mapping does: one pass over a
6 GB training set leaves 6 GB resident. :func:`read_rows` reads the windows asked for from
the file (through the page cache) into an array of its own instead, so a pass in batches
holds one batch; any other array is indexed as it is.
"""

from __future__ import annotations

import mmap
import os

import numpy as np

__all__ = ["file_position", "read_only_identity", "read_rows"]


def _backing_map(X) -> np.memmap | None:
    """The :class:`numpy.memmap` whose buffer ``X`` views, if any."""
    base = X
    while base is not None and not isinstance(base, np.memmap):
        base = getattr(base, "base", None)
    return base


def file_position(X) -> tuple[str, int] | None:
    """(file name, byte offset of ``X[0]``) where ``X`` is a C-ordered view of a read-only or
    shared :class:`numpy.memmap` (what its file holds is what it holds); None otherwise."""
    base = _backing_map(X)
    if (base is None or getattr(base, "_mmap", None) is None or base.filename is None
            or base.mode == "c" or not isinstance(X, np.ndarray) or not X.flags.c_contiguous
            or X.size == 0):
        return None
    mapped_from = base.offset - base.offset % mmap.ALLOCATIONGRANULARITY
    address = np.frombuffer(base._mmap, dtype=np.uint8).ctypes.data
    return str(base.filename), X.ctypes.data - address + mapped_from


def read_only_identity(X) -> tuple | None:
    """What identifies the windows of a read-only memory map (its file, where they start,
    their shape and type, and the file's size and modification time), so that a check of
    them holds until the file changes; None for anything else."""
    position = file_position(X)
    if position is None or _backing_map(X).mode != "r":
        return None
    status = os.stat(position[0])
    return (*position, X.shape, X.dtype.str, status.st_size, status.st_mtime_ns)


def read_rows(X, index) -> np.ndarray:
    """``X[index]`` in memory, for ``index`` a slice (step 1) or integer indices.

    Where ``X`` is memory-mapped (:func:`file_position`) the rows are read from its file into
    an array of their own, and none of its pages stays mapped in this process; otherwise it
    is ``X[index]`` (a view for a slice)."""
    position = file_position(X)
    if position is None:
        return np.asarray(X[index])
    picked = np.arange(len(X))[index]
    out = np.empty((len(picked),) + X.shape[1:], dtype=X.dtype)
    row_bytes = X[0].nbytes
    name, start = position
    with open(name, "rb") as handle:
        for k, (first, count) in _consecutive(picked):
            handle.seek(start + first * row_bytes)
            target = memoryview(out[k:k + count]).cast("B")
            if handle.readinto(target) != target.nbytes:
                raise OSError(f"{name} ended before row {first + count} of its windows")
    return out


def _consecutive(picked: np.ndarray):
    """(position in ``picked``, (first row, number of rows)) of each run of consecutive rows."""
    breaks = np.flatnonzero(np.diff(picked) != 1) + 1
    for begin, end in zip(np.r_[0, breaks], np.r_[breaks, len(picked)]):
        if end > begin:
            yield int(begin), (int(picked[begin]), int(end - begin))
