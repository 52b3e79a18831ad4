"""Signals of a run: states and algebraic outputs sampled at any times.

A state comes from the run's dense trajectory; an output (``bit.T_b``, ``pid.torque``) is
evaluated from the state with the output expressions (as written) of the mode each component
is in at each time, by the model's kernels, in the order of the port graph.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from .result import Result

__all__ = ["signals", "evaluate", "resolve"]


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
    vectors = result.trace.vectors_at(times)
    return _evaluate(result.automaton, result.parameters, names, times, states, vectors, aliases)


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
    return _evaluate(automaton, parameters, names, times, states, table, aliases)


def _evaluate(automaton, parameters, names, times, states, vectors, aliases):
    """:func:`evaluate` with the mode vector of each time (rows of ``vectors``)."""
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
                np.ascontiguousarray(vectors, dtype=np.int64),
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
