"""numpy's own random draws, inlined into the beach kernels: the same numbers, without a call per draw.

A numba kernel that calls ``Generator.standard_normal()`` or ``Generator.random()`` goes through
the bit generator's C function pointer at every draw: the call cannot be inlined, and on this
project's machine a normal cost about 14 ns and a uniform about 8 ns, 44 of the ~100 ns of a
hand-written beach step (issue 27). This module reproduces, inside the kernel, exactly what numpy
computes for those two draws:

* **the bit generator**: ``numpy.random.PCG64`` (what ``default_rng`` makes), a 128-bit linear
  congruential generator ``s <- s * M + inc (mod 2^128)`` whose 64-bit output is the XSL-RR
  permutation of the new state (O'Neill 2014, "PCG: a family of simple fast space-efficient
  statistically good algorithms"), with numpy's multiplier. The 128-bit arithmetic is LLVM's ``i128``
  (:func:`_lcg_step`: one 64x64->128 multiply and two 64-bit ones on x86-64);
* **the uniform** ``random()``: ``(next_uint64 >> 11) * 2^-53``;
* **the normal** ``standard_normal()``: numpy's 256-layer ziggurat on one 64-bit draw (Marsaglia &
  Tsang 2000, J. Stat. Softw. 5(8)) with its tail and wedge rejections, using the ziggurat tables
  numba ships for its own implementation (``numba.np.random._constants``, ported from numpy).

It also holds the walks' unit increments (:func:`walk_increment`, the scene keys ``transport.noise`` and
``longshore_transport.noise``): numpy's normal, or a two-point ``+-1`` from the top bit of one 64-bit draw
(the simplified weak Euler scheme, below), which numpy has no draw for.

The state is not copied: :func:`state_view` returns a ``uint64[4]`` view of the generator's own C
state (low and high words of the state, then of the increment), so a kernel's draws advance the very
generator a checkpoint saves and restores, and the draws are those the generator would have returned.
:func:`check_layout` verifies both against numpy before the first use (a numpy whose PCG64 lays out
its state differently is refused with a clear error instead of drawing wrong numbers);
``tests/beach/test_inline_draws.py`` compares long sequences bit for bit.
"""
from __future__ import annotations

import ctypes

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic
from numba.np.random._constants import fi_double, ki_double, wi_double, ziggurat_nor_inv_r, ziggurat_nor_r

#: numpy's PCG64 multiplier (PCG_DEFAULT_MULTIPLIER_128), as high and low 64-bit words
_MULT_HI = 0x2360ED051FC65DA4
_MULT_LO = 0x4385DF649FCCF645
_TWO_M53 = 1.0 / 9007199254740992.0  # 2^-53

_KI = np.ascontiguousarray(ki_double, dtype=np.uint64)
_WI = np.ascontiguousarray(wi_double, dtype=np.float64)
_FI = np.ascontiguousarray(fi_double, dtype=np.float64)
_NOR_R = float(ziggurat_nor_r)
_NOR_INV_R = float(ziggurat_nor_inv_r)


@intrinsic
def _lcg_step(typingctx, lo, hi, inc_lo, inc_hi):
    """``(lo, hi) <- (lo, hi) * M + (inc_lo, inc_hi)`` modulo 2^128, in LLVM i128; returns the new (lo, hi)."""
    u64 = types.uint64
    sig = types.UniTuple(u64, 2)(u64, u64, u64, u64)

    def codegen(context, builder, signature, args):
        i128 = ir.IntType(128)
        lo_, hi_, ilo, ihi = (builder.zext(a, i128) for a in args)
        sixty_four = ir.Constant(i128, 64)
        s = builder.or_(builder.shl(hi_, sixty_four), lo_)
        inc = builder.or_(builder.shl(ihi, sixty_four), ilo)
        mult = ir.Constant(i128, (_MULT_HI << 64) | _MULT_LO)
        s = builder.add(builder.mul(s, mult), inc)
        new_lo = builder.trunc(s, ir.IntType(64))
        new_hi = builder.trunc(builder.lshr(s, sixty_four), ir.IntType(64))
        return context.make_tuple(builder, signature.return_type, (new_lo, new_hi))

    return sig, codegen


@numba.njit(inline="always")
def next_uint64(st):
    """numpy PCG64's next 64-bit output; advances the state ``st`` (uint64[4]: state lo, hi, inc lo, hi)."""
    lo, hi = _lcg_step(st[0], st[1], st[2], st[3])
    st[0] = lo
    st[1] = hi
    x = hi ^ lo
    rot = hi >> np.uint64(58)
    return (x >> rot) | (x << ((np.uint64(64) - rot) & np.uint64(63)))


@numba.njit(inline="always")
def random(st):
    """``Generator.random()``: a uniform double in [0, 1) from 53 bits, bit for bit numpy's."""
    return float(np.int64(next_uint64(st) >> np.uint64(11))) * _TWO_M53  # < 2^53: a signed conversion, exact


@numba.njit(inline="always")
def standard_normal(st):
    """``Generator.standard_normal()``: numpy's ziggurat, bit for bit (99.3 % of draws return at the first test)."""
    while True:
        r = next_uint64(st)
        idx = np.intp(r & np.uint64(0xFF))
        r = r >> np.uint64(8)
        rabs = (r >> np.uint64(1)) & np.uint64(0x000FFFFFFFFFFFFF)
        x = float(np.int64(rabs)) * _WI[idx]  # rabs < 2^52: a signed conversion (one instruction), exact
        if r & np.uint64(1):
            x = -x
        if rabs < _KI[idx]:
            return x
        if _rejected(st, idx, x):
            continue
        if idx == 0:
            return _tail(st, rabs)
        return x


@numba.njit(cache=True)
def _rejected(st, idx, x):
    """The wedge test of layer ``idx > 0`` (True: draw again); layer 0 goes to the tail (False)."""
    if idx == 0:
        return False
    return not ((_FI[idx - 1] - _FI[idx]) * random(st) + _FI[idx] < np.exp(-0.5 * x * x))


@numba.njit(cache=True)
def _tail(st, rabs):
    """The base layer's tail beyond ``r`` (Marsaglia's method), as numpy draws it."""
    while True:
        xx = -_NOR_INV_R * np.log1p(-random(st))
        yy = -np.log1p(-random(st))
        if yy + yy > xx * xx:
            return -(_NOR_R + xx) if (rabs >> np.uint64(8)) & np.uint64(1) else _NOR_R + xx


#: the walks' unit increments (scene keys ``transport.noise``, ``longshore_transport.noise``); code = index
NOISES = ("gaussian", "two_point")


@numba.njit(inline="always")
def two_point(st):
    """``+1.0`` or ``-1.0`` with probability 1/2 each: the top bit of one 64-bit draw.

    The increment of the *simplified weak Euler scheme* (Kloeden & Platen 1992, Numerical Solution of
    Stochastic Differential Equations, Springer, section 14.1): a walk step ``sqrt(2 D dt) xi`` with a
    two-point ``xi`` has the mean (0), variance (``2 D dt``) and third moment (0) of the Gaussian step, so the
    scheme keeps Euler-Maruyama's weak order 1 for smooth coefficients; only the fourth moment differs
    (1 against 3), which the sum of ``n`` steps brings to within ``-2 / n`` of the Gaussian's excess kurtosis.
    It is not a strong (pathwise) approximation. In the beach walks it takes 1-1.6 ns per step off the
    normal draw (``docs/accuracy.md``, "The walks' increments").
    """
    return 1.0 if next_uint64(st) >> np.uint64(63) else -1.0


@numba.njit(inline="always")
def walk_increment(st, noise):
    """A walk step's unit increment by the code ``noise`` (:data:`NOISES`): 0 a standard normal
    (:func:`standard_normal`, numpy's), 1 two-point ``+-1`` (:func:`two_point`). One 64-bit draw either way
    (the normal more on its 0.7 % of rejections)."""
    if noise == 0:
        return standard_normal(st)
    return two_point(st)


def state_view(gen: np.random.Generator) -> np.ndarray:
    """A ``uint64[4]`` view of ``gen``'s PCG64 state (state lo, hi, increment lo, hi): no copy.

    Raises TypeError for another bit generator. Keep ``gen`` alive while the view is used.
    """
    bg = gen.bit_generator
    if type(bg) is not np.random.PCG64:
        raise TypeError(f"inline draws need numpy.random.PCG64 generators; got {type(bg).__name__}")
    # pcg64_state { pcg_state_setseq_128 *pcg_state; int has_uint32; uint32_t uinteger; }
    addr = ctypes.cast(bg.ctypes.state_address, ctypes.POINTER(ctypes.c_void_p))[0]
    buf = (ctypes.c_uint64 * 4).from_address(addr)
    view = np.ctypeslib.as_array(buf)
    view.flags.writeable = True
    return view


def addresses(gens) -> np.ndarray:
    """The addresses of the PCG64 states of a tuple of generators (uint64, one per generator) for :func:`stream_state`.

    Keep the generators alive while the addresses are used (the model's context holds them); setting a
    generator's ``bit_generator.state`` (a checkpoint's restore) writes in place and keeps its address.
    """
    return np.array([state_view(g).ctypes.data for g in gens], dtype=np.uint64)


@intrinsic
def _as_pointer(typingctx, addr):
    """The integer ``addr`` as a ``uint64*``."""
    sig = types.CPointer(types.uint64)(types.uint64)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], context.get_value_type(signature.return_type))

    return sig, codegen


@numba.njit(inline="always")
def stream_state(addrs, s):
    """The live ``uint64[4]`` state of generator ``s`` of :func:`addresses` (its draws advance the generator)."""
    return numba.carray(_as_pointer(addrs[s]), 4)


@numba.njit(cache=True)
def _draws(st, n, kind):
    out = np.empty(n)
    for i in range(n):
        out[i] = standard_normal(st) if kind == 0 else random(st)
    return out


_CHECKED = []


def check_layout() -> None:
    """Verify once per process that the inline draws equal numpy's (normals with tail and wedge cases, uniforms).

    Raises RuntimeError naming numpy's version if they do not: the inline draws would then be wrong.
    """
    if _CHECKED:
        return
    for seed in (0, 12345):
        a, b = np.random.default_rng(seed), np.random.default_rng(seed)
        got = np.concatenate([_draws(state_view(a), 5000, 0), _draws(state_view(a), 100, 1)])
        want = np.concatenate([b.standard_normal(5000), b.random(100)])
        if not (np.array_equal(got, want) and a.bit_generator.state == b.bit_generator.state):
            raise RuntimeError(f"the inline PCG64 draws differ from numpy {np.__version__}'s; this numpy's PCG64 "
                               "or ziggurat is not the one beachsim.beach.engine.inline_draws reproduces")
    _CHECKED.append(True)
