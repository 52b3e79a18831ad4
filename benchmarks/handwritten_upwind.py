"""The synthetic case of Aarsnes & Shor (2018) with the paper's own scheme, written in numba.

The distributed torsional model (``../shared/spec/aarsnes2018-model.md``) in Riemann invariants
``alpha = w + c_t*strain``, ``beta = w - c_t*strain`` on a grid of cells (drill pipe, then
collars), first-order upwind with the CFL step ``dt = 0.99*dx/c_t`` (several per controller
step of 0.01 s), the along-string Coulomb inclusion resolved per cell and step (the friction
that would stop the cell in this step, clamped to the static torque, inside the velocity band
``w_c``; the kinetic torque ``f_rat*Fc*sign(w)`` outside it), the top drive's inertia by an
explicit step, the PI speed loop with its lagged set-point at the controller step. As the
authors' published MATLAB/Python code, with two differences: the static friction per metre
includes ``g`` (as the spec writes it: 9,640 N m of break-off torque at 2,500 m), and ``kt`` is
the continuous damping constant (the published code's ``dt*kt`` per step is ``2*kt*dt``).

It shares no code with hybridrill: it is what a user would write instead, the yardstick of
``benchmarks/bench_field.py`` and an independent reference for the tests of the field string.

    python benchmarks/handwritten_upwind.py [--cells 1000] [--rpm 60] [--t-end 60]
"""

from __future__ import annotations

import argparse
import math
import time

import numba
import numpy as np

RHO, G_EARTH = 7850.0, 9.81
PIPE_OD, PIPE_ID, G_PIPE = 0.146529, 0.123024, 61e9
J_COLLAR, A_COLLAR, R_COLLAR, G_COLLAR, L_COLLAR = 8.4937e-5, 1.55634e-2, 0.0835906, 67e9, 230.0
PROFILE_MD = np.array([0.0, 1500.0, 2100.0, 4000.0])
PROFILE_INC = np.radians([0.0, 0.0, 60.0, 60.0])


def grid(md: float, cells: int):
    """The cells of the pipe and of the collars, their lengths and static friction per metre
    (at unit friction factor), at the cells' middles."""
    length_pipe = md - L_COLLAR
    n_pipe = round(cells * length_pipe / md)
    n_collar = cells - n_pipe
    dx_p, dx_c = length_pipe / n_pipe, L_COLLAR / n_collar
    x_p = (np.arange(n_pipe) + 0.5) * dx_p
    x_c = length_pipe + (np.arange(n_collar) + 0.5) * dx_c
    j_p = math.pi * (PIPE_OD**4 - PIPE_ID**4) / 32
    a_p = math.pi * (PIPE_OD**2 - PIPE_ID**2) / 4
    fc_p = np.sin(np.interp(x_p, PROFILE_MD, PROFILE_INC)) * RHO * G_EARTH * a_p * PIPE_OD / 2
    fc_c = np.sin(np.interp(x_c, PROFILE_MD, PROFILE_INC)) * RHO * G_EARTH * A_COLLAR * R_COLLAR
    return n_pipe, n_collar, dx_p, dx_c, j_p, fc_p, fc_c


@numba.njit(cache=True)
def _friction(alpha, beta, pad_a, pad_b, dt, dx, c, kt, rho_j, threshold, f_rat, w_c, out):
    for i in range(alpha.size):
        w = 0.5 * (alpha[i] + beta[i])
        if abs(w) < w_c:  # the friction that stops the cell in this step, within the static
            stop = (
                0.5
                * (
                    (alpha[i] + beta[i]) / dt
                    - c / dx * (pad_a[i + 1] - pad_a[i])
                    + c / dx * (pad_b[i + 1] - pad_b[i])
                )
                - kt * w
            )
            stop *= rho_j
            out[i] = max(min(stop, threshold[i]), -threshold[i])
        else:
            out[i] = math.copysign(threshold[i] * f_rat, w)


@numba.njit(cache=True)
def _advance(alpha, beta, pad_a, pad_b, dt, dx, c, kt, rho_j, friction):
    for i in range(alpha.size):
        w = 0.5 * (alpha[i] + beta[i])
        source = kt * w + friction[i] / rho_j
        alpha[i] = alpha[i] - dt * c / dx * (pad_a[i + 1] - pad_a[i]) - dt * source
        beta[i] = beta[i] + dt * c / dx * (pad_b[i + 1] - pad_b[i]) - dt * source


@numba.njit(cache=True)
def simulate(
    n_pipe, n_collar, dx_p, dx_c, j_p, fc_p, fc_c, mu, f_rat, w_c, kt, rpm, t_end, i_td, kp, ki,
    t_sp, p_dt,
):  # fmt: skip
    """Run the synthetic case from rest; every controller step's time, motor torque, top
    drive speed, speed of the lowest cell and fraction of cells in their band."""
    c = math.sqrt(G_PIPE / RHO)
    dt_min = 0.99 * min(dx_p, dx_c) / c
    sub = int(math.ceil(p_dt / dt_min))
    dt = p_dt / sub
    thr_p, thr_c = fc_p * mu, fc_c * mu
    ap, bp = np.zeros(n_pipe), np.zeros(n_pipe)
    ac, bc = np.zeros(n_collar), np.zeros(n_collar)
    pad_ap, pad_bp = np.zeros(n_pipe + 1), np.zeros(n_pipe + 1)
    pad_ac, pad_bc = np.zeros(n_collar + 1), np.zeros(n_collar + 1)
    fp, fcl = np.zeros(n_pipe), np.zeros(n_collar)
    z_bar = J_COLLAR * G_COLLAR / (j_p * G_PIPE)
    w_cmd = rpm * math.pi / 30
    n_out = int(round(t_end / p_dt))
    out = np.zeros((n_out + 1, 5))
    w_td, w_sp, integral = 0.0, 0.0, 0.0
    for k in range(n_out + 1):
        w_sp += (w_cmd - w_sp) * p_dt / t_sp
        tau_m = kp * (w_sp - w_td) + ki * integral
        integral += p_dt * (w_sp - w_td)
        stuck = 0
        for i in range(n_pipe):
            stuck += abs(0.5 * (ap[i] + bp[i])) < w_c
        for i in range(n_collar):
            stuck += abs(0.5 * (ac[i] + bc[i])) < w_c
        out[k, 0] = k * p_dt
        out[k, 1] = tau_m
        out[k, 2] = w_td
        out[k, 3] = 0.5 * (ac[-1] + bc[-1])
        out[k, 4] = stuck / (n_pipe + n_collar)
        if k == n_out:
            break
        for _ in range(sub):
            # boundaries: the top drive's speed at the top, a free end, the pipe-collar joint
            pad_ap[0] = -bp[0] + 2 * w_td
            pad_ap[1:] = ap
            pad_bp[:-1] = bp
            pad_bp[-1] = ((1 - z_bar) * ap[-1] + 2 * z_bar * bc[0]) / (1 + z_bar)
            pad_ac[0] = (2 * ap[-1] - (1 - z_bar) * bc[0]) / (1 + z_bar)
            pad_ac[1:] = ac
            pad_bc[:-1] = bc
            pad_bc[-1] = ac[-1]
            _friction(ap, bp, pad_ap, pad_bp, dt, dx_p, c, kt, RHO * j_p, thr_p, f_rat, w_c, fp)
            _friction(
                ac, bc, pad_ac, pad_bc, dt, dx_c, c, kt, RHO * J_COLLAR, thr_c, f_rat, w_c, fcl
            )
            _advance(ap, bp, pad_ap, pad_bp, dt, dx_p, c, kt, RHO * j_p, fp)
            _advance(ac, bc, pad_ac, pad_bc, dt, dx_c, c, kt, RHO * J_COLLAR, fcl)
            tau_top = j_p * G_PIPE / (2 * c) * (ap[0] - bp[0])
            w_td += dt / i_td * (tau_m - tau_top)
    return out


def run(cells=1000, md=2500.0, mu=0.3, f_rat=0.65, w_c=1.0, kt=1 / 6, rpm=60.0, t_end=60.0,
        i_td=2900.0, kp=38e3, ki=100e3, t_sp=1.0, p_dt=0.01):  # fmt: skip
    """:func:`simulate` with the synthetic case's defaults; columns ``t``, ``tau_m``, ``w_TD``,
    ``w_bit``, the fraction of cells in their band."""
    n_pipe, n_collar, dx_p, dx_c, j_p, fc_p, fc_c = grid(md, cells)
    return simulate(
        n_pipe, n_collar, dx_p, dx_c, j_p, fc_p, fc_c, mu, f_rat, w_c, kt, rpm, t_end, i_td, kp,
        ki, t_sp, p_dt,
    )  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=1000)
    parser.add_argument("--rpm", type=float, default=60.0)
    parser.add_argument("--t-end", type=float, default=60.0)
    args = parser.parse_args()
    run(cells=args.cells, rpm=args.rpm, t_end=1.0)  # compiles (cached afterwards)
    start = time.perf_counter()
    out = run(cells=args.cells, rpm=args.rpm, t_end=args.t_end)
    wall = time.perf_counter() - start
    late = out[:, 0] >= args.t_end / 2
    print(
        f"{args.cells} cells, {args.rpm:g} rpm, {args.t_end:g} s in {wall:.2f} s: motor torque "
        f"max {out[:, 1].max():.0f} N m, over the second half {out[late, 1].min():.0f} to "
        f"{out[late, 1].max():.0f} N m; top drive speed at the end {out[-1, 2]:.3f} rad/s"
    )


if __name__ == "__main__":
    main()
