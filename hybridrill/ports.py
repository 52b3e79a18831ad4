"""Subsystems: hybrid automata with typed input and output ports.

A :class:`Subsystem` is an *open* :class:`~hybridrill.automaton.HybridAutomaton` (its
expressions may use inputs, and it defines outputs) together with the physical kind of every
port. Subsystems are the components of a :class:`~hybridrill.graph.PortGraph`, which connects
output ports to input ports of matching kind.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import sympy as sp

from .automaton import HybridAutomaton
from .errors import ModelError

__all__ = ["PORT_KINDS", "KIND_UNITS", "Port", "Subsystem"]

PORT_KINDS = ("torque", "angle", "speed", "force", "dimensionless")
"""The physical kinds a port may carry."""

KIND_UNITS: Mapping[str, str] = {
    "torque": "N m",
    "angle": "rad",
    "speed": "rad/s",
    "force": "N",
    "dimensionless": "1",
}
"""The unit of each port kind: the one place the library's units are written (rotation in
radians, never revolutions; see docs/units.md). A state that a port gives out as it is (a
``speed`` output ``omega``) has its port's unit."""


@dataclass(frozen=True)
class Port:
    """A typed port of a subsystem.

    Attributes
    ----------
    name : str
        The input or output name in the subsystem's automaton.
    kind : str
        One of :data:`PORT_KINDS`.
    direction : {"input", "output"}
    default : float or None
        For an input: the value it takes when nothing drives it; ``None`` if it must be driven.
    """

    name: str
    kind: str
    direction: str
    default: float | None = None

    def __post_init__(self) -> None:
        if self.kind not in PORT_KINDS:
            raise ModelError(
                f"port {self.name!r}: unknown kind {self.kind!r}; expected one of: "
                f"{', '.join(PORT_KINDS)}",
                ("ports", self.name),
            )
        if self.direction not in ("input", "output"):
            raise ModelError(
                f"port {self.name!r}: direction must be 'input' or 'output'", ("ports", self.name)
            )
        if self.default is not None and (
            self.direction == "output" or not math.isfinite(self.default)
        ):
            raise ModelError(
                f"port {self.name!r}: only an input may have a default, and it must be finite",
                ("ports", self.name),
            )


def inputs(**kinds: str | tuple[str, float]) -> list[Port]:
    """Input ports from ``name=kind`` or ``name=(kind, default)``."""
    ports = []
    for name, spec in kinds.items():
        kind, default = (spec, None) if isinstance(spec, str) else spec
        ports.append(Port(name, kind, "input", default))
    return ports


def outputs(**kinds: str) -> list[Port]:
    """Output ports from ``name=kind``."""
    return [Port(name, kind, "output") for name, kind in kinds.items()]


class Subsystem:
    """A hybrid automaton with typed ports: a component of a port graph.

    Parameters
    ----------
    automaton : HybridAutomaton
        The subsystem's dynamics, in local names: its inputs and outputs are the ports.
    ports : sequence of Port
        One port per input and per output of the automaton.
    type_name : str
        The component type (``"bit"``, ``"pid"``), for listings and model files.
    description : str, optional
    units : mapping of str to str, optional
        Units of states and parameters that no port says (``{"Omega": "rad/s"}``; a state
        given out by a port has its port's unit, :data:`KIND_UNITS`).
    reference : (str, str), optional
        For a controller: the parameter that is its set-point and the input that it drives
        towards it (``("Omega", "speed")``), for the notes on a run
        (:func:`hybridrill.analysis.run_notes`).

    Raises
    ------
    ModelError
        If the ports and the automaton's inputs and outputs differ, ``units`` names something
        that is neither a state nor a parameter, or ``reference`` is not a parameter and an
        input.
    """

    def __init__(
        self,
        automaton: HybridAutomaton,
        ports: Sequence[Port],
        *,
        type_name: str,
        description: str = "",
        units: Mapping[str, str] | None = None,
        reference: tuple[str, str] | None = None,
    ):
        self.automaton = automaton
        self.type_name = type_name
        self.description = description
        self.units: Mapping[str, str] = dict(units or {})
        unknown = set(self.units) - {*automaton.states, *automaton.parameters}
        if unknown:
            raise ModelError(
                f"subsystem {type_name!r}: units of {', '.join(sorted(unknown))}, which are "
                "neither states nor parameters",
                ("units",),
            )
        self.reference = reference
        if reference is not None and (
            reference[0] not in automaton.parameters or reference[1] not in automaton.inputs
        ):
            raise ModelError(
                f"subsystem {type_name!r}: reference {reference!r} is not (a parameter, an input)",
                ("reference",),
            )
        self.inputs: Mapping[str, Port] = {p.name: p for p in ports if p.direction == "input"}
        self.outputs: Mapping[str, Port] = {p.name: p for p in ports if p.direction == "output"}
        for kind, declared, actual in (
            ("input", self.inputs, automaton.inputs),
            ("output", self.outputs, automaton.output_names),
        ):
            if set(declared) != set(actual):
                missing = sorted(set(actual) - set(declared))
                extra = sorted(set(declared) - set(actual))
                raise ModelError(
                    f"subsystem {type_name!r}: the {kind} ports do not match the automaton's "
                    f"{kind}s (no port for: {', '.join(missing) or '-'}; no {kind} for: "
                    f"{', '.join(extra) or '-'})",
                    ("ports",),
                )

    def state_ports(self) -> dict[str, Port]:
        """The states that an output port gives out as they are (``speed = omega``), with the
        port."""
        found: dict[str, Port] = {}
        a = self.automaton
        for given in (a.outputs, *(mode.outputs for mode in a.modes.values())):
            for output, expr in given.items():
                if isinstance(expr, sp.Symbol) and expr.name in a.states:
                    found.setdefault(expr.name, self.outputs[output])
        return found

    def state_units(self) -> dict[str, str]:
        """The unit of every state and parameter that has one: from :attr:`units`, else from
        the kind of the port that gives the state out (:meth:`state_ports`)."""
        found = {state: KIND_UNITS[port.kind] for state, port in self.state_ports().items()}
        return {**found, **self.units}

    def feedthrough(self) -> dict[str, set[str]]:
        """For each output, the inputs it depends on directly (in any mode)."""
        a = self.automaton
        depends: dict[str, set[str]] = {o: set() for o in a.output_names}
        for mode in a.modes.values():
            for output, expr in mode.outputs.items():
                names = {s.name for s in expr.free_symbols}
                depends[output] |= names & set(a.inputs)
        return depends

    def __repr__(self) -> str:
        ins = ", ".join(f"{p.name}: {p.kind}" for p in self.inputs.values())
        outs = ", ".join(f"{p.name}: {p.kind}" for p in self.outputs.values())
        return f"Subsystem({self.type_name!r}, inputs [{ins}], outputs [{outs}])"
