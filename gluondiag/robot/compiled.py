"""Compile CasADi functions to native code once and keep the shared library in a disk cache.

The C source CasADi generates is hashed; the library for that hash is built with the system C
compiler (``CC``, default ``gcc``) the first time and reused by every later process. Without a
working compiler the function is returned as it is (CasADi's virtual machine: correct, slower).
Set ``GLUONDIAG_CACHE`` to move the cache (default ``$XDG_CACHE_HOME/gluondiag`` or
``~/.cache/gluondiag``).

``evaluate_rows`` runs a function over many rows of NumPy data without copying it into CasADi
matrices (the copy, not the arithmetic, dominates otherwise).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
import warnings
from functools import lru_cache
from pathlib import Path

import casadi as ca
import numpy as np

CFLAGS = ("-O2", "-shared", "-fPIC")


def cache_dir() -> Path:
    root = os.environ.get("GLUONDIAG_CACHE")
    if root:
        return Path(root)
    return Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "gluondiag"


def compile_function(f: ca.Function) -> ca.Function:
    """``f`` as a natively compiled CasADi function (or ``f`` itself if no compiler works)."""
    compiler = os.environ.get("CC", "gcc")
    if shutil.which(compiler) is None:
        warnings.warn(f"C compiler {compiler!r} not found: CasADi functions run uncompiled")
        return f
    generator = ca.CodeGenerator(f"{f.name()}.c", {"with_header": False})
    generator.add(f)
    source = generator.dump()
    digest = hashlib.sha256((source + " ".join(CFLAGS) + compiler).encode()).hexdigest()[:20]
    library = cache_dir() / f"{f.name()}_{digest}.so"
    if not library.exists():
        try:
            _build(source, library, compiler)
        except (OSError, subprocess.CalledProcessError) as exc:
            warnings.warn(f"compiling {f.name()} failed ({exc}): it runs uncompiled")
            return f
    return ca.external(f.name(), str(library))


def _build(source: str, library: Path, compiler: str) -> None:
    library.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=library.parent) as tmp:
        c_file = Path(tmp) / "f.c"
        c_file.write_text(source)
        built = Path(tmp) / library.name
        subprocess.run(
            [compiler, *CFLAGS, "-o", str(built), str(c_file), "-lm"],
            check=True, capture_output=True, text=True,
        )
        os.replace(built, library)  # atomic: concurrent builders never see half a library


MAP_ROWS = 4096
"""Rows per native call. Mapping a function over n rows costs tens of milliseconds for each new
n, so rows go in blocks of this many, the last padded to a power of two: a function is mapped
once per block size in a process, whatever lengths it is asked for."""


@lru_cache(maxsize=128)
def _mapped(f: ca.Function, rows: int) -> ca.Function:
    return f.map(rows, "serial")


def evaluate_rows(f: ca.Function, *arrays: np.ndarray) -> list[np.ndarray]:
    """Evaluate ``f`` once per row of the (m, n_i) input arrays, in native calls of up to
    :data:`MAP_ROWS` rows.

    Each input row is one column vector argument of ``f``. Returns one array per output, of shape
    (m, rows, cols) for an output of shape (rows, cols); outputs must be dense.
    """
    rows = arrays[0].shape[0]
    inputs = [np.ascontiguousarray(a, dtype=float) for a in arrays]
    # CasADi stores column-major, so each row's (height, width) block reads as (width, height).
    shapes = [f.size_out(i)[::-1] for i in range(f.n_out())]
    outputs = [np.empty((rows, *shape)) for shape in shapes]
    for start in range(0, rows, MAP_ROWS):
        count = min(MAP_ROWS, rows - start)
        size = 1 << (count - 1).bit_length()          # MAP_ROWS for every full block
        blocks = [_padded(a[start:start + count], size) for a in inputs]
        results = [np.empty((size, *shape)) for shape in shapes]
        _run(_mapped(f, size), blocks, results)
        for out, result in zip(outputs, results):
            out[start:start + count] = result[:count]
    return [out.transpose(0, 2, 1) for out in outputs]


def _padded(block: np.ndarray, size: int) -> np.ndarray:
    """``block`` with its last row repeated up to ``size`` rows (valid inputs, results unused)."""
    if len(block) == size:
        return block
    return np.concatenate([block, np.repeat(block[-1:], size - len(block), axis=0)])


def _run(mapped: ca.Function, inputs: list, outputs: list) -> None:
    buffer, run = mapped.buffer()
    for i, a in enumerate(inputs):
        buffer.set_arg(i, memoryview(a))
    for i, out in enumerate(outputs):
        buffer.set_res(i, memoryview(out))
    run()
