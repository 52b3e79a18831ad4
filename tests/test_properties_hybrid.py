"""Property-based tests of hybrid invariants over simulated runs.

Whole drillstrings (``hybridrill.components.drillstring(n)``, n = 2 or 3, both slip laws,
constant or harmonic weight on bit, with and without shock sub and weight-on-bit feedback) and
a bit on a pipe driven at a prescribed speed (``hybridrill.testing.bit_rig``, which also turns
the bit backwards), with parameters drawn by ``hybridrill.testing``, run for 10-30 s of model
time. Each run is checked against the model as written (its sympy expressions, evaluated
independently of the compiler): transitions only along declared edges, the target's condition
after every reset, continuity except at resets, mode invariants along the run, an energy
balance, determinism, and the symmetries of the equations.
"""

import hashlib
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hybridrill import SolverError, simulate
from hybridrill.signals import signals
from hybridrill.testing import (
    BIT_MODES,
    bit_states,
    check_continuity,
    check_declared_edges,
    check_invariants_along,
    check_reset_targets,
    drillstring_automaton,
    drillstring_energy_balance,
    drillstring_models,
    evaluator,
    rig_automaton,
    rig_models,
    rig_parameters,
    simulate_case,
)

# trial steps of the integrator far beyond an event may overflow in a flow (exp of a large
# speed); the integrator rejects them (semantics.md, "Failures")
pytestmark = [
    pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning"),
    pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning"),
]

TIGHT = dict(rtol=1e-10, atol=1e-12)
MODELS = drillstring_models(shock=None, feedback=None, t_end=(10.0, 30.0))
RIGS = rig_models(backward=None)
ANY = st.one_of(MODELS, RIGS)

ENERGY_RTOL = 1e-6
"""Tolerance of the energy balance, relative to the total work of all power terms. The balance
is an identity of the equations of motion (``drillstring_energy_balance`` derives it), so its
residual is the integrator's global error plus the quadrature error: at ``rtol = 1e-12``,
``atol = 1e-14`` (DOP853) the largest residual seen over 300 random models run for 10-30 s was
7e-8 of the total work (2.4e-7 at ``rtol = 1e-10``, and it falls with the tolerance). 1e-6
leaves a margin of more than ten."""


run = simulate_case
"""``case.simulate(**settings)``, discarding an example that meets the known simulator bug
(``hybridrill.testing.missed_crossing``)."""


# -- transitions, resets, continuity, invariants ---------------------------------------------
@given(ANY)
def test_transitions_only_along_declared_edges(case):
    check_declared_edges(run(case, **TIGHT))


@given(ANY)
def test_after_every_reset_the_state_satisfies_the_target_mode(case):
    check_reset_targets(run(case, **TIGHT))


@given(RIGS)
def test_the_bit_comes_back_into_its_band_in_the_mode_its_torque_says(case):
    """Backward motion and fast tops bring the bit back into its band with ``|Te| > Ts`` as
    well as below: both band-entry edges are taken and land where the state belongs."""
    result = run(case, **TIGHT)
    check_reset_targets(result)
    check_continuity(result)


@given(ANY)
def test_states_are_continuous_except_where_a_reset_says_otherwise(case):
    check_continuity(run(case, **TIGHT))


@given(ANY)
def test_mode_invariants_hold_along_the_run(case):
    check_invariants_along(run(case, **TIGHT), samples=20)


RIG_KEY = {mode: ("run", "run", mode, "run") for mode in BIT_MODES}


@given(data=st.data())
def test_entry_settles_in_the_mode_the_state_satisfies(data):
    """From any state, started in the bit's initial mode (``stick``; ``slip`` outside the
    band, since no edge leads there from ``stick``), the entry cascade settles in the mode whose
    condition the state satisfies."""
    law = data.draw(st.sampled_from(["stribeck", "constant"]))
    flat = rig_automaton(law)
    p = data.draw(rig_parameters(law, backward=False))
    local = {k[4:]: v for k, v in p.items() if k.startswith("bit.")}
    state = data.draw(
        bit_states(local, law, omega=data.draw(st.sampled_from(["rest", "band", "slip"])))
    )
    # give the pipe the twist that makes the drawn applied torque: Te = k*phi0 + c*(Omega - w)
    w = state["omega"]
    Te = state["string"] + state["absorber"] - local["cb"] * w
    p["Omega"] = w  # the top turns with the bit: no damping torque in the pipe
    p["phi0"] = (Te + local["cb"] * w) / p["pipe.k"]
    start = "slip" if abs(w) >= local["Dv"] else "stick"
    try:
        result = simulate(
            flat,
            1e-3,
            parameters=p,
            initial_state={"bit.omega": w},
            initial_mode=RIG_KEY[start],
            **TIGHT,
        )
    except SolverError as stop:
        # a run may stop after the entry (a bit started on its band edge and braking: see
        # test_pathological.py::test_a_bit_started_on_its_band_edge_and_braking_enters_the_band);
        # the entry is what is checked here, and a failure at the entry itself still fails
        result = stop.result
    settled = next((s for s in result.trace if s.duration > 0), result.trace[-1]).label["bit"]
    ev = evaluator(flat)
    values = ev.state_values(0.0, result.trace[0].x_start, result.parameters)
    holding = [m for m in BIT_MODES if ev.invariant(RIG_KEY[m], values, tol=1e-9)]
    assert settled in holding
    exact = [m for m in BIT_MODES if ev.invariant(RIG_KEY[m], values)]
    if len(holding) == 1:
        assert exact == [settled]


# -- energy ------------------------------------------------------------------------------------
@given(drillstring_models(shock=None, feedback=None, t_end=(10.0, 30.0)))
def test_energy_balance(case):
    """Work of the top drive (and of the shock sub on the bit) minus dissipation equals the
    change of kinetic plus spring energy, within ``ENERGY_RTOL`` of the total work; the
    Karnopp resets ``omega_b := 0`` remove ``Jb*omega_b**2/2`` each, with ``|omega_b|`` at the
    band edge ``Dv``."""
    result = run(case, rtol=1e-12, atol=1e-14)
    balance = drillstring_energy_balance(result)
    assert balance.relative_residual <= ENERGY_RTOL, balance
    Jb, Dv = case.parameters["bit.Jb"], case.parameters["bit.Dv"]
    assert -balance.n_resets * Jb * (1.1 * Dv) ** 2 / 2 <= balance.jumps <= 0.0


@given(MODELS)
def test_friction_dissipates_along_the_run(case):
    result = run(case, **TIGHT)
    times = np.linspace(result.t_start, result.t_final, 2001)
    omega = result(times)[result.automaton.states.index("bit.omega")]
    power = signals(result, ["bit.T_f"], times)["bit.T_f"] * omega
    assert np.all(power >= -1e-12 * np.abs(power).max()), power.min()
    assert drillstring_energy_balance(result).friction_work >= 0.0


# -- determinism ---------------------------------------------------------------------------------
def fingerprint(result) -> str:
    data = [result.t.tobytes(), result.y.tobytes()]
    data += [repr((s.mode, s.t_start, s.t_end, s.edge)).encode() for s in result.trace]
    data += [s.x_start.tobytes() + s.x_end.tobytes() for s in result.trace]
    return hashlib.sha256(b"".join(data)).hexdigest()


@given(ANY)
def test_same_input_gives_identical_output_bit_for_bit(case):
    first, second = run(case, **TIGHT), run(case, **TIGHT)
    assert fingerprint(first) == fingerprint(second)
    times = np.linspace(first.t_start, first.t_final, 101)
    assert np.array_equal(first(times), second(times))


def test_a_fresh_model_and_a_fresh_process_give_identical_output():
    """A newly built automaton (compiled again) and another Python process with another hash
    seed give the same bits."""
    from hybridrill.components import drillstring

    reference = fingerprint(simulate(drillstring_automaton(3), 30.0))
    assert fingerprint(simulate(drillstring(3).compose(), 30.0)) == reference
    script = textwrap.dedent(
        f"""
        import sys
        sys.path.insert(0, {os.path.dirname(__file__)!r})
        from test_properties_hybrid import fingerprint
        from hybridrill import simulate
        from hybridrill.components import drillstring
        print(fingerprint(simulate(drillstring(3).compose(), 30.0)))
        """
    )
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, env=env, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == reference


# -- symmetries ----------------------------------------------------------------------------------
SYMMETRY = dict(rtol=1e-12, atol=1e-14)
"""Two runs related by a symmetry agree to the integrators' global error, not bit for bit:
the zero tolerance ``guard_tol*(1 + m)`` of a function on its surface is not scale-invariant,
so the first steps differ, and DOP853's global error over 10-30 s is far above ``rtol`` (1e-6
of a state's range at ``rtol = 1e-10``, measured). Hence tight tolerances here, and states
compared to ``1e-5`` of their range (the largest difference seen over 300 examples at
``rtol = 1e-12`` was 1.1e-6, after a dozen stick-slip events)."""


def assert_same_motion(actual, expected, rel=1e-5):
    """Equal within ``rel`` of each state's range over the run."""
    size = np.abs(expected).max(axis=1, keepdims=True) + 1e-300
    np.testing.assert_allclose(actual / size, expected / size, rtol=0, atol=rel)


MIRROR = {"high": "low", "low": "high"}


def mirrored_label(label):
    return {c: MIRROR.get(m, m) for c, m in label.items()}


@given(MODELS)
def test_turning_the_other_way_mirrors_the_run(case):
    """Every term of the drillstring is odd in the angles and speeds (the weight on bit is
    even), so ``Omega -> -Omega`` gives the mirrored run: states negated, the PID's ``high``
    and ``low`` swapped, the same switching times."""
    result = run(case, **SYMMETRY)
    opposite = {**case.parameters, "Omega": -case.parameters["Omega"]}
    mirror = simulate(case.automaton, case.t_end, parameters=opposite, **SYMMETRY)
    assert [mirrored_label(s.label) for s in result.trace] == [s.label for s in mirror.trace]
    np.testing.assert_allclose(
        [s.t_end for s in mirror.trace], [s.t_end for s in result.trace], rtol=1e-8, atol=1e-8
    )
    times = np.linspace(0.0, case.t_end, 501)
    assert_same_motion(mirror(times), -result(times))


TORQUE_PARAMETERS = (
    "k", "c", "Jp", "ka", "ca", "table.Jr", "table.cr", "table.Tcr", "pid.Kp", "pid.Kd",
    "pid.Ki", "pid.umax", "bit.Jb", "bit.cb", "bit.Rb", "bit.Tsb",
)  # fmt: skip


@given(MODELS, st.sampled_from([0.25, 0.5, 2.0, 8.0]))
def test_scaling_every_torque_leaves_the_motion_unchanged(case, scale):
    """The equations are homogeneous in torque: multiplying every inertia, damping, stiffness,
    friction torque (``Rb``, ``Tsb``), PID gain and the torque limit by the same factor leaves
    angles, speeds and the mode trace unchanged and scales ``u`` by it. ``Dv``, ``gamma_b``,
    ``Omega`` and the weight on bit are not torques and stay."""
    scaled = {
        k: v * scale if k in TORQUE_PARAMETERS or k.endswith((".c", ".Tc")) else v
        for k, v in case.parameters.items()
    }
    result = run(case, **SYMMETRY)
    other = simulate(case.automaton, case.t_end, parameters=scaled, **SYMMETRY)
    assert [s.label for s in other.trace] == [s.label for s in result.trace]
    np.testing.assert_allclose(
        [s.t_end for s in other.trace], [s.t_end for s in result.trace], rtol=1e-8, atol=1e-8
    )
    times = np.linspace(0.0, case.t_end, 501)
    assert_same_motion(other(times), result(times))
    u = signals(result, ["pid.torque"], times)["pid.torque"]
    scaled_u = signals(other, ["pid.torque"], times)["pid.torque"]
    np.testing.assert_allclose(scaled_u, scale * u, rtol=0, atol=1e-5 * scale * np.abs(u).max())
