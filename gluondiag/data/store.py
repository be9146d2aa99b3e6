"""The on-disk dataset: a directory of ``.npy`` arrays and ``meta.json``, written atomically.

Layout of a dataset directory::

    X.npy          float32 (n, T, C) windows, memory-mappable
    y.npy          int64 (n, 6) per-joint fault codes (Table 6)
    y_label.npy    str (n,) label of each window's run (Table 3 name, or JF0-JF5 for stage 2)
    groups.npy     int64 (n,) run id of each window
    meta.json      written last: generator config, labels, sampling, versions, runs

While a generation runs, ``generation.json`` (its config) and a work directory ``runs/`` are
there too: ``runs/X.npy``, the windows file at its final size, into which each finished run's
windows are written at their place (positioned writes: the generating process does not map
the file, so its memory does not grow with the dataset), and ``runs/run_00042.done``, written
once run 42's windows are flushed to it, holding the fingerprint of the run's plan. At the end
the windows file is renamed to X.npy: nothing is copied. The windows file is allocated on disk
when it is made, so a full disk shows at the start (as a DatasetError naming the size needed
and the space free), not as a crash while a run is stored; a failed allocation leaves no file
behind.
Every other file is written to a temporary name in the same
directory and renamed into place, so it is either whole or missing; ``meta.json`` is removed
before the arrays are replaced and written after them, so a directory with ``meta.json`` is
complete.
"""

from __future__ import annotations

import json
import os
import shutil
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np

FORMAT = "gluondiag-dataset"
FORMAT_VERSION = 1
META = "meta.json"
GENERATION = "generation.json"
RUNS = "runs"
ARRAYS = ("X", "y", "y_label", "groups")
_TEMPORARY = ".tmp-"
WINDOW_DTYPE = np.dtype(np.float32)
_HEADER_READERS = {(1, 0): np.lib.format.read_array_header_1_0,
                   (2, 0): np.lib.format.read_array_header_2_0}


class DatasetError(ValueError):
    """A directory is not a complete, consistent gluondiag dataset, or cannot be written."""


@contextmanager
def writing(out: Path):
    """Report an OSError of the block (permissions, disk full, ...) as a DatasetError on ``out``."""
    try:
        yield
    except OSError as exc:
        where = f" ({exc.filename})" if exc.filename else ""
        raise _cannot_write(out, f"{exc.strerror or exc}{where}") from exc


def _cannot_write(out: Path, reason: str) -> DatasetError:
    return DatasetError(
        f"cannot write the dataset in {out}: {reason}; free space or choose another directory "
        "(a rerun resumes the runs already stored)"
    )


def _temporary(path: Path) -> Path:
    return path.with_name(f".{path.name}{_TEMPORARY}{os.getpid()}")


def _commit(temporary: Path, path: Path) -> None:
    with open(temporary, "rb+") as handle:
        os.fsync(handle.fileno())
    os.replace(temporary, path)


def write_json(path: Path, content: dict) -> None:
    """Write ``content`` to ``path`` atomically."""
    temporary = _temporary(path)
    temporary.write_text(json.dumps(content, indent=1) + "\n", encoding="utf-8")
    _commit(temporary, path)


def read_json(path: Path) -> dict:
    """The JSON object in ``path``; DatasetError if it is unreadable or not an object."""
    try:
        content = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise DatasetError(f"cannot read {path}: {exc}") from None
    if not isinstance(content, dict):
        raise DatasetError(f"{path} does not hold a JSON object")
    return content


def prepare(out: Path, config: dict, overwrite: bool) -> bool:
    """Make ``out`` ready for a generation of ``config``; True if it already holds that dataset.

    ``out`` must be missing, empty, a dataset or an unfinished generation. A complete dataset
    of another config is replaced only with ``overwrite``. Leftover temporary files go.
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise DatasetError(f"{out} exists and is not a directory")
    with writing(out):
        return _prepare(out, config, overwrite)


def _prepare(out: Path, config: dict, overwrite: bool) -> bool:
    out.mkdir(parents=True, exist_ok=True)
    ours = {META, GENERATION} & {entry.name for entry in out.iterdir()}
    if not ours and any(not entry.name.startswith(".") for entry in out.iterdir()):
        raise DatasetError(
            f"{out} holds other files and no gluondiag dataset; choose another directory"
        )
    complete = (out / META).exists()
    if complete and read_json(out / META).get("config") == config:
        remove_work(out)
        return True
    if complete and not overwrite:
        raise DatasetError(
            f"{out} holds a dataset of another configuration; pass overwrite=True "
            f"(--overwrite on the command line) to replace it"
        )
    write_json(out / GENERATION, config)  # before meta goes, so the directory stays ours
    (out / META).unlink(missing_ok=True)
    for leftover in [*out.glob(f".*{_TEMPORARY}*"), *out.glob(f"{RUNS}/.*{_TEMPORARY}*")]:
        leftover.unlink()
    (out / RUNS).mkdir(exist_ok=True)
    return False


@dataclass(frozen=True)
class WindowsFile:
    """The windows file of an unfinished generation: an ``.npy`` of float32 windows of
    ``shape``, its data ``offset`` bytes in. Runs are written at their place with positioned
    writes, not through a mapping, so the writing process's memory does not grow with the
    file."""

    path: Path
    shape: tuple
    offset: int

    @classmethod
    def opened(cls, path: Path) -> "WindowsFile":
        """The windows file at ``path``; ValueError (or OSError) if it is no float32 ``.npy``."""
        with open(path, "rb") as handle:
            version = np.lib.format.read_magic(handle)
            if version not in _HEADER_READERS:
                raise ValueError(f"{path} is an .npy of format {version}")
            shape, fortran, dtype = _HEADER_READERS[version](handle)
            if fortran or np.dtype(dtype) != WINDOW_DTYPE:
                raise ValueError(f"{path} does not hold C-ordered {WINDOW_DTYPE} windows")
            return cls(Path(path), tuple(shape), handle.tell())

    def write(self, start: int, windows: np.ndarray) -> None:
        """Put ``windows`` at row ``start`` and flush them to the disk."""
        data = np.ascontiguousarray(windows, dtype=WINDOW_DTYPE)
        if data.shape[1:] != self.shape[1:] or not 0 <= start <= self.shape[0] - len(data):
            raise ValueError(f"windows of shape {data.shape} do not fit at row {start} of a "
                             f"windows file of shape {self.shape}")
        row_bytes = int(np.prod(self.shape[1:])) * WINDOW_DTYPE.itemsize
        with open(self.path, "rb+") as handle:
            handle.seek(self.offset + start * row_bytes)
            handle.write(memoryview(data).cast("B"))
            handle.flush()
            os.fsync(handle.fileno())


def open_work(out: Path, shape: tuple) -> WindowsFile:
    """The windows file of an unfinished generation, opened for writing.

    It is reused when it has ``shape``; otherwise it is made anew (zeros) and the run markers
    go with the old one. Its blocks are allocated on disk either way. A new file that the free
    space cannot hold is refused before anything is written; one whose allocation fails is
    removed, so that a failed start does not leave the disk full.
    """
    path = Path(out) / RUNS / "X.npy"
    with writing(out):
        windows = _reusable(path, shape)
        made = windows is None
        if made:
            _check_space(out, path, np.prod(shape, dtype=np.int64) * WINDOW_DTYPE.itemsize)
            for marker in (Path(out) / RUNS).glob("run_*.done"):
                marker.unlink()
            with open(path, "wb") as handle:
                np.lib.format.write_array_header_1_0(handle, {
                    "descr": np.lib.format.dtype_to_descr(WINDOW_DTYPE),
                    "fortran_order": False, "shape": tuple(shape)})
                handle.truncate(handle.tell() + np.prod(shape, dtype=np.int64)
                                * WINDOW_DTYPE.itemsize)
            windows = WindowsFile.opened(path)
        if hasattr(os, "posix_fallocate"):  # Linux; elsewhere the file stays sparse
            try:
                with open(path, "rb+") as handle:
                    os.posix_fallocate(handle.fileno(), 0, path.stat().st_size)
            except OSError:
                if made:  # it holds no run yet; some file systems keep a failed allocation
                    path.unlink()
                raise
    return windows


def _check_space(out: Path, path: Path, size: int) -> None:
    """Refuse a windows file of ``size`` bytes that the file system cannot hold."""
    reclaimed = path.stat().st_blocks * 512 if path.is_file() else 0  # the file it replaces
    free = shutil.disk_usage(path.parent).free + reclaimed
    if size > free:
        raise _cannot_write(out, f"No space left on device (its windows need {_size(size)}, "
                                 f"{_size(free)} are free)")


def _size(n_bytes: int) -> str:
    return f"{n_bytes / 1e9:.1f} GB" if n_bytes >= 1e8 else f"{n_bytes / 1e6:.1f} MB"


def _reusable(path: Path, shape: tuple) -> WindowsFile | None:
    try:
        windows = WindowsFile.opened(path)
    except (OSError, ValueError, EOFError):
        return None
    return windows if windows.shape == tuple(shape) else None


def _marker(out: Path, run: int) -> Path:
    return Path(out) / RUNS / f"run_{run:05d}.done"


def has_run(out: Path, run: int, fingerprint: str) -> bool:
    """Whether run ``run`` is in the windows file, made from the same plan (fingerprint)."""
    try:
        return _marker(out, run).read_text(encoding="ascii") == fingerprint
    except (OSError, UnicodeDecodeError):
        return False


def write_run(work: WindowsFile, out: Path, run: int, start: int, windows: np.ndarray,
              fingerprint: str) -> None:
    """Put a finished run's windows at ``start`` in the windows file, then mark the run done."""
    with writing(out):
        work.write(start, windows)
        marker = _marker(out, run)
        temporary = _temporary(marker)
        temporary.write_text(fingerprint, encoding="ascii")
        _commit(temporary, marker)


def finish(out: Path, work: WindowsFile, arrays: dict, meta: dict) -> None:
    """Turn a generation whose runs are all done into the dataset; meta.json is written last.

    Parameters
    ----------
    out : Path
    work : WindowsFile
        The windows file (``open_work``), every run written; it becomes X.npy.
    arrays : dict
        ``y``, ``y_label`` and ``groups`` arrays, one row per window.
    meta : dict
        Content of meta.json; its ``files`` entry is filled in here.
    """
    out = Path(out)
    with writing(out):
        (out / META).unlink(missing_ok=True)
        for name, array in arrays.items():
            temporary = _temporary(out / f"{name}.npy")
            with open(temporary, "wb") as handle:
                np.save(handle, array, allow_pickle=False)
            _commit(temporary, out / f"{name}.npy")
        _commit(work.path, out / "X.npy")  # last: a failure before leaves the runs resumable
        meta["files"] = {name: describe_array(out / f"{name}.npy") for name in ARRAYS}
        write_json(out / META, meta)
    remove_work(out)


def remove_work(out: Path) -> None:
    """Delete the run files and generation marker of a finished generation."""
    shutil.rmtree(Path(out) / RUNS, ignore_errors=True)
    (Path(out) / GENERATION).unlink(missing_ok=True)


def describe_array(path: Path) -> dict:
    array = np.load(path, mmap_mode="r")
    return {"shape": list(array.shape), "dtype": array.dtype.str, "bytes": path.stat().st_size}


def read_meta(path: Path) -> dict:
    """The meta of a complete dataset at ``path``, or DatasetError saying what it is instead."""
    path = Path(path)
    if not path.is_dir():
        raise DatasetError(f"{path} is not a directory")
    if not (path / META).exists():
        if (path / GENERATION).exists():
            raise DatasetError(
                f"{path} is an unfinished generation; run make_dataset with the same arguments "
                "to resume it"
            )
        raise DatasetError(f"{path} is not a gluondiag dataset (no {META})")
    meta = read_json(path / META)
    if meta.get("format") != FORMAT:
        raise DatasetError(f"{path / META} is not the meta of a gluondiag dataset")
    if meta.get("format_version") != FORMAT_VERSION:
        raise DatasetError(
            f"{path} has dataset format version {meta.get('format_version')!r}; this gluondiag "
            f"reads version {FORMAT_VERSION}"
        )
    return meta


def open_arrays(path: Path, meta: dict, mmap_mode: str | None = "r") -> dict:
    """The arrays of a dataset, checked against the shapes, dtypes and sizes in its meta."""
    path = Path(path)
    arrays = {}
    for name in ARRAYS:
        file = path / f"{name}.npy"
        expected = meta.get("files", {}).get(name)
        try:
            array = np.load(file, mmap_mode=mmap_mode, allow_pickle=False)
            actual = {"shape": list(array.shape), "dtype": array.dtype.str,
                      "bytes": file.stat().st_size}
        except (OSError, ValueError, EOFError) as exc:
            raise DatasetError(f"cannot read {file}: {exc}") from None
        if actual != expected:
            raise DatasetError(f"{file} is {actual}, but {META} says {expected}: corrupt dataset")
        arrays[name] = array
    return arrays
