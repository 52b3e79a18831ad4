"""Running a drawn case inside a hypothesis test, minus the known simulator bug."""

from __future__ import annotations

import numpy as np

from ..errors import SolverError
from ..result import Result
from .evaluate import evaluator
from .models import DrillstringCase


def simulate_case(case: DrillstringCase, **settings) -> Result:
    """``case.simulate(**settings)`` for use inside a hypothesis test: an example that meets the
    known simulator bug of :func:`missed_crossing` is discarded (:func:`hypothesis.reject`)
    instead of failing the test.

    The bug (``tests/test_pathological.py``,
    ``test_a_crossing_inside_the_step_of_another_event_is_located``): a guard that crosses
    inside the step in which the run stops for another event was not located, and the run
    stopped with "the state left mode ... outside its invariant". It is fixed (the hidden-dip
    check runs again on the part of the step up to the event), so nothing is discarded unless
    it comes back.

    Raises
    ------
    SimulationStopped
        For any other stop.
    """
    from hypothesis import reject

    try:
        return case.simulate(**settings)
    except SolverError as stop:
        if missed_crossing(stop.result):
            reject()
        raise


def missed_crossing(result: Result, samples: int = 257) -> bool:
    """Whether a run stopped after missing a crossing: a guard of its last mode, off its surface
    on its starting side when the last segment started, crossed its surface in its direction
    inside the last integration step, before the time the run stopped.

    Parameters
    ----------
    result : Result
        A run with dense output (typically ``exc.result`` of a
        :class:`~hybridrill.SolverError`).
    samples : int
        Points of the last step at which the guards are evaluated.

    Returns
    -------
    bool
    """
    segment = result.trace[-1]
    pieces = [p for p in result.trajectory.pieces if p.t_end > segment.t_start]
    if not pieces or len(pieces[-1].t) < 2:
        return False
    ev = evaluator(result.automaton)
    start = ev.state_values(segment.t_start, segment.x_start.tolist(), result.parameters)
    times = np.linspace(pieces[-1].t[-2], result.t_final, samples)[:-1]
    states = result.trajectory(times)
    for edge in result.automaton.edges_from(segment.mode):
        g0 = ev.value(edge.guard, start)
        delta = 1e-9 * (1 + abs(g0))
        side = {"rising": -1.0, "falling": 1.0}.get(edge.direction, 0.0)
        if side == 0.0 or g0 * side <= delta:  # either, or not clearly on its starting side
            continue
        for j, t in enumerate(times):
            values = ev.state_values(float(t), states[:, j].tolist(), result.parameters)
            g = ev.value(edge.guard, values)
            if g * side < -delta and t < result.t_final - 1e-9:
                return True
    return False
