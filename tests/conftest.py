"""Shared test settings and fixtures.

Settings: hypothesis without deadlines (the first call of a kernel compiles it), matplotlib
without a display, and the ``slow`` marker (``make test-fast`` leaves those tests out; ``make
test`` runs everything).

Fixtures (the plain helpers behind them are in :mod:`testkit`):

``small_beach``
    factory ``small_beach(**sections) -> dict``: the small beach of the engine tests
    (:data:`testkit.SMALL_BEACH`) with sections merged in, for ``Beach(cfg)``.
``tiny_scene``
    factory ``tiny_scene(name="tiny.toml", **sections) -> Path``: the tiny beach
    (:data:`testkit.TINY_BEACH`) written as a scene file into the test's ``tmp_path``.
``cli_run``
    ``cli_run(*argv) -> (exit code, stdout, stderr)`` of ``beachsim`` in this process (arguments
    may be paths or numbers).
``dask_client``
    one ``distributed.Client`` on an embedded (TLS) cluster of 2 worker processes, shared by the
    whole test run; started the first time a test asks for it, closed at the end of the run.
"""
from __future__ import annotations

import matplotlib
import pytest
from hypothesis import HealthCheck, settings

import testkit

matplotlib.use("Agg")

settings.register_profile("beachsim", deadline=None, max_examples=60,
                          suppress_health_check=[HealthCheck.too_slow], derandomize=True)
settings.load_profile("beachsim")


@pytest.fixture(scope="session")
def small_beach():
    """Factory: ``small_beach(**sections)``, a new dict of the small beach with ``sections`` merged."""
    def make(**sections) -> dict:
        return testkit.scene(testkit.SMALL_BEACH, **sections)
    return make


@pytest.fixture
def tiny_scene(tmp_path):
    """Factory: ``tiny_scene(name="tiny.toml", **sections)`` writes the tiny beach scene file."""
    def write(name: str = "tiny.toml", **sections):
        p = tmp_path / name
        p.write_text(testkit.tiny_toml(**sections))
        return p
    return write


@pytest.fixture
def cli_run(capsys):
    """``cli_run(*argv)``: run ``beachsim argv...`` in-process, return ``(code, out, err)``."""
    from beachsim import cli

    def run(*argv):
        code = cli.main([str(a) for a in argv])
        out, err = capsys.readouterr()
        return code, out, err
    return run


@pytest.fixture(scope="session")
def dask_client():
    """One client on 2 worker processes (one thread each) for the whole run, started lazily.

    The cluster speaks TLS with its own certificate; the dask configuration
    of this process holds the client's credentials while it runs, so that
    ``--scheduler`` / ``DASK_SCHEDULER_ADDRESS`` of the CLI in this process
    can reach it (as a user's configuration would reach a remote scheduler).
    """
    import dask

    from beachsim.ensemble import open_client
    from beachsim.ensemble.cluster import client_config

    with open_client(workers=2) as c, dask.config.set(client_config(c.security)):
        yield c
