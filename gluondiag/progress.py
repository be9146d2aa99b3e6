"""Progress of long loops: a tqdm bar on a terminal or in a notebook, a line per tenth of the
work where stderr is a file or a pipe (a log then holds lines, not carriage-return frames)."""

from __future__ import annotations

import sys
import time

LINE_STEPS = 10
"""A piped progress writes a line each time another tenth of the work is done (and at the end)."""


def progress_bar(iterable=None, *, total: int, desc: str, unit: str, enabled: bool = True,
                 initial: int = 0, leave: bool = True):
    """A progress indicator with tqdm's interface (``update``, iteration, context manager).

    Parameters
    ----------
    iterable : iterable or None
        Wrapped (each item one step), or None to count with ``update``.
    total : int
        Steps of the whole work.
    desc, unit : str
        What is done, and the name of one step.
    enabled : bool
        False: nothing is shown.
    initial : int
        Steps done before (e.g. runs a resumed dataset already holds).
    leave : bool
        Whether a terminal bar stays when done.
    """
    from tqdm.auto import tqdm

    if not enabled or sys.stderr.isatty() or "ipykernel" in sys.modules:
        return tqdm(iterable, total=total, desc=desc, unit=unit, initial=initial, leave=leave,
                    disable=not enabled)
    return LineProgress(iterable, total=total, desc=desc, unit=unit, initial=initial)


class LineProgress:
    """Progress as plain lines on stderr: ``desc: done/total units (elapsed s)``."""

    def __init__(self, iterable=None, *, total: int, desc: str, unit: str, initial: int = 0):
        self.iterable, self.total, self.desc, self.unit = iterable, total, desc, unit
        self.n, self._started, self._written = initial, time.perf_counter(), None
        self._write()

    def update(self, n: int = 1) -> None:
        self.n += n
        if self._step() != self._written:
            self._write()

    def _step(self) -> int:
        """How many tenths are done."""
        return self.n * LINE_STEPS // max(self.total, 1)

    def _write(self) -> None:
        self._written = self._step()
        elapsed = time.perf_counter() - self._started
        print(f"{self.desc}: {self.n}/{self.total} {self.unit}s ({elapsed:.0f} s)",
              file=sys.stderr, flush=True)

    def __iter__(self):
        for item in self.iterable:
            yield item
            self.update(1)

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()
