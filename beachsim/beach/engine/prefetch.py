"""A cache-prefetch hint for compiled kernels (``llvm.prefetch``), for random gathers that outgrow the caches.

The pairing step gathers each cell's pebbles in a random order. While a cell's records fit in
the L2 cache the processor overlaps those reads by itself; at 10^6 to 10^7 pebbles a cell's
records are tens of MB and every read waits for memory. Asking for the record a few iterations
ahead (:data:`PREFETCH_DISTANCE`) keeps that many reads in flight: on this project's machine the
gather of a 333 000-pebble cell went from 34 to 16 ns per pebble (``docs/performance.md``).
A prefetch never faults and never changes a result; it only moves a cache line early.
"""
from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

#: how many iterations ahead a gather asks for its record (16 to 32 measured alike; 16 keeps the
#: look-ahead inside small cells)
PREFETCH_DISTANCE = 16


@intrinsic
def prefetch(typingctx, arr, i):
    """``prefetch(a, i)``: ask for the cache line holding flat element ``i`` of the C-contiguous array ``a``.

    For reading, highest temporal locality. Works on any numeric array (the element index is
    scaled by its item size); an index outside the array is harmless (no load is made).
    """
    if not isinstance(arr, types.Array) or not isinstance(i, types.Integer):
        return None
    sig = types.void(arr, i)

    def codegen(context, builder, signature, args):
        ary = context.make_array(signature.args[0])(context, builder, args[0])
        idx = context.cast(builder, args[1], signature.args[1], types.intp)
        i8p = ir.IntType(8).as_pointer()
        ptr = builder.bitcast(builder.gep(ary.data, [idx]), i8p)
        i32 = ir.IntType(32)
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32]),
                                            "llvm.prefetch.p0i8")
        # (address, read = 0, locality = 3: keep in all levels, data cache = 1)
        builder.call(fn, [ptr, ir.Constant(i32, 0), ir.Constant(i32, 3), ir.Constant(i32, 1)])
        return context.get_dummy_value()

    return sig, codegen
