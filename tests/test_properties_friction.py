"""Property-based tests of the friction invariants of the Karnopp bit, for every slip law shipped.

The bit's automaton (``hybridrill.components.bit(law)``) is evaluated from its sympy
expressions at states drawn by ``hybridrill.testing`` (the stick/slip boundaries ``|omega| = Dv``
and ``|Te| = Ts`` are drawn exactly, often). Eq. (3) of Navarro-López & Suárez (2004) and the
slip laws (4), (8) are restated here, independently of the code, where a property needs them.
``tests/mutation_check.py`` shows that these tests catch deliberate faults.
"""

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from hybridrill.modes.friction import SLIP_LAWS
from hybridrill.testing import (
    FrictionModel,
    bit_values,
    check_edges_land_in_target,
    check_guard_directions,
    check_mode_selection,
    check_slip_dissipates,
    check_stick,
    check_stick_transition_continuity,
    check_transition,
)

LAWS = list(SLIP_LAWS)
MODELS = {law: FrictionModel(law) for law in LAWS}
laws = pytest.mark.parametrize("law", LAWS)


def static_as_documented(law, v):
    """``Ts`` of components.md: ``Rb*wob*mu_sb`` (Stribeck), ``Tsb`` (constant)."""
    return v["Rb"] * v["wob"] * v["mu_sb"] if law == "stribeck" else v["Tsb"]


def coulomb_as_documented(law, v):
    """The Coulomb level (the slip friction at high speed): ``Rb*wob*mu_cb`` (Stribeck),
    ``mu_b*Rb*wob/2`` (constant)."""
    return (
        v["Rb"] * v["wob"] * v["mu_cb"] if law == "stribeck" else v["mu_b"] * v["Rb"] * v["wob"] / 2
    )


# -- mode selection --------------------------------------------------------------------------
@laws
@given(data=st.data())
def test_mode_selection_is_total_and_exclusive(law, data):
    """Every state satisfies exactly one mode's invariant (exactly, without tolerance), and it
    is the mode eq. (3) gives."""
    check_mode_selection(MODELS[law], data.draw(bit_values(law)))


@laws
@given(data=st.data())
def test_at_rest_below_the_static_torque_the_bit_sticks(law, data):
    values = data.draw(
        bit_values(
            law, omega="rest", applied=data.draw(st.sampled_from(["zero", "inside", "edge"]))
        )
    )
    assert MODELS[law].modes_holding(values) == ["stick"]


# -- stick and transition --------------------------------------------------------------------
@laws
@given(data=st.data())
def test_stick_holds_the_bit_with_no_more_than_the_static_torque(law, data):
    """stick: ``|Tf| <= Tsb`` and the bit's acceleration is exactly zero."""
    values = data.draw(
        bit_values(
            law,
            omega=data.draw(st.sampled_from(["rest", "band"])),
            applied=data.draw(st.sampled_from(["zero", "inside", "edge"])),
        )
    )
    model = MODELS[law]
    assert model.modes_holding(values) == ["stick"]
    check_stick(model, values)
    assert model.friction("stick", values) == pytest.approx(model.applied(values), rel=1e-12)


@laws
@given(data=st.data())
def test_transition_friction_is_the_static_torque_with_the_sign_of_te(law, data):
    """transition: ``|Tfb| = Tsb`` with the sign of ``Teb``."""
    values = data.draw(
        bit_values(law, omega=data.draw(st.sampled_from(["rest", "band"])), applied="beyond")
    )
    model = MODELS[law]
    assert model.modes_holding(values) == ["transition"]
    check_transition(model, values)


@laws
@given(data=st.data())
def test_static_torque_is_the_documented_one(law, data):
    """The transition friction is ``Tsb`` as components.md writes it, for the law's data."""
    values = data.draw(bit_values(law, omega="rest", applied="beyond"))
    Tf = MODELS[law].friction("transition", values)
    assert abs(Tf) == pytest.approx(static_as_documented(law, values), rel=1e-12)


@laws
@given(data=st.data())
def test_friction_is_continuous_between_stick_and_transition(law, data):
    """At ``|Te| = Ts`` both modes give ``Tf = ±Ts``: continuous for every law."""
    check_stick_transition_continuity(MODELS[law], data.draw(bit_values(law)))


# -- slip ------------------------------------------------------------------------------------
@laws
@given(data=st.data())
def test_slip_friction_dissipates(law, data):
    """slip: ``Tfb*omega_b > 0``."""
    values = data.draw(bit_values(law, omega=data.draw(st.sampled_from(["slip", "edge"]))))
    model = MODELS[law]
    assert model.modes_holding(values) == ["slip"]
    check_slip_dissipates(model, values)


@laws
@given(data=st.data())
def test_slip_friction_is_odd_in_the_speed(law, data):
    values = data.draw(bit_values(law, omega="slip"))
    model = MODELS[law]
    mirrored = {**values, "omega": -values["omega"]}
    assert model.friction("slip", mirrored) == -model.friction("slip", values)


@laws
@given(data=st.data())
def test_slip_friction_lies_between_coulomb_and_static(law, data):
    """``Tcb <= |Tfb| <= Tsb`` in slip (for the Stribeck law; the constant law's slip friction
    is its Coulomb level)."""
    values = data.draw(bit_values(law, omega=data.draw(st.sampled_from(["slip", "edge"]))))
    Tf = abs(MODELS[law].friction("slip", values))
    Tc, Ts = coulomb_as_documented(law, values), static_as_documented(law, values)
    eps = 1e-12 * Ts
    if law == "stribeck":
        assert Tc - eps <= Tf <= Ts + eps
    else:
        assert Tf == pytest.approx(Tc, rel=1e-12)
        assert Tf < Ts  # the strategies give a Coulomb level below the static torque


@laws
@given(data=st.data(), ratio=st.floats(1.0, 100.0))
def test_friction_coefficient_does_not_increase_with_the_speed(law, data, ratio):
    """``mu_b`` is non-increasing in ``|omega_b|``: for the same weight, the slip friction at a
    higher speed of the same sign is not larger."""
    values = data.draw(bit_values(law, omega=data.draw(st.sampled_from(["slip", "edge"]))))
    model = MODELS[law]
    faster = {**values, "omega": values["omega"] * ratio}
    slow, fast = abs(model.friction("slip", values)), abs(model.friction("slip", faster))
    assert fast <= slow * (1 + 1e-14)


@laws
@given(data=st.data())
def test_slip_friction_at_the_band_edge_is_as_continuous_as_the_law_promises(law, data):
    """Stribeck: ``mu(0) = mu_sb``, so at ``|omega| = Dv`` the slip friction is within
    ``Rb*wob*(mu_sb - mu_cb)*(1 - exp(-gamma_b*Dv))`` of the transition friction ``±Ts``. The
    constant law promises nothing there: its slip friction is the Coulomb level at every speed,
    and the jump at the band edge is ``Tsb - Tcb``."""
    values = data.draw(bit_values(law, omega="edge"))
    model = MODELS[law]
    slip = model.friction("slip", values)
    Ts = static_as_documented(law, values)
    if law == "stribeck":
        v = values
        gap = v["Rb"] * v["wob"] * (v["mu_sb"] - v["mu_cb"]) * -math.expm1(-v["gamma_b"] * v["Dv"])
        assert abs(abs(slip) - Ts) <= gap * (1 + 1e-6) + 1e-12 * Ts
    else:
        jump = Ts - abs(slip)
        assert jump == pytest.approx(Ts - coulomb_as_documented(law, values), rel=1e-9, abs=1e-12)


@laws
@given(data=st.data())
def test_torque_on_bit_is_viscous_plus_friction(law, data):
    values = data.draw(bit_values(law))
    model = MODELS[law]
    for mode in model.automaton.modes:
        out = model.evaluator.outputs(mode, values)
        viscous = values["cb"] * values["omega"]
        size = abs(viscous) + abs(out["T_f"]) + abs(values["string"]) + abs(values["absorber"])
        assert out["T_b"] == pytest.approx(viscous + out["T_f"], rel=0, abs=1e-12 * size)


# -- the edges -------------------------------------------------------------------------------
@laws
@given(data=st.data())
def test_guards_are_crossed_in_the_direction_that_leaves_the_mode(law, data):
    check_guard_directions(MODELS[law], data.draw(bit_values(law)))


@laws
@given(data=st.data())
def test_edges_land_in_the_mode_the_state_satisfies(law, data):
    """On a guard surface (``|omega| = Dv``, or ``|Te| = Ts``), the edge that fires lands,
    after its reset, in a state that satisfies its target's condition."""
    values = data.draw(
        bit_values(
            law,
            omega=data.draw(st.sampled_from(["edge", "rest", "band"])),
            applied=data.draw(st.sampled_from(["edge", "inside", "beyond"])),
        )
    )
    check_edges_land_in_target(MODELS[law], values)


# -- the example of docs/testing.md ----------------------------------------------------------
def test_the_example_of_docs_testing_md_passes():
    """The user-facing example (a slip law of one's own, tested with the same strategies and
    checks) runs as written."""
    import pathlib
    import re

    text = (pathlib.Path(__file__).parent.parent / "docs" / "testing.md").read_text()
    (block,) = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    namespace = {"__name__": "docs_testing_example"}
    exec(compile(block, "docs/testing.md", "exec"), namespace)
    tests = [f for name, f in namespace.items() if name.startswith("test_")]
    assert len(tests) == 3
    for test in tests:
        test()
