"""The embedded cluster is private (issue 26, finding 8): loopback only, TLS with its own certificate,
no dashboard unless asked for.

The outsider is another process of this machine (as another local user would be): it knows every
address of the cluster, but not the certificate made for it, and tries to make the workers run code
(``client.run``) through the scheduler, and to talk to each worker and nanny directly.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import urllib.error
import urllib.request

import psutil
import pytest

from beachsim.ensemble import open_client

#: the outsider: a plain ``Client(address)`` (what the cluster accepted before), a plain TCP client, a
#: client with a certificate of its own, and direct connections to every worker and nanny; prints JSON
#: (attempt -> "connected" or the error) and creates MARKER if any code of it ran on a worker
OUTSIDER = r'''
import asyncio, json, os, sys
from distributed import Client
from distributed.comm import connect
from distributed.protocol.pickle import dumps
from distributed.security import Security

scheduler, marker, others = sys.argv[1], sys.argv[2], sys.argv[3:]

def touch():
    with open(marker, "w") as f:
        f.write(str(os.getpid()))
    return os.getpid()

own = Security.temporary()
out = {}
for name, address, kw in [("plain", scheduler, {}), ("tcp", scheduler.replace("tls://", "tcp://"), {}),
                          ("own certificate", scheduler, {"security": own})]:
    try:
        with Client(address, timeout="3s", **kw) as c:
            c.run(touch)
        out[name] = "connected"
    except Exception as e:
        out[name] = f"{type(e).__name__}: {e}"

async def direct(address):
    comm = await connect(address, timeout="3s", **own.get_connection_args("client"))
    await comm.write({"op": "run", "function": dumps(touch), "args": dumps(()), "kwargs": dumps({})})
    return await comm.read()

for address in others:
    try:
        asyncio.run(direct(address))
        out[address] = "connected"
    except Exception as e:
        out[address] = f"{type(e).__name__}: {e}"
print(json.dumps(out))
'''


def _addresses(client) -> list[str]:
    workers = client.scheduler_info()["workers"]
    return list(workers) + [w["nanny"] for w in workers.values()]


def _listening(pids) -> list[str]:
    return [c.laddr.ip for p in pids for c in psutil.Process(p).net_connections("inet") if c.status == "LISTEN"]


def test_an_outside_client_cannot_run_code_on_the_workers(dask_client, tmp_path):
    marker = tmp_path / "ran"
    env = {k: v for k, v in os.environ.items() if not k.startswith("DASK_")}
    r = subprocess.run([sys.executable, "-c", OUTSIDER, dask_client.scheduler.address, str(marker),
                        *_addresses(dask_client)], capture_output=True, text=True, timeout=120, env=env)
    assert r.returncode == 0, r.stderr
    tried = json.loads(r.stdout.strip().splitlines()[-1])
    assert len(tried) == 3 + 2 * len(dask_client.scheduler_info()["workers"])
    assert not [k for k, v in tried.items() if v == "connected"], tried
    assert not marker.exists()
    # and the cluster's own client still can
    assert len(dask_client.run(os.getpid)) == 2


def test_the_cluster_listens_on_loopback_only_without_a_dashboard(dask_client):
    assert dask_client.scheduler.address.startswith("tls://127.0.0.1:")
    assert all(a.startswith("tls://127.0.0.1:") for a in _addresses(dask_client))
    # the scheduler's HTTP server always runs: without a dashboard it answers only its health check
    port = dask_client.scheduler_info()["services"]["dashboard"]
    with pytest.raises(urllib.error.HTTPError, match="404"):
        urllib.request.urlopen(f"http://127.0.0.1:{port}/status", timeout=10)
    pids = [os.getpid(), *dask_client.run(os.getpid).values()]
    assert set(_listening(pids)) == {"127.0.0.1"}


def test_a_dashboard_when_asked_for_on_loopback(tmp_path):
    said = []
    with open_client(workers=1, dashboard=True, log=said.append) as c:
        port = c.scheduler_info()["services"]["dashboard"]
        assert said == [f"dask dashboard: http://127.0.0.1:{port}/status (plain HTTP on 127.0.0.1: other users "
                        "of this machine can read it)"]
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/status", timeout=30) as page:
            assert page.status == 200
        pids = [os.getpid(), *c.run(os.getpid).values()]
        assert set(_listening(pids)) == {"127.0.0.1"}
        assert c.scheduler.address.startswith("tls://127.0.0.1:")


def _profiler_on():
    import dask

    return bool(dask.config.get("distributed.worker.profile.enabled"))


def test_the_embedded_clusters_workers_run_no_sampling_profiler_without_a_dashboard(dask_client):
    """Without a dashboard (its profile page is the profiler's only reader) the embedded cluster's workers run
    no sampling profiler."""
    assert set(dask_client.run(_profiler_on).values()) == {False}


def test_the_embedded_clusters_client_talks_to_its_workers_directly(dask_client):
    """The embedded cluster's client fetches results from, and calls the member runners on, its workers
    directly (they listen on 127.0.0.1 with the cluster's certificate), not through the scheduler."""
    assert dask_client.direct_to_workers is True
