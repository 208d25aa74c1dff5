"""numpy's draws inlined into the kernels (beachsim.beach.engine.inline_draws) are numpy's, bit for bit (issue 27).

The general path's output is unchanged by the inlining only if every draw is the number the Generator
would have returned and the Generator's state afterwards is the one its own draws leave (a checkpoint
saves it). Checked on long, interleaved sequences: the normal's ziggurat takes its wedge and tail
branches about once in 140 draws, so 2 * 10^5 normals exercise both thousands of times.
"""
import numba
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from beachsim.beach.engine.inline_draws import (NOISES, addresses, check_layout, random, standard_normal, state_view,
                                                stream_state, walk_increment)


@numba.njit
def _mixed(addrs, kinds):
    out = np.empty(kinds.size)
    g = stream_state(addrs, 0)
    for i in range(kinds.size):
        out[i] = standard_normal(g) if kinds[i] == 0 else random(g)
    return out


@given(seed=st.integers(0, 2**63 - 1), pattern=st.lists(st.integers(0, 1), min_size=1, max_size=64))
@settings(max_examples=30, deadline=None)
def test_inline_draws_are_numpys_draws_in_any_interleaving(seed, pattern):
    kinds = np.resize(np.array(pattern), 20000)
    a, b = np.random.default_rng(seed), np.random.default_rng(seed)
    got = _mixed(addresses((a,)), kinds)
    want = np.array([b.standard_normal() if k == 0 else b.random() for k in kinds])
    np.testing.assert_array_equal(got, want)
    assert a.bit_generator.state == b.bit_generator.state  # the generator itself advanced, exactly


def test_the_ziggurat_tail_and_wedges_are_numpys():
    a, b = np.random.default_rng(7), np.random.default_rng(7)
    got = _mixed(addresses((a,)), np.zeros(200000, dtype=np.int64))
    want = b.standard_normal(200000)
    np.testing.assert_array_equal(got, want)
    assert np.sum(np.abs(want) > 3.6541528853610088) > 10  # the tail beyond the base layer was drawn


def test_a_restored_generator_state_is_seen_by_the_kernels():
    """A checkpoint's restore sets ``bit_generator.state`` in place: the addresses stay valid."""
    g = np.random.default_rng(3)
    addrs = addresses((g,))
    saved = g.bit_generator.state
    first = _mixed(addrs, np.zeros(100, dtype=np.int64))
    g.bit_generator.state = saved
    np.testing.assert_array_equal(_mixed(addrs, np.zeros(100, dtype=np.int64)), first)


def test_other_bit_generators_are_refused_and_the_layout_is_checked():
    with pytest.raises(TypeError, match="PCG64"):
        state_view(np.random.Generator(np.random.MT19937(1)))
    check_layout()  # raises if this numpy's PCG64 is not the one reproduced


@numba.njit
def _increments(addrs, noise, n):
    out = np.empty(n)
    g = stream_state(addrs, 0)
    for i in range(n):
        out[i] = walk_increment(g, noise)
    return out


@pytest.mark.parametrize("seed", [0, 7, 2**40 + 3])
def test_walk_increments_are_numpys_normal_or_the_top_bit_of_one_raw_draw(seed):
    """``noise = 0`` is numpy's normal; ``noise = 1`` the sign of the top bit of exactly one PCG64 output per
    increment (numpy's ``random_raw``), so the generator's state after n increments is that of n raw draws."""
    assert NOISES == ("gaussian", "two_point")
    a, b = np.random.default_rng(seed), np.random.default_rng(seed)
    np.testing.assert_array_equal(_increments(addresses((a,)), 0, 3000), b.standard_normal(3000))
    got = _increments(addresses((a,)), 1, 20000)
    raw = b.bit_generator.random_raw(20000)
    np.testing.assert_array_equal(got, np.where(raw >> np.uint64(63), 1.0, -1.0))
    assert a.bit_generator.state == b.bit_generator.state
    # mean 0 and variance 1 (exactly for the values; the frequency of +1 within 4.5 binomial sd of 1/2)
    assert set(np.unique(got)) == {-1.0, 1.0}
    assert abs(np.mean(got > 0) - 0.5) < 4.5 * 0.5 / np.sqrt(got.size)
