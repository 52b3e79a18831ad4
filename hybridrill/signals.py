"""Signals of a run: states and algebraic outputs sampled at any times.

A state comes from the run's dense trajectory; an output (``bit.T_b``, ``pid.torque``) is
evaluated from the state with the output expressions (as written) of the mode each component
is in at each time, by the model's kernels, in the order of the port graph.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from .result import Result

__all__ = ["signals", "stored_signals", "stored_rows", "evaluate", "resolve"]

CHUNK = 2048
"""Times evaluated at once by :func:`stored_signals` (its memory is bounded by this)."""


def resolve(automaton, name: str, aliases: Mapping[str, str] | None = None) -> str:
    """The state or output of ``automaton`` (or of a result's) that ``name``, possibly an
    alias, refers to.

    Raises
    ------
    KeyError
        If ``name`` is neither an alias, a state nor an output.
    """
    automaton = getattr(automaton, "automaton", automaton)
    target = (aliases or {}).get(name, name)
    if target in automaton.states or target in automaton.output_names:
        return target
    known = [*(aliases or {}), *automaton.states, *automaton.output_names]
    raise KeyError(f"unknown signal {name!r}; known: {', '.join(known)}")


def signals(
    result: Result,
    names: Sequence[str],
    times: np.ndarray,
    aliases: Mapping[str, str] | None = None,
) -> dict[str, np.ndarray]:
    """Sample states and outputs of a run.

    Parameters
    ----------
    result : Result
        A run that kept its dense output.
    names : sequence of str
        States, outputs, or aliases of them.
    times : numpy.ndarray
        Times within the run (right-continuous at events: the value after a reset).
    aliases : mapping, optional
        Alias -> state or output (a model's ``[outputs]``).

    Returns
    -------
    dict of str to numpy.ndarray
        One array per name, in the order given.
    """
    times = np.asarray(times, dtype=float)
    states = result.trajectory(times) if times.size else np.empty((len(result.states), 0))
    states = states.reshape(len(result.states), -1)

    def vectors():  # the modes, only for outputs
        return result.trace.vectors_at(times)

    return _evaluate(result.automaton, result.parameters, names, times, states, vectors, aliases)


def stored_rows(result: Result, window: tuple[float, float] | None = None) -> np.ndarray:
    """The indices of the points a run stored (``result.trajectory.times``, ``.points``),
    those in ``[T0, T1]`` if a window is given."""
    times = result.trajectory.times
    if window is None:
        return np.arange(len(times))
    return np.flatnonzero((times >= window[0]) & (times <= window[1]))


def stored_signals(
    result: Result,
    names: Sequence[str],
    window: tuple[float, float] | None = None,
    aliases: Mapping[str, str] | None = None,
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """States and outputs of a run at the points it stored (the solver's steps), without dense
    output: what a run of the time-stepping solver, or one with ``dense=False``, can give.

    Parameters
    ----------
    result : Result
    names : sequence of str
        States, outputs, or aliases of them.
    window : (float, float), optional
        Only the points in ``[T0, T1]``.
    aliases : mapping, optional

    Returns
    -------
    times : numpy.ndarray
        The stored times, in order (an event time appears twice: before and after it).
    values : dict of str to numpy.ndarray
        One array per name, in the order given.
    """
    trajectory = result.trajectory
    times = trajectory.times
    rows = stored_rows(result, window)
    # at an event time the second point is after the event, in the modes entered there
    second = np.append(False, times[rows][1:] == times[rows][:-1])
    parts: dict[str, list[np.ndarray]] = {name: [] for name in names}
    for start in range(0, len(rows), CHUNK):
        chunk = rows[start : start + CHUNK]
        t = times[chunk]
        after = second[start : start + CHUNK]

        def vectors(t=t, after=after):  # the modes, only for outputs
            return result.trace.vectors_at(np.where(after, t, np.nextafter(t, -np.inf)))

        states = trajectory.points[chunk].T  # (a view: _evaluate wants it time-major again)
        values = _evaluate(result.automaton, result.parameters, names, t, states, vectors, aliases)
        for name in names:
            parts[name].append(values[name])
    empty = np.empty(0)
    return times[rows], {n: np.concatenate(v) if v else empty for n, v in parts.items()}


def evaluate(
    automaton,
    parameters: Mapping[str, float],
    names: Sequence[str],
    times: np.ndarray,
    states: np.ndarray,
    modes: Sequence,
    aliases: Mapping[str, str] | None = None,
) -> dict[str, np.ndarray]:
    """Signals at given times from the states and modes there.

    Parameters
    ----------
    automaton : Automaton
    parameters : mapping
        The parameter values of the run.
    names : sequence of str
        States, outputs, or aliases of them.
    times : numpy.ndarray
    states : numpy.ndarray
        The states at ``times``, shape ``(n_states, len(times))``.
    modes : sequence
        The mode (key) at each time (its outputs are used there).
    """
    from .engine.layout import layout_of

    layout = layout_of(automaton)
    vectors: dict = {}
    rows = []
    for mode in modes:
        if mode not in vectors:
            vectors[mode] = layout.mode_vector(mode)
        rows.append(vectors[mode])
    table = np.array(rows, dtype=np.int64).reshape(len(rows), len(layout.names))
    return _evaluate(automaton, parameters, names, times, states, lambda: table, aliases)


def _evaluate(automaton, parameters, names, times, states, vectors, aliases):
    """:func:`evaluate` with the mode vector of each time (the rows of ``vectors()``, asked
    for only if an output is wanted: states need no modes)."""
    targets = {name: resolve(automaton, name, aliases) for name in names}
    wanted = [t for t in dict.fromkeys(targets.values()) if t in automaton.output_names]
    values: dict[str, np.ndarray] = {}
    if wanted:
        from .engine.layout import layout_of
        from .engine.model import sample
        from .engine.state import model

        layout = layout_of(automaton)
        mo, _ = model(layout, layout.parameters(parameters))
        out = np.empty((len(times), max(layout.n_y, 1)))
        if len(times):
            sample(
                mo,
                np.ascontiguousarray(times, dtype=float),
                np.ascontiguousarray(states.T),
                np.ascontiguousarray(vectors(), dtype=np.int64),
                out,
            )
        columns = {name: k for k, name in enumerate(automaton.output_names)}
        values = {w: out[:, columns[w]] for w in wanted}
    return {
        name: states[automaton.states.index(target)]
        if target in automaton.states
        else values[target]
        for name, target in targets.items()
    }
