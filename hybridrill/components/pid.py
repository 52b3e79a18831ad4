"""Top-drive speed controllers: the saturated PID of eqs. (5)-(6), and a PI speed loop with a
lagged set-point."""

from __future__ import annotations

import functools
import math

import sympy as sp

from ..automaton import HybridAutomaton, Mode
from ..modes.saturation import saturation
from ..ports import Subsystem, inputs, outputs
from ..symbolic import t

__all__ = ["pid", "pi_speed"]


@functools.cache
def pid(anti_windup: bool = False) -> Subsystem:
    """``u = sat(Kp*(Omega*t - angle) + Kd*(Omega - speed) + Ki*y)``, ``y' = Omega*t - angle``.

    The saturation ``|u| <= umax`` is the mode family ``linear`` / ``high`` / ``low``
    (:func:`hybridrill.modes.saturation.saturation`), so its corners are guard surfaces.

    Parameters
    ----------
    anti_windup : bool
        If true, the integrator stops while the output is saturated (conditional integration).
        The paper has none (the default).

    Notes
    -----
    Ports: inputs ``angle``, ``speed`` (of the rotary table); outputs ``torque`` (``u``) and
    ``raw`` (the unsaturated ``u``). State ``y``. Defaults: Section II-B (``Omega = 16``,
    ``Kp = 3``, ``Kd = 10``, ``Ki = 4``, ``umax = 20``).
    """
    y, angle, speed = sp.symbols("y angle speed")
    Omega, Kp, Kd, Ki, umax = sp.symbols("Omega Kp Kd Ki umax")
    error = Omega * t - angle
    raw = Kp * error + Kd * (Omega - speed) + Ki * y
    family = saturation(raw, -umax, umax)
    modes = [
        Mode(
            name,
            {"y": 0 if anti_windup and name != "linear" else error},
            family.invariants[name],
            {"torque": value},
        )
        for name, value in family.values.items()
    ]
    automaton = HybridAutomaton(
        ["y"],
        modes,
        family.edges,
        parameters={"Omega": 16.0, "Kp": 3.0, "Kd": 10.0, "Ki": 4.0, "umax": 20.0},
        initial_mode=family.initial,
        inputs=["angle", "speed"],
        outputs={"torque": None, "raw": raw},
        name="pid",
        constraints=["umax > 0", "Kp >= 0", "Kd >= 0", "Ki >= 0"],
    )
    ports = [*inputs(angle="angle", speed="speed"), *outputs(torque="torque", raw="torque")]
    kind = "with anti-windup" if anti_windup else "without anti-windup"
    units = {"Omega": "rad/s", "umax": "N m", "y": "rad s"}
    return Subsystem(
        automaton,
        ports,
        type_name="pid",
        description=f"saturated PID, {kind}",
        units=units,
        reference=("Omega", "speed"),
    )


@functools.cache
def pi_speed() -> Subsystem:
    """A top drive's PI speed controller with a lagged set-point (Aarsnes & Shor 2018).

    ``torque = kp*(w_sp - speed) + ki*z``, ``z' = w_sp - speed``, and the set-point follows
    the commanded speed through a first-order lag, ``w_sp' = (w_cmd - w_sp)/T_sp`` (from
    ``w_sp = 0``: a start-up ramp). No saturation.

    Notes
    -----
    Ports: input ``speed`` (of the top drive); output ``torque``. States ``z``, ``w_sp``.
    Parameters ``w_cmd`` (rad/s), ``kp`` (N m s/rad), ``ki`` (N m/rad), ``T_sp`` (s); the
    defaults are the paper's stiff controller (``kp = 38e3``, ``ki = 100e3``, ``T_sp = 1``)
    at 60 rpm.
    """
    z, w_sp, speed = sp.symbols("z w_sp speed")
    w_cmd, kp, ki, T_sp = sp.symbols("w_cmd kp ki T_sp")
    automaton = HybridAutomaton(
        ["z", "w_sp"],
        [Mode("run", {"z": w_sp - speed, "w_sp": (w_cmd - w_sp) / T_sp})],
        parameters={"w_cmd": 2 * math.pi, "kp": 38e3, "ki": 100e3, "T_sp": 1.0},
        inputs=["speed"],
        outputs={"torque": kp * (w_sp - speed) + ki * z},
        name="pi_speed",
        constraints=["kp >= 0", "ki >= 0", "T_sp > 0"],
    )
    ports = [*inputs(speed="speed"), *outputs(torque="torque")]
    return Subsystem(
        automaton,
        ports,
        type_name="pi_speed",
        description="PI speed control, lagged set-point",
        units={"w_cmd": "rad/s", "w_sp": "rad/s", "z": "rad", "T_sp": "s"},
        reference=("w_cmd", "speed"),
    )
