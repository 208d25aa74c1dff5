"""Handing a kernel its random streams without unboxing every generator on every call.

A beach kernel takes the :data:`~beachsim.beach.engine.process.N_STREAMS` generators of its
role. Called with a tuple of ``numpy.random.Generator``, numba types each generator in Python
and unboxes it with three ``ctypes.cast`` calls: about 8 us per generator on this project's
machine, 190 us per beach step for the three kernel calls, more than a whole step of 1000
pebbles (``docs/performance.md``). :func:`streams` packs the tuple once into a numba structure
(:class:`Streams`) that is typed and unboxed as one pointer, after which numba's own C-level
argument check is cheaper than any Python-side shortcut. The kernels take either it or the
plain tuple (:func:`stream_tuple`). The generators inside are the very same objects: draws
advance their state, which checkpoints save and restore in place, so nothing else changes.
"""
from __future__ import annotations

import numba
from numba import types
from numba.experimental import structref
from numba.extending import overload


@structref.register
class StreamsType(types.StructRef):
    """numba type of :class:`Streams`."""

    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class Streams(structref.StructRefProxy):
    """A tuple of ``numpy.random.Generator`` held by numba, for kernels called at every step (see :func:`streams`)."""

    @property
    def gens(self):
        """The tuple of generators."""
        return _gens(self)


structref.define_proxy(Streams, StreamsType, ["gens"])


@numba.njit(cache=True)
def _gens(st):
    return st.gens


@numba.njit(cache=True)
def _pack(gens):
    return Streams(gens)


def streams(gens: tuple) -> Streams:
    """The generators ``gens`` packed for cheap kernel calls (keep ``gens`` alive as long as the result)."""
    return _pack(tuple(gens))


def stream_tuple(gens):
    """The tuple of generators of ``gens`` (a tuple, or a :class:`Streams`); also inside compiled kernels."""
    return gens if isinstance(gens, tuple) else gens.gens


@overload(stream_tuple)
def _stream_tuple(gens):
    if isinstance(gens, StreamsType):
        return lambda gens: gens.gens
    if isinstance(gens, types.BaseTuple):
        return lambda gens: gens
    return None
