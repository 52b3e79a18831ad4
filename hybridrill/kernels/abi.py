"""The kernel ABI: how the event loop calls the compiled code of a component definition.

A definition's kernel (:mod:`hybridrill.kernels.source`) is one C function (a numba
``cfunc`` of :data:`KERNEL_SIGNATURE`)::

    void kernel(int64 what, int64 m, int64 j, double t, double *x, double *xd, double *xdd,
                double *u, double *ud, double *udd, double *p, double *s, double *out)

It evaluates quantity ``what`` (one of the codes below) for one instance in mode ``m``, from
the instance's slices of the state ``x``, its derivatives ``xd``, ``xdd``, the inputs ``u``
and their derivatives ``ud``, ``udd``, the parameters ``p`` and the branches ``s``, into
``out``. Every slice is in the definition's own order (states, inputs, parameters as declared;
branches as the mode's surfaces). ``j`` selects an edge of the mode (``RESET``) or an output
(``OUTPUTS``, ``OUTPUT_RATES``, ``OUTPUT_RATES2``, ``EXACT_OUTPUTS``: outputs are evaluated one
at a time, in the order of the port graph). A quantity that needs no derivative ignores those
vectors. The event loop, compiled once for every model, calls it through its address
(:func:`hybridrill.engine.call.kernel`); the fused evaluator of a model inlines it, with
``what`` a constant (:mod:`hybridrill.kernels.fused`). (One function, not one per quantity:
numba's cost is mostly per function compiled.)
"""

from numba import types

__all__ = ["KERNEL_SIGNATURE", "WHAT"]

_P = types.CPointer(types.float64)
KERNEL_SIGNATURE = types.void(types.int64, types.int64, types.int64, types.float64, *([_P] * 9))
"""``kernel(what, m, j, t, x, xd, xdd, u, ud, udd, p, s, out)``."""

OUTPUTS = 0
"""Output ``j`` (frozen) into ``out[0]``, from ``t, x, u, p, s``."""
FLOW = 1
"""The flow (frozen): the state's time derivative."""
OUTPUT_RATES = 2
"""The time derivative of output ``j``, from ``x, xd, u, ud``."""
FLOW_RATES = 3
"""The flow's time derivative (the state's second derivative), from ``x, xd, u, ud``."""
OUTPUT_RATES2 = 4
"""The second derivative of output ``j``, from ``x, xd, xdd, u, ud, udd``."""
EVENTS = 5
"""The raw event functions: the guard of each edge of the mode (0 for an edge without one),
then each surface."""
EVENT_RATES = 6
"""Their time derivatives."""
EVENT_RATES2 = 7
"""Their second derivatives."""
SIZES = 8
"""The scales of their zero tolerances."""
CONDITIONS = 9
"""1.0 where an edge's condition holds, else 0.0 (as written: exact, not frozen)."""
INVARIANT = 10
"""``out[0]`` is the tolerance on entry; 1.0 if the relaxed invariant holds, else 0.0."""
RESET = 11
"""The whole new local state after the reset of edge ``j`` (as written, not frozen)."""
JUMPS = 12
"""Per surface, the size of its jump for the parameters, -1 where that depends on more."""
EXACT_OUTPUTS = 13
"""Output ``j`` as written (not frozen), for signals sampled after a run."""

WHAT = {
    name: code
    for name, code in globals().items()
    if name.isupper() and isinstance(code, int) and name != "WHAT"
}
"""The codes by name."""
