"""Validation of automata built from Python: each error names the mode, edge or symbol."""

import math

import pytest
import sympy as sp

from hybridrill import Edge, HybridAutomaton, Mode, ModelError, SimulationOptions, simulate


def automaton(**changes):
    spec = dict(
        states=["x", "v"],
        modes=[Mode("a", {"x": "v", "v": "-k*x"}), Mode("b", {"x": "v", "v": "0"})],
        edges=[Edge("a", "b", "x - 1", "rising", reset={"v": "0"})],
        parameters={"k": 1.0},
        initial_mode="a",
        initial_state={"x": 0.0, "v": 2.0},
    )
    spec.update(changes)
    return HybridAutomaton(**spec)


def test_valid_automaton():
    a = automaton()
    assert a.states == ("x", "v") and list(a.modes) == ["a", "b"]
    assert a.edges_from("a")[0].label == "a->b" and a.edges_from("b") == ()
    assert "mode a" in a.describe() and "reset v := 0" in a.describe()


@pytest.mark.parametrize(
    "changes, key, message",
    [
        (dict(states=[]), "states", "at least one state"),
        (dict(states=["x", "x"]), "states", "declared twice"),
        (dict(states=["x", "t"]), "states", "invalid state name 't'"),
        (dict(states=["x", "2v"]), "states", "invalid state name"),
        (dict(states="xv"), "states", "list of state names"),
        (dict(parameters={"x": 1.0}), "parameters.x", "both a state and a parameter"),
        (dict(parameters={"k": math.inf}), "parameters.k", "finite"),
        (dict(parameters={"k": math.nan}), "parameters.k", "finite"),
        (dict(parameters={"k": "1"}), "parameters.k", "expected a number"),
        (dict(modes=[]), "modes", "at least one mode"),
        (dict(modes=[Mode("a", {"x": "v"})]), "modes.a.flow", "no flow for state(s) 'v'"),
        (
            dict(modes=[Mode("a", {"x": "v", "v": "0", "y": "1"})]),
            "modes.a.flow.y",
            "unknown state 'y'",
        ),
        (
            dict(modes=[Mode("a", {"x": "v", "v": "-kk*x"})]),
            "modes.a.flow.v",
            "unknown symbol(s) 'kk'",
        ),
        (
            dict(modes=[Mode("a", {"x": "v", "v": sp.floor(sp.Symbol("x"))})]),
            "modes.a.flow.v",
            "function 'floor' is not supported",
        ),
        (
            dict(modes=[Mode("a", {"x": "v", "v": sp.Function("f")(sp.Symbol("x"))})]),
            "modes.a.flow.v",
            "undefined function 'f'",
        ),
        (
            dict(modes=[Mode("a", {"x": "v", "v": "0"}, invariant="y < 1")]),
            "modes.a.invariant",
            "unknown symbol(s) 'y'",
        ),
        (
            dict(modes=[Mode("a", {"x": "v", "v": "0"}), Mode("a", {"x": "v", "v": "0"})]),
            "modes.a",
            "declared twice",
        ),
        (dict(edges=[Edge("a", "c", "x", "rising")]), "edges[0].target", "unknown mode 'c'"),
        (dict(edges=[Edge("z", "a", "x", "rising")]), "edges[0].source", "unknown mode 'z'"),
        (dict(edges=[Edge("a", "b", "x", "upwards")]), "edges[0].direction", "not one of"),
        (dict(edges=[Edge("a", "b", "y", "rising")]), "edges[0].guard", "unknown symbol(s) 'y'"),
        (dict(edges=[Edge("a", "b", "3", "rising")]), "edges[0].guard", "constant 3"),
        (
            dict(edges=[Edge("a", "b", "x", "rising", reset={"y": "0"})]),
            "edges[0].reset.y",
            "unknown state 'y'",
        ),
        (
            dict(edges=[Edge("a", "b", "x", "rising", reset={"v": "q"})]),
            "edges[0].reset.v",
            "unknown symbol(s) 'q'",
        ),
        (
            dict(edges=[Edge("a", "b", "x", "rising", priority=1.5)]),
            "edges[0].priority",
            "integer priority",
        ),
        (
            dict(edges=[Edge("a", "b", "x", "rising"), Edge("a", "b", "x - 1", "falling")]),
            "edges[1].name",
            "give them distinct names",
        ),
        (dict(initial_mode="c"), "initial_mode", "unknown mode 'c'"),
        (dict(initial_state={"x": 0.0}), "initial_state", "no initial value for state(s) 'v'"),
        (dict(initial_state={"x": 0.0, "v": math.inf}), "initial_state.v", "finite"),
        (
            dict(initial_state={"x": 0.0, "v": 0.0, "w": 1.0}),
            "initial_state.w",
            "unknown state 'w'",
        ),
    ],
)
def test_validation_errors(changes, key, message):
    with pytest.raises(ModelError) as caught:
        automaton(**changes)
    assert caught.value.key == key
    assert message in str(caught.value)


def test_invalid_expression_strings_in_modes_and_edges():
    with pytest.raises(ModelError, match="modes.a.flow.x: cannot parse"):
        Mode("a", {"x": "v +* 2"})
    with pytest.raises(ModelError, match=r"edges\[a->b\].guard: cannot parse"):
        Edge("a", "b", "x.y", "rising")
    with pytest.raises(ModelError, match="expected an expression"):
        Mode("a", {"x": [1, 2]})
    with pytest.raises(ModelError, match="finite"):
        Mode("a", {"x": math.nan})


def test_symbols_are_matched_by_name():
    x = sp.Symbol("x", real=True)
    a = automaton(modes=[Mode("a", {"x": sp.Symbol("v"), "v": -x}), Mode("b", {"x": 0, "v": 0})])
    assert a.modes["a"].flow["v"] == -a.symbols["x"]


def test_simulate_arguments():
    a = automaton()
    with pytest.raises(ModelError, match="unknown parameter 'kk'"):
        simulate(a, 1.0, parameters={"kk": 1.0})
    with pytest.raises(ModelError, match="finite"):
        simulate(a, 1.0, parameters={"k": math.inf})
    with pytest.raises(ModelError, match="unknown state 'w'"):
        simulate(a, 1.0, initial_state={"w": 1.0})
    with pytest.raises(ModelError, match="unknown mode"):
        simulate(a, 1.0, initial_mode="c")
    with pytest.raises(ModelError, match="later than t_start"):
        simulate(a, 0.0)
    with pytest.raises(ModelError, match="finite"):
        simulate(a, math.inf)
    with pytest.raises(ModelError, match="unknown setting"):
        simulate(a, 1.0, rtoll=1e-3)
    with pytest.raises(ModelError, match="rtol: expected a positive number"):
        SimulationOptions(rtol=0.0)
    with pytest.raises(ModelError, match="unknown method"):
        SimulationOptions(method="Euler")
    with pytest.raises(ModelError, match="positive integer"):
        SimulationOptions(max_events=0)
    result = simulate(a, 1.0, parameters={"k": 4.0}, initial_state={"v": 1.0})
    assert result.parameters == {"k": 4.0}
    assert result.trace[0].x_start.tolist() == [0.0, 1.0]
