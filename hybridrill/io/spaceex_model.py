"""A SpaceEx model (XML and configuration) as a hybridrill :class:`~hybridrill.model.Model`.

:func:`load_spaceex` reads the two files (:mod:`hybridrill.io.spaceex`,
:mod:`hybridrill.io.spaceex_cfg`), instantiates the network and composes it
(:mod:`hybridrill.io.spaceex_network`), takes the initial point
(:mod:`hybridrill.io.spaceex_initial`) and builds one :class:`~hybridrill.HybridAutomaton`
with SpaceEx's semantics written in hybridrill's rules (:mod:`hybridrill.io.spaceex_automaton`;
``docs/spaceex.md``). The model, a :class:`SpaceExImport`, stops a run that reaches an
invariant's boundary, or a location where time cannot pass, with :class:`BlockedError`.

Variables that no location gives a flow and no transition resets are **inputs**; those bounded
only by invariants (nondeterministic in SpaceEx) become parameters, by default the centre of
their bounds (``--set`` chooses another value). A variable named ``t`` is an ordinary state
(``t_``: ``t`` is hybridrill's time); the constants are parameters.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import sympy as sp

from ..automaton import HybridAutomaton
from ..errors import ModelError, ModelFileError, SimulationStopped, SolverError
from ..model import Model
from ..options import SimulationOptions
from ..reading import MAX_MODEL_BYTES, read_limited
from ..result import Result
from .spaceex import Document, read_document
from .spaceex_automaton import ALWAYS, BLOCKED, NetworkAutomaton, identifiers, roles
from .spaceex_cfg import read_config
from .spaceex_initial import (
    CONDITION_TOL,
    POINTS,
    Point,
    initial_location,
    input_bounds,
    read_initial_set,
)
from .spaceex_network import instantiate, product

__all__ = [
    "BLOCKED",
    "CONDITION_TOL",
    "POINTS",
    "BlockedError",
    "SpaceExImport",
    "load_spaceex",
    "loads_spaceex",
]


class BlockedError(SimulationStopped):
    """The run reached the boundary of a location's invariant where no transition is enabled:
    under SpaceEx's semantics it can go no further."""

    status = "blocked"


@dataclass(frozen=True)
class SpaceExImport(Model):
    """A model read from a SpaceEx file: a :class:`~hybridrill.model.Model` whose runs stop
    with :class:`BlockedError` where they reach an invariant's boundary.

    Attributes
    ----------
    boundaries : dict of str to str
        ``{edge label: "location 'NAME' (BOUND)"}`` of the edges into :data:`BLOCKED`.
    urgent : tuple of str
        The modes where time cannot pass (a location whose flow is ``false``): a run that
        settles in one ends there.
    inputs : tuple of str
        The parameters that are SpaceEx inputs (variables bounded only by invariants).
    document : Document
        The SpaceEx file as read (the export writes it again).
    system, initially : str
        The configuration's ``system`` and ``initially``.
    """

    boundaries: Mapping[str, str] = dataclasses.field(default_factory=dict)
    urgent: tuple[str, ...] = ()
    inputs: tuple[str, ...] = ()
    document: Document | None = None
    system: str = ""
    initially: str = ""

    def options(self, **overrides: object) -> SimulationOptions:
        """The settings of a run; see :meth:`Model.options`.

        Raises
        ------
        ModelError
            For the time-stepping solver, which takes an edge at the end of the step its guard
            crossed in, past the crossing, where the tolerances of these edges' conditions do
            not reach.
        """
        options = super().options(**overrides)
        if options.solver == "stepping":
            raise ModelError(
                "a SpaceEx model runs with the event-driven solver (events): its "
                "transitions are taken where their guards are crossed, which the stepping "
                "solver overshoots by up to a step",
                ("solver",),
                self.source,
            )
        return options

    def simulate(self, **kwargs: Any) -> Result:
        """Simulate; see :meth:`Model.simulate`. A run that reaches an invariant's boundary
        raises :class:`BlockedError`."""
        try:
            result = super().simulate(**kwargs)
        except SolverError as exc:
            raise self._blocked(exc.result) or exc from None
        blocked = self._blocked(result)  # without invariant checks the run goes on in blocked
        if blocked is not None:
            raise blocked
        return result

    def simulate_many(
        self, parameter_sets: Sequence[Mapping[str, float]], **kwargs: Any
    ) -> list[Result]:
        """Simulate many points; see :meth:`Model.simulate_many`. A blocked run is returned
        with the status ``blocked``."""
        results = super().simulate_many(parameter_sets, **kwargs)
        out = []
        for result in results:
            blocked = self._blocked(result)
            out.append(result if blocked is None else blocked.result)
        return out

    def _blocked(self, result: Result) -> BlockedError | None:
        """The stop of a run that ended in :data:`BLOCKED` or an urgent mode, else ``None``;
        its time is the entry there (a run without invariant checks goes on in it, frozen)."""
        if not len(result.trace):
            return None
        stopped = result.trace[len(result.trace) - 1].t_start
        at = f"t = {stopped:.12g}"
        if result.final_mode in self.urgent:
            message = (
                f"the run entered location {result.final_mode!r} at {at}, where time cannot "
                "pass (its flow is false) and no transition is enabled; it ends there"
            )
        elif result.final_mode == BLOCKED and len(result.trace) > 1:
            edge = result.trace[len(result.trace) - 2].edge
            where = self.boundaries.get(edge or "", "an invariant")
            message = (
                f"the run reached the boundary of the invariant of {where} at {at}, where no "
                "transition is enabled (SpaceEx semantics: a run cannot leave an invariant); "
                "the run is kept up to there"
            )
        else:
            return None
        return BlockedError(
            message,
            dataclasses.replace(result, status="blocked", message=message, t_final=stopped),
        )


def loads_spaceex(
    xml: str,
    cfg: str,
    *,
    source: str = "<string>",
    cfg_source: str = "<string>",
    point: str = "centre",
) -> SpaceExImport:
    """Read a SpaceEx model from the texts of its XML and configuration; see
    :func:`load_spaceex`."""
    rule = Point(point)
    config = read_config(cfg, cfg_source)
    document: Document = read_document(xml, source)
    if config.system is None:
        raise ModelFileError(
            "no system: the configuration needs system = NAME", ("system",), cfg_source
        )
    instances, numbered = instantiate(document, config.system)
    states, inputs, constants = roles(instances)
    constants = [c for c in constants if c not in numbered]
    every = [*states, *inputs, *constants, *numbered]
    initial = read_initial_set(config, instances, set(every))
    table = identifiers(every, {ALWAYS})
    parameters: dict[str, float] = {}
    for name in constants:
        low, high = initial.bounds.get(name, [None, None])
        if low is None or low != high:
            raise ModelFileError(
                f"constant {name!r} has no value: bind it to a number in the XML or give "
                f"{name} == VALUE in initially",
                ("initially",),
                cfg_source,
            )
        parameters[table[name]] = float(low)
    for name, value in numbered.items():
        parameters[table[name]] = value
    known = {sp.Symbol(n): parameters[table[n]] for n in [*constants, *numbered]}
    for name in inputs:
        bounds = input_bounds(name, instances, initial, known)
        parameters[table[name]] = Point("centre").pick(*bounds)
    values = {name: rule.pick(*initial.interval(name)) for name in states}
    initial_state = {table[n]: v for n, v in values.items()}
    at = {sp.Symbol(n): v for n, v in values.items()}
    at.update({sp.Symbol(n): parameters[table[n]] for n in every if table[n] in parameters})
    vector = [initial_location(instance, initial, at, cfg_source) for instance in instances]
    try:
        vectors, transitions = product(instances, tuple(vector))
        builder = NetworkAutomaton(
            instances, vectors, transitions, table, [table[s] for s in states], parameters, source
        )
        automaton = HybridAutomaton(
            [table[s] for s in states],
            builder.modes,
            builder.edges,
            parameters=builder.parameters,
            initial_mode=builder.names[tuple(vector)],
            initial_state=initial_state,
            name=config.system,
        )
    except ModelError as exc:
        raise exc.located(file=source) from None
    return SpaceExImport(
        name=config.system,
        automaton=automaton,
        t_end=config.time_horizon,
        source=source,
        boundaries=builder.boundaries,
        urgent=tuple(builder.urgent),
        document=document,
        system=config.system,
        initially=config.initially or "",
        inputs=tuple(table[n] for n in inputs),
    )


def load_spaceex(
    path: str | os.PathLike, cfg: str | os.PathLike | None, *, point: str = "centre"
) -> SpaceExImport:
    """Read a SpaceEx model: the XML file and its configuration.

    Parameters
    ----------
    path : str or path-like
        The SpaceEx XML file.
    cfg : str or path-like
        The configuration file (``.cfg``): ``system``, ``initially`` and ``time-horizon``.
    point : str, optional
        Which point of the initial set to start from: ``centre`` (default), ``corner:K``
        (bit ``i`` of ``K`` picks the high bound of the ``i``-th variable with two bounds) or
        ``random:SEED``.

    Returns
    -------
    SpaceExImport

    Raises
    ------
    ModelFileError
        If a file cannot be read, or does not follow the language; the message names the
        file, the element or key, and what was expected. Without ``cfg`` the error says that
        the configuration is needed and what it gives.
    """
    name = os.fspath(path)
    if cfg is None:
        raise ModelFileError(
            "a SpaceEx model needs its configuration file: --cfg MODEL.cfg (Python: "
            "load_model(path, cfg=...)), which gives the system, the initial location and set "
            "(initially) and the time horizon",
            (),
            name,
        )
    cfg_name = os.fspath(cfg)
    texts = []
    for file, what in ((name, "the SpaceEx file"), (cfg_name, "the SpaceEx configuration")):
        raw = read_limited(file, MAX_MODEL_BYTES, what)
        try:
            texts.append(raw.decode("utf-8"))
        except UnicodeDecodeError:
            texts.append(raw.decode("latin-1"))  # the files SpaceEx writes say iso-8859-1
    return loads_spaceex(texts[0], texts[1], source=name, cfg_source=cfg_name, point=point)
