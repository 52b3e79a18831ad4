"""Composition without product modes: the fused evaluator against the symbolic product, the
synchronisation labels, the mode vector.

The fused evaluator (:mod:`hybridrill.kernels.fused`) computes a model's flow from its
components' kernels in the order of the port graph. It is checked here against an independent
evaluation: the product mode that :meth:`Composition.mode` builds symbolically (every input
replaced by the expression of the output that drives it), evaluated by sympy, exactly, at
random states, in random mode vectors; and against the per-instance calls of the same kernels.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import sympy as sp

from hybridrill import Edge, HybridAutomaton, Mode, PortGraph, simulate
from hybridrill.components import drillstring
from hybridrill.engine import state as S
from hybridrill.engine.model import call, flow, outputs
from hybridrill.engine.rules import choose
from hybridrill.kernels import abi
from hybridrill.options import SimulationOptions
from hybridrill.ports import Subsystem, inputs
from hybridrill.ports import outputs as output_ports
from hybridrill.simulate import _Run


def _run_at(automaton, key, x, t):
    """A run's arrays at state ``x``, mode ``key``, time ``t``, its branches chosen."""
    run = _Run(automaton, 0.0, 1.0, None, None, None, SimulationOptions(backend="compiled"))
    run.A["x"][:] = x
    run.A["m"][:] = run.layout.mode_vector(key)
    run.A["F"][S.F_T] = t
    assert choose(run.run) == 0
    return run


@pytest.mark.parametrize("n", [2, 4])
def test_the_fused_flow_is_the_symbolic_product_flow(n):
    automaton = drillstring(n, parameters={"Kw": 0.3, "ka": 0.02, "ca": 0.05}).compose()
    rng = np.random.default_rng(n)
    values = {sp.Symbol(k): v for k, v in automaton.parameters.items()}
    modes = [list(p.automaton.modes) for p in automaton.parts]
    keys = list(itertools.product(*modes))
    for key in [keys[k] for k in rng.choice(len(keys), size=min(len(keys), 12), replace=False)]:
        x = rng.normal(0.0, 3.0, len(automaton.states))
        t = float(rng.uniform(0.0, 5.0))
        run = _run_at(automaton, key, x, t)
        mine = np.empty(len(x))
        flow(run.model, t, x, run.A["s"], run.A["m"], mine)
        product = automaton.mode(key)
        numbers = {**values, sp.Symbol("t"): t}
        numbers.update({sp.Symbol(s): v for s, v in zip(automaton.states, x)})
        exact = [float(product.flow[s].xreplace(numbers)) for s in automaton.states]
        np.testing.assert_allclose(mine, exact, rtol=1e-12, atol=1e-12, err_msg=str(key))


def test_the_fused_evaluator_computes_what_each_kernel_computes():
    """Bit for bit: the evaluator inlines the kernels, it does not reorder their arithmetic."""
    automaton = drillstring(5).compose()
    key = tuple("slip" if p.name == "bit" else p.automaton.initial_mode for p in automaton.parts)
    x = np.random.default_rng(7).normal(1.0, 2.0, len(automaton.states))
    run = _run_at(automaton, key, x, 2.5)
    mo, s, m = run.model, run.A["s"], run.A["m"]
    fused = np.empty(len(x))
    flow(mo, 2.5, x, s, m, fused)
    outputs(mo, 2.5, x, s, m)  # the inputs, for the calls of single instances
    alone = np.full(len(x), math.nan)
    inst = run.layout.inst
    for i in range(len(run.layout.names)):
        if inst[i, 2]:
            call(mo, abi.FLOW, i, 0, 2.5, x, s, m, alone, inst[i, 1])
    assert fused.tobytes() == alone.tobytes()


# -- synchronisation labels --------------------------------------------------------------------
def _lamp(name: str, guard: str | None, condition: str | None = None) -> Subsystem:
    """A component with a timer ``x' = 1`` and modes ``off -> on``, the edge labelled
    ``switch``: driven by ``guard`` (rising), or, without one, only by a partner."""
    automaton = HybridAutomaton(
        ["x"],
        [Mode("off", {"x": "1"}), Mode("on", {"x": "1"})],
        [
            Edge(
                "off",
                "on",
                guard,
                "rising",
                reset={"x": "0"},
                sync="switch",
                condition=condition,
            )
        ],
        inputs=["level"],
        outputs={"lit": "x"},
        parameters={"a": 1.0},
        name=name,
    )
    ports = [*inputs(level=("dimensionless", 0.0)), *output_ports(lit="dimensionless")]
    return Subsystem(automaton, ports, type_name=name)


def _pair(follower: Subsystem) -> PortGraph:
    graph = PortGraph()
    graph.add("leader", _lamp("leader", "x - a")).add("follower", follower)
    return graph


def test_a_labelled_edge_fires_with_its_partner_and_only_with_it():
    composition = _pair(_lamp("follower", None)).compose()
    result = simulate(composition, 2.0, rtol=1e-10, atol=1e-12)
    assert len(result.trace) == 2  # one event: no visit of ("on", "off") in between
    visit, after = result.trace[0], result.trace[1]
    assert after.label == {"leader": "on", "follower": "on"}
    assert visit.t_end == pytest.approx(1.0, abs=1e-9)
    assert visit.edge == "leader.off->on + follower.off->on"
    # one event, two transitions, both resets applied to the state before it
    assert result.counters.n_transitions == 2
    assert result.final_state["follower.x"] == pytest.approx(1.0, abs=1e-9)
    assert result.final_state["leader.x"] == pytest.approx(1.0, abs=1e-9)


def test_an_edge_whose_partner_cannot_fire_is_blocked():
    composition = _pair(_lamp("follower", None, condition="x < 0")).compose()
    result = simulate(composition, 2.0, rtol=1e-10, atol=1e-12)
    assert result.counters.n_transitions == 0
    assert result.final_mode == ("off", "off")
    assert result.status == "completed"


def test_a_partner_with_a_guard_must_be_on_its_firing_side():
    late = _lamp("follower", "x - 1.5")  # its guard crosses at t = 1.5, after the leader's
    result = simulate(_pair(late).compose(), 3.0, rtol=1e-10, atol=1e-12)
    # at t = 1 the partner's guard is below its surface: blocked; at t = 1.5 the follower's
    # guard crosses and the leader's (past its surface) may follow: both fire then
    assert result.trace.transition_times.tolist() == pytest.approx([1.5, 1.5], abs=1e-9)
    assert result.final_mode == ("on", "on")


def test_an_edge_without_guard_needs_a_label():
    with pytest.raises(Exception, match="guard"):
        HybridAutomaton(["x"], [Mode("a", {"x": "1"}), Mode("b", {"x": "1"})],
                        [Edge("a", "b", None, "rising")])  # fmt: skip


# -- the mode vector ------------------------------------------------------------------------------
def test_the_mode_is_a_vector_of_component_modes():
    composition = drillstring(3).compose()
    result = simulate(composition, 30.0)
    assert composition.built_modes == ()
    assert all(len(v.mode) == len(composition.components) for v in result.trace)
    bit = result.trace.component("bit")
    assert set(bit.modes) == {"stick", "transition", "slip"}
    assert bit.t_start[1:].tolist() == bit.t_end[:-1].tolist()
    assert result.trace.mode_at(result.t_final) == result.final_mode


def test_exports_refuse_synchronised_edges_by_name():
    from hybridrill.errors import ModelError
    from hybridrill.io.exports import to_dot, to_latex, to_spaceex

    composition = _pair(_lamp("follower", None)).compose()
    for export in (to_dot, to_latex, to_spaceex):
        with pytest.raises(ModelError, match="'off->on' has the synchronisation label 'switch'"):
            export(composition)
