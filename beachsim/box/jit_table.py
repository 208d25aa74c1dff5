"""Tables of compiled functions that cached kernels call by slot number: how a law registered later reaches them.

The shipped kernels are compiled once and cached on disk; they dispatch on
an integer code and inline the shipped functions. A function registered
after they were compiled cannot be inlined into them, so codes past the
shipped ones go through a :class:`FunctionTable`: a fixed array of C
function pointers, owned by Python (``ctypes``) and exported to the JIT
linker under a symbol name (``llvmlite.binding.add_symbol``). A kernel
reads the pointer in the slot at run time and calls it. The compiled
kernel refers to the table by its symbol name only, so the on-disk cache
stays valid across processes: every process exports its own table before
any kernel is loaded (this module is imported by the kernels' modules).

Registering a function compiles a ``numba.cfunc`` trampoline (the caller's
compile cost) and writes its address into the slot; the shipped paths never
read the table. The module knows nothing about physics.
"""
from __future__ import annotations

import ctypes

import llvmlite.binding as ll
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

_F64 = ir.DoubleType()
_I64 = ir.IntType(64)


class FunctionTable:
    """``size`` slots of C function pointers of one LLVM type, exported under ``symbol``.

    Parameters
    ----------
    symbol : str
        Linker name of the table (unique in the process).
    fnty : llvmlite.ir.FunctionType
        C type of the functions in the slots.
    size : int
        Number of slots.
    """

    def __init__(self, symbol: str, fnty: ir.FunctionType, size: int):
        self.symbol, self.fnty, self.size = symbol, fnty, int(size)
        self._slots = (ctypes.c_void_p * self.size)()
        self._keep: list = [None] * self.size  # the cfunc objects owning the compiled code
        ll.add_symbol(symbol, ctypes.addressof(self._slots))

    def set(self, slot: int, cfunc) -> None:
        """Put the compiled ``numba.cfunc`` ``cfunc`` into ``slot`` (0 <= slot < size)."""
        if not 0 <= slot < self.size:
            raise ValueError(f"slot must be in [0, {self.size}); got {slot!r} (the table {self.symbol} is full)")
        self._keep[slot] = cfunc
        self._slots[slot] = cfunc.address

    def clear(self, slot: int) -> None:
        """Empty ``slot`` (a kernel then finds no function there)."""
        if 0 <= slot < self.size:
            self._slots[slot] = None
            self._keep[slot] = None

    def filled(self, slot: int) -> bool:
        """Whether ``slot`` holds a function."""
        return 0 <= slot < self.size and bool(self._slots[slot])

    def pointer(self, builder, slot):
        """LLVM IR: the function pointer in ``slot`` (an i64 value), or null for an empty or out-of-range slot."""
        mod = builder.module
        gv = mod.globals.get(self.symbol)
        if gv is None:
            gv = ir.GlobalVariable(mod, ir.ArrayType(self.fnty.as_pointer(), self.size), self.symbol)
            gv.linkage = "external"
        null = ir.Constant(self.fnty.as_pointer(), None)
        inside = builder.and_(builder.icmp_signed(">=", slot, ir.Constant(_I64, 0)),
                              builder.icmp_signed("<", slot, ir.Constant(_I64, self.size)))
        with builder.if_else(inside) as (then, otherwise):
            with then:
                bb_then = builder.block
                fn = builder.load(builder.gep(gv, [ir.Constant(_I64, 0), slot]))
            with otherwise:
                bb_else = builder.block
        phi = builder.phi(self.fnty.as_pointer())
        phi.add_incoming(fn, bb_then)
        phi.add_incoming(null, bb_else)
        return phi


def _slot_arg(builder, context, ty, value):
    return context.cast(builder, value, ty, types.int64)


def make_filled(table: FunctionTable):
    """An ``@intrinsic`` ``filled(slot) -> bool`` for njit code: whether ``slot`` of ``table`` holds a function."""

    @intrinsic
    def filled(typingctx, slot):
        if not isinstance(slot, types.Integer):
            return None

        def codegen(context, builder, sig, args):
            fn = table.pointer(builder, _slot_arg(builder, context, sig.args[0], args[0]))
            return builder.icmp_unsigned("!=", builder.ptrtoint(fn, _I64), ir.Constant(_I64, 0))

        return types.boolean(slot), codegen

    return filled


def make_call_out(table: FunctionTable, n_in: int, n_out: int):
    """An ``@intrinsic`` ``call(slot, x_1, ..., x_n_in) -> n_out-tuple of float64`` through ``table``.

    ``n_in`` is 2 or 5. The slot's C type is :func:`out_type` ``(n_in)``; the
    caller must have checked that the slot is filled (see :func:`make_filled`).
    """

    def typer(slot, xs):
        if not isinstance(slot, types.Integer) or not all(isinstance(x, (types.Float, types.Integer)) for x in xs):
            return None
        sig = types.UniTuple(types.float64, n_out)(slot, *xs)

        def codegen(context, builder, signature, args):
            fn = table.pointer(builder, _slot_arg(builder, context, signature.args[0], args[0]))
            vals = [context.cast(builder, a, t, types.float64) for a, t in zip(args[1:], signature.args[1:])]
            out = cgutils.alloca_once(builder, _F64, size=n_out)
            builder.call(fn, vals + [out])
            res = [builder.load(builder.gep(out, [ir.Constant(_I64, i)])) for i in range(n_out)]
            return context.make_tuple(builder, signature.return_type, res)

        return sig, codegen

    if n_in == 2:
        @intrinsic
        def call(typingctx, slot, x1, x2):
            return typer(slot, (x1, x2))
    elif n_in == 5:
        @intrinsic
        def call(typingctx, slot, x1, x2, x3, x4, x5):
            return typer(slot, (x1, x2, x3, x4, x5))
    else:
        raise ValueError(f"n_in must be 2 or 5; got {n_in!r}")
    return call


def out_type(n_in: int) -> ir.FunctionType:
    """C type ``void(double * n_in, double *out)`` of the functions of :func:`make_call_out`."""
    return ir.FunctionType(ir.VoidType(), [_F64] * n_in + [_F64.as_pointer()])
