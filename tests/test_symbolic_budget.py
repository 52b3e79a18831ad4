"""Symbolic work after parsing, in bounded time and memory (issue 16).

Tiny files whose symbolic preparation once took gigabytes or hours: a flow non-affine in a
``sign()`` branch raised to the 150th power (its affinity and jump tests expanded a multinomial
of 10^7 terms), a long product in a guard (its second time derivative grows as the cube of its
factors), ``abs(exp(x))`` (sympy's ``exp(re(x))``, which the code printer refused), a guard of
ten nested ``exp``, and six and more surfaces sliding at once. Each ends fast: a correct answer,
or an error at its key.
"""

from __future__ import annotations

import time

import pytest
import sympy as sp
from conftest import time_limit

from hybridrill import ExpressionError, SimulationStopped, loads_model
from hybridrill.kernels.definition import MAX_RATE_SIZE, Definition
from hybridrill.symbolic.budget import affine_in, expand_within, expanded_terms, rate_size

s, x, y, z, t = sp.symbols("s x y z t")


def raw(flow: dict[str, str], states: str = "x", guard: str | None = None, init=None) -> str:
    """A raw automaton of one mode ``a`` as a model file."""
    names = states.split()
    init = init or {n: 1.0 for n in names}
    text = (
        f'[model]\nname = "budget"\n[automaton]\nstates = {names!r}\n'.replace("'", '"')
        + 'initial_mode = "a"\n'
        + "initial_state = {"
        + ", ".join(f"{k} = {v}" for k, v in init.items())
        + "}\n[automaton.modes.a]\nflow = {"
        + ", ".join(f'{k} = "{v}"' for k, v in flow.items())
        + "}\n"
    )
    if guard:
        text += f'[[automaton.edges]]\nsource = "a"\ntarget = "a"\nguard = "{guard}"\n'
        text += 'direction = "rising"\n'
    return text


def test_terms_and_degrees_come_from_the_tree_without_expanding():
    power = (s + x + y + z + t) ** 150
    with time_limit(1.0):
        assert expanded_terms(power) == 22_533_126  # C(154, 4)
        assert not affine_in(sp.Float(1e-3) * power, s)
        assert expand_within(power) is power
    assert expanded_terms((x + y) ** 2) == 3 == len(sp.expand((x + y) ** 2).args)
    assert affine_in(3 * s * x + y, s) and affine_in(x, s)
    assert affine_in((s + x) ** 2 - (s - x) ** 2, s)  # 4 s x: the degree bound says 2
    assert not affine_in(sp.sin(s) * x, s) and not affine_in(s**2 * x, s)
    assert affine_in((s + x) ** 3 - s**3 - 3 * s**2 * x, s)  # decided by expanding


def test_rate_size_bounds_the_derivatives_it_estimates():
    product = sp.Mul(*(sp.sin(i * x + y) for i in range(1, 11)))
    rate = sp.diff(product, x) + sp.diff(product, y)
    assert sum(1 for _ in sp.preorder_traversal(rate)) <= rate_size(product, {x, y})
    assert rate_size(product, {z}) == 0


def test_a_flow_not_affine_in_its_branch_is_prepared_fast():
    text = raw({"x": "1e-3*(sign(x)+x+y+z+t)**150", "y": "1", "z": "1"}, "x y z")
    model = loads_model(text)
    start = time.perf_counter()
    with time_limit(10.0):
        mode = Definition(model.automaton).modes[0]
    assert time.perf_counter() - start < 5.0
    (info,) = mode.surface_info
    assert info.origin == "sign(x)" and not info.affine
    assert mode.jumps == [-1]  # the jump depends on the state


PRODUCT = "*".join(f"sin({i}*x+y)" for i in range(1, 41))


@pytest.mark.parametrize(
    "flow, guard, key, what",
    [
        ({"x": "1", "y": "1"}, PRODUCT, "automaton.edges[0].guard", "its second"),
        ({"x": f"sign({PRODUCT})", "y": "1"}, "x - 2", "automaton.modes.a", "the surface of"),
    ],
    ids=["guard", "surface"],
)
def test_derivatives_beyond_the_budget_are_refused_at_the_key(flow, guard, key, what):
    model = loads_model(raw(flow, "x y", guard), file="product.toml")
    with time_limit(10.0), pytest.raises(ExpressionError) as caught:
        model.simulate(t_end=0.1)
    assert caught.value.key == key and caught.value.file == "product.toml"
    assert caught.value.message.startswith(what) and f"{MAX_RATE_SIZE:,}" in str(caught.value)


def test_sympys_real_parts_are_taken_back():
    from hybridrill.kernels.source import kernel_source

    model = loads_model(raw({"x": "abs(exp(-x))"}, guard="exp(exp(exp(exp(x - 5)))) - 1e6"))
    assert model.automaton.modes["a"].flow["x"] == sp.exp(-sp.Symbol("x"))
    with time_limit(10.0):
        source = kernel_source(Definition(model.automaton))  # |exp(g)| is exp(re(g)) to sympy
    assert "re(" not in source


def test_a_guard_of_ten_nested_exp_ends_in_a_diagnosis():
    nested = "exp(" * 10 + "x" + ")" * 10  # infinite for every x: exp of 3.8e6 and up
    model = loads_model(raw({"x": "1"}, guard=f"{nested} - 100"))
    with time_limit(20.0), pytest.raises(SimulationStopped, match="guard of edge .* not finite"):
        model.simulate(t_end=1.0)


def test_many_surfaces_sliding_at_once_are_solved_numerically():
    n = 8
    flow = {
        f"x{i}": f"0.3*sin(t+{i}) - sign(x{i}) - 0.05*("
        + "+".join(f"sign(x{j})" for j in range(n) if j != i)
        + ")"
        for i in range(n)
    }
    init = {f"x{i}": 0.1 * (i + 1) for i in range(n)}
    model = loads_model(raw(flow, " ".join(flow), init=init))
    with time_limit(20.0):
        result = model.simulate(t_end=3.0)
    assert result.status == "completed"
    assert max(abs(v) for v in result.final_state.values()) < 1e-9  # all eight slide at 0


def test_couplings_beyond_the_mask_are_taken_as_not_sliding():
    terms = "+".join(f"sign(x-{i / 100})*sign(y-{i / 100})" for i in range(32))
    model = loads_model(raw({"x": f"1 + 0.001*({terms})", "y": "-1"}, "x y"))
    info = Definition(model.automaton).modes[0].surface_info
    assert len(info) == 64 and all(0 <= s.coupled < 2**63 for s in info)
    late = {k for k, s in enumerate(info) if k >= 63}
    for k, s in enumerate(info):  # each x-surface is multiplied by its y-surface
        partner = k + 1 if k % 2 == 0 else k - 1
        assert s.affine == (partner not in late)
