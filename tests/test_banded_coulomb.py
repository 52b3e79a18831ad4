"""The banded Coulomb friction of Aarsnes & Shor (2018) as modes: closed forms of a body under
a constant torque, on the event-driven loop and on the time-stepping solver."""

import pytest
import sympy as sp

from hybridrill import HybridAutomaton, Mode, simulate
from hybridrill.modes.friction import banded_coulomb

J, FS, F_RAT, W_C = 2.0, 10.0, 0.6, 1.0


def body(torque: float, omega0: float = 0.0, mode: str = "stick") -> HybridAutomaton:
    phi, omega = sp.symbols("phi omega")
    T, Fs, f_rat, w_c = sp.symbols("T Fs f_rat w_c")
    family = banded_coulomb(omega, T, Fs, f_rat * Fs * sp.sign(omega), w_c)
    modes = [
        Mode(name, {"phi": omega, "omega": (T - friction) / J}, family.invariants[name])
        for name, friction in family.values.items()
    ]
    return HybridAutomaton(
        ["phi", "omega"],
        modes,
        family.edges,
        parameters={"T": torque, "Fs": FS, "f_rat": F_RAT, "w_c": W_C},
        initial_mode=mode,
        initial_state={"phi": 0.0, "omega": omega0},
    )


SOLVERS = [({}, 1e-9), ({"solver": "stepping", "dt": 1e-3}, 2e-3)]


@pytest.mark.parametrize(("settings", "tol"), SOLVERS)
def test_below_the_static_torque_the_body_stays_at_rest(settings, tol):
    result = simulate(body(0.5 * FS), 5.0, **settings)
    assert result.trace.edges == []
    assert result.final_state["omega"] == 0.0 and result.final_state["phi"] == 0.0


@pytest.mark.parametrize(("settings", "tol"), SOLVERS)
def test_above_it_the_body_breaks_away_against_the_static_then_the_kinetic_torque(settings, tol):
    T = 2 * FS
    result = simulate(body(T), 2.0, **settings)
    assert result.trace.edges[:2] == ["stick->transition", "transition->slip"]
    t1 = W_C * J / (T - FS)  # the band left at the static level
    assert result.trace.times("transition->slip")[0] == pytest.approx(t1, abs=tol)
    expected = W_C + (T - F_RAT * FS) / J * (2.0 - t1)
    assert result.final_state["omega"] == pytest.approx(expected, abs=50 * tol)


@pytest.mark.parametrize(("settings", "tol"), SOLVERS)
def test_a_body_entering_the_band_is_braked_to_rest_not_stopped(settings, tol):
    """From 3 rad/s with no torque: the kinetic torque brakes it to the band, the static one
    to rest, where it sticks (Karnopp's model would stop it at the band's edge)."""
    result = simulate(body(0.0, omega0=3.0, mode="slip"), 3.0, **settings)
    assert result.trace.edges == ["slip->transition", "transition->stick"]
    t1 = (3.0 - W_C) * J / (F_RAT * FS)
    t2 = t1 + W_C * J / FS
    assert result.trace.times("slip->transition")[0] == pytest.approx(t1, abs=tol)
    assert result.trace.times("transition->stick")[0] == pytest.approx(t2, abs=tol)
    phi = 3.0 * t1 - F_RAT * FS / J * t1**2 / 2 + W_C**2 * J / (2 * FS)
    assert result.final_state["phi"] == pytest.approx(phi, abs=10 * tol)
    assert result.final_state["omega"] == 0.0
