"""Calling compiled model code from jitted code: a plain C call through its address.

:func:`kernel` calls one quantity of one instance's kernel; :func:`evaluate` calls a model's
fused evaluator (:mod:`hybridrill.kernels.fused`) for a pass over the whole model.

The engine is compiled once for every model; the models' kernels (:mod:`hybridrill.kernels`)
come in as the addresses of C functions of the ABI
(:data:`hybridrill.kernels.abi.KERNEL_SIGNATURE`), and this intrinsic calls one with
pointers into nine vectors, each given as the vector and the offset of the instance's slice in
it: no array is sliced (a slice would count a reference to its vector twice per call).
"""

import numba
from llvmlite import ir
from numba import types
from numba.core.extending import intrinsic

__all__ = ["kernel", "evaluate"]


@intrinsic
def kernel(
    typingctx,
    address,
    what,
    m,
    j,
    t,
    x,
    xo,
    xd,
    xdo,
    xdd,
    xddo,
    u,
    uo,
    ud,
    udo,
    udd,
    uddo,
    p,
    po,
    s,
    so,
    out,
    oo,
):
    """``kernel(address, what, m, j, t, x, xo, xd, xdo, ..., out, oo)``: call the kernel
    function at ``address`` (:mod:`hybridrill.kernels.abi`) for quantity ``what`` with
    ``x + xo``, ``xd + xdo``, ... as its vectors."""
    pairs = ((x, xo), (xd, xdo), (xdd, xddo), (u, uo), (ud, udo), (udd, uddo), (p, po))
    pairs += ((s, so), (out, oo))
    for vector, offset in pairs:
        if not (isinstance(vector, types.Array) and vector.ndim == 1):
            raise numba.core.errors.TypingError(f"expected a vector, got {vector}")
        if not isinstance(offset, types.Integer):
            raise numba.core.errors.TypingError(f"expected an integer offset, got {offset}")
    flat = [arg for pair in pairs for arg in pair]
    signature = types.void(types.intp, types.int64, types.int64, types.int64, types.float64, *flat)

    def codegen(context, builder, signature, arguments):
        where, quantity, mode, index, time, *rest = arguments
        pointers = []
        for k in range(9):
            kind = signature.args[5 + 2 * k]
            data = context.make_array(kind)(context, builder, value=rest[2 * k]).data
            offset = context.cast(builder, rest[2 * k + 1], signature.args[6 + 2 * k], types.intp)
            pointers.append(builder.gep(data, [offset]))
        double = ir.DoubleType().as_pointer()
        i64 = ir.IntType(64)
        kind = ir.FunctionType(ir.VoidType(), [i64, i64, i64, ir.DoubleType(), *[double] * 9])
        function = builder.inttoptr(where, kind.as_pointer())
        builder.call(function, [quantity, mode, index, time, *pointers])
        return context.get_dummy_value()

    return signature, codegen


@intrinsic
def evaluate(
    typingctx,
    address,
    what,
    j,
    n_u,
    t,
    x,
    xd,
    xdd,
    u,
    ud,
    udd,
    y,
    yd,
    ydd,
    s,
    m,
    p,
    out,
    inst,
    usrc,
    udef,
    members,
    bounds,
):
    """``evaluate(address, what, j, n_u, t, x, xd, xdd, u, ud, udd, y, yd, ydd, s, m, p, out,
    inst, usrc, udef, members, bounds)``: call the evaluator at ``address`` (its C signature:
    :data:`hybridrill.kernels.fused.SIGNATURE`)."""
    vectors = (x, xd, xdd, u, ud, udd, y, yd, ydd, s, m, p, out, inst, usrc, udef, members)
    vectors += (bounds,)
    for vector in vectors:
        if not isinstance(vector, types.Array):
            raise numba.core.errors.TypingError(f"expected an array, got {vector}")
    signature = types.void(
        types.intp, types.int64, types.int64, types.int64, types.float64, *vectors
    )

    def codegen(context, builder, signature, arguments):
        where, *scalars = arguments[:5]
        pointers = [
            context.make_array(kind)(context, builder, value=value).data
            for kind, value in zip(signature.args[5:], arguments[5:])
        ]
        kinds = [pointer.type for pointer in pointers]
        i64 = ir.IntType(64)
        kind = ir.FunctionType(ir.VoidType(), [i64, i64, i64, ir.DoubleType(), *kinds])
        builder.call(builder.inttoptr(where, kind.as_pointer()), [*scalars, *pointers])
        return context.get_dummy_value()

    return signature, codegen
