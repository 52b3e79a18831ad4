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

__all__ = ["signals", "resolve"]


def resolve(result: Result, name: str, aliases: Mapping[str, str] | None = None) -> str:
    """The state or output that ``name`` (possibly an alias) refers to.

    Raises
    ------
    KeyError
        If ``name`` is neither an alias, a state nor an output.
    """
    automaton = result.automaton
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
    automaton = result.automaton
    times = np.asarray(times, dtype=float)
    targets = {name: resolve(result, name, aliases) for name in names}
    states = result.trajectory(times) if times.size else np.empty((len(automaton.states), 0))
    states = states.reshape(len(automaton.states), -1)
    out: dict[str, np.ndarray] = {}
    wanted = [t for t in targets.values() if t in automaton.output_names]
    values = _outputs(result, wanted, times, states) if wanted else {}
    for name, target in targets.items():
        if target in automaton.states:
            out[name] = states[automaton.states.index(target)]
        else:
            out[name] = values[target]
    return out


def _outputs(result, wanted, times, states) -> dict[str, np.ndarray]:
    automaton = result.automaton
    compiled = compile_automaton(automaton)
    columns = [automaton.output_names.index(w) for w in wanted]
    p = tuple(result.parameters[name] for name in automaton.parameters)
    pieces = result.trajectory.pieces
    starts = np.array([piece.t_start for piece in pieces])
    which = np.clip(np.searchsorted(starts, times, side="right") - 1, 0, None)
    values = np.empty((len(wanted), times.size))
    for index in np.unique(which):
        kernel = compiled.mode(pieces[index].mode).outputs
        for j in np.nonzero(which == index)[0]:
            row = kernel(times[j], states[:, j], p)
            values[:, j] = [row[c] for c in columns]
    return {w: values[i] for i, w in enumerate(wanted)}
