"""The energy balance of a drillstring run."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ..compose import Composition
from ..result import Result
from ..signals import signals
from .checks import _edge_taken
from .evaluate import evaluator


@dataclass(frozen=True)
class EnergyBalance:
    """The energy balance of a drillstring run (:func:`drillstring_energy_balance`).

    ``E_end - E_start = work_in - dissipated + jumps + residual``, with ``residual`` the error.

    Attributes
    ----------
    E_start, E_end : float
        Kinetic energy of the inertias plus spring energy of the pipe sections.
    work_in : float
        Work of the top drive ``∫ u*omega_r dt`` plus that of the shock sub on the bit
        ``∫ T_shock*omega_b dt``.
    dissipated : float
        ``∫ (cr*omega_r² + Tcr*|omega_r| + Σ c_s*Δω_s² + Σ (c_i*ω_i² + Tc_i*|ω_i|)
        + cb*omega_b² + T_f*omega_b) dt``.
    jumps : float
        Energy changes at resets (the bit's ``omega := 0`` on entering its band).
    n_resets : int
        Edges with a reset taken.
    scale : float
        ``∫|power terms| dt + |E_start| + |E_end|``, the size against which ``residual`` is
        judged.
    friction_work : float
        ``∫ T_f*omega_b dt`` alone.
    """

    E_start: float
    E_end: float
    work_in: float
    dissipated: float
    jumps: float
    n_resets: int
    scale: float
    friction_work: float
    terms: Mapping[str, float] = field(default_factory=dict)

    @property
    def residual(self) -> float:
        """``E_end - E_start - (work_in - dissipated + jumps)``."""
        return self.E_end - self.E_start - (self.work_in - self.dissipated + self.jumps)

    @property
    def relative_residual(self) -> float:
        """``|residual| / scale``."""
        return abs(self.residual) / self.scale if self.scale else abs(self.residual)


def _inertias(a: Composition) -> list[str]:
    return ["table", *(c for c in a.components if c.startswith("node")), "bit"]


def _sections(a: Composition) -> list[str]:
    return [c for c in a.components if c == "pipe" or (c.startswith("pipe") and c[4:].isdigit())]


def drillstring_energy_balance(result: Result, nodes: int = 6) -> EnergyBalance:
    """The energy balance of a run of :func:`hybridrill.components.drillstring` ``(n)``.

    Derivation (components.md): with ``J_i`` the inertias (``Jr``, ``Jp/(n-2)`` each,
    ``Jb``), ``k_s = k*(n-1)``, ``c_s = c*(n-1)`` each section's stiffness and damping,
    ``Δφ_s``, ``Δω_s`` its twist and twist rate, and
    ``E = Σ J_i*ω_i²/2 + Σ k_s*Δφ_s²/2``, the equations of motion give

        dE/dt = u*ω_r + T_shock*ω_b - cr*ω_r² - Tcr*|ω_r| - Σ c_s*Δω_s²
                - Σ (c_i*ω_i² + Tc_i*|ω_i|) - cb*ω_b² - T_f*ω_b

    where the shock sub's torque ``T_shock = ka*Δφ + ca*Δω`` acts on the bit only (eq. 12b),
    so it is work done on the bit, not a stored or dissipated term. The power terms are
    integrated with ``nodes``-point Gauss-Legendre quadrature on every solver step of the
    dense output (inside a step every term is smooth: kinks of ``|ω|`` and mode switches are
    events, which end steps). At an edge with a reset the energy jumps by
    ``E(x after) - E(x before)``: ``-Jb*ω_b²/2`` with ``|ω_b| = Dv`` for the Karnopp reset.

    Parameters
    ----------
    result : Result
        A completed run with dense output.
    nodes : int
        Gauss-Legendre nodes per step.

    Returns
    -------
    EnergyBalance
    """
    a = result.automaton
    if not isinstance(a, Composition):
        raise TypeError(
            f"expected a run of a drillstring's port graph (a Composition), not of a "
            f"{type(a).__name__}"
        )
    p = result.parameters
    n = len(_inertias(a))
    index = {s: i for i, s in enumerate(a.states)}
    inertia = {"table": p["table.Jr"], "bit": p["bit.Jb"]}
    damping = {"table": (p["table.cr"], p["table.Tcr"]), "bit": (p["bit.cb"], 0.0)}
    for c in _inertias(a)[1:-1]:
        inertia[c] = p["Jp"] / (n - 2)
        damping[c] = (p[f"{c}.c"], p[f"{c}.Tc"])
    chain = _inertias(a)
    sections = list(zip(_sections(a), chain, chain[1:]))
    k_s, c_s = p["k"] * (n - 1), p["c"] * (n - 1)

    def energy_terms(x) -> list[float]:
        kinetic = [0.5 * J * x[index[f"{c}.omega"]] ** 2 for c, J in inertia.items()]
        spring = [
            0.5 * k_s * (x[index[f"{top}.phi"]] - x[index[f"{bottom}.phi"]]) ** 2
            for _, top, bottom in sections
        ]
        return kinetic + spring

    def energy(x) -> float:
        return sum(energy_terms(x))

    gauss, weights = np.polynomial.legendre.leggauss(nodes)
    step_times: list[np.ndarray] = []
    step_weights: list[np.ndarray] = []
    for piece in result.trajectory.pieces:
        a_, b_ = piece.t[:-1], piece.t[1:]
        half = (b_ - a_) / 2
        mid = (b_ + a_) / 2
        step_times.append((mid[:, None] + half[:, None] * gauss[None, :]).ravel())
        step_weights.append((half[:, None] * weights[None, :]).ravel())
    times, w = np.concatenate(step_times), np.concatenate(step_weights)
    sig = signals(result, ["pid.torque", "bit.T_f", "shock.torque"], times)
    x = result.trajectory(times)
    omega = {c: x[index[f"{c}.omega"]] for c in inertia}
    terms = {
        "top drive": sig["pid.torque"] * omega["table"],
        "shock sub": sig["shock.torque"] * omega["bit"],
        "friction": sig["bit.T_f"] * omega["bit"],
    }
    for c, (viscous, coulomb) in damping.items():
        terms[f"{c} damping"] = viscous * omega[c] ** 2 + coulomb * np.abs(omega[c])
    for name, top, bottom in sections:
        terms[f"{name} damping"] = c_s * (omega[top] - omega[bottom]) ** 2
    integral = {name: float(np.dot(w, values)) for name, values in terms.items()}
    absolute = sum(float(np.dot(w, np.abs(values))) for values in terms.values())
    work_in = integral["top drive"] + integral["shock sub"]
    dissipated = sum(v for k, v in integral.items() if k not in ("top drive", "shock sub"))
    jumps, resets = 0.0, 0
    ev = evaluator(a)
    trace = list(result.trace)
    for before, after in zip(trace, trace[1:]):
        if _edge_taken(ev, before).reset:
            resets += 1
            # term by term, so that the terms a reset leaves alone contribute exactly 0
            jumps += sum(
                a_ - b_ for a_, b_ in zip(energy_terms(after.x_start), energy_terms(before.x_end))
            )
    E0, E1 = energy(trace[0].x_start), energy(trace[-1].x_end)
    return EnergyBalance(
        E0,
        E1,
        work_in,
        dissipated,
        jumps,
        resets,
        absolute + abs(E0) + abs(E1),
        integral["friction"],
        integral,
    )
