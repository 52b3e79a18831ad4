"""Linear stability of steady slip, from the symbolic flows."""

import math

import pytest
from conftest import EXAMPLES

from hybridrill import HybridAutomaton, Mode, ModelError, PortGraph, Subsystem, load_model
from hybridrill.components import bit, constant_wob, pipe
from hybridrill.ports import outputs
from hybridrill.stability import bit_only_boundary, hopf_boundary, steady_slip


@pytest.fixture(scope="module")
def navarro():
    return load_model(EXAMPLES / "navarro2004.toml").automaton


def test_equilibrium_is_the_closed_form_steady_slip(navarro):
    p = navarro.parameters
    s = steady_slip(navarro, {"Omega": 17.0})
    friction = (
        p["bit.Rb"]
        * p["Wob0"]
        * (p["bit.mu_cb"] + (p["bit.mu_sb"] - p["bit.mu_cb"]) * math.exp(-p["bit.gamma_b"] * 17.0))
    )
    twist = s.value("e(bit.phi)") - s.value("e(table.phi)")
    assert twist == pytest.approx((p["bit.cb"] * 17.0 + friction) / p["pipe.k"], rel=1e-12)
    u = (p["table.cr"] + p["bit.cb"]) * 17.0 + p["table.Tcr"] + friction
    assert s.value("pid.y") * p["pid.Ki"] == pytest.approx(u, rel=1e-12)
    assert s.value("e(table.phi)") == pytest.approx(0.0, abs=1e-12)  # integral action
    assert s.value("bit.omega") == s.value("table.omega") == 17.0
    assert s.stable


def test_closed_loop_boundary_is_near_the_bit_only_closed_form(navarro):
    p = navarro.parameters
    for wob in (0.2, 1.0, 2.0):
        closed = bit_only_boundary(
            p["bit.Rb"],
            wob,
            p["bit.mu_sb"],
            p["bit.mu_cb"],
            p["bit.gamma_b"],
            p["pipe.c"],
            p["bit.cb"],
        )
        full = hopf_boundary(navarro, wob)
        assert abs(full - closed) < 0.02
        assert steady_slip(navarro, {"Wob0": wob, "Omega": full - 0.05}).growth > 0
        assert steady_slip(navarro, {"Wob0": wob, "Omega": full + 0.05}).growth < 0
    assert bit_only_boundary(10, 1, 0.8, 0.5, 0.9, 0.0001, 0.03) == pytest.approx(5.0, abs=0.01)


def test_bit_alone_matches_the_closed_form_exactly():
    # the bit equation alone: the top of the pipe turns at exactly Omega
    top = Subsystem(
        HybridAutomaton(
            [],
            [Mode("run", {})],
            parameters={"Omega": 16.0},
            outputs={"angle": "Omega*t", "speed": "Omega"},
            name="ideal",
        ),
        outputs(angle="angle", speed="speed"),
        type_name="ideal_drive",
    )
    graph = PortGraph({"Omega": 16.0, "Wob0": 1.0})
    graph.add("top", top, Omega="Omega").add("pipe", pipe()).add("bit", bit())
    graph.add("wob", constant_wob(), Wob0="Wob0")
    for end, node in (("top", "top"), ("bottom", "bit")):
        graph.connect(f"{node}.angle", f"pipe.angle_{end}")
        graph.connect(f"{node}.speed", f"pipe.speed_{end}")
    graph.connect("pipe.torque", "bit.string").connect("wob.force", "bit.wob")
    automaton = graph.compose()
    p = automaton.parameters
    closed = bit_only_boundary(
        p["bit.Rb"],
        1.0,
        p["bit.mu_sb"],
        p["bit.mu_cb"],
        p["bit.gamma_b"],
        p["pipe.c"],
        p["bit.cb"],
    )
    assert closed == pytest.approx(5.0, abs=0.01)
    assert hopf_boundary(automaton, 1.0) == pytest.approx(closed, rel=1e-9)


def test_raw_automata_are_refused():
    raw = load_model(EXAMPLES / "spring_bit.toml").automaton
    with pytest.raises(ModelError, match="model of components"):
        steady_slip(raw)
