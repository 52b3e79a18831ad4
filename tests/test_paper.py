"""The paper's cases from rest, its steady slip in closed form, and exact composition."""

import math

import numpy as np
import pytest
import sympy as sp
from conftest import EXAMPLES

from hybridrill import Edge, HybridAutomaton, Mode, simulate
from hybridrill.analysis import model_metrics
from hybridrill.io.modelfile import load_model
from hybridrill.paper import CASES, FIGURES, reproduce, run_case

NAVARRO = EXAMPLES / "navarro2004.toml"


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_every_case_of_the_paper_from_rest(case):
    run = run_case(case)
    assert run.result.status == "completed"
    assert run.metrics["stick_slip"] == case.stick_slip, case.claim
    if case.stick_slip:
        assert run.metrics["period"] is not None and run.metrics["stick_fraction"] > 0.3
        assert run.metrics["bit_speed_min"] == 0.0  # held in stick
        assert run.metrics["bit_speed_max"] > 3 * case.parameters.get("Omega", 16.0)
    else:
        assert run.metrics["stick_fraction"] == 0.0


def test_steady_slip_at_omega_17_matches_the_equilibrium():
    model = load_model(NAVARRO)
    result = model.simulate(parameters={"Omega": 17.0}, t_end=300.0, rtol=1e-10, atol=1e-12)
    p, x = result.parameters, result.final_state
    Omega = p["Omega"]
    friction = (
        p["bit.Rb"]
        * p["Wob0"]
        * (p["bit.mu_cb"] + (p["bit.mu_sb"] - p["bit.mu_cb"]) * math.exp(-p["bit.gamma_b"] * Omega))
    )
    assert x["bit.omega"] == pytest.approx(Omega, rel=1e-6)
    assert x["table.omega"] == pytest.approx(Omega, rel=1e-6)
    twist = x["table.phi"] - x["bit.phi"]
    assert twist == pytest.approx((p["bit.cb"] * Omega + friction) / p["pipe.k"], rel=1e-6)
    expected_u = (p["table.cr"] + p["bit.cb"]) * Omega + p["table.Tcr"] + friction
    u = result.automaton  # the control torque is an output: evaluate it at the end
    from hybridrill.signals import signals

    final_u = signals(result, ["u"], np.array([result.t_final]), model.outputs)["u"][0]
    assert final_u == pytest.approx(expected_u, rel=1e-6)
    assert u.mode_label(result.final_mode)["bit"] == "slip"


def test_steady_slip_parameters_from_the_command_line_override():
    model = load_model(NAVARRO)
    result = model.simulate(parameters={"Omega": 17.0}, t_end=100.0)
    metrics = model_metrics(model, result)
    assert metrics["stick_slip"] is False
    assert metrics["bit_speed_mean"] == pytest.approx(17.0, rel=1e-3)


# -- the port-graph model against a hand-written single automaton ---------------------------
def hand_written(p):
    """Model (1)-(6) with Kw = ka = ca = 0, written out by hand: 3 bit modes x 3 PID modes."""
    Jr, cr, Tcr, k, c = p["table.Jr"], p["table.cr"], p["table.Tcr"], p["pipe.k"], p["pipe.c"]
    Jb, cb, Dv = p["bit.Jb"], p["bit.cb"], p["bit.Dv"]
    Ts = p["bit.Rb"] * p["Wob0"] * p["bit.mu_sb"]
    Omega, Kp, Kd, Ki, umax = p["Omega"], p["pid.Kp"], p["pid.Kd"], p["pid.Ki"], p["pid.umax"]
    Te = f"({c}*(wr - wb) + {k}*(pr - pb) - {cb}*wb)"
    raw = f"({Kp}*({Omega}*t - pr) + {Kd}*({Omega} - wr) + {Ki}*y)"
    slip = (
        f"{p['bit.Rb']}*{p['Wob0']}*({p['bit.mu_cb']} + ({p['bit.mu_sb']} - {p['bit.mu_cb']})"
        f"*exp(-{p['bit.gamma_b']}*abs(wb)))*sign(wb)"
    )
    friction = {"stick": Te, "transition": f"{Ts}*sign({Te})", "slip": slip}
    control = {"linear": raw, "high": str(umax), "low": str(-umax)}
    modes, edges = [], []
    for b, tf in friction.items():
        for s, u in control.items():
            modes.append(
                Mode(
                    f"{s}_{b}",
                    {
                        "pr": "wr",
                        "wr": f"({u} - {c}*(wr - wb) - {k}*(pr - pb) - {cr}*wr "
                        f"- {Tcr}*sign(wr))/{Jr}",
                        "y": f"{Omega}*t - pr",
                        "pb": "wb",
                        "wb": f"({Te} - {tf})/{Jb}",
                    },
                )
            )
    for s in control:
        edges += [
            Edge(f"{s}_stick", f"{s}_transition", f"abs({Te}) - {Ts}", "rising"),
            Edge(f"{s}_transition", f"{s}_slip", f"abs(wb) - {Dv}", "rising"),
            Edge(
                f"{s}_transition", f"{s}_stick", f"abs({Te}) - {Ts}", "falling", reset={"wb": "0"}
            ),
            Edge(
                f"{s}_slip",
                f"{s}_stick",
                f"abs(wb) - {Dv}",
                "falling",
                reset={"wb": "0"},
                condition=f"abs({Te}) <= {Ts}",
            ),
            Edge(
                f"{s}_slip",
                f"{s}_transition",
                f"abs(wb) - {Dv}",
                "falling",
                reset={"wb": "0"},
                condition=f"abs({Te}) > {Ts}",
            ),
        ]
    for b in friction:
        edges += [
            Edge(f"linear_{b}", f"high_{b}", f"{raw} - {umax}", "rising"),
            Edge(f"high_{b}", f"linear_{b}", f"{raw} - {umax}", "falling"),
            Edge(f"linear_{b}", f"low_{b}", f"{raw} + {umax}", "falling"),
            Edge(f"low_{b}", f"linear_{b}", f"{raw} + {umax}", "rising"),
        ]
    return HybridAutomaton(["pr", "wr", "y", "pb", "wb"], modes, edges, initial_mode="linear_stick")


def test_composition_gives_the_same_equations_in_every_mode():
    """Every product mode of the port graph has the hand-written flow and guards (evaluated as
    written, at random states and times)."""
    flat = load_model(NAVARRO).automaton
    single = hand_written(dict(flat.parameters))
    params = {flat.symbols[n]: v for n, v in flat.parameters.items()}
    rename = dict(zip(flat.state_symbols, single.state_symbols))
    rng = np.random.default_rng(1)
    args = [single.symbols["t"], *single.state_symbols]
    for pid in ("linear", "high", "low"):
        for bit in ("stick", "transition", "slip"):
            key = ("run", pid, "run", bit, "run", "run", "run")
            ours = [e.xreplace(params).xreplace(rename) for e in flat.mode(key).flow.values()]
            theirs = list(single.mode(f"{pid}_{bit}").flow.values())
            guards = {e.name.split(".")[1]: e.guard for e in flat.edges_from(key)}
            hand_guards = {}
            for e in single.edges_from(f"{pid}_{bit}"):
                (s_pid, s_bit), (t_pid, t_bit) = e.source.split("_"), e.target.split("_")
                label = f"{s_bit}->{t_bit}" if s_bit != t_bit else f"{s_pid}->{t_pid}"
                hand_guards[label] = e.guard
            assert set(guards) == set(hand_guards)
            names = sorted(guards)
            ours += [guards[n].xreplace(params).xreplace(rename) for n in names]
            theirs += [hand_guards[n] for n in names]
            f, g = sp.lambdify(args, ours), sp.lambdify(args, theirs)
            for _ in range(50):
                point = [rng.uniform(0, 100), *rng.normal(0, 20, 5)]
                np.testing.assert_allclose(f(*point), g(*point), rtol=1e-12, atol=1e-12)


def test_composition_gives_the_same_run():
    """The port-graph model and the hand-written automaton give the same mode trace, event
    times and trajectories. ``max_step`` keeps the dense-output interpolation error of both
    runs far below the comparison: without it, two correct runs on different step grids differ
    by about 1e-8 between steps, whatever the model."""
    model = load_model(NAVARRO)
    settings = dict(rtol=1e-12, atol=1e-14, max_step=0.05)
    graph_run = model.simulate(t_end=60.0, **settings)
    hand_run = simulate(hand_written(dict(graph_run.parameters)), 60.0, **settings)
    graph_modes = [(s.label["pid"], s.label["bit"]) for s in graph_run.trace]
    hand_modes = [tuple(s.mode.split("_")) for s in hand_run.trace]
    assert graph_modes == hand_modes
    assert len(graph_modes) > 20
    np.testing.assert_allclose(
        [s.t_end for s in graph_run.trace], [s.t_end for s in hand_run.trace], rtol=0, atol=1e-9
    )
    times = np.linspace(0.0, 60.0, 6001)
    # the flat states are (table.phi, table.omega, pid.y, bit.phi, bit.omega)
    np.testing.assert_allclose(graph_run(times), hand_run(times), rtol=1e-9, atol=1e-9)


def test_figures_and_tables(tmp_path):
    runs = reproduce(str(tmp_path), progress=lambda line: None)
    assert all(run.agrees for run in runs.values())
    for figure in FIGURES:
        png = tmp_path / f"fig{figure.name.replace('.', '_')}.png"
        assert png.stat().st_size > 10_000
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    table = (tmp_path / "cases.md").read_text()
    assert table.count("\n| ") == len(CASES) + 1
    assert (tmp_path / "cases.csv").read_text().count("\n") == len(CASES) + 1
    # the one part of a claim not reproduced, reported as such
    assert "backward bit motion: min omega_b = 0 rad/s [DISAGREE]" in table
