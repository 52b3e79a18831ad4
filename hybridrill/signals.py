"""Signals of a run: states and algebraic outputs sampled at any times.

A state comes from the run's dense trajectory; an output (``bit.T_b``, ``pid.torque``) is
evaluated from the state with the output expressions of the mode active at each time, compiled
once per mode.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from .compile import compile_automaton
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
    trajectory = result.trajectory
    positions = np.arange(times.size)
    groups: dict = {}
    for piece, where in trajectory.locate(times) if trajectory.pieces else ():
        groups.setdefault(trajectory.pieces[piece].mode, []).append(positions[where])
    groups = {mode: np.concatenate(parts) for mode, parts in groups.items()}
    return _evaluate(result.automaton, result.parameters, names, times, states, groups, aliases)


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
        The mode at each time (its outputs are used there).
    """
    where: dict = {}
    for j, mode in enumerate(modes):
        where.setdefault(mode, []).append(j)
    return _evaluate(automaton, parameters, names, times, states, where, aliases)


def _evaluate(automaton, parameters, names, times, states, where, aliases):
    """:func:`evaluate` with the times grouped by mode (``{mode: indices}``)."""
    targets = {name: resolve(automaton, name, aliases) for name in names}
    wanted = [t for t in dict.fromkeys(targets.values()) if t in automaton.output_names]
    values: dict[str, np.ndarray] = {}
    if wanted:
        compiled = compile_automaton(automaton)
        columns = [automaton.output_names.index(w) for w in wanted]
        p = tuple(float(parameters[name]) for name in automaton.parameters)
        table = np.empty((len(wanted), len(times)))
        for mode, indices in where.items():  # all the times of one mode at once
            row = compiled.mode(mode).outputs_array(times[indices], states[:, indices], p)
            for i, c in enumerate(columns):
                table[i, indices] = row[c]
        values = {w: table[i] for i, w in enumerate(wanted)}
    return {
        name: states[automaton.states.index(target)]
        if target in automaton.states
        else values[target]
        for name, target in targets.items()
    }
