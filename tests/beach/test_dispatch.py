"""Streams: a packed tuple of generators draws exactly what the tuple draws, from the same generators."""
import numba
import numpy as np
import pytest

from beachsim.beach.engine.dispatch import Streams, stream_tuple, streams
from beachsim.beach.engine.process import N_STREAMS, Context, make_rngs
from beachsim.beach.processes import Abrasion, Transport


@numba.njit(cache=True)
def _draws(gens, n, out):
    gens = stream_tuple(gens)
    for s in range(len(gens)):
        for i in range(n):
            out[s, i] = gens[s].standard_normal() + gens[s].random()


def test_packed_streams_draw_the_same_numbers_and_advance_the_same_generators():
    a = tuple(np.random.default_rng(s) for s in range(N_STREAMS))
    b = tuple(np.random.default_rng(s) for s in range(N_STREAMS))
    packed = streams(a)
    assert isinstance(packed, Streams) and packed.gens == a  # the very same objects
    x, y = np.zeros((N_STREAMS, 5)), np.zeros((N_STREAMS, 5))
    _draws(packed, 5, x)
    _draws(b, 5, y)
    assert np.array_equal(x, y)
    # the draws advanced the generators themselves: their next numbers agree too
    assert [g.random() for g in a] == [g.random() for g in b]
    # a state restored in place (as a checkpoint does) is seen through the packed streams
    st = a[0].bit_generator.state
    _draws(packed, 5, x)
    a[0].bit_generator.state = st
    _draws(packed, 5, y)
    assert np.array_equal(x[0], y[0]) and not np.array_equal(x[1], y[1])


def test_stream_tuple_in_python_and_context_packs_once():
    gens = tuple(np.random.default_rng(s) for s in range(3))
    assert stream_tuple(gens) is gens and stream_tuple(streams(gens)) == gens
    ctx = Context(length=1.0, n_cells=1, dx=1.0, rngs=make_rngs(3, Abrasion.streams), names=())
    p = ctx.streams("pairing")
    assert ctx.streams("pairing") is p and p.gens == ctx.rngs["pairing"]
    ctx.rngs["pairing"] = tuple(np.random.default_rng(s) for s in range(N_STREAMS))  # replaced: packed anew
    assert ctx.streams("pairing").gens == ctx.rngs["pairing"]


@pytest.mark.parametrize("n", [1, 7])
def test_kernels_take_both_forms(n):
    x, y = np.zeros((N_STREAMS, n)), np.zeros((N_STREAMS, n))
    _draws(make_rngs(11, Transport.streams)["transport"], n, x)
    _draws(streams(make_rngs(11, Transport.streams)["transport"]), n, y)
    assert np.array_equal(x, y)
