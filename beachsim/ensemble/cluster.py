"""Where members run: an embedded ``distributed.LocalCluster`` or an existing scheduler.

The embedded cluster is private to the process that starts it: scheduler,
nannies and workers listen on 127.0.0.1 only and speak TLS with a
self-signed certificate made for this cluster alone
(``distributed.security.Security.temporary``; kept in memory). Binding to
the loopback address keeps other machines out; TLS with mutual
authentication keeps out the other users of this machine, who can reach
any port on 127.0.0.1: a client without this cluster's certificate is
refused, so it cannot run code on the workers. The dashboard (plain HTTP,
read by anyone who can reach its port) is started only when asked for, on
127.0.0.1. docs/ensembles.md says how to secure a remote scheduler.
"""
from __future__ import annotations

import contextlib
import logging
import os
from collections.abc import Callable

from beachsim.config.extras import require

logger = logging.getLogger(__name__)

#: what needs the ensemble extra, in its message (beachsim.config.extras)
WHAT = "a dask cluster (beachsim ensemble, beachsim calibrate)"

#: the only address the embedded cluster listens on
LOOPBACK = "127.0.0.1"


def client_config(security) -> dict:
    """Dask configuration that lets another ``distributed.Client`` of this process join a TLS cluster.

    Parameters
    ----------
    security : distributed.Security
        The cluster's credentials (``client.security`` of a client of
        :func:`open_client`'s embedded cluster).

    Returns
    -------
    dict
        ``distributed.comm.tls.*`` keys for ``dask.config.set``: the CA and
        the client certificate and key, as PEM text (in memory; never
        written to a file by this function). With them set, ``Client(address)``
        and ``beachsim ensemble --scheduler ADDRESS`` in this process can
        connect; nothing outside the process learns them.
    """
    return {"distributed.comm.tls.ca-file": security.tls_ca_file,
            "distributed.comm.tls.client.cert": security.tls_client_cert,
            "distributed.comm.tls.client.key": security.tls_client_key}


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

    require("ensemble", "distributed", what=WHAT)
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
def open_client(scheduler: str | None = None, workers: int | None = None, *, client=None, dashboard: bool = False,
                log: Callable[[str], None] | None = None):
    """A ``distributed.Client`` for the duration of a ``with`` block.

    Parameters
    ----------
    scheduler : str, optional
        Address of an existing dask scheduler (``tls://host:8786``). Default:
        the ``DASK_SCHEDULER_ADDRESS`` environment variable; when neither is
        given an embedded ``LocalCluster`` is started and closed again. The
        client's TLS credentials for a remote scheduler come from the dask
        configuration (``distributed.comm.tls.*``, see docs/ensembles.md).
    workers : int, optional
        Worker processes of the embedded cluster (one thread each); default
        the number of cores. Ignored with a scheduler address.
    client : distributed.Client, optional
        An already-open client; it is yielded as is and left open.
    dashboard : bool
        Start the embedded cluster's dashboard on 127.0.0.1 (a free port) and
        report its address through ``log``. Default: no dashboard. A remote
        scheduler serves its own dashboard, if any; none is started here.
    log : callable, optional
        Receives one-line messages (the dashboard's address).

    Raises
    ------
    ClusterError
        ``workers`` is not a positive integer, or the scheduler at the address does not answer as a dask
        scheduler within :data:`SCHEDULER_TIMEOUT` seconds (nothing listens, a firewall drops the
        packets, or another program listens there).
    """
    say = log or (lambda s: None)
    if client is not None:
        yield client
        return
    require("ensemble", "dask", "distributed", "cryptography", what=WHAT)
    import dask
    from distributed import Client, LocalCluster
    from distributed.security import Security

    address = scheduler or os.environ.get("DASK_SCHEDULER_ADDRESS")
    if address:
        try:  # bounded: distributed's handshake read has no timeout, a listener that never answers blocks it
            _probe(address, SCHEDULER_TIMEOUT)
            c = Client(address, timeout=SCHEDULER_TIMEOUT)
        except Exception as e:  # noqa: BLE001 - OSError, TimeoutError, or a non-dask peer's garbage (MemoryError)
            why = " ".join(str(e).split())[:160] or "no answer"
            raise ClusterError(f"--scheduler {address}: no dask scheduler answered within {SCHEDULER_TIMEOUT:g} s "
                               f"({type(e).__name__}: {why})") from None
        logger.debug("client of the scheduler at %s", address)
        with c:
            if dashboard:
                say(f"dask dashboard: none started here; the scheduler at {address} serves its own, if any")
            yield c
        return
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ClusterError(f"workers: {workers!r} is not allowed; allowed: an integer >= 1")
    n = workers or os.cpu_count() or 1
    # a fresh certificate per cluster: only this process holds it, so only its clients get in
    security = Security.temporary()
    # the scheduler always serves HTTP (the dashboard's server); on a free port of 127.0.0.1 (several
    # clusters may run on one machine), and without a dashboard nothing but its health check
    routes = {} if dashboard else {"distributed.scheduler.http.routes": ["distributed.http.health"]}
    # the workers' sampling profiler (a thread that wakes every 10 ms) feeds only the dashboard's profile
    # page: without a dashboard it is off (an idle worker took 4.0 % of a core with it, 2.7 % without; a
    # calibration's batches are short enough for that to count, docs/performance.md)
    routes["distributed.worker.profile.enabled"] = bool(dashboard)
    # processes, one thread each: numba kernels hold the GIL-free loop, but the
    # model's Python glue does not, and a crashed member must not take others down;
    # the cluster's own log lines (a worker restarted, a slow shutdown) are not the user's concern:
    # member failures are recorded in the store
    with contextlib.ExitStack() as stack:
        with dask.config.set(routes):  # read as the cluster starts: no other cluster is affected
            cluster = stack.enter_context(LocalCluster(
                n_workers=n, threads_per_worker=1, processes=True, host=LOOPBACK, protocol="tls://",
                security=security, dashboard_address=f"{LOOPBACK}:0", scheduler_kwargs={"dashboard": dashboard},
                worker_dashboard_address=None, silence_logs=logging.ERROR))
        # straight to the workers for results and the member runners' calls (beachsim.ensemble.runners): they
        # listen on this machine, and the scheduler need not relay (a round of two runner calls took 2.8 ms
        # instead of 3.9-4.5 ms)
        c = stack.enter_context(Client(cluster, security=security, direct_to_workers=True))
        logger.debug("embedded cluster: %d worker process(es) at %s", n, cluster.scheduler_address)
        if dashboard:
            say(f"dask dashboard: {c.dashboard_link} (plain HTTP on 127.0.0.1: other users of this machine "
                "can read it)")
        yield c
