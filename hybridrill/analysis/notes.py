"""Notes on a run that did something other than what its model file likely meant.

Two are looked for, in every component that says what it controls
(:attr:`hybridrill.ports.Subsystem.reference`: the PID top drive's ``Omega`` and ``speed``, the
PI speed loop's ``w_cmd``):

* a controller **saturated** (its ``high`` or ``low`` mode of the saturation family) for the
  whole run, or for its second half: it cannot follow its set-point;
* a **reference never reached**: the signal that drives its measured input (the rotary
  table's speed) stays below :data:`REACHED` of the set-point for the whole run, and has
  stopped approaching it (its second half gets no closer than its first, :data:`PROGRESS`).

Both usually mean a set-point in other units than the model's: ``Omega = 100`` meant as rpm,
where hybridrill's speeds are rad/s (docs/units.md). :func:`run_notes` gives the notes as text;
:meth:`hybridrill.Model.simulate` keeps them in :attr:`hybridrill.Result.notes` and issues each
as a :class:`RunWarning`; the command line prints them on standard error.
"""

from __future__ import annotations

import math

import numpy as np
import sympy as sp

from ..result import Result
from ..signals import stored_signals
from .phases import component_phases

__all__ = ["RunWarning", "REACHED", "PROGRESS", "SATURATED", "run_notes"]

REACHED = 0.95
"""The share of its set-point a controlled signal must reach once in a run."""

PROGRESS = 1.01
"""A signal whose best in the second half of a run exceeds its best in the first by more than
this factor is still on its way to its set-point (a start-up ramp, a run cut short): no note."""

SATURATED = ("high", "low")
"""The saturated modes of the saturation family (:func:`hybridrill.modes.saturation`)."""


class RunWarning(UserWarning):
    """A run that likely does not do what its model meant (see :func:`run_notes`)."""


def run_notes(model, result: Result) -> list[str]:
    """The notes on a run of ``model`` (see the module docstring).

    Parameters
    ----------
    model : Model
        A model of components (a raw automaton has no controller to look at: no notes).
    result : Result

    Returns
    -------
    list of str
        One sentence each, naming the component, what it did and a hint.
    """
    graph = getattr(model, "graph", None)
    if graph is None or result.t_final <= result.t_start:
        return []
    from ..units import signal_units

    units = signal_units(model)
    notes = []
    for component, sub in graph.components.items():
        if sub.reference is None:
            continue
        set_point = _set_point(model, result, component, sub.reference[0])
        saturated = _saturated_since(result, component, sub)
        if saturated is not None:
            mode, since = saturated
            span = (
                "for the whole run"
                if since <= result.t_start
                else f"from t = {since:.4g} s to the end of the run (t = {result.t_final:g} s)"
            )
            notes.append(
                f"{component} ({sub.type_name}) stayed saturated (mode {mode}) {span}: its "
                "output is held at its limit, which cannot bring what it controls to its "
                "set-point"
            )
        if set_point is not None:
            missed = _never_reached(model, result, component, sub.reference[1], set_point[1])
            if missed is not None:
                signal, best = missed
                name, value = set_point
                unit = f" {units[name]}" if name in units else ""
                notes.append(
                    f"{signal} never reached the set-point {name} = {value:g}{unit} of "
                    f"{component} (at best {best:.4g}{unit} in "
                    f"{result.t_final - result.t_start:g} s){_hint(name, value, units)}"
                )
    return notes


def _set_point(model, result: Result, component: str, local: str) -> tuple[str, float] | None:
    """The name of a controller's set-point in the model (``Omega``, else ``pid.Omega``) and
    its value in the run; ``None`` if it varies in time."""
    source = model.automaton.part(component).parameter(local)
    if isinstance(source, str):
        return source, float(result.parameters[source])
    if any(s.name == "t" for s in source.free_symbols):
        return None
    names = [s.name for s in source.free_symbols]
    value = float(source.subs({sp.Symbol(n): result.parameters[n] for n in names}))
    return (names[0] if isinstance(source, sp.Symbol) else f"{component}.{local}"), value


def _hint(name: str, value: float, units) -> str:
    """The hint about rpm, for a set-point that is a model parameter in rad/s (not one computed
    from another parameter: ``w_cmd = "rpm*pi/30"`` is converted already)."""
    if "." in name or units.get(name) != "rad/s" or value == 0:
        return ""
    return (
        f"; is {name} = {value:g} meant in rpm? hybridrill's speeds are rad/s "
        f"({value:g} rpm = {value * 2 * math.pi / 60:.4g} rad/s; see docs/units.md)"
    )


def _saturated_since(result: Result, component: str, sub) -> tuple[str, float] | None:
    """``(mode, since)`` if ``component`` was saturated from ``since`` to the end, over at
    least the second half of the run; else ``None``."""
    if not set(SATURATED) <= set(sub.automaton.modes):
        return None
    phases = [p for p in component_phases(result.trace, component) if p.duration > 0]
    if not phases or phases[-1].mode not in SATURATED:
        return None
    since = result.t_start
    for phase in phases:
        if phase.mode not in SATURATED:
            since = phase.t_end
    middle = result.t_start + 0.5 * (result.t_final - result.t_start)
    return (phases[-1].mode, since) if since <= middle else None


def _never_reached(model, result: Result, component: str, port: str, target: float):
    """``(signal, best)`` if the signal that drives input ``port`` of ``component`` stayed
    below :data:`REACHED` of ``target`` (in its direction) for the whole run; else ``None``."""
    driver = model.graph.driver(component, port)
    if driver is None or target == 0:
        return None
    source, output = driver  # a state given out as it is is read as such, not evaluated
    states = model.graph.subsystem(source).state_ports().items()
    name = next((state for state, port in states if port.name == output), output)
    signal = f"{source}.{name}"
    times, values = stored_signals(result, [signal])
    toward = math.copysign(1.0, target) * values[signal]  # in the set-point's direction
    if not len(toward):
        return None
    best = float(np.max(toward))
    first = toward[times <= result.t_start + 0.5 * (result.t_final - result.t_start)]
    if best < REACHED * abs(target) and len(first) and best <= PROGRESS * max(first.max(), 0.0):
        return signal, math.copysign(best, target)
    return None  # reached, or still on its way (a start-up cut short): not a fault
