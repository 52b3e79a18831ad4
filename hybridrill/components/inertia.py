"""Rotating inertias: the rotary table / top drive, and the inertias of a multi-section string."""

from __future__ import annotations

import functools

import sympy as sp

from ..automaton import HybridAutomaton, Mode
from ..ports import Subsystem, inputs, outputs

__all__ = ["rotary_table", "inertia"]


def _inertia(type_name: str, J: str, c: str, Tc: str, defaults: dict, description: str):
    constraints = [f"{J} > 0", f"{c} >= 0", f"{Tc} >= 0"]
    """An inertia ``J`` driven by ``drive``, loaded by ``load``, with viscous friction ``c`` and
    Coulomb friction ``Tc*sign(omega)`` (a discontinuity surface at ``omega = 0``: the
    integrator never steps across it, and a state that would stick there is diagnosed)."""
    phi, omega, drive, load = sp.symbols("phi omega drive load")
    Jv, cv, Tcv = sp.symbols(f"{J} {c} {Tc}")
    accel = (drive - load - cv * omega - Tcv * sp.sign(omega)) / Jv
    automaton = HybridAutomaton(
        ["phi", "omega"],
        [Mode("run", {"phi": omega, "omega": accel})],
        parameters=defaults,
        inputs=["drive", "load"],
        outputs={"angle": phi, "speed": omega},
        name=type_name,
        constraints=constraints,
    )
    ports = [
        *inputs(drive="torque", load=("torque", 0.0)),
        *outputs(angle="angle", speed="speed"),
    ]
    return Subsystem(automaton, ports, type_name=type_name, description=description)


@functools.cache
def rotary_table() -> Subsystem:
    """The rotary table or top drive of eq. (1a): inertia ``Jr``, viscous ``cr``, Coulomb
    ``Tcr``.

    Ports: inputs ``drive`` (torque, the motor's) and ``load`` (torque, the string's; default
    0); outputs ``angle``, ``speed``. States ``phi``, ``omega``. Defaults: Section II-B.
    """
    return _inertia(
        "rotary_table",
        "Jr",
        "cr",
        "Tcr",
        {"Jr": 0.518, "cr": 0.18, "Tcr": 0.5},
        "rotary table / top drive: Jr*omega' = drive - load - cr*omega - Tcr*sign(omega)",
    )


@functools.cache
def inertia() -> Subsystem:
    """A lumped inertia of a multi-section string: ``J``, viscous ``c``, Coulomb ``Tc``
    (default 0). Ports and states as :func:`rotary_table`."""
    return _inertia(
        "inertia",
        "J",
        "c",
        "Tc",
        {"J": 0.0318, "c": 0.0, "Tc": 0.0},
        "string inertia: J*omega' = drive - load - c*omega - Tc*sign(omega)",
    )
