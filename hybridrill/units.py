"""The units of a model's signals, from one source each.

* The library's components: a port's kind has its unit (:data:`hybridrill.ports.KIND_UNITS`:
  torques in N m, angles in rad, speeds in rad/s, forces in N), a state given out by a port
  has its port's unit, and a component may declare more (:attr:`Subsystem.units`: the PID's
  reference ``Omega`` in rad/s).
* The model file's ``[units]`` table (:attr:`hybridrill.model.Model.units`), which names ``t``,
  states, outputs, aliases and parameters and overrides the above.

Nothing is converted: a unit is text for axes and messages. What the paper's normalised units
are, and why speeds are rad/s and not rpm: docs/units.md.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import sympy as sp

from .ports import KIND_UNITS

if TYPE_CHECKING:
    from .model import Model

__all__ = ["TIME_UNIT", "signal_units", "unit_text"]

TIME_UNIT = "s"
"""The unit of time unless ``[units] t`` says another."""


def signal_units(model: Model) -> dict[str, str]:
    """The unit of every signal of ``model`` that has one.

    Parameters
    ----------
    model : Model

    Returns
    -------
    dict of str to str
        ``"t"`` (time), and every state, output, ``[outputs]`` alias and parameter whose unit
        is known, in the composition's names (``bit.omega``: ``rad/s``; ``Omega``: ``rad/s``
        where it drives the PID's ``Omega``).
    """
    units: dict[str, str] = {"t": TIME_UNIT}
    graph = model.graph
    if graph is not None:
        for component, sub in graph.components.items():
            for port in sub.outputs.values():
                units[f"{component}.{port.name}"] = KIND_UNITS[port.kind]
            for name, unit in sub.state_units().items():
                units[f"{component}.{name}"] = unit
            for name, value in graph.values(component).items():  # pid's Omega = "Omega"
                if name in sub.units and isinstance(value, sp.Symbol):
                    units.setdefault(value.name, sub.units[name])
    file_units = dict(model.units)
    for alias, target in model.outputs.items():
        given = file_units.get(target, units.get(target))
        if given is not None:
            units.setdefault(alias, given)
    units.update(file_units)
    return units


def unit_text(name: str, units: dict[str, str]) -> str:
    """``name (unit)``, or ``name`` where the unit is unknown."""
    unit = units.get(name)
    return f"{name} ({unit})" if unit else name
