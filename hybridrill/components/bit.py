"""The bit: inertia, viscous damping and Karnopp bit-rock friction with a pluggable slip law."""

from __future__ import annotations

import functools

import sympy as sp

from ..automaton import HybridAutomaton, Mode
from ..modes.friction import SlipLaw, karnopp, slip_law
from ..ports import Subsystem, inputs, outputs

__all__ = ["bit"]


def bit(law: str | SlipLaw = "stribeck") -> Subsystem:
    """The bit and bottom-hole assembly of eqs. (1b)-(4), or (7)-(8) with ``law="constant"``.

    ``Jb*omega' = Te - Tf`` with the applied torque ``Te = string + absorber - cb*omega`` and
    the Karnopp friction torque ``Tf`` of modes ``stick``, ``transition``, ``slip``
    (:func:`hybridrill.modes.friction.karnopp`).

    Parameters
    ----------
    law : {"stribeck", "constant"} or SlipLaw
        The slip law: eq. (4) (:class:`~hybridrill.modes.friction.Stribeck`), eq. (8)
        (:class:`~hybridrill.modes.friction.ConstantCoefficient`), or a
        :class:`~hybridrill.modes.friction.SlipLaw` of one's own, whose parameters and
        constraints the bit takes on.

    Notes
    -----
    Ports: inputs ``string`` (torque from the pipe), ``absorber`` (torque from a shock sub,
    default 0), ``wob`` (force, the weight on bit); outputs ``angle``, ``speed``, ``T_f`` (the
    friction torque), ``T_b = cb*omega + T_f`` (the torque on the bit, eq. 2b). States ``phi``,
    ``omega``. The applied torque includes the shock sub's, so that the bit is held in ``stick``
    (the paper's ``Teb`` is written without it).
    """
    if isinstance(law, str):  # a library law: the same subsystem every time
        return _named(law)
    return _bit(slip_law(law))


@functools.cache
def _named(law: str) -> Subsystem:
    return _bit(slip_law(law))


def _bit(law: SlipLaw) -> Subsystem:
    phi, omega, string, absorber, wob = sp.symbols("phi omega string absorber wob")
    parameters = {"Jb": 0.0318, "cb": 0.03, "Dv": 1e-6, **law.parameters}
    p = {name: sp.Symbol(name) for name in parameters}
    applied = string + absorber - p["cb"] * omega
    family = karnopp(
        omega,
        applied,
        law.static_torque(wob, p),
        law.slip_torque(omega, wob, p),
        p["Dv"],
    )
    modes = [
        Mode(
            name,
            {"phi": omega, "omega": (applied - friction) / p["Jb"]},
            family.invariants[name],
            {"T_f": friction, "T_b": p["cb"] * omega + friction},
        )
        for name, friction in family.values.items()
    ]
    automaton = HybridAutomaton(
        ["phi", "omega"],
        modes,
        family.edges,
        parameters=parameters,
        initial_mode=family.initial,
        inputs=["string", "absorber", "wob"],
        outputs={"angle": phi, "speed": omega, "T_f": None, "T_b": None},
        name="bit",
        constraints=["Jb > 0", "cb >= 0", "Dv > 0", *law.constraints],
    )
    ports = [
        *inputs(string="torque", absorber=("torque", 0.0), wob="force"),
        *outputs(angle="angle", speed="speed", T_f="torque", T_b="torque"),
    ]
    return Subsystem(
        automaton,
        ports,
        type_name="bit",
        description=f"bit with Karnopp friction, {law.name} slip law",
    )
