"""Simulation settings: :class:`SimulationOptions`."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any

from .errors import ModelError

__all__ = [
    "BACKENDS",
    "COMPILED_METHODS",
    "MAX_GUARD_TOL",
    "MAX_STEPS",
    "options_of",
    "UNBOUNDED",
    "METHODS",
    "SimulationOptions",
    "check_span",
    "with_settings",
]

METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")
"""The integration methods of :func:`scipy.integrate.solve_ivp`."""

BACKENDS = ("scipy", "compiled")
"""The segment integrators: scipy's solvers, or the compiled one (:mod:`hybridrill.engine`);
the event rules are the same compiled code for both."""

COMPILED_METHODS = ("RK45", "DOP853")
"""The methods of the compiled backend."""
MAX_STEPS = 10**9
"""The most steps a run's span may need at its smallest allowed step: ``(t_end - t_start) /
max_step`` (the event-driven solver) or ``/ dt`` (the time-stepping one). A run beyond it
would not end in a lifetime (and would fill memory first): refused before it starts."""
MAX_GUARD_TOL = 0.01
"""The largest ``guard_tol``: a guard is on its surface within ``guard_tol`` of its size, so
that one beyond it would hold every guard on its surface at once."""
UNBOUNDED = ("max_step", "max_wall_s", "max_record_mb")
"""The settings that may be ``inf`` (no bound)."""
SOLVERS = ("events", "stepping")
"""The solvers: the event-driven loop, or the time-stepping one (``SimulationOptions.solver``)."""


@dataclass(frozen=True)
class SimulationOptions:
    """Settings of a simulation.

    Attributes
    ----------
    rtol, atol : float
        Relative and absolute tolerances of the integrator.
    method : str
        A :func:`scipy.integrate.solve_ivp` method (default ``"DOP853"``, the most efficient
        at the tight tolerances event location needs).
    max_step : float
        Largest step the integrator may take.
    max_events : int
        Largest number of discrete events (edges and surface crossings) in a run.
    max_event_rate : float
        Largest number of events of one component per unit of simulated time, measured over
        its last ``rate_window`` events. A run beyond it is stopped as Zeno.
    rate_window : int
        Number of recent events of a component the rate is measured over.
    max_cascade : int
        Largest number of edges taken at one instant.
    guard_tol : float
        Relative zero tolerance of guards and surfaces: a function ``g`` whose terms have total
        size ``m`` is on its surface when ``|g| <= guard_tol * (1 + m)``; at most
        :data:`MAX_GUARD_TOL`.
    dense : bool
        Keep the dense output (the trajectory callable at any time). Without it the result
        keeps the solver's steps, the mode trace and the final state.
    check_invariants : bool
        Check each mode's invariant when it is entered and left.
    backend : {"compiled", "scipy"}
        What integrates the segments between events: the compiled integrator, which runs a
        whole run in one call of the compiled event loop (methods RK45 and DOP853: scipy's
        steps, step for step), or scipy's solver objects (every method), driven step by step
        from Python. The event rules are the same compiled code for both
        (:mod:`hybridrill.engine.rules`). Default: the environment variable
        ``HYBRIDRILL_BACKEND`` if set, else ``"compiled"`` for RK45 and DOP853 and
        ``"scipy"`` for the other methods.
    solver : {"events", "stepping"}
        ``"events"`` (the default): the event-driven loop, every event located in time.
        ``"stepping"``: the time-stepping solver (:mod:`hybridrill.engine.stepping`): fixed
        steps of size ``dt`` of the classical Runge-Kutta method, each edge taken at the end
        of the step in which its guard crossed, by the same rules; for models with many
        switching components (a field string of a thousand cells). It runs compiled whatever
        ``backend`` says, ignores ``method``, ``rtol``, ``atol`` and ``max_step``, keeps no
        dense output and checks invariants only at entries.
    dt : float
        The step of the time-stepping solver (s); required with ``solver="stepping"``.
    max_wall_s : float
        The wall-clock budget of the run in seconds, compilation not counted (default
        ``inf``: none). Checked between the calls of the compiled loop (every
        :data:`~hybridrill.engine.state.CHUNK` steps or so) and between the steps of scipy's
        solvers; a run beyond it stops with a :class:`~hybridrill.errors.TimeLimitError`
        (status ``"timeout"``) that carries the partial result (``sweep --point-timeout``).
    max_record_mb : float
        The memory budget of what the run records (step points, dense output, transitions),
        in MiB (default 2048; ``inf``: none). Checked where ``max_wall_s`` is; a run beyond it
        (``t_end = 1e300`` with ``max_step = inf``) stops with a
        :class:`~hybridrill.errors.RecordLimitError` (status ``"memory"``) that carries the
        partial result.
    """

    rtol: float = 1e-8
    atol: float = 1e-10
    method: str = "DOP853"
    max_step: float = math.inf
    max_events: int = 1_000_000
    max_event_rate: float = 1e4
    rate_window: int = 50
    max_cascade: int = 100
    guard_tol: float = 1e-10
    dense: bool = True
    check_invariants: bool = True
    backend: str = field(default_factory=lambda: os.environ.get("HYBRIDRILL_BACKEND", ""))
    solver: str = "events"
    dt: float = 0.0
    max_wall_s: float = math.inf
    max_record_mb: float = 2048.0
    _chosen: bool = field(default=True, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not self.backend:  # the default: compiled where it can be (again if method changes)
            compiled = self.method in COMPILED_METHODS
            object.__setattr__(self, "backend", "compiled" if compiled else "scipy")
            object.__setattr__(self, "_chosen", False)
        for name in ("rtol", "atol", "max_event_rate", "guard_tol", *UNBOUNDED):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
                raise ModelError(f"expected a positive number, got {value!r}", (name,))
            if name not in UNBOUNDED and not math.isfinite(value):
                raise ModelError(f"expected a finite number, got {value!r}", (name,))
        if self.guard_tol > MAX_GUARD_TOL:  # beyond it every guard would be on its surface
            raise ModelError(
                f"expected a relative tolerance of at most {MAX_GUARD_TOL:g}, got "
                f"{self.guard_tol!r} (the default is 1e-10)",
                ("guard_tol",),
            )
        for name in ("max_events", "rate_window", "max_cascade"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ModelError(f"expected a positive integer, got {value!r}", (name,))
        if self.method not in METHODS:
            raise ModelError(
                f"unknown method {self.method!r}; expected one of: {', '.join(METHODS)}",
                ("method",),
            )
        if self.backend not in BACKENDS:
            raise ModelError(
                f"unknown backend {self.backend!r}; expected one of: {', '.join(BACKENDS)}",
                ("backend",),
            )
        if self.backend == "compiled" and self.method not in COMPILED_METHODS:
            raise ModelError(
                f"the compiled backend integrates with {' or '.join(COMPILED_METHODS)}, "
                f"not {self.method!r}",
                ("method",),
            )
        if self.solver not in SOLVERS:
            raise ModelError(
                f"unknown solver {self.solver!r}; expected one of: {', '.join(SOLVERS)}",
                ("solver",),
            )
        if isinstance(self.dt, bool) or not isinstance(self.dt, (int, float)):
            raise ModelError(f"expected a number, got {self.dt!r}", ("dt",))
        if not (math.isfinite(self.dt) and self.dt >= 0):
            raise ModelError(f"expected a finite step, 0 or more; got {self.dt!r}", ("dt",))
        if self.solver == "stepping" and not self.dt > 0:
            raise ModelError(
                "the time-stepping solver needs its step: dt > 0 (--step on the command line; "
                "for a string of cells about sqrt(J/k) of its stiffest cell: "
                "hybridrill.components.field.stable_step)",
                ("dt",),
            )
        for name in ("dense", "check_invariants"):
            if not isinstance(getattr(self, name), bool):
                raise ModelError(f"expected true or false, got {getattr(self, name)!r}", (name,))

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """The names of the settings."""
        return tuple(f.name for f in fields(cls) if f.init)


_MADE: dict[tuple, SimulationOptions] = {}


def options_of(values: Mapping[str, Any]) -> SimulationOptions:
    """``SimulationOptions(**values)``: the same (frozen) object for the same values and
    ``HYBRIDRILL_BACKEND``, so that a short run does not pay for the checks again."""
    try:
        key = (
            os.environ.get("HYBRIDRILL_BACKEND", ""),
            *((k, type(v), v) for k, v in sorted(values.items())),
        )
        made = _MADE.get(key)
    except TypeError:  # a value that cannot be a key: checked (and refused) anew
        return SimulationOptions(**values)
    if made is None:
        made = SimulationOptions(**values)
        if len(_MADE) < 256:
            _MADE[key] = made
    return made


def with_settings(
    options: SimulationOptions | None, settings: Mapping[str, object]
) -> SimulationOptions:
    """``options`` (default: the defaults) with individual ``settings`` changed."""
    if options is None:
        options = SimulationOptions()
    if not settings:
        return options
    unknown = sorted(set(settings) - set(SimulationOptions.names()))
    if unknown:
        raise ModelError(
            f"unknown setting(s) {', '.join(unknown)}; "
            f"expected: {', '.join(SimulationOptions.names())}"
        )
    values = {f: getattr(options, f) for f in SimulationOptions.names()}
    if not options._chosen:
        values["backend"] = ""
    values.update(settings)
    return SimulationOptions(**values)


def check_span(options: SimulationOptions, t_start: float, t_end: float) -> None:
    """Refuse a run whose span needs more than :data:`MAX_STEPS` steps of the smallest step
    ``options`` allow (``max_step``, or ``dt`` of the time-stepping solver).

    Parameters
    ----------
    options : SimulationOptions
    t_start, t_end : float
        The span, finite, ``t_start < t_end``.

    Raises
    ------
    ModelError
        At the key of the step setting (``max_step`` or ``dt``), naming the span and the limit.
    """
    name = "dt" if options.solver == "stepping" else "max_step"
    step = getattr(options, name)
    steps = (t_end - t_start) / step
    if steps > MAX_STEPS:
        raise ModelError(
            f"a span of {t_end - t_start:g} s (t_start {t_start:g} to t_end {t_end:g}) over "
            f"{name} = {step:g} s is {steps:.3g} steps, more than {MAX_STEPS:.0e} "
            f"(hybridrill.options.MAX_STEPS); take a shorter span or a larger {name}",
            (name,),
        )
