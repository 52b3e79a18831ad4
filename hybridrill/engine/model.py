"""Evaluating a composed model: every instance's kernel, in the order of the port graph.

The functions here evaluate the whole model at one instant: ``mo`` is the model (a
:class:`~hybridrill.engine.state.Model`: the layout's tables, the instances' parameters and the
workspace, which holds the inputs ``u`` and outputs ``y`` and their first and second
derivatives, the state's derivatives, and the raw event functions of every instance and their
derivatives); ``x`` is the state, ``s`` the branches, ``m`` the mode of each instance.

* :func:`outputs` evaluates each output in the port order, each after the inputs it depends on
  are gathered from the outputs that drive them; then every input is gathered;
* :func:`flow` evaluates the outputs, then each instance's flow;
* :func:`all_rates` and :func:`second` do the same for the first and second time derivatives
  (the chain rule runs through the port graph: the kernels take the derivatives of their
  inputs); :func:`rates_at` is :func:`all_rates` right after a :func:`flow` at the same
  instant and state (the end of a Runge-Kutta step), without evaluating the flow again;
* :func:`raw` evaluates one quantity of the raw event functions of every instance, or of one;
* :func:`slide` replaces the branches of the surfaces the state slides along by their
  equivalent values (Filippov's), solving the linear system that keeps them on their surfaces.

A pass over the whole model is a call of the model's fused evaluator
(:mod:`hybridrill.kernels.fused`), in which the kernels are inlined; a quantity of one instance
is a call of its kernel (:func:`call`). These are the hot path of a run (a flow evaluation per
Runge-Kutta stage): the structure's fields are read borrowed
(:func:`~hybridrill.engine.fields.field`).
"""

import math

import numpy as np

from ..kernels import abi
from ..kernels.fused import (
    PASS_EXACT,
    PASS_FLOW,
    PASS_OUTPUTS,
    PASS_RATES,
    PASS_RATES_AT,
    PASS_RAW,
    PASS_SECOND,
)
from .call import evaluate, kernel
from .fields import field, fields
from .jit import hot, jit
from .layout import I_DEF, I_NS, I_PO, I_RO, I_SO, I_UO, I_XO, M_EDGES

__all__ = [
    "call",
    "outputs",
    "exact_outputs",
    "flow",
    "all_rates",
    "rates_at",
    "second",
    "raw",
    "holds",
    "slide",
    "sample",
    "surface_raw",
]


@hot
def call(mo, what, i, j, t, x, s, m, out, oo):
    """Quantity ``what`` (``j``: the edge or output) of instance ``i`` into ``out`` from
    ``oo`` on; the inputs and derivatives it needs must be in the workspace."""
    inst = field(mo, "inst")
    xo, uo = inst[i, I_XO], inst[i, I_UO]
    xd, xdd = fields(mo, "xd xdd")
    u, ud, udd = fields(mo, "u ud udd")
    kernel(
        field(mo, "kern")[inst[i, I_DEF], 0],
        what,
        m[i],
        j,
        t,
        x,
        xo,
        xd,
        xo,
        xdd,
        xo,
        u,
        uo,
        ud,
        uo,
        udd,
        uo,
        field(mo, "p"),
        inst[i, I_PO],
        s,
        inst[i, I_SO],
        out,
        oo,
    )


@hot
def _pass(mo, what, j, t, x, s, m, out):
    """Pass ``what`` of the model's evaluator (:data:`hybridrill.kernels.fused.PASSES`)."""
    evaluate(
        field(mo, "evaluator")[0],
        what,
        j,
        field(mo, "usrc").size,
        t,
        x,
        field(mo, "xd"),
        field(mo, "xdd"),
        field(mo, "u"),
        field(mo, "ud"),
        field(mo, "udd"),
        field(mo, "y"),
        field(mo, "yd"),
        field(mo, "ydd"),
        s,
        m,
        field(mo, "p"),
        out,
        field(mo, "inst"),
        field(mo, "usrc"),
        field(mo, "udef"),
        field(mo, "members"),
        field(mo, "bounds"),
    )


@hot
def outputs(mo, t, x, s, m):
    """Every output into ``mo.y`` and every input into ``mo.u``."""
    _pass(mo, PASS_OUTPUTS, 0, t, x, s, m, field(mo, "y"))


@jit
def exact_outputs(mo, t, x, s, m):
    """:func:`outputs` with the outputs as written (not frozen), for sampled signals."""
    _pass(mo, PASS_EXACT, 0, t, x, s, m, field(mo, "y"))


@hot
def flow(mo, t, x, s, m, dx):
    """The outputs, then the flow of every instance into ``dx``."""
    _pass(mo, PASS_FLOW, 0, t, x, s, m, dx)


@jit
def all_rates(mo, t, x, s, m):
    """The outputs, the state's derivative, the outputs' derivatives and the raw event
    functions' derivatives of every instance, into the workspace."""
    _pass(mo, PASS_RATES, 0, t, x, s, m, field(mo, "rate"))


@hot
def rates_at(mo, t, x, s, m, dx):
    """:func:`all_rates` at the instant and state of the last :func:`flow`, which gave
    ``dx``: its outputs and inputs are in the workspace still, and the flow is ``dx``."""
    xd = field(mo, "xd")
    for i in range(dx.size):
        xd[i] = dx[i]
    _pass(mo, PASS_RATES_AT, 0, t, x, s, m, field(mo, "rate"))


@jit
def second(mo, t, x, s, m):
    """The state's, outputs' and inputs' second derivatives; needs :func:`all_rates`."""
    _pass(mo, PASS_SECOND, 0, t, x, s, m, field(mo, "xdd"))


@hot
def raw(mo, what, i, t, x, s, m, out):
    """Quantity ``what`` of the raw event functions of instance ``i`` (of every instance if
    ``i < 0``) into their slices of ``out``; the inputs and derivatives the quantity needs
    must be in the workspace."""
    if i < 0:
        _pass(mo, PASS_RAW, what, t, x, s, m, out)
    else:
        call(mo, what, i, 0, t, x, s, m, out, field(mo, "inst")[i, I_RO])


@jit
def holds(mo, i, t, x, s, m, tol):
    """Whether the invariant of instance ``i`` holds, relaxed by ``tol``; needs the inputs."""
    one = field(mo, "one")
    one[0] = tol
    call(mo, abi.INVARIANT, i, 0, t, x, s, m, one, 0)
    return one[0] > 0.5


@jit
def surface_raw(mo, i, m, local):
    """The index in the raw vector of surface ``local`` of instance ``i`` in mode ``m``."""
    inst = field(mo, "inst")
    return inst[i, I_RO] + field(mo, "dmode")[inst[i, I_DEF], m, M_EDGES] + local


@jit
def slide(mo, t, x, s, m, sliding, owners, A, b):
    """Set the branches ``s[sliding]`` (surfaces of instances ``owners``) to the values that
    keep every one of those surfaces' rates at zero: the rates are affine in the branches
    (checked when the sliding began), so they are ``b + A @ branches``, found from ``n + 1``
    evaluations. Returns False if the system is singular."""
    n = sliding.size
    if n == 0:
        return True
    inst = field(mo, "inst")
    rate = field(mo, "rate")
    for q in range(n):
        s[sliding[q]] = 0.0
    all_rates(mo, t, x, s, m)
    for q in range(n):
        i = owners[q]
        b[q] = rate[surface_raw(mo, i, m[i], sliding[q] - inst[i, I_SO])]
    for c in range(n):
        s[sliding[c]] = 1.0
        all_rates(mo, t, x, s, m)
        for q in range(n):
            i = owners[q]
            A[q, c] = rate[surface_raw(mo, i, m[i], sliding[q] - inst[i, I_SO])] - b[q]
        s[sliding[c]] = 0.0
    # Gaussian elimination with partial pivoting on A z = -b
    for q in range(n):
        b[q] = -b[q]
    for c in range(n):
        pivot = c
        for r in range(c + 1, n):
            if abs(A[r, c]) > abs(A[pivot, c]):
                pivot = r
        if not abs(A[pivot, c]) > 0.0 or not math.isfinite(A[pivot, c]):
            return False
        if pivot != c:
            for k in range(n):
                A[c, k], A[pivot, k] = A[pivot, k], A[c, k]
            b[c], b[pivot] = b[pivot], b[c]
        for r in range(c + 1, n):
            f = A[r, c] / A[c, c]
            for k in range(c, n):
                A[r, k] -= f * A[c, k]
            b[r] -= f * b[c]
    for c in range(n - 1, -1, -1):
        acc = b[c]
        for k in range(c + 1, n):
            acc -= A[c, k] * b[k]
        b[c] = acc / A[c, c]
    for q in range(n):
        s[sliding[q]] = b[q]
    return True


@jit
def sample(mo, times, X, M, out):
    """The outputs as written at many instants into the rows of ``out``: instant ``k`` at
    time ``times[k]``, state ``X[k]``, modes ``M[k]``."""
    inst = field(mo, "inst")
    n_s = 1
    for i in range(inst.shape[0]):
        n_s = max(n_s, inst[i, I_SO] + inst[i, I_NS])
    s = np.zeros(n_s)
    y = field(mo, "y")
    for k in range(times.size):
        exact_outputs(mo, times[k], X[k], s, M[k])
        out[k] = y[: out.shape[1]]
