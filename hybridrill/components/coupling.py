"""Torsional couplings between two inertias: drill pipe sections and the shock sub."""

from __future__ import annotations

import functools

import sympy as sp

from ..automaton import HybridAutomaton, Mode
from ..graph import PortGraph
from ..ports import Subsystem, inputs, outputs

__all__ = ["pipe", "shock_sub", "wire"]


def _spring_damper(type_name: str, k: str, c: str, defaults: dict, description: str) -> Subsystem:
    """A torsional spring ``k`` and damper ``c``: ``torque = k*(angle_top - angle_bottom) +
    c*(speed_top - speed_bottom)``; no states."""
    a_top, a_bot, w_top, w_bot = sp.symbols("angle_top angle_bottom speed_top speed_bottom")
    kv, cv = sp.symbols(f"{k} {c}")
    automaton = HybridAutomaton(
        [],
        [Mode("run", {})],
        parameters=defaults,
        inputs=["angle_top", "speed_top", "angle_bottom", "speed_bottom"],
        outputs={"torque": kv * (a_top - a_bot) + cv * (w_top - w_bot)},
        name=type_name,
        constraints=[f"{k} >= 0", f"{c} >= 0"],
    )
    ports = [
        *inputs(angle_top="angle", speed_top="speed", angle_bottom="angle", speed_bottom="speed"),
        *outputs(torque="torque"),
    ]
    return Subsystem(automaton, ports, type_name=type_name, description=description)


@functools.cache
def pipe() -> Subsystem:
    """The drill pipes of eq. (1): torsional stiffness ``k`` and damping ``c`` (Section II-B
    defaults). The output ``torque`` drives the inertia below and loads the one above."""
    return _spring_damper(
        "pipe",
        "k",
        "c",
        {"k": 0.073, "c": 0.0001},
        "drill pipe: torque = k*(angle_top - angle_bottom) + c*(speed_top - speed_bottom)",
    )


@functools.cache
def shock_sub() -> Subsystem:
    """The shock sub of eqs. (11)-(12): ``Tsub = ka*(phi_r - phi_b) + ca*(omega_r - omega_b)``,
    added to the bit's equation only (as in the paper's eq. 12b). Defaults ``ka = ca = 0``."""
    return _spring_damper(
        "shock_sub",
        "ka",
        "ca",
        {"ka": 0.0, "ca": 0.0},
        "shock sub: torque = ka*(angle_top - angle_bottom) + ca*(speed_top - speed_bottom)",
    )


def wire(
    graph: PortGraph, coupling: str, above: str, below: str, port: str, *, react: bool = True
) -> None:
    """Wire the two-ended ``coupling`` (a :func:`pipe` or a :func:`shock_sub` in ``graph``)
    between the components ``above`` and ``below``: their angles and speeds into its ends, its
    torque into ``below``'s input ``port`` and, with ``react``, into ``above``'s ``load``."""
    graph.connect(f"{above}.angle", f"{coupling}.angle_top")
    graph.connect(f"{above}.speed", f"{coupling}.speed_top")
    graph.connect(f"{below}.angle", f"{coupling}.angle_bottom")
    graph.connect(f"{below}.speed", f"{coupling}.speed_bottom")
    if react:
        graph.connect(f"{coupling}.torque", f"{above}.load")
    graph.connect(f"{coupling}.torque", f"{below}.{port}")
