"""Run a generation on a Dask cluster through joblib's ``dask`` backend (extra ``distributed``).

Workers only simulate; the process that calls :func:`make_dataset` writes the store. So the
workers need gluondiag with the same FMU installed (each run checks it), but no access to the
dataset directory. A worker lost mid-run has its runs rescheduled by Dask on another worker;
the store places each run by number, so nothing is duplicated or missing.
"""

from __future__ import annotations

import asyncio
from contextlib import contextmanager

import joblib

CONNECT_TIMEOUT_S = 10.0


class ClusterError(RuntimeError):
    """The Dask cluster cannot be used: ``distributed`` is missing or the scheduler is unreachable
    or has no workers."""


@contextmanager
def dask_backend(scheduler: str, timeout_s: float = CONNECT_TIMEOUT_S):
    """Within the block, ``joblib.Parallel`` runs its tasks on the cluster of ``scheduler``.

    Parameters
    ----------
    scheduler : str
        Address of the Dask scheduler, e.g. ``"tcp://10.0.0.5:8786"``.
    timeout_s : float
        Longest wait [s] for the connection and for the first worker.

    Yields
    ------
    distributed.Client
        The connection, closed when the block ends.

    Raises
    ------
    ClusterError
        If ``distributed`` is not installed, or the scheduler does not answer or has no worker
        within ``timeout_s``.
    """
    try:
        from distributed import Client
    except ImportError:
        raise ClusterError(
            "running on a Dask scheduler needs dask.distributed: "
            "pip install 'gluondiag[distributed]'"
        ) from None
    # A Client that fails to connect blocks the interpreter's exit for 20 s: probe first.
    try:
        asyncio.run(_probe(scheduler, timeout_s))
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise ClusterError(
            f"cannot reach the Dask scheduler at {scheduler!r} within {timeout_s:g} s: {exc}"
        ) from None
    with Client(scheduler, timeout=timeout_s, set_as_default=False) as client:
        try:
            client.wait_for_workers(1, timeout=timeout_s)
        except TimeoutError:
            raise ClusterError(
                f"the Dask scheduler at {scheduler!r} has no worker after {timeout_s:g} s"
            ) from None
        with joblib.parallel_config(backend="dask", client=client):
            yield client


async def _probe(address: str, timeout_s: float) -> None:
    from distributed.comm import connect

    comm = await connect(address, timeout=timeout_s)
    await comm.close()
