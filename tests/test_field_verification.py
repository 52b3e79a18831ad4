"""The field string against the analytic results of Aarsnes & Shor (2018), Section 4, as the
spec restates them (``shared/spec/aarsnes2018-model.md``): the break-off torque of a
quasi-static start-up, the amplitude and period estimates, the trends in ``mu``, ``f_rat`` and
``rpm``, and convergence in the number of cells. The expected values are closed forms of the
geometry (exact integrals, an eigenvalue of the lumped chain), not outputs of the simulator.
"""

import functools

import numpy as np
import pytest
from conftest import EXAMPLES

from hybridrill import load_model
from hybridrill.aarsnes2018 import fundamental_period, minimum_torque_estimate, period_estimate
from hybridrill.analysis import model_metrics
from hybridrill.components import synthetic_geometry

AARSNES = EXAMPLES / "aarsnes2018.toml"
GEOMETRY = synthetic_geometry(2500.0)
TAU_MAX = GEOMETRY.breakoff_torque(0.3)


@functools.cache
def _model(cells: int):
    return load_model(AARSNES, parameters={"cells": cells})


@functools.cache
def _metrics(cells: int, t_end: float = 60.0, window=(30.0, 60.0), **parameters):
    model = _model(cells)
    result = model.simulate(t_end=t_end, parameters=parameters)
    assert result.status == "completed"
    return model_metrics(model, result, window)


def _run(cells=100, **parameters):
    return _metrics(cells, **parameters)


def test_the_breakoff_torque_of_the_synthetic_case():
    """``integral Fc dx`` over the profile: 9,640 N m (the spec's integration)."""
    assert TAU_MAX == pytest.approx(9640.0, abs=1.0)


@pytest.mark.parametrize("solver", ["events", "stepping"])
@pytest.mark.parametrize("mu", [0.2, 0.3])
def test_a_quasi_static_startup_peaks_at_the_breakoff_torque(solver, mu):
    """3 rpm, damping 0.01 1/s: the surface torque climbs to ``integral Fc dx`` before the
    bottom breaks free, within 2%, on both solvers and in proportion to ``mu``."""
    model = _model(100)
    result = model.simulate(
        t_end=60.0, solver=solver, parameters={"rpm": 3.0, "kt": 0.01, "mu": mu}
    )
    metrics = model_metrics(model, result, (40.0, 60.0))
    expected = GEOMETRY.breakoff_torque(mu)
    assert metrics["breakoff_torque"] == pytest.approx(expected, rel=0.02)
    assert metrics["breakoff_time"] < 60.0


def test_the_minimum_torque_is_near_the_amplitude_estimate():
    """``tau_max (1 - 2 (1 - f_rat))`` = 2,892 N m at f_rat = 0.65: the torque swings down to
    it (within 5% of ``tau_max``) once stick-slip is established at 10 rpm."""
    estimate = minimum_torque_estimate(GEOMETRY, 0.3, 0.65)
    assert estimate == pytest.approx(2892.0, abs=1.0)
    metrics = _run(rpm=10.0)
    assert metrics["classification"] == "stick_slip"
    assert abs(metrics["torque_min"] - estimate) < 0.05 * TAU_MAX


def test_the_fundamental_period_of_the_string():
    """The lumped chain's first period with the top held: the paper reports 4.5 s for its
    Well A; the eigenvalue converges in the cells."""
    coarse, fine = fundamental_period(GEOMETRY, 250), fundamental_period(GEOMETRY, 1000)
    assert fine == pytest.approx(4.42, abs=0.01)
    assert abs(coarse - fine) < 1e-3 * fine
    assert abs(fine - 4.5) < 0.1


@pytest.mark.parametrize("rpm", [10.0, 20.0, 60.0])
def test_the_period_estimate_is_an_upper_bound(rpm):
    """Observed periods are shorter than ``t_bu + t_fp`` (and longer than ``t_fp``)."""
    period = _run(rpm=rpm)["period"]
    assert fundamental_period(GEOMETRY) < period < period_estimate(GEOMETRY, 0.3, 0.65, rpm)


def test_higher_speed_gives_shorter_periods():
    periods = [_run(rpm=rpm)["period"] for rpm in (10.0, 20.0, 60.0)]
    assert periods[0] > periods[1] > periods[2]


def test_the_amplitude_grows_as_f_rat_falls_and_dies_out_towards_one():
    """The swing of the surface torque grows as kinetic friction falls below static; between
    f_rat = 0.7 and 1 the oscillation dies out: at 1 the bit no longer sticks after the
    start-up and the torque swings by less than a tenth of its swing at 0.65."""
    swing = {}
    for f_rat in (0.5, 0.65, 0.8, 1.0):
        m = _run(rpm=20.0, f_rat=f_rat)
        swing[f_rat] = m["torque_max"] - m["torque_min"]
    assert swing[0.5] > swing[0.65] > swing[0.8] > swing[1.0]
    assert swing[1.0] < 0.1 * swing[0.65]
    assert _run(rpm=20.0, f_rat=1.0)["stick_fraction"] == 0.0
    assert _run(rpm=20.0, f_rat=0.7)["stick_slip"]


def test_the_string_converges_in_cells():
    """500, 1,000 and 2,000 cells, the first stick-slip cycle at 20 rpm (5-10 s): the surface
    torque's extremes agree better as the cells double, and to 0.1% from 1,000 cells on."""
    runs = {n: _metrics(n, 10.0, (5.0, 10.0), rpm=20.0) for n in (500, 1000, 2000)}
    for key in ("torque_max", "torque_min"):
        a, b, c = (runs[n][key] for n in (500, 1000, 2000))
        assert abs(c - b) < abs(b - a)
        assert abs(c - b) < 1e-3 * TAU_MAX
    assert np.isfinite(runs[2000]["breakoff_torque"])
