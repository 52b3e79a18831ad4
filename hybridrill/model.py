"""A model: an automaton together with its name and simulation settings."""

from __future__ import annotations

import contextlib
import warnings
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, cast

from .automaton import Automaton, HybridAutomaton
from .components.field import StringLayout
from .errors import ExpressionError, ModelError
from .graph import PortGraph
from .result import Result
from .simulate import SimulationOptions, simulate, simulate_many

__all__ = ["Analysis", "Model"]


@dataclass(frozen=True)
class Analysis:
    """What a model's ``[analysis]`` table says its stick-slip metrics measure.

    Attributes
    ----------
    component : str or None
        The component whose modes :attr:`stick_modes` are (``"main"`` for a raw automaton).
    stick_modes : tuple of str or None
        The component's stuck modes; ``()``: the model has none (no stick-slip metrics);
        ``None``: the default (a Karnopp ``bit``'s ``stick``, a raw automaton's ``stick``).
    speed : str or None
        The speed signal of the metrics (a state, an output or an alias); ``None``: the
        default (:func:`hybridrill.analysis.model_metrics`).
    """

    component: str | None = None
    stick_modes: tuple[str, ...] | None = None
    speed: str | None = None


@dataclass(frozen=True)
class Model:
    """What a model file holds: an automaton, its name and its simulation settings.

    Attributes
    ----------
    name : str
    automaton : Automaton
    t_end : float or None
        The default end time (``[simulation] t_end``).
    t_start : float
    settings : dict
        Default :class:`~hybridrill.SimulationOptions` settings from the file.
    source : str or None
        The file it was read from.
    graph : PortGraph or None
        The port graph, for a model of components.
    outputs : dict of str to str
        Aliases (``[outputs]``): name -> a state or output of the automaton.
    string : StringLayout or None
        Where the cells are, for a model with a ``[string]``
        (:class:`~hybridrill.components.StringLayout`).
    structural : frozenset of str
        The parameters that shape the model (the number of cells, a section's length): a new
        value of one needs a new model (:func:`~hybridrill.load_model` with ``parameters=``);
        :meth:`simulate` refuses them.
    analysis : Analysis
        The ``[analysis]`` table: the stuck modes and the speed the stick-slip metrics use.
    units : dict of str to str
        The ``[units]`` table: the unit of ``t`` and of states, outputs, aliases and parameters
        as the file writes them (``T = "degC"``); :func:`hybridrill.units.signal_units` adds
        the units the library's components declare.
    """

    name: str
    automaton: Automaton
    t_end: float | None = None
    t_start: float = 0.0
    settings: Mapping[str, object] = field(default_factory=dict)
    source: str | None = None
    graph: PortGraph | None = None
    outputs: Mapping[str, str] = field(default_factory=dict)
    string: StringLayout | None = None
    structural: frozenset[str] = frozenset()
    analysis: Analysis = Analysis()
    units: Mapping[str, str] = field(default_factory=dict)

    def summary(self) -> str:
        """One line: the model's size."""
        a = self.automaton
        size = f"{len(a.states)} states, {len(a.parameters)} parameters"
        if self.graph is None:
            # a model without a port graph is the raw form: an explicit automaton
            explicit = cast(HybridAutomaton, a)
            return f"{size}, {len(explicit.modes)} modes, {len(explicit.edges)} edges"
        modes = sum(len(sub.automaton.modes) for sub in self.graph.components.values())
        return (
            f"{len(self.graph.components)} components, {len(self.graph.connections)} "
            f"connections, {size}, {modes} component modes"
        )

    @property
    def parameters(self) -> Mapping[str, float]:
        """The parameters and their default values."""
        return self.automaton.parameters

    def options(self, **overrides: object) -> SimulationOptions:
        """The simulation settings of the file, with ``overrides`` applied."""
        # the settings are checked by SimulationOptions itself (a ModelError for a wrong type)
        values: dict[str, Any] = {
            **self.settings,
            **{k: v for k, v in overrides.items() if v is not None},
        }
        return SimulationOptions(**values)

    def simulate(
        self,
        *,
        parameters: Mapping[str, float] | None = None,
        t_end: float | None = None,
        observe=None,
        progress=None,
        notes: bool = True,
        **settings: object,
    ) -> Result:
        """Simulate the model; see :func:`hybridrill.simulate`.

        Parameters
        ----------
        parameters : mapping, optional
            Parameter values overriding the file's.
        t_end : float, optional
            End time overriding ``[simulation] t_end``.
        observe : callable, optional
            Called with every integration segment (see :func:`hybridrill.simulate`).
        progress : callable, optional
            ``progress(t, wall)`` as the run goes (see :func:`hybridrill.simulate`).
        notes : bool
            Whether to look at the finished run for signs that it does not do what the model
            meant (:func:`hybridrill.analysis.run_notes`: a controller saturated for the whole
            run, a set-point never reached): each is kept in :attr:`Result.notes` and issued
            as a :class:`~hybridrill.analysis.RunWarning`.
        **settings
            Simulation settings overriding the file's (``rtol=1e-10``).
        """
        self._unstructural(parameters)
        with self._in_file():
            result = simulate(
                self.automaton,
                self._t_end(t_end),
                t_start=self.t_start,
                parameters=parameters,
                options=self.options(**settings),
                observe=observe,
                progress=progress,
            )
        if notes:
            from .analysis.notes import RunWarning, run_notes

            result.notes.extend(run_notes(self, result))
            for note in result.notes:
                warnings.warn(note, RunWarning, stacklevel=2)
        return result

    def simulate_many(
        self,
        parameter_sets: Sequence[Mapping[str, float]],
        *,
        t_end: float | None = None,
        **settings: object,
    ) -> list[Result]:
        """Simulate the model for many parameter points, one after the other, the model
        prepared once; see :func:`hybridrill.simulate_many`. To measure many points without
        making their trajectories, :func:`hybridrill.analysis.measure_points` runs them in
        compiled batches.

        Parameters
        ----------
        parameter_sets : sequence of mapping
            Parameter values overriding the file's, one mapping per point.
        t_end : float, optional
            End time overriding ``[simulation] t_end``.
        **settings
            Simulation settings overriding the file's.
        """
        for point in parameter_sets:
            self._unstructural(point)
        with self._in_file():
            return simulate_many(
                self.automaton,
                self._t_end(t_end),
                parameter_sets,
                t_start=self.t_start,
                options=self.options(**settings),
            )

    @contextlib.contextmanager
    def _in_file(self) -> Iterator[None]:
        """Put an expression's error found at run time (one nested too deeply for the symbolic
        work: :func:`~hybridrill.kernels.definition.too_deep`) into the model file, at the
        key of a raw automaton's expression (``automaton.edges[0].guard``)."""
        try:
            yield
        except ExpressionError as exc:
            if exc.file is not None or self.source is None:
                raise
            prefix = ("automaton",) if self.graph is None else ()
            raise exc.located(prefix, self.source) from None

    def _unstructural(self, parameters: Mapping[str, float] | None) -> None:
        """Refuse a new value of a structural parameter: it needs a new model."""
        for name, value in (parameters or {}).items():
            if name in self.structural and value != self.parameters[name]:
                raise ModelError(
                    f"{name} shapes the model (the number or the size of its cells): read the "
                    f"model anew with it, load_model(path, parameters={{{name!r}: {value!r}}}) "
                    "or --set on the command line"
                )

    def _t_end(self, t_end: float | None) -> float:
        t_end = self.t_end if t_end is None else t_end
        if t_end is None:
            raise ModelError(
                "no end time: set t_end in [simulation] or pass one (--t-end)",
                ("simulation", "t_end"),
                self.source,
            )
        return t_end
