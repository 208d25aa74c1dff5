"""The beach step's kernels on their own: the counting sort by cell, the transport's reuse of logs, prefetch."""
import math

import numba
import numpy as np
import pytest

from beachsim.beach.engine.inline_draws import addresses
from beachsim.beach.engine.prefetch import prefetch
from beachsim.beach.engine.process import make_rngs
from beachsim.beach.processes import Transport
from beachsim.beach.engine.state import ACTIVE, SAND
from beachsim.beach.processes.abrasion import record_buffer, records_by_cell
from beachsim.beach.processes.transport import law_parameters, random_walk_step


def _population(n, n_cells, seed):
    rng = np.random.default_rng(seed)
    F = np.vstack([rng.uniform(0, 10, n), np.sort(rng.uniform(1, 40, (3, n)), axis=0), rng.uniform(0, 1, n)])
    slot = rng.permutation(n).astype(np.int32)
    status = np.where(rng.random(n) < 0.1, SAND, ACTIVE).astype(np.int8)
    cell = rng.integers(0, n_cells, n).astype(np.int32)
    return F, slot, status, cell


@pytest.mark.parametrize("blocks,threads", [(1, 1), (3, 2), (8, 1), (8, 2)])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_records_by_cell_is_a_stable_sort_whatever_the_blocks_and_threads(blocks, threads, seed):
    n, n_cells = 1001, 7
    F, slot, status, cell = _population(n, n_cells, seed)
    keep = np.flatnonzero(status == ACTIVE)
    order = keep[np.argsort(cell[keep], kind="stable")]  # the reference: active pebbles by cell, index ascending
    start = np.zeros(n_cells + 1, dtype=np.int64)
    R = record_buffer(None, n, F.shape[0])
    old = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        m = records_by_cell(F, slot, status, cell, n, n_cells, start, np.zeros((blocks, n_cells),
                                                                                         dtype=np.int64), R)
    finally:
        numba.set_num_threads(old)
    assert m == keep.size
    counts = np.bincount(cell[keep], minlength=n_cells)
    np.testing.assert_array_equal(np.diff(start), counts)
    np.testing.assert_array_equal(R[:m, :F.shape[0]], F[:, order].T)
    np.testing.assert_array_equal(R[:m, F.shape[0]], slot[order])
    assert R.shape[1] * 8 % 64 == 0 and R.ctypes.data % 64 == 0  # one cache line per record


def _walk(F, status, cell, gens, memo, dt=0.01):
    code, p = law_parameters({"law": "null_point", "restoring_rate": 5.0, "fine_length": 8.0,
                              "coarse_length": 256.0, "shape_drift": 0.0}, 10.0)
    random_walk_step(F, status, cell, F.shape[1], addresses(gens), code, p, 0.5, dt, 10.0, 10, True, *memo, 0)


@pytest.mark.parametrize("seed", [3, 4, 5])
def test_transport_reuses_a_log_only_for_the_same_size(seed):
    """A memo left by an earlier call on other pebbles gives the same walk, bit for bit, as no memo."""
    n = 500
    F, _, status, cell = _population(n, 10, seed)
    status[:] = ACTIVE
    memo = (np.zeros(n), np.full(n, np.nan))
    _walk(F.copy(), status, cell.copy(), make_rngs(seed, Transport.streams)["transport"], memo)  # fills the memo
    G = F.copy()
    rng = np.random.default_rng(seed)
    G[:, :] = G[:, rng.permutation(n)]  # other pebbles at the positions (as after a re-sort)
    G[3, ::3] *= 0.999  # and some sizes changed (as by abrasion or a user process)
    a, b = G.copy(), G.copy()
    _walk(a, status, cell.copy(), make_rngs(seed + 100, Transport.streams)["transport"], memo)
    _walk(b, status, cell.copy(), make_rngs(seed + 100, Transport.streams)["transport"], (np.zeros(n), np.full(n, np.nan)))
    np.testing.assert_array_equal(a, b)
    # the memo now holds each position's size and its log
    np.testing.assert_array_equal(memo[1], G[3])
    np.testing.assert_array_equal(memo[0], [math.log(2.0 * u) for u in G[3]])


@numba.njit(cache=True)
def _gathered_sum(R, order, v):
    s = 0.0
    for k in range(order.size):
        if k + 4 < order.size:
            prefetch(R, order[k + 4] * R.shape[1])
            prefetch(v, order[k + 4])
        s += R[order[k], 0] + v[order[k]]
    return s


def test_prefetch_is_only_a_hint():
    rng = np.random.default_rng(0)
    R, v = rng.random((50, 8)), rng.integers(0, 9, 50).astype(np.int32)
    order = rng.permutation(50)
    assert _gathered_sum(R, order, v) == pytest.approx(R[order, 0].sum() + v.sum(), rel=1e-15)
