"""A cell of a string lying on the borehole wall: an inertia with Karnopp wall friction."""

from __future__ import annotations

import functools

import sympy as sp

from ..automaton import HybridAutomaton, Mode
from ..modes.friction import banded_coulomb
from ..ports import Subsystem, inputs, outputs

__all__ = ["contact_cell"]


@functools.cache
def contact_cell() -> Subsystem:
    """A lumped cell of a string in contact with the wall (Aarsnes & Shor 2018).

    ``J*omega' = Te - Tf`` with the applied torque ``Te = drive - load - c*omega`` and the
    wall friction ``Tf`` of the paper's inclusion, as modes ``stick``, ``transition``, ``slip``
    (:func:`hybridrill.modes.friction.banded_coulomb`): inside the velocity band ``w_c`` the
    static torque ``Fs`` against the motion, or what holds the cell at rest; outside it the
    kinetic torque ``f_rat*Fs*sign(omega)``. Nothing is reset: a cell entering the band keeps
    its speed and sticks only when its speed comes through zero with ``|Te| <= Fs``. (The
    2004 bit's Karnopp model instead stops a body entering its band at once; with a band of
    1 rad/s that stops cells the paper's scheme only brakes.)

    Notes
    -----
    Ports: inputs ``drive`` (torque from the string above) and ``load`` (torque from the
    string below; default 0, a free end); outputs ``angle``, ``speed``, ``T_f`` (the wall
    friction torque). States ``phi``, ``omega``. Parameters ``J`` (kg m^2), ``c`` (viscous,
    N m s/rad), ``Fs`` (N m), ``f_rat`` (kinetic over static, 0 to 1), ``w_c`` (rad/s);
    :func:`hybridrill.components.field_string` sets them cell by cell from the string's
    geometry.
    """
    phi, omega, drive, load = sp.symbols("phi omega drive load")
    J, c, Fs, f_rat, w_c = sp.symbols("J c Fs f_rat w_c")
    applied = drive - load - c * omega
    family = banded_coulomb(omega, applied, Fs, f_rat * Fs * sp.sign(omega), w_c)
    modes = [
        Mode(
            name,
            {"phi": omega, "omega": (applied - friction) / J},
            family.invariants[name],
            {"T_f": friction},
        )
        for name, friction in family.values.items()
    ]
    automaton = HybridAutomaton(
        ["phi", "omega"],
        modes,
        family.edges,
        parameters={"J": 1.0, "c": 0.0, "Fs": 1.0, "f_rat": 0.65, "w_c": 1.0},
        initial_mode=family.initial,
        inputs=["drive", "load"],
        outputs={"angle": phi, "speed": omega, "T_f": None},
        name="contact_cell",
        constraints=["J > 0", "c >= 0", "Fs > 0", "f_rat >= 0", "f_rat <= 1", "w_c > 0"],
    )
    ports = [
        *inputs(drive="torque", load=("torque", 0.0)),
        *outputs(angle="angle", speed="speed", T_f="torque"),
    ]
    return Subsystem(
        automaton,
        ports,
        type_name="contact_cell",
        description="string cell on the wall: inertia, viscous damping, Karnopp wall friction",
    )
