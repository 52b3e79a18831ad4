"""The metrics measured where the run is (hybridrill.engine.measure), against references
written here: the signals sampled on a fine grid (with the left limits at events), the stuck
phases of the trace, the return map from the trace's visits, and the previous definition (a
grid of 20,001 samples and the steps); and the compiled batches against single runs.

What is the truth: the supremum, infimum and time average of the run's signal (its dense
output, an output evaluated from it) over the window. The meter finds the extremes by search
on the interpolants and integrates each step exactly (for a state; to the rule's order for an
output), so a grid of spacing ``dt`` differs from it by at most ``max|f''| dt**2 / 8`` at an
extreme (a parabola's peak between two samples) and ``max|f''| dt**2 / 12`` in the mean (the
trapezoid rule), with ``f''`` estimated from the grid itself; a coarser grid that misses the left
limit at an event by up to ``dt`` also by ``max|f'| dt`` at an extreme and ``|jump| dt / 2`` per
event in the integral.
"""

import numpy as np
import pytest
from conftest import EXAMPLES

from hybridrill import load_model
from hybridrill.analysis import component_phases, measure_points, model_metrics, trace_statistics
from hybridrill.analysis.meter import measure_run, meter_spec
from hybridrill.analysis.metrics import _choice
from hybridrill.paper import CASES, load_paper_model
from hybridrill.signals import signals

NAVARRO = EXAMPLES / "navarro2004.toml"
FINE = 1e-3
"""The spacing of the reference grid (s): 20 times finer than the previous definition's."""


@pytest.fixture(scope="module")
def navarro():
    return load_model(NAVARRO)


def _events(result, t0, t1):
    times = result.trace.transition_times
    return np.unique(times[(times > t0) & (times <= t1)])


def reference(result, name, window, aliases, dt):
    """The signal on a grid of spacing ``dt`` over the window, with the steps, the events and
    the left limit at each event: ``(times, values, grid values, events)``."""
    t0, t1 = window
    grid = np.linspace(t0, t1, int(round((t1 - t0) / dt)) + 1)
    events = _events(result, t0, t1)
    steps = result.t[(result.t >= t0) & (result.t <= t1)]
    left = events - 1e-10 * np.maximum(1.0, np.abs(events))
    times = np.union1d(np.union1d(grid, steps), np.union1d(events, left))
    values = signals(result, [name], times, aliases)[name]
    on_grid = signals(result, [name], grid, aliases)[name]
    return times, values, on_grid, events


def curvature(grid_values, dt, t0, events):
    """``max|f''|`` and ``max|f'|`` from the uniform grid, leaving out the samples next to an
    event (a jump or a kink there)."""
    n = len(grid_values)
    near = np.zeros(n, dtype=bool)
    for te in events:
        k = int((te - t0) / dt)
        near[max(k - 2, 0) : k + 4] = True
    second = np.abs(np.diff(grid_values, 2)) / dt**2
    first = np.abs(np.diff(grid_values)) / dt
    keep2 = ~(near[:-2] | near[1:-1] | near[2:])
    keep1 = ~(near[:-1] | near[1:])
    return float(second[keep2].max(initial=0.0)), float(first[keep1].max(initial=0.0))


def check_against_fine_grid(model, result, metrics):
    """The meter's supremum, infimum and mean of every signal of the metrics against the fine
    reference, within its sampling error; the metrics made of them."""
    window = tuple(metrics["window"])
    span = window[1] - window[0]
    choice = _choice(model)
    measured = {}
    for name in choice.names:
        spec = meter_spec(result.automaton, "bit", ("stick",), [name], [True], model.outputs)
        high, low, integral = measure_run(result, spec, window).values[-3:].tolist()
        times, values, grid, events = reference(result, name, window, model.outputs, FINE)
        c2, _ = curvature(grid, FINE, window[0], events)
        scale = max(1.0, float(np.abs(values).max()))
        peak = c2 * FINE**2 / 8 + 1e-11 * scale
        # the supremum is at least every sample, and within the bound of the largest
        assert values.max() - 1e-11 * scale <= high <= values.max() + peak, name
        assert values.min() - peak <= low <= values.min() + 1e-11 * scale, name
        mean = float(np.trapezoid(values, times) / span)
        assert integral / span == pytest.approx(mean, abs=c2 * FINE**2 / 12 + 1e-11 * scale)
        measured[name] = (high, low, integral / span)
    high, low, mean = measured[choice.speed]
    assert (metrics["bit_speed_max"], metrics["bit_speed_min"]) == (high, low)
    assert metrics["bit_speed_mean"] == pytest.approx(mean, rel=1e-14)
    if mean == 0:
        assert metrics["severity"] is None
    else:
        assert metrics["severity"] == pytest.approx((high - low) / (2 * mean), rel=1e-13)
    for key, name in choice.torques.items():
        top, bottom, average = measured[name]
        assert metrics[f"torque_fluctuation_{key}"] == pytest.approx(
            (top - bottom) / abs(average), rel=1e-13
        )


def check_trace_metrics(result, metrics, window):
    """The stuck phases against the trace's statistics (rounding only: a two-pass standard
    deviation there, Welford's update here; an overlap summed per visit, not per phase)."""
    stats = trace_statistics(component_phases(result.trace, "bit", ("stick",)), window)
    assert metrics["stick_fraction"] == pytest.approx(
        stats["fraction_in_mode"].get("stick", 0.0), rel=1e-12, abs=1e-15
    )
    assert metrics["n_stick_phases"] == len(stats["stick_onsets"])
    if stats["period"] is None:
        assert metrics["period"] is None and metrics["period_cv"] is None
    else:
        assert metrics["period"] == pytest.approx(stats["period"]["mean"], rel=1e-12)
        assert metrics["period_cv"] == pytest.approx(stats["period"]["cv"], rel=1e-8, abs=1e-14)
    onsets = stats["stick_onsets"]
    if len(onsets) < 2:
        assert metrics["return_map"] is None
        return
    trace = result.trace  # the state after the events of each onset, from the trace's visits
    first = np.searchsorted(trace.event_times, onsets, side="right").tolist()
    keep = [i for i, s in enumerate(result.states) if not s.endswith("phi")]
    points = np.array([trace[k].x_start for k in first])[:, keep]
    change = np.linalg.norm(points[-1] - points[-2]) / np.linalg.norm(points, axis=1).max()
    assert metrics["return_map"]["n_points"] == len(points)
    assert metrics["return_map"]["last_change"] == pytest.approx(change, rel=1e-9, abs=1e-15)


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_the_papers_cases_against_a_fine_grid_and_the_trace(case):
    model = load_paper_model(case.model)
    result = model.simulate(parameters=dict(case.parameters))
    metrics = model_metrics(model, result, (50.0, 100.0))
    check_against_fine_grid(model, result, metrics)
    check_trace_metrics(result, metrics, (50.0, 100.0))
    assert (metrics["classification"] == "stick_slip") == case.stick_slip


def test_random_runs_against_a_fine_grid_the_trace_and_the_previous_grid(navarro):
    rng = np.random.default_rng(15)
    for _ in range(6):
        point = {
            "Omega": float(rng.uniform(3.0, 20.0)),
            "Wob0": float(rng.uniform(0.1, 2.0)),
            "Kw": float(rng.choice([0.0, rng.uniform(0.0, 0.2)])),
            "ka": float(rng.choice([0.0, rng.uniform(0.0, 0.02)])),
            "ca": float(rng.choice([0.0, rng.uniform(0.0, 0.1)])),
        }
        t0 = float(rng.uniform(5.0, 30.0))
        window = (t0, t0 + float(rng.uniform(5.0, 10.0)))
        result = navarro.simulate(parameters=point, t_end=40.0)
        metrics = model_metrics(navarro, result, window)
        check_against_fine_grid(navarro, result, metrics)
        check_trace_metrics(result, metrics, window)
        # the previous definition: 20,001 samples and the steps, trapezoid means
        coarse = np.union1d(
            np.linspace(*window, 20001), result.t[(result.t >= window[0]) & (result.t <= window[1])]
        )
        values = signals(result, ["omega_b"], coarse, navarro.outputs)["omega_b"]
        gap = float(np.diff(coarse).max())
        times, fine, grid, events = reference(result, "omega_b", window, navarro.outputs, FINE)
        c2, c1 = curvature(grid, FINE, window[0], events)
        jumps = np.abs(
            signals(result, ["omega_b"], events, navarro.outputs)["omega_b"]
            - signals(result, ["omega_b"], events - 1e-10 * events, navarro.outputs)["omega_b"]
        ).sum()
        scale = max(1.0, float(np.abs(fine).max()))
        assert 0 <= metrics["bit_speed_max"] - values.max() <= c1 * gap + 1e-11 * scale
        span = window[1] - window[0]
        old_mean = np.trapezoid(values, coarse) / span
        bound = (jumps * gap / 2 + c2 * gap**2 * span / 12) / span + c1 * gap**2 / span
        assert abs(metrics["bit_speed_mean"] - old_mean) <= bound + 1e-11 * scale


def test_batches_give_the_metrics_of_single_runs_in_any_order(navarro):
    points = [{"Omega": 16.0}, {"Omega": 17.0}, {"Omega": 8.0, "Wob0": 0.3}, {"Kw": 0.1}]
    batch, runs = measure_points(navarro, points, t_end=60.0)
    single = [model_metrics(navarro, navarro.simulate(parameters=p, t_end=60.0)) for p in points]
    assert batch == single  # every number, exactly
    assert runs.completed.all() and (runs.t_final == 60.0).all()
    alone, _ = measure_points(navarro, points[2:3], t_end=60.0)
    assert alone[0] == batch[2]  # a point after others: nothing of them is left


def test_a_long_run_measured_in_chunks_as_in_one(navarro):
    # 300 s take some 2,500 steps: the loop hands its records over in chunks of 1,024 points
    batch, runs = measure_points(navarro, [{"Omega": 10.0, "Wob0": 0.8}], t_end=300.0)
    assert runs.n_steps[0] > 2048
    result = navarro.simulate(parameters={"Omega": 10.0, "Wob0": 0.8}, t_end=300.0)
    assert batch[0] == model_metrics(navarro, result)


def test_a_run_that_stops_is_left_to_a_single_run():
    model = load_model(EXAMPLES / "navarro2004_harmonic.toml")
    points = [{"Tsb": 0.1}, {"Tsb": 2.0}]
    batch, runs = measure_points(model, points, t_end=30.0)
    assert batch[0] is None and not runs.completed[0]
    assert batch[1] == model_metrics(model, model.simulate(parameters=points[1], t_end=30.0))
