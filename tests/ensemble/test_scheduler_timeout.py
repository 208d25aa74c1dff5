"""A ``--scheduler`` that does not answer: exit 2 naming --scheduler within the timeout, and no store left
behind (issue 26, finding 13: it blocked until the peer went away, exit 1, a half-made store)."""
from __future__ import annotations

import socket
import threading
import time

import pytest

from beachsim.ensemble import cluster


@pytest.fixture
def silent_listener():
    """A TCP port that accepts connections and never says a word (a firewall or another program)."""
    s = socket.socket()
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    s.bind(("127.0.0.1", 0))
    s.listen(8)
    conns, stop = [], threading.Event()

    def accept():
        s.settimeout(0.2)
        while not stop.is_set():
            try:
                conns.append(s.accept()[0])
            except OSError:
                pass

    t = threading.Thread(target=accept, daemon=True)
    t.start()
    yield f"tcp://127.0.0.1:{s.getsockname()[1]}"
    stop.set()
    t.join(2)
    for c in conns:
        c.close()
    s.close()


@pytest.mark.parametrize("command", ["ensemble", "calibrate"])
def test_a_scheduler_that_does_not_answer_exits_2_and_leaves_nothing(tmp_path, cli_run, monkeypatch,
                                                                     silent_listener, command):
    monkeypatch.setattr(cluster, "SCHEDULER_TIMEOUT", 2.0)
    out = tmp_path / "e.zarr"
    if command == "ensemble":
        argv = ["ensemble", "pure_transport", "--members", "1", "--set", "initial.count=10", "--out", out]
    else:
        obs = tmp_path / "t.toml"
        obs.write_text("[size_profile]\nx = [1.0]\nvalue = [20.0]\nuncertainty = [1.0]\n")
        argv = ["calibrate", "pure_transport", "--observed", obs, "--fit", "transport.restoring_rate=1:5",
                "--set", "initial.count=10", "--out", out]
    t0 = time.monotonic()
    code, _, err = cli_run(*argv, "--scheduler", silent_listener)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and f"--scheduler {silent_listener}" in lines[0], err
    assert time.monotonic() - t0 < 30
    assert not out.exists() and not list(tmp_path.glob("*.zarr"))


def test_a_refused_connection_is_the_same_error(monkeypatch):
    monkeypatch.setattr(cluster, "SCHEDULER_TIMEOUT", 1.0)
    with socket.socket() as s:  # a port nothing listens on (bound, not listening, then closed)
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(cluster.ClusterError, match=f"--scheduler tcp://127.0.0.1:{port}: no dask scheduler"):
        with cluster.open_client(f"tcp://127.0.0.1:{port}"):
            pass
