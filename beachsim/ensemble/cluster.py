"""Where members run: an embedded ``distributed.LocalCluster`` or an existing scheduler."""
from __future__ import annotations

import contextlib
import logging
import os


#: seconds a scheduler given by address has to accept the connection and answer the handshake
SCHEDULER_TIMEOUT = 20.0


class ClusterError(ValueError):
    """No cluster to run on: a bad worker count, or a scheduler that does not answer (exit 2)."""


def _probe(address: str, timeout: float) -> None:
    """OSError unless the ``tcp://`` address accepts a connection and speaks first within ``timeout`` s.

    A dask scheduler writes its handshake as soon as it accepts (``distributed.comm.core.Listener``);
    other schemes (``tls://`` waits for the client) are left to ``Client``'s own timeout.
    """
    import socket
    import time

    from distributed.comm.addressing import parse_address, parse_host_port

    scheme, loc = parse_address(address)
    if scheme != "tcp":
        return
    deadline = time.monotonic() + timeout
    with socket.create_connection(parse_host_port(loc), timeout=timeout) as s:
        s.settimeout(max(deadline - time.monotonic(), 0.01))
        if not s.recv(1):
            raise ConnectionError("the peer closed the connection without a handshake")


@contextlib.contextmanager
def open_client(scheduler: str | None = None, workers: int | None = None, *, client=None):
    """A ``distributed.Client`` for the duration of a ``with`` block.

    Parameters
    ----------
    scheduler : str, optional
        Address of an existing dask scheduler (``tcp://host:8786``). Default:
        the ``DASK_SCHEDULER_ADDRESS`` environment variable; when neither is
        given an embedded ``LocalCluster`` is started and closed again.
    workers : int, optional
        Worker processes of the embedded cluster (one thread each); default
        the number of cores. Ignored with a scheduler address.
    client : distributed.Client, optional
        An already-open client; it is yielded as is and left open.

    Raises
    ------
    ClusterError
        ``workers`` is not a positive integer, or the scheduler at the address does not answer as a dask
        scheduler within :data:`SCHEDULER_TIMEOUT` seconds (nothing listens, a firewall drops the
        packets, or another program listens there).
    """
    if client is not None:
        yield client
        return
    from distributed import Client, LocalCluster

    address = scheduler or os.environ.get("DASK_SCHEDULER_ADDRESS")
    if address:
        try:  # bounded: distributed's handshake read has no timeout, a listener that never answers blocks it
            _probe(address, SCHEDULER_TIMEOUT)
            c = Client(address, timeout=SCHEDULER_TIMEOUT)
        except Exception as e:  # noqa: BLE001 - OSError, TimeoutError, or a non-dask peer's garbage (MemoryError)
            why = " ".join(str(e).split())[:160] or "no answer"
            raise ClusterError(f"--scheduler {address}: no dask scheduler answered within {SCHEDULER_TIMEOUT:g} s "
                               f"({type(e).__name__}: {why})") from None
        with c:
            yield c
        return
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ClusterError(f"workers: {workers!r} is not allowed; allowed: an integer >= 1")
    n = workers or os.cpu_count() or 1
    # processes, one thread each: numba kernels hold the GIL-free loop, but the
    # model's Python glue does not, and a crashed member must not take others down
    # a free port for the dashboard (several clusters may run on one machine); the cluster's own
    # log lines (a worker restarted, a slow shutdown) are not the user's concern: member failures are
    # recorded in the store
    with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                      silence_logs=logging.ERROR) as cluster, Client(cluster) as c:
        yield c
