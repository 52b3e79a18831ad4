"""The paper's drillstring as a careful user writes it in numba: a hand-written event loop.

Model (1)-(6) of Navarro-López & Suárez (2004), with the data of ``examples/navarro2004.toml``
(no weight-on-bit feedback, no shock sub): the bit's Karnopp modes (stick, transition, slip)
and the PID's saturation (linear, high, low) as integer modes, the flow of each mode written
out by hand, and one compiled loop that integrates with scipy's DOP853 (the same tableau, error
norm and step-size control, ported to numba), keeps the dense output of every step (the same
7th-order interpolant), finds the first sign change of the mode's event functions in each step
and locates it on the interpolant (the Illinois method, to solve_ivp's tolerance), then
switches mode and resets by hand. It knows what hybridrill finds out at run time:
which event functions each mode has, that the table never turns back (so ``sign(omega_r)``
needs no event), that a bit leaving slip lands in stick or transition by ``|Te| <= Ts``, and
that the slip friction's ``sign(omega_b)`` is best held fixed for a segment (evaluated as it
comes, it flips in the trial stages of the steps that approach the end of slip, and the
integrator takes some 40 % more steps).

It is the yardstick of ``benchmarks/bench_drillstring.py``: the same outputs (the trajectory
at any time, every mode change) as hybridrill's compiled backend, with nothing general about
it. It shares no code with hybridrill.

    python benchmarks/handwritten_numba.py     # one run, its events and its time
"""

from __future__ import annotations

import math
import time

import numba
import numpy as np
from scipy.integrate._ivp import dop853_coefficients as dop

# the paper's data (examples/navarro2004.toml), in one vector
P_NAMES = ("Jr", "cr", "Tcr", "k", "c", "Jb", "cb", "Dv", "Om", "Kp", "Kd", "Ki", "umax", "Ts",
           "Rb_W", "mu_sb", "mu_cb", "gamma")  # fmt: skip
STICK, TRANSITION, SLIP = 0, 1, 2
LINEAR, HIGH, LOW = 0, 1, 2

A = np.ascontiguousarray(dop.A, dtype=float)
B = np.ascontiguousarray(dop.B, dtype=float)
C = np.ascontiguousarray(dop.C, dtype=float)
D = np.ascontiguousarray(dop.D, dtype=float)
E3 = np.ascontiguousarray(dop.E3, dtype=float)
E5 = np.ascontiguousarray(dop.E5, dtype=float)
STAGES, EXTENDED = dop.N_STAGES, dop.N_STAGES_EXTENDED
EPS = np.finfo(float).eps


def parameters(omega: float = 16.0, wob: float = 1.0) -> np.ndarray:
    """The parameter vector at top-drive speed ``omega`` and weight on bit ``wob``."""
    Rb, mu_sb, mu_cb = 10.0, 0.8, 0.5
    values = dict(Jr=0.518, cr=0.18, Tcr=0.5, k=0.073, c=0.0001, Jb=0.0318, cb=0.03, Dv=1e-6,
                  Om=omega, Kp=3.0, Kd=10.0, Ki=4.0, umax=20.0, Ts=Rb * wob * mu_sb,
                  Rb_W=Rb * wob, mu_sb=mu_sb, mu_cb=mu_cb, gamma=0.9)  # fmt: skip
    return np.array([values[n] for n in P_NAMES])


@numba.njit(cache=True, inline="always")
def _pid(t, y, p):
    return p[9] * (p[8] * t - y[0]) + p[10] * (p[8] - y[1]) + p[11] * y[2]


@numba.njit(cache=True, inline="always")
def _te(y, p):
    return p[4] * (y[1] - y[4]) + p[3] * (y[0] - y[3]) - p[6] * y[4]


@numba.njit(cache=True, inline="always")
def flow(bit, pid, sgn, t, y, p, out):
    """The flow of mode ``(bit, pid)``; in slip, the bit turns in direction ``sgn`` (fixed for
    the segment, so that the integrator's trial stages past ``omega_b = 0`` see a smooth
    flow; the event at ``|omega_b| = Dv`` ends the segment before)."""
    raw = _pid(t, y, p)
    u = raw if pid == LINEAR else (p[12] if pid == HIGH else -p[12])
    te = _te(y, p)
    if bit == STICK:
        tf = te
    elif bit == TRANSITION:
        tf = p[13] * math.copysign(1.0, te)
    else:
        mu = p[16] + (p[15] - p[16]) * math.exp(-p[17] * sgn * y[4])
        tf = p[14] * mu * sgn
    torque = p[4] * (y[1] - y[4]) + p[3] * (y[0] - y[3])
    out[0] = y[1]
    out[1] = (u - torque - p[1] * y[1] - p[2] * math.copysign(1.0, y[1])) / p[0]
    out[2] = p[8] * t - y[0]
    out[3] = y[4]
    out[4] = (te - tf) / p[5]


@numba.njit(cache=True, inline="always")
def events(bit, pid, sgn, t, y, p, out):
    """The event functions of mode ``(bit, pid)``: ``out[0..1]`` the PID's, ``out[2..3]`` the
    bit's (NaN where the mode has none); in slip, ``|omega_b|`` is ``sgn*omega_b``, as in the
    flow (else a step that the smooth flow allows may jump over the band ``|omega_b| < Dv``)."""
    raw = _pid(t, y, p)
    out[0] = raw - p[12] if pid != LOW else raw + p[12]
    out[1] = raw + p[12] if pid == LINEAR else math.nan
    te = abs(_te(y, p)) - p[13]
    if bit == STICK:
        out[2], out[3] = te, math.nan
    elif bit == TRANSITION:
        out[2], out[3] = abs(y[4]) - p[7], te
    else:
        out[2], out[3] = sgn * y[4] - p[7], math.nan


@numba.njit(cache=True, inline="always")
def direction(bit, pid, q):
    """The direction in which event ``q`` of mode ``(bit, pid)`` fires."""
    if q == 0:
        return 1 if pid == LINEAR else (-1 if pid == HIGH else 1)
    if q == 1:
        return -1
    if q == 2:
        return 1 if bit != SLIP else -1
    return -1


@numba.njit(cache=True, inline="always")
def dense_at(t_old, h, y_old, F, t, out):
    """scipy's DOP853 dense output at ``t``."""
    x = (t - t_old) / h
    n = y_old.size
    for i in range(n):
        out[i] = 0.0
    rows = F.shape[0]
    for r in range(rows):
        f = F[rows - 1 - r]
        for i in range(n):
            out[i] += f[i]
            out[i] *= x if r % 2 == 0 else 1.0 - x
    for i in range(n):
        out[i] += y_old[i]


@numba.njit(cache=True)
def _event_at(bit, pid, sgn, p, q, t_old, h, y_old, F, t, y, g):
    dense_at(t_old, h, y_old, F, t, y)
    events(bit, pid, sgn, t, y, p, g)
    return g[q]


@numba.njit(cache=True)
def locate(bit, pid, sgn, p, q, a, b, t_old, h, y_old, F, y, g):
    """The root of event ``q`` in ``[a, b]`` on the interpolant, by the Illinois method, to
    4 eps (solve_ivp's tolerance)."""
    fa = _event_at(bit, pid, sgn, p, q, t_old, h, y_old, F, a, y, g)
    fb = _event_at(bit, pid, sgn, p, q, t_old, h, y_old, F, b, y, g)
    if fa == 0.0:
        return a
    for _ in range(200):
        if fb == 0.0 or abs(b - a) <= 4.0 * EPS * (1.0 + abs(b)):
            return b
        c = b - fb * (b - a) / (fb - fa)
        fc = _event_at(bit, pid, sgn, p, q, t_old, h, y_old, F, c, y, g)
        if fc * fb < 0.0:
            a, fa = b, fb
        else:
            fa *= 0.5
        b, fb = c, fc
    return b


@numba.njit(cache=True, inline="always")
def stages(bit, pid, sgn, t, y, h, p, K, work, first, last):
    """Runge-Kutta stages ``first`` to ``last - 1`` into ``K``."""
    for s in range(first, last):
        for i in range(y.size):
            acc = 0.0
            for r in range(s):
                acc += K[r, i] * A[s, r]
            work[i] = y[i] + acc * h
        flow(bit, pid, sgn, t + C[s] * h, work, p, K[s])


@numba.njit(cache=True)
def _norm(v, scale):
    total = 0.0
    for i in range(v.size):
        total += (v[i] / scale[i]) ** 2
    return math.sqrt(total / v.size)


@numba.njit(cache=True)
def run(p, t_end, rtol, atol, max_points):
    """The whole run: step points, their interpolants, and the mode changes.

    Returns ``(n_points, times, states, F, transitions, n_transitions, nfev)``: ``F[k]`` the
    interpolant of the step that ends at point ``k`` (none for a segment's first point),
    ``transitions[i] = (t, bit, pid)`` after the ``i``-th change.
    """
    n = 5
    times = np.empty(max_points)
    states = np.empty((max_points, n))
    dense = np.zeros((max_points, 7, n))
    transitions = np.empty((1000, 3))
    K = np.empty((EXTENDED, n))
    y, y_new, f, f_new = np.zeros(n), np.empty(n), np.empty(n), np.empty(n)
    work, scale, yi = np.empty(n), np.empty(n), np.empty(n)
    g0, g1, gi = np.empty(4), np.empty(4), np.empty(4)
    t, bit, pid = 0.0, STICK, HIGH  # u(0) = Kd*Omega > umax
    n_points, n_tr, nfev = 0, 0, 0
    times[0] = t
    states[0] = y
    n_points = 1
    while t < t_end and n_points < max_points - 1:
        # a segment: the initial step (scipy's select_initial_step), then steps until an event
        sgn = math.copysign(1.0, y[4])
        flow(bit, pid, sgn, t, y, p, f)
        events(bit, pid, sgn, t, y, p, g0)
        nfev += 1
        for i in range(n):
            scale[i] = atol + abs(y[i]) * rtol
        d0, d1 = _norm(y, scale), _norm(f, scale)
        h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
        h0 = min(h0, t_end - t)
        for i in range(n):
            work[i] = y[i] + h0 * f[i]
        flow(bit, pid, sgn, t + h0, work, p, f_new)
        nfev += 1
        for i in range(n):
            f_new[i] = (f_new[i] - f[i]) / scale[i]
        d2 = math.sqrt(np.sum(f_new * f_new) / n) / h0
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:
            h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
        h_abs = min(100 * h0, h1, t_end - t)
        while True:
            # one step of DOP853 (scipy's RungeKutta._step_impl)
            min_step = 10 * abs(np.nextafter(t, math.inf) - t)
            h_abs = max(h_abs, min_step)
            rejected = False
            while True:
                h = h_abs
                t_new = t + h
                if t_new - t_end > 0:
                    t_new = t_end
                h = t_new - t
                h_abs = abs(h)
                K[0] = f
                stages(bit, pid, sgn, t, y, h, p, K, work, 1, STAGES)
                for i in range(n):
                    acc = 0.0
                    for r in range(STAGES):
                        acc += K[r, i] * B[r]
                    y_new[i] = y[i] + h * acc
                flow(bit, pid, sgn, t + h, y_new, p, f_new)
                K[STAGES] = f_new
                nfev += STAGES
                err5 = err3 = 0.0
                for i in range(n):
                    sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                    e5 = e3 = 0.0
                    for r in range(STAGES + 1):
                        e5 += K[r, i] * E5[r]
                        e3 += K[r, i] * E3[r]
                    err5 += (e5 / sc) ** 2
                    err3 += (e3 / sc) ** 2
                if err5 == 0.0 and err3 == 0.0:
                    error = 0.0
                else:
                    error = h_abs * err5 / math.sqrt((err5 + 0.01 * err3) * n)
                if error < 1.0:
                    factor = 10.0 if error == 0.0 else min(10.0, 0.9 * error ** (-1.0 / 8.0))
                    if rejected:
                        factor = min(1.0, factor)
                    h_abs *= factor
                    break
                h_abs *= max(0.2, 0.9 * error ** (-1.0 / 8.0))
                rejected = True
            # the step's dense output (scipy's _dense_output_impl)
            stages(bit, pid, sgn, t, y, h, p, K, work, STAGES + 1, EXTENDED)
            nfev += EXTENDED - STAGES - 1
            F = dense[n_points]
            for i in range(n):
                dy = y_new[i] - y[i]
                F[0, i] = dy
                F[1, i] = h * f[i] - dy
                F[2, i] = 2 * dy - h * (f_new[i] + f[i])
                for r in range(4):
                    acc = 0.0
                    for s in range(EXTENDED):
                        acc += D[r, s] * K[s, i]
                    F[3 + r, i] = h * acc
            # the first sign change of an event function in its direction
            events(bit, pid, sgn, t_new, y_new, p, g1)
            found, which = math.inf, -1
            for q in range(4):
                if math.isnan(g1[q]):
                    continue
                d = direction(bit, pid, q)
                up = g0[q] <= 0.0 and g1[q] >= 0.0
                down = g0[q] >= 0.0 and g1[q] <= 0.0
                if (d > 0 and up) or (d < 0 and down):
                    root = locate(bit, pid, sgn, p, q, t, t_new, t, h, y, F, yi, gi)
                    if root < found:
                        found, which = root, q
            if which < 0:
                t = t_new
                y[:] = y_new
                f[:] = f_new
                g0[:] = g1
                times[n_points] = t
                states[n_points] = y
                n_points += 1
                if t >= t_end or n_points >= max_points - 1:
                    break
                continue
            # the event: the state there, then the mode change and its reset
            dense_at(t, h, y, F, found, yi)
            t = found
            y[:] = yi
            times[n_points] = t
            states[n_points] = y
            n_points += 1
            if which <= 1:
                pid = (HIGH if which == 0 else LOW) if pid == LINEAR else LINEAR
            elif bit == STICK:
                bit = TRANSITION
            elif bit == TRANSITION and which == 2:
                bit = SLIP
            else:  # transition -> stick, or slip -> stick or transition: omega_b = 0
                y[4] = 0.0
                bit = STICK if which == 3 or abs(_te(y, p)) <= p[13] else TRANSITION
            transitions[n_tr, 0], transitions[n_tr, 1], transitions[n_tr, 2] = t, bit, pid
            n_tr += 1
            times[n_points] = t  # the new segment's first point
            states[n_points] = y
            n_points += 1
            break
    return n_points, times, states, dense, transitions, n_tr, nfev


def simulate(omega: float = 16.0, t_end: float = 100.0, rtol: float = 1e-8, atol: float = 1e-10):
    """One run: ``(times, states, dense, transitions, nfev)``, trimmed."""
    n_points, times, states, dense, transitions, n_tr, nfev = run(
        parameters(omega), t_end, rtol, atol, 20000
    )
    return times[:n_points], states[:n_points], dense[:n_points], transitions[:n_tr], nfev


if __name__ == "__main__":
    start = time.perf_counter()
    simulate(t_end=1.0)
    print(f"compiled in {time.perf_counter() - start:.1f} s")
    best = math.inf
    for _ in range(20):
        start = time.perf_counter()
        times, states, dense, transitions, nfev = simulate()
        best = min(best, time.perf_counter() - start)
    print(f"{len(transitions)} mode changes, {nfev} flow evaluations, {len(times)} points")
    print(f"first changes at t = {np.round(transitions[:4, 0], 8).tolist()}")
    print(f"best of 20: {best * 1e3:.3f} ms")
