"""Metrics where the run is: the extremes and time averages of signals and the stuck phases of
a component, measured from a run's own records, as the run goes.

A *meter* (:func:`new_meter`) reads what the event loop records (:mod:`hybridrill.engine.state`):
the step points, each step's interpolant (:mod:`hybridrill.engine.dense`), where each segment
starts and the transitions, one chunk of records after the other (:func:`meter_chunk`), the
same whether the chunks come from a run under way (:mod:`hybridrill.engine.batch`) or from a
finished run's columns (:class:`~hybridrill.result.Trajectory`,
:class:`~hybridrill.trace.ModeTrace`: one chunk); :func:`meter_finish` gives the numbers. The
metrics of :mod:`hybridrill.analysis.metrics` are made from them, and from nothing else.

What it measures over a window ``[T0, T1]``, for each signal (a state, or an output as written,
evaluated by the model's evaluator in the mode of the segment):

* the **time integral**, step by step, by the five-point Gauss-Lobatto rule on the part of
  the step in the window: exact for a polynomial of degree 7, so exact (to rounding) for a
  state on the interpolants of RK45 (degree 4) and DOP853 (degree 7);
* the **supremum and infimum** over the window of the signal, right-continuous at events and
  with its left limits there (each step's interpolant on its closed span): the nodes of the
  rule, and near every discrete local extremum of a segment's nodes a search (Brent's method,
  to :data:`SEARCH_XTOL` of the bracket) on the interval between the node and the neighbour
  towards which the signal grows, unless a bound says the extremum there cannot pass the one
  found so far (:func:`_node_check`).

And for the stuck component: its visits in stuck and in other modes merged into phases (a visit
of no duration dropped), the time stuck in the window, the stick onsets in it (a stuck phase
after a moving one), the mean and the spread of the intervals between them (Welford's update),
and the state at each onset (the state after the events at that instant: the first point of
the last segment that starts then), for the return map.
"""

import math

import numpy as np
from numba import types
from numba.experimental import structref

from .dense import dense_at
from .fields import field, fields
from .jit import hot, jit
from .model import exact_outputs
from .state import TR_INST, TR_TARGET

__all__ = [
    "STATE",
    "OUTPUT",
    "SEARCH_STEPS",
    "OUT_STUCK",
    "OUT_ONSETS",
    "OUT_PERIOD",
    "OUT_CV",
    "OUT_POINTS",
    "OUT_CHANGE",
    "OUT_SIGNALS",
    "Meter",
    "METER_TYPE",
    "new_meter",
    "meter_reset",
    "meter_chunk",
    "meter_finish",
]

STATE, OUTPUT = 0, 1
"""What a signal is (the first column of a meter's signal table): a state or an output."""
SIG_KIND, SIG_INDEX, SIG_EXTREMES = 0, 1, 2
SEARCH_STEPS = 60
"""The most steps of the search for an extremum (Brent's method; see the module docstring)."""
SEARCH_XTOL = 1e-9
"""The search's tolerance on the time of an extremum, as a fraction of its bracket."""
PROBE = 1e-6
"""Where the direction of growth at a node is looked at: this fraction of the interval."""

# float scalars of a meter
G_T0, G_T1, G_VSTART, G_STUCK, G_LASTON, G_MEAN, G_M2, G_RMMAX, G_RMCHANGE = range(9)
N_G = 9
# integer scalars of a meter
J_COMP, J_VLABEL, J_PLABEL, J_NON, J_NRM, J_CAPTURED, J_OUTPUTS = range(7)
N_J = 7
# what meter_finish writes: these, then max, min and integral of each signal
OUT_STUCK, OUT_ONSETS, OUT_PERIOD, OUT_CV, OUT_POINTS, OUT_CHANGE = range(6)
OUT_SIGNALS = 6

_LOBATTO_X = (-1.0, -math.sqrt(3.0 / 7.0), 0.0, math.sqrt(3.0 / 7.0), 1.0)
_LOBATTO_W = (0.1, 49.0 / 90.0, 32.0 / 45.0, 49.0 / 90.0, 0.1)
_SHRINK = (3.0 - math.sqrt(5.0)) / 2.0
_SQRT_EPS = math.sqrt(2.2e-16)


METER_FIELDS = ("G", "J", "m", "stuck", "spec", "acc", "sv", "sn", "rm", "keep", "xb", "sb",
                "vals", "hk", "hs", "hy", "hc")  # fmt: skip
"""A meter's arrays: its float and integer scalars (``G``, ``J``), the mode vector, the stuck
modes, the signals, their extremes and integrals (``acc``), their last two nodes (``sv``, with
their count ``sn``), the return map's states (``rm``, ``keep``), scratch (``xb``, ``sb``,
``vals``), and the interpolants it holds between two chunks (``hk``, ``hs``, ``hy``, ``hc``)."""


@structref.register
class MeterType(types.StructRef):
    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class Meter(structref.StructRefProxy):
    """A meter (see the module docstring): a compiled structure of arrays, like a run's."""


structref.define_boxing(MeterType, Meter)

_I1, _I2 = types.Array(types.int64, 1, "C"), types.Array(types.int64, 2, "C")
_F1, _F2, _F3 = (types.Array(types.float64, n, "C") for n in (1, 2, 3))
METER_TYPE = MeterType(
    list(
        zip(
            METER_FIELDS,
            (_F1, _I1, _I1, _I1, _I2, _F2, _F3, _I1, _F2, _I1, _F1, _F1, _F1, _I2, _F2, _F2, _F3),
        )
    )
)
"""The compiled type of every meter."""


@jit
def _new_meter(arrays):
    """A meter of the arrays of :data:`METER_FIELDS`, in order."""
    st = structref.new(METER_TYPE)
    st.G = arrays[0]
    st.J = arrays[1]
    st.m = arrays[2]
    st.stuck = arrays[3]
    st.spec = arrays[4]
    st.acc = arrays[5]
    st.sv = arrays[6]
    st.sn = arrays[7]
    st.rm = arrays[8]
    st.keep = arrays[9]
    st.xb = arrays[10]
    st.sb = arrays[11]
    st.vals = arrays[12]
    st.hk = arrays[13]
    st.hs = arrays[14]
    st.hy = arrays[15]
    st.hc = arrays[16]
    return st


def new_meter(layout, component: int, stuck, signals, keep, window, m0, t_start: float, rows: int):
    """A :class:`Meter` of a run of ``layout``, reset by :func:`meter_reset`, and its arrays by
    name.

    Parameters
    ----------
    layout : Layout
    component : int
        The instance whose stuck phases to measure.
    stuck : sequence of bool
        For each mode of that instance, whether it is stuck.
    signals : sequence of (int, int, bool)
        ``(STATE or OUTPUT, index, extremes)``: the signals; ``extremes``: their supremum and
        infimum too (else the integral only).
    keep : sequence of bool
        The states of the return map, one per state.
    window : (float, float)
        ``[T0, T1]``.
    m0 : numpy.ndarray
        The mode vector at the start of the run.
    t_start : float
    rows : int
        The most coefficient rows of an interpolant (:data:`hybridrill.engine.dense.ROWS`).
    """
    n_sig = max(len(signals), 1)
    spec = np.zeros((n_sig, 3), dtype=np.int64)
    for k, (kind, index, extremes) in enumerate(signals):
        spec[k] = kind, index, int(extremes)
    n_s = max(layout.n_s, 1)
    arrays = (
        np.zeros(N_G),
        np.zeros(N_J, dtype=np.int64),
        np.zeros(len(layout.names), dtype=np.int64),
        np.asarray(stuck, dtype=np.int64),
        spec[: len(signals)],
        np.zeros((n_sig, 3)),
        np.zeros((n_sig, 2, 3)),
        np.zeros(n_sig, dtype=np.int64),
        np.zeros((3, layout.n_x)),
        np.asarray(keep, dtype=np.int64),
        np.zeros(layout.n_x),
        np.zeros(n_s),
        np.zeros(n_sig),
        np.zeros((n_sig, 2), dtype=np.int64),
        np.zeros((n_sig, 3)),
        np.zeros((n_sig, layout.n_x)),
        np.zeros((n_sig, rows, layout.n_x)),
    )
    meter = _new_meter(arrays)
    meter_reset(meter, component, np.asarray(m0, dtype=np.int64), t_start, window[0], window[1])
    return meter, dict(zip(METER_FIELDS, arrays))


@jit
def meter_reset(meter, component, m0, t_start, t0, t1):
    """Start measuring a run from ``t_start`` in modes ``m0`` over ``[t0, t1]``."""
    G, J, m, stuck, spec, acc, sn, rm = fields(meter, "G J m stuck spec acc sn rm")
    G[:] = 0.0
    J[:] = 0
    G[G_T0], G[G_T1], G[G_VSTART] = t0, t1, t_start
    m[:] = m0
    J[J_COMP] = component
    J[J_VLABEL] = stuck[m0[component]]
    J[J_PLABEL] = -1
    for k in range(spec.shape[0]):
        if spec[k, SIG_KIND] == OUTPUT:
            J[J_OUTPUTS] = 1
    acc[:, 0] = -math.inf
    acc[:, 1] = math.inf
    acc[:, 2] = 0.0
    sn[:] = 0
    rm[:] = 0.0


@hot
def _states_at(meter, iv, t, kinds, spans, y_old, coef, x):
    """The states at ``t`` by interpolant ``iv`` of the chunk, or (``iv < 0``) by the one the
    meter holds for signal ``-1 - iv`` (:func:`_hold`)."""
    if iv >= 0:
        dense_at(kinds[iv, 0], kinds[iv, 1], spans[iv, 0], spans[iv, 1], spans[iv, 2],
                 y_old[iv], coef[iv], t, x)  # fmt: skip
    else:
        h = -1 - iv
        hk, hs, hy, hc = fields(meter, "hk hs hy hc")
        dense_at(hk[h, 0], hk[h, 1], hs[h, 0], hs[h, 1], hs[h, 2], hy[h], hc[h], t, x)


@jit
def _hold(meter, kinds, spans, y_old, coef):
    """At the end of a chunk: the interpolant on the left of each signal's last node, kept by
    the meter, since the next chunk's records take the place of this one's."""
    spec, sv, sn = fields(meter, "spec sv sn")
    hk, hs, hy, hc = fields(meter, "hk hs hy hc")
    for k in range(spec.shape[0]):
        iv = int(sv[k, 1, 2])
        if sn[k] > 0 and iv >= 0:
            hk[k] = kinds[iv]
            hs[k] = spans[iv]
            hy[k] = y_old[iv]
            hc[k] = coef[iv]
            sv[k, 1, 2] = -1.0 - k


@hot
def _values(mo, meter, iv, t, kinds, spans, y_old, coef):
    """Every signal at ``t`` by interpolant ``iv``, into the meter's ``vals``."""
    J, m, spec, xb, sb, vals = fields(meter, "J m spec xb sb vals")
    _states_at(meter, iv, t, kinds, spans, y_old, coef, xb)
    if J[J_OUTPUTS]:
        exact_outputs(mo, t, xb, sb, m)
    y = field(mo, "y")
    for k in range(spec.shape[0]):
        vals[k] = xb[spec[k, SIG_INDEX]] if spec[k, SIG_KIND] == STATE else y[spec[k, SIG_INDEX]]


@hot
def _value(mo, meter, k, iv, t, kinds, spans, y_old, coef):
    """Signal ``k`` at ``t`` by interpolant ``iv``."""
    m, spec, xb, sb = fields(meter, "m spec xb sb")
    _states_at(meter, iv, t, kinds, spans, y_old, coef, xb)
    if spec[k, SIG_KIND] == STATE:
        return xb[spec[k, SIG_INDEX]]
    exact_outputs(mo, t, xb, sb, m)
    return field(mo, "y")[spec[k, SIG_INDEX]]


@jit
def _search(mo, meter, k, iv, a, b, sense, kinds, spans, y_old, coef):
    """The largest value of ``sense`` times signal ``k`` on ``[a, b]`` (Brent's method, as
    scipy's ``fminbound``, in the bracket's own coordinate), into the signal's extremes."""
    width = b - a
    lo, hi = 0.0, width
    xatol = SEARCH_XTOL * width
    x = nfc = fulc = _SHRINK * width
    fx = -sense * _value(mo, meter, k, iv, a + x, kinds, spans, y_old, coef)
    ffulc = fnfc = fx
    best = fx
    rat = e = 0.0
    xm = 0.5 * (lo + hi)
    tol1 = _SQRT_EPS * abs(x) + xatol / 3.0
    tol2 = 2.0 * tol1
    for _ in range(SEARCH_STEPS):
        if abs(x - xm) <= tol2 - 0.5 * (hi - lo):
            break
        golden = True
        if abs(e) > tol1:  # a parabola through the three best points
            golden = False
            r = (x - nfc) * (fx - ffulc)
            q = (x - fulc) * (fx - fnfc)
            p = (x - fulc) * q - (x - nfc) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            r, e = e, rat
            if abs(p) < abs(0.5 * q * r) and q * (lo - x) < p < q * (hi - x):
                rat = p / q
                u = x + rat
                if u - lo < tol2 or hi - u < tol2:
                    rat = tol1 if xm >= x else -tol1
            else:
                golden = True
        if golden:
            e = lo - x if x >= xm else hi - x
            rat = _SHRINK * e
        u = x + (max(abs(rat), tol1) if rat >= 0.0 else -max(abs(rat), tol1))
        fu = -sense * _value(mo, meter, k, iv, a + u, kinds, spans, y_old, coef)
        best = min(best, fu)
        if fu <= fx:
            if u >= x:
                lo = x
            else:
                hi = x
            fulc, ffulc = nfc, fnfc
            nfc, fnfc = x, fx
            x, fx = u, fu
        else:
            if u < x:
                lo = u
            else:
                hi = u
            if fu <= fnfc or nfc == x:
                fulc, ffulc = nfc, fnfc
                nfc, fnfc = u, fu
            elif fu <= ffulc or fulc == x or fulc == nfc:
                fulc, ffulc = u, fu
        xm = 0.5 * (lo + hi)
        tol1 = _SQRT_EPS * abs(x) + xatol / 3.0
        tol2 = 2.0 * tol1
    _extreme(meter, k, -sense * best)


@hot
def _extreme(meter, k, v):
    acc = field(meter, "acc")
    if v > acc[k, 0]:
        acc[k, 0] = v
    if v < acc[k, 1]:
        acc[k, 1] = v


@jit
def _node_check(mo, meter, k, sides, tl, vl, t, v, iv, tr, vr, ivr, kinds, spans, y_old, coef):
    """Search near the node ``(t, v)`` (``iv``: the interpolant of the interval on its left)
    if it is a discrete local extremum of its segment's nodes, between it and its neighbour
    ``(tl, vl)`` on the left (if ``sides & 1``) or ``(tr, vr)`` on the right (interpolant
    ``ivr``; if ``sides & 2``), on the side towards which the signal grows, unless the
    extremum there cannot pass the largest value found so far: within a step the signal is
    its interpolant, locally a parabola, whose peak a distance ``d`` at most the interval
    ``w`` from the node exceeds the node's value by ``|f'| d / 2 <= |f'| w / 2``, less than
    the bound taken, ``|f'| w`` (``f'`` from the probe)."""
    acc = field(meter, "acc")
    for side in range(2):
        sense = 1.0 if side == 0 else -1.0
        best = sense * acc[k, side]
        if sides & 1 and sense * v < sense * vl:
            continue
        if sides & 2 and sense * v < sense * vr:
            continue
        if (not sides & 1 or v == vl) and (not sides & 2 or v == vr):
            continue  # flat
        if sides & 2:
            w = tr - t
            probe = _value(mo, meter, k, ivr, t + PROBE * w, kinds, spans, y_old, coef)
            if sense * (probe - v) > 0.0:
                if sense * v + abs(probe - v) / PROBE >= best:
                    _search(mo, meter, k, ivr, t, tr, sense, kinds, spans, y_old, coef)
                continue
        if sides & 1:
            w = t - tl
            probe = _value(mo, meter, k, iv, t - PROBE * w, kinds, spans, y_old, coef)
            if sense * (probe - v) > 0.0 and sense * v + abs(probe - v) / PROBE >= best:
                _search(mo, meter, k, iv, tl, t, sense, kinds, spans, y_old, coef)


@hot
def _candidate(sides, vl, v, vr):
    """Whether a node of value ``v`` may be near an extremum: a discrete local extremum of its
    neighbours ``vl`` (if ``sides & 1``) and ``vr`` (if ``sides & 2``), not flat."""
    above = (not sides & 1 or v >= vl) and (not sides & 2 or v >= vr)
    below = (not sides & 1 or v <= vl) and (not sides & 2 or v <= vr)
    flat = (not sides & 1 or v == vl) and (not sides & 2 or v == vr)
    return (above or below) and not flat


@hot
def _check(mo, meter, k, sides, right_t, right_v, right_iv, kinds, spans, y_old, coef):
    """:func:`_node_check` of signal ``k``'s last node, its neighbours the node before it
    (with ``sides & 1``) and the one given (with ``sides & 2``), if it is a candidate."""
    sv = field(meter, "sv")
    if _candidate(sides, sv[k, 0, 1], sv[k, 1, 1], right_v):
        _node_check(mo, meter, k, sides, sv[k, 0, 0], sv[k, 0, 1], sv[k, 1, 0], sv[k, 1, 1],
                    int(sv[k, 1, 2]), right_t, right_v, right_iv, kinds, spans, y_old,
                    coef)  # fmt: skip


@hot
def _push(mo, meter, k, t, v, iv, kinds, spans, y_old, coef):
    """Node ``(t, v)`` of signal ``k``'s nodes in the open segment; ``iv``: the interpolant of
    the interval from the previous node to it."""
    spec, sv, sn = fields(meter, "spec sv sn")
    _extreme(meter, k, v)
    n = sn[k]
    if spec[k, SIG_EXTREMES] and n >= 1:
        _check(mo, meter, k, 2 if n == 1 else 3, t, v, iv, kinds, spans, y_old, coef)
    sv[k, 0, 0], sv[k, 0, 1], sv[k, 0, 2] = sv[k, 1, 0], sv[k, 1, 1], sv[k, 1, 2]
    sv[k, 1, 0], sv[k, 1, 1], sv[k, 1, 2] = t, v, float(iv)
    sn[k] = n + 1


@jit
def _close_segment(mo, meter, kinds, spans, y_old, coef):
    """The segment's nodes end: the last node of each signal checked from its left."""
    spec, sn = fields(meter, "spec sn")
    for k in range(spec.shape[0]):
        if spec[k, SIG_EXTREMES] and sn[k] >= 2:
            _check(mo, meter, k, 1, 0.0, 0.0, 0, kinds, spans, y_old, coef)
        sn[k] = 0


@jit
def _step(mo, meter, iv, t_end, kinds, spans, y_old, coef):
    """The step of interpolant ``iv``, from its start to ``t_end``: its part in the window."""
    G, spec, acc, sv, sn, vals = fields(meter, "G spec acc sv sn vals")
    a = max(spans[iv, 0], G[G_T0])
    b = min(t_end, G[G_T1])
    if not b > a or spec.shape[0] == 0:
        return
    half, middle = 0.5 * (b - a), 0.5 * (a + b)
    n_sig = spec.shape[0]
    for j in range(5):
        t = a if j == 0 else (b if j == 4 else middle + half * _LOBATTO_X[j])
        if j == 0 and n_sig > 0 and sn[0] > 0 and sv[0, 1, 0] == t:
            for k in range(n_sig):  # the last step's end, in the same segment
                vals[k] = sv[k, 1, 1]
        else:
            _values(mo, meter, iv, t, kinds, spans, y_old, coef)
        for k in range(n_sig):
            acc[k, 2] += half * _LOBATTO_W[j] * vals[k]
            if j > 0 or sn[k] == 0:
                _push(mo, meter, k, t, vals[k], iv, kinds, spans, y_old, coef)


@hot
def _norm(x, keep):
    total = 0.0
    for i in range(x.size):
        if keep[i]:
            total += x[i] * x[i]
    return math.sqrt(total)


@jit
def _onset(meter, t):
    """A stick onset at ``t`` in the window."""
    G, J, rm, keep = fields(meter, "G J rm keep")
    n = J[J_NON]
    if n >= 1:  # Welford's update of the intervals' mean and sum of squares
        d = t - G[G_LASTON]
        delta = d - G[G_MEAN]
        G[G_MEAN] += delta / n
        G[G_M2] += delta * (d - G[G_MEAN])
    G[G_LASTON] = t
    J[J_NON] = n + 1
    if J[J_CAPTURED]:  # the return map: the state at the onset
        if J[J_NRM] >= 1:
            G[G_RMCHANGE] = _norm(rm[0] - rm[2], keep)
        rm[1] = rm[2]
        rm[2] = rm[0]
        G[G_RMMAX] = max(G[G_RMMAX], _norm(rm[0], keep))
        J[J_NRM] += 1


@jit
def _close_visit(meter, t):
    """The stuck component's visit ends at ``t``: a phase, if it lasted."""
    G, J = fields(meter, "G J")
    a = G[G_VSTART]
    if not t > a:
        return
    label = J[J_VLABEL]
    if label != J[J_PLABEL]:
        if label == 1 and J[J_PLABEL] == 0 and G[G_T0] <= a <= G[G_T1]:
            _onset(meter, a)
        J[J_PLABEL] = label
    if label == 1:
        G[G_STUCK] += max(0.0, min(t, G[G_T1]) - max(a, G[G_T0]))


@jit
def _transitions(meter, until, tr_t, tr_i, n_tr, q):
    """Take transitions ``q`` on with times up to ``until``; the next one's index."""
    G, J, m, stuck = fields(meter, "G J m stuck")
    while q < n_tr and tr_t[q] <= until:
        i, target = tr_i[q, TR_INST], tr_i[q, TR_TARGET]
        m[i] = target
        if i == J[J_COMP]:
            _close_visit(meter, tr_t[q])
            G[G_VSTART] = tr_t[q]
            J[J_VLABEL] = stuck[target]
            J[J_CAPTURED] = 0
        q += 1
    return q


@jit
def meter_chunk(mo, meter, pt_t, pt_y, n_pt, kinds, spans, y_old, coef, n_iv, sg, n_sg, tr_t,
                tr_i, n_tr):  # fmt: skip
    """Measure a chunk of records: ``n_pt`` step points, ``n_iv`` interpolants, ``n_sg``
    segment starts (``sg``: the first point and interpolant of each), ``n_tr`` transitions;
    the steps before the first segment start continue the last chunk's segment. ``mo``: the
    run's model (for the outputs)."""
    G, J, rm = fields(meter, "G J rm")
    first = sg[0, 1] if n_sg > 0 else n_iv
    for iv in range(first):  # the open segment goes on: step iv ends at point iv
        _step(mo, meter, iv, pt_t[iv], kinds, spans, y_old, coef)
    q = 0
    for g in range(n_sg):
        a, c = sg[g, 0], sg[g, 1]
        _close_segment(mo, meter, kinds, spans, y_old, coef)
        q = _transitions(meter, pt_t[a], tr_t, tr_i, n_tr, q)
        if pt_t[a] == G[G_VSTART]:  # the state after the events of the visit's start
            rm[0] = pt_y[a]
            J[J_CAPTURED] = 1
        stop = sg[g + 1, 1] if g + 1 < n_sg else n_iv
        for j in range(stop - c):
            _step(mo, meter, c + j, pt_t[a + 1 + j], kinds, spans, y_old, coef)
    _transitions(meter, math.inf, tr_t, tr_i, n_tr, q)
    _hold(meter, kinds, spans, y_old, coef)


@jit
def meter_finish(mo, meter, t_final, kinds, spans, y_old, coef, out):
    """The run ended at ``t_final``: the numbers into ``out`` (``OUT_*``, then each signal's
    supremum, infimum and integral; NaN where there is none)."""
    G, J, spec, acc = fields(meter, "G J spec acc")
    _close_segment(mo, meter, kinds, spans, y_old, coef)
    _close_visit(meter, t_final)
    G[G_VSTART] = t_final
    n = J[J_NON]
    out[OUT_STUCK] = G[G_STUCK]
    out[OUT_ONSETS] = n
    out[OUT_PERIOD] = G[G_MEAN] if n >= 2 else math.nan
    out[OUT_CV] = math.sqrt(G[G_M2] / (n - 1)) / G[G_MEAN] if n >= 2 else math.nan
    out[OUT_POINTS] = J[J_NRM]
    out[OUT_CHANGE] = G[G_RMCHANGE] / max(G[G_RMMAX], 1e-300) if J[J_NRM] >= 2 else math.nan
    for k in range(spec.shape[0]):
        out[OUT_SIGNALS + 3 * k] = acc[k, 0]
        out[OUT_SIGNALS + 3 * k + 1] = acc[k, 1]
        out[OUT_SIGNALS + 3 * k + 2] = acc[k, 2]
