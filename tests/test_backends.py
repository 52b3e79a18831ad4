"""The two segment integrators: the same mode trace, the same closed forms, the same errors.

The event rules are one compiled implementation (:mod:`hybridrill.engine.rules`); the backends
differ in what integrates a segment: the compiled integrator inside the event loop (the
default), or scipy's solvers driven from Python. The guard-semantics and closed-form suites are
collected here a second time and run on the scipy backend (``HYBRIDRILL_BACKEND=scipy``), so
that both are held to the same tests.
"""

import math
import os

import numpy as np
import pytest
from conftest import EXAMPLES
from hypothesis import given
from hypothesis import strategies as st
from test_closed_forms import *  # noqa: F403 - run again on the scipy backend
from test_semantics import *  # noqa: F403

from hybridrill import (
    Edge,
    HybridAutomaton,
    Mode,
    ModelError,
    ZenoError,
    load_model,
    simulate,
    simulate_many,
)
from hybridrill.analysis import component_phases, stick_onsets
from hybridrill.components import drillstring as drillstring_graph
from hybridrill.options import SimulationOptions
from hybridrill.testing import drillstring_models, rig_models, simulate_case


@pytest.fixture(autouse=True)
def scipy_backend(monkeypatch):
    """Every simulation in this module that does not name a backend runs on scipy's."""
    monkeypatch.setenv("HYBRIDRILL_BACKEND", "scipy")


def _events(result):
    return [(s.t_end, s.edge) for s in result.trace if s.edge is not None]


@pytest.fixture(scope="module")
def drillstring():
    return load_model(EXAMPLES / "navarro2004.toml")


@pytest.mark.parametrize("omega", [16.0, 17.0, 5.0])
def test_same_mode_trace_as_scipy(drillstring, omega):
    """Same modes, same edges, and event times as close to an rtol 1e-12 reference as scipy's.
    At rtol 1e-8 the event times are known to a few 1e-6 s only (the angles are ~100 rad, and
    1e-8 of them moves a break-away by ~1e-6 s): the two integrators take scipy's steps but
    for rounding, and the rounding moves their events by that much (1.7e-6 s apart at
    Omega = 16, each 2-4e-6 s from the reference). About the same work."""
    reference = drillstring.simulate(
        parameters={"Omega": omega}, rtol=1e-12, atol=1e-14, backend="scipy"
    )
    runs = {
        backend: drillstring.simulate(
            parameters={"Omega": omega}, rtol=1e-8, atol=1e-10, backend=backend
        )
        for backend in ("scipy", "compiled")
    }
    scipy_run, compiled_run = runs["scipy"], runs["compiled"]
    assert compiled_run.status == scipy_run.status == "completed"
    assert compiled_run.trace.modes == scipy_run.trace.modes == reference.trace.modes
    truth = _events(reference)
    errors = {}
    for backend, run in runs.items():
        mine = _events(run)
        assert [e for _, e in mine] == [e for _, e in truth]
        errors[backend] = max(abs(x - y) for (x, _), (y, _) in zip(mine, truth))
    assert max(errors.values()) < 5e-6
    assert errors["compiled"] <= 2 * errors["scipy"] + 1e-6
    # the same steps but for rounding: a few steps in hundreds
    assert compiled_run.counters.n_rhs == pytest.approx(scipy_run.counters.n_rhs, rel=0.02)
    assert compiled_run.counters.n_steps == pytest.approx(scipy_run.counters.n_steps, rel=0.02)


def test_compiled_against_a_tight_reference(drillstring):
    """At rtol 1e-8 the compiled run is as close to an rtol 1e-12 reference as scipy's."""
    reference = drillstring.simulate(rtol=1e-12, atol=1e-14, backend="scipy")
    onsets = stick_onsets(component_phases(reference.trace, "bit"))
    grid = np.linspace(0.0, 100.0, 10001)
    errors = {}
    for backend in ("scipy", "compiled"):
        run = drillstring.simulate(rtol=1e-8, atol=1e-10, backend=backend)
        mine = stick_onsets(component_phases(run.trace, "bit"))
        assert len(mine) == len(onsets)
        assert np.max(np.abs(np.subtract(mine, onsets))) < 1e-5
        errors[backend] = np.max(np.abs(run(grid)[4] - reference(grid)[4]))
    assert errors["compiled"] < 1e-3
    assert errors["compiled"] <= 2 * errors["scipy"]


@pytest.mark.parametrize("method", ["RK45", "DOP853"])
def test_methods_match_scipy(method):
    ball = HybridAutomaton(
        ["h", "v"],
        [Mode("fall", {"h": "v", "v": "-9.81 - 0.1*v*Abs(v)"})],
        [Edge("fall", "fall", "h", "falling", reset={"v": "-0.8*v"})],
        initial_state={"h": 1.0, "v": 0.0},
    )
    from hybridrill import simulate

    runs = [simulate(ball, 3.0, method=method, backend=b) for b in ("scipy", "compiled")]
    assert runs[0].counters.n_rhs == runs[1].counters.n_rhs  # short segments: step for step
    times = [[s.t_end for s in r.trace] for r in runs]
    assert len(times[0]) == len(times[1]) > 5
    assert np.max(np.abs(np.subtract(*times))) < 1e-9


def test_dense_output_between_steps():
    """The compiled dense output is the same interpolant as scipy's."""
    from hybridrill import simulate

    spring = HybridAutomaton(
        ["x", "v"], [Mode("m", {"x": "v", "v": "-x"})], initial_state={"x": 1.0, "v": 0.0}
    )
    times = np.linspace(0.0, 10.0, 777)
    for method in ("RK45", "DOP853"):
        a, b = (simulate(spring, 10.0, method=method, backend=k) for k in ("scipy", "compiled"))
        assert np.max(np.abs(a(times) - b(times))) < 1e-12
        assert b(2.5)[0] == pytest.approx(math.cos(2.5), abs=1e-6)


def test_the_default_backend_is_the_compiled_one_where_it_can_be(monkeypatch):
    from hybridrill.options import with_settings

    monkeypatch.delenv("HYBRIDRILL_BACKEND")
    assert SimulationOptions().backend == "compiled"
    assert SimulationOptions(method="RK45").backend == "compiled"
    assert SimulationOptions(method="LSODA").backend == "scipy"
    assert with_settings(None, {"method": "Radau"}).backend == "scipy"  # chosen again
    assert with_settings(SimulationOptions(), {"method": "BDF"}).backend == "scipy"
    chosen = SimulationOptions(backend="compiled")
    with pytest.raises(ModelError, match="compiled backend integrates with RK45 or DOP853"):
        with_settings(chosen, {"method": "BDF"})  # chosen by the user: kept, and explained
    monkeypatch.setenv("HYBRIDRILL_BACKEND", "scipy")
    assert SimulationOptions().backend == "scipy"


def test_unsupported_method_is_a_clear_error():
    with pytest.raises(ModelError, match="compiled backend integrates with RK45 or DOP853"):
        SimulationOptions(backend="compiled", method="LSODA")
    with pytest.raises(ModelError, match="unknown backend 'fortran'"):
        SimulationOptions(backend="fortran")


def test_kernels_are_cached_on_disk_by_content(tmp_path):
    """A definition is compiled once per machine: the first process compiles the kernels of
    the model's distinct definitions (saying so on stderr), a second loads them silently."""
    import subprocess
    import sys

    from hybridrill.components import drillstring
    from hybridrill.engine.layout import layout_of
    from hybridrill.kernels.cache import kernel_dir

    (tmp_path / "engine").symlink_to(kernel_dir().parent / "engine")  # the event loop: reused
    script = (
        "from hybridrill import simulate; from hybridrill.components import drillstring;"
        "r = simulate(drillstring(4).compose(), 5.0); print(r.counters.n_transitions)"
    )
    env = {k: v for k, v in os.environ.items() if k != "HYBRIDRILL_QUIET"}
    env["HYBRIDRILL_CACHE"] = str(tmp_path)
    runs = [
        subprocess.run(
            [sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True
        )
        for _ in range(2)
    ]
    assert runs[0].stdout == runs[1].stdout
    compiled = [line for line in runs[0].stderr.splitlines() if "compiling the kernel" in line]
    # one kernel per distinct definition, however many instances it has
    layout = layout_of(drillstring(4).compose())
    distinct = {layout.kernel(i).key for i in range(len(layout.names))}
    assert len(layout.names) > len(distinct)
    assert len(compiled) == len(distinct)
    assert len(list((tmp_path / "kernels").glob("hybridrill_kernel_*.py"))) == len(distinct)
    assert "compiling" not in runs[1].stderr


def test_identical_components_share_one_kernel():
    from hybridrill.components import drillstring, inertia
    from hybridrill.engine.layout import layout_of
    from hybridrill.kernels.cache import kernel_of

    assert kernel_of(inertia().automaton) is kernel_of(inertia().automaton)
    layout = layout_of(drillstring(6).compose())
    definitions = set(layout.inst[:, 0].tolist())
    assert len(layout.names) > len(definitions)  # instances of one definition share it
    assert len(definitions) == len({layout.kernel(i).key for i in range(len(layout.names))})


def test_command_line_and_model_file_choose_the_backend(tmp_path, capsys):
    import json

    from hybridrill.cli import main

    model = str(EXAMPLES / "navarro2004.toml")
    runs = {}
    for backend in ("scipy", "compiled"):
        assert main(["run", model, "--json", "--backend", backend]) == 0
        runs[backend] = json.loads(capsys.readouterr().out)
    assert runs["compiled"]["n_events"] == runs["scipy"]["n_events"] == 52
    assert runs["compiled"]["metrics"]["stick_slip"] is True
    for key in ("stick_fraction", "period", "bit_speed_max"):
        scipy_value, compiled_value = (
            runs["scipy"]["metrics"][key],
            runs["compiled"]["metrics"][key],
        )
        assert compiled_value == pytest.approx(scipy_value, rel=1e-4)
    text = (EXAMPLES / "spring_bit.toml").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("[simulation]", '[simulation]\nbackend = "fortran"'))
    assert main(["run", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "bad.toml" in err and "simulation.backend" in err and "unknown backend" in err
    good = tmp_path / "good.toml"
    good.write_text(text.replace("[simulation]", '[simulation]\nbackend = "compiled"'))
    assert load_model(good).options().backend == "compiled"


def test_sweep_on_the_compiled_backend_classifies_as_scipy(tmp_path):
    from hybridrill.sweep import Sweep, parse_grid, read_rows

    grids = [parse_grid("Omega=5:17:3"), parse_grid("Wob0=0.5:1:2")]
    classes = {}
    for backend in ("scipy", "compiled"):
        out = tmp_path / f"{backend}.csv"
        Sweep(str(EXAMPLES / "navarro2004.toml"), grids, str(out), t_end=60.0,
              settings={"backend": backend}).run(jobs=2)  # fmt: skip
        rows = read_rows(out)[1]
        assert {r["status"] for r in rows} == {"completed"}
        classes[backend] = {(r["Omega"], r["Wob0"]): r["classification"] for r in rows}
    assert classes["compiled"] == classes["scipy"]
    assert set(classes["scipy"].values()) == {"stick_slip", "steady_slip"}


def test_every_case_of_the_paper_takes_the_same_edges_on_both_backends():
    """The paper's ten cases (both model files): the same classification and the same edges,
    at times as close to an rtol 1e-12 reference as the scipy backend's. (Surface restarts may
    differ: where the bit breaks away its acceleration starts at ~0, and a rounding-level
    difference of the entry state can flip the initial branch of ``|omega_b|``, undone by a
    restart at once; in case 4.1 the two backends' event times then lie on either side of the
    reference, 1.6e-6 and 1.8e-6 s from it.)"""
    from hybridrill.analysis import model_metrics
    from hybridrill.paper import CASES, load_paper_model

    models = {}
    for case in CASES:
        model = models.setdefault(case.model, load_paper_model(case.model))
        parameters = dict(case.parameters)
        reference = model.simulate(parameters=parameters, rtol=1e-12, atol=1e-14, backend="scipy")
        errors, kinds = {}, {}
        for backend in ("scipy", "compiled"):
            run = model.simulate(parameters=parameters, backend=backend)
            kinds[backend] = model_metrics(model, run)["classification"]
            mine, theirs = _events(run), _events(reference)
            assert [e for _, e in mine] == [e for _, e in theirs], (case.name, backend)
            errors[backend] = max((abs(a - b) for (a, _), (b, _) in zip(mine, theirs)), default=0)
        assert kinds["compiled"] == kinds["scipy"], case.name
        assert errors["compiled"] <= 2 * errors["scipy"] + 1e-7, (case.name, errors)


# -- the compiled event loop ---------------------------------------------------------------------
def test_the_event_loop_runs_a_whole_drillstring_run_in_one_call(drillstring):
    result = drillstring.simulate(parameters={"Omega": 16.0}, backend="compiled")
    assert result.counters.n_calls == 1  # the whole run, every event, in one call
    assert result.counters.n_transitions > 40
    again = drillstring.simulate(parameters={"Omega": 16.0}, backend="compiled")
    assert _events(again) == _events(result)  # and deterministic
    by_scipy = drillstring.simulate(parameters={"Omega": 16.0}, backend="scipy")
    assert by_scipy.counters.n_calls == by_scipy.counters.n_segments + 1  # one per segment


def test_a_sliding_motion_runs_in_the_loop_and_matches_scipy():
    system = HybridAutomaton(
        ["x"], [Mode("m", {"x": "-sign(x) + 2*sin(t)"})], initial_state={"x": 0.1}
    )
    runs = {
        b: simulate(system, 6.0, rtol=1e-10, atol=1e-12, backend=b) for b in ("scipy", "compiled")
    }
    a, b = runs["scipy"], runs["compiled"]
    assert b.counters.n_calls == 1
    assert a.counters.n_crossings == b.counters.n_crossings > 2
    np.testing.assert_allclose(
        [s.t_end for s in b.trace], [s.t_end for s in a.trace], rtol=0, atol=1e-9
    )
    times = np.linspace(0.0, 6.0, 61)
    np.testing.assert_allclose(b.trajectory(times), a.trajectory(times), rtol=0, atol=1e-8)


@pytest.mark.parametrize("e", [0.5, 0.8])
def test_zeno_found_in_the_loop_is_diagnosed_as_on_scipy(e):
    """The event-rate limit is one rule of the loop: the run stops at the same impact, with the
    same diagnosis, on both backends."""
    from test_closed_forms import ball

    stops = {}
    automaton = ball(e)
    for backend in ("scipy", "compiled"):
        with pytest.raises(ZenoError) as caught:
            simulate(automaton, 10.0, rtol=1e-10, atol=1e-12, backend=backend)
        stops[backend] = caught.value.result
    a, b = stops["scipy"], stops["compiled"]
    assert b.counters.n_calls == 1
    assert len(b.trace) == len(a.trace)
    assert b.message.split("cycling:")[1] == a.message.split("cycling:")[1] == " fall->fall (50x)"
    np.testing.assert_allclose(b.trace.times(), a.trace.times(), rtol=0, atol=1e-9)


def test_an_event_rate_limit_on_surface_crossings_names_them_as_on_scipy():
    """The event window names the restarts (the crossings are kept per event, not as bits, so
    a mode may have any number of surfaces)."""
    oscillator = HybridAutomaton(
        ["x", "v"],
        [Mode("m", {"x": "v", "v": "-400*x - 0.01*sign(v)"})],
        initial_state={"x": 1.0, "v": 0.0},
    )
    stops = {}
    for backend in ("scipy", "compiled"):  # a crossing every pi/20 s: 6.4 a second
        with pytest.raises(ZenoError) as caught:
            simulate(oscillator, 100.0, max_event_rate=5.0, backend=backend)
        stops[backend] = caught.value.result
    a, b = stops["scipy"], stops["compiled"]
    assert a.counters.n_crossings == b.counters.n_crossings == 50
    assert b.message.endswith("cycling: surface sign(v) (50x)")
    assert a.message.endswith("cycling: surface sign(v) (50x)")
    assert b.t_final == pytest.approx(a.t_final, abs=1e-9)


def test_simulate_many_gives_what_simulate_gives():
    from test_closed_forms import ball

    automaton = ball(0.8)
    points = [{"e": 0.5}, {"e": 0.7}, {"e": 0.9}]
    for backend in ("scipy", "compiled"):
        many = simulate_many(automaton, 1.0, points, rtol=1e-10, atol=1e-12, backend=backend)
        for point, result in zip(points, many):
            alone = simulate(
                automaton, 1.0, parameters=point, rtol=1e-10, atol=1e-12, backend=backend
            )
            assert result.status == alone.status == "completed"
            assert result.parameters["e"] == point["e"]
            assert _events(result) == _events(alone)
            assert result.counters == alone.counters
            assert result.timing["simulate_s"] >= 0.0
    # a run that stops is returned with its status, not raised
    stopped = simulate_many(automaton, 10.0, [{"e": 0.5}, {"e": 0.8}], backend="compiled")
    assert [r.status for r in stopped] == ["zeno", "zeno"]
    assert "Zeno behaviour" in stopped[0].message
    with pytest.raises(ModelError, match="unknown parameter"):
        simulate_many(automaton, 1.0, [{"e": 0.5}, {"E": 0.5}], backend="compiled")


def test_a_sweep_batch_gives_the_rows_of_single_runs():
    from hybridrill.sweep import run_point, run_points

    path = str(EXAMPLES / "navarro2004.toml")
    points = [{"Omega": omega, "Wob0": 1.0} for omega in (8.0, 16.0, 17.0)]
    settings = {"backend": "compiled"}
    alone = [run_point(path, p, t_end=40.0, settings=settings) for p in points]
    batch = run_points(path, points, t_end=40.0, settings=settings)
    for one, row in zip(alone, batch):
        assert {k: v for k, v in row.items() if k != "wall_s"} == pytest.approx(
            {k: v for k, v in one.items() if k != "wall_s"}, nan_ok=True
        )
    # an invalid point: only that point fails
    bad = {"Omega": 16.0, "bit.Jb": -1.0}  # violates Jb > 0
    rows = run_points(path, [points[0], bad], t_end=40.0, settings=settings)
    assert rows[0]["status"] == "completed"
    assert rows[1]["status"] == "error"
    assert "Jb" in rows[1]["message"]


@given(st.one_of(rig_models(backward=None), drillstring_models(sizes=(2,), wobs=("constant",))))
def test_the_compiled_loop_takes_the_edges_scipy_takes(case):
    """Random bits on a pipe (turned backwards too) and two-inertia strings: both backends
    take the same edges, at times within 5e-6 s, and end in the same state. (Examples: those
    of the hypothesis profile: 25 in CI, 300 with ``HYPOTHESIS_PROFILE=thorough``.) The
    backends' step sequences may part where the error norm is at rounding level (see the next
    test); the times then differ by the integration error, up to 1.2e-6 s measured at rtol
    1e-10 on a slow breakaway."""
    runs = [simulate_case(case, backend=b, rtol=1e-10, atol=1e-12) for b in ("scipy", "compiled")]
    a, b = (_events(run) for run in runs)
    assert [e for _, e in b] == [e for _, e in a]
    assert max((abs(x - y) for (x, _), (y, _) in zip(a, b)), default=0.0) < 5e-6
    assert runs[1].final_mode == runs[0].final_mode
    np.testing.assert_allclose(
        list(runs[1].final_state.values()), list(runs[0].final_state.values()), rtol=1e-5, atol=1e-7
    )


def test_the_backends_part_by_rounding_where_the_error_norm_is_rounding():
    """Found by the test above: a string whose table accelerates at a nearly constant rate from
    rest. The true local error of the first steps is zero, so the error norm is rounding, and
    the compiled sums (in loop order) and numpy's dot products round differently: here, from
    the second step the step sizes differ. Both are accurate to their tolerance: against an
    rtol 1e-13 reference the breakaway was 1.2e-6 s late on the scipy backend, 1e-9 s on the
    compiled one (on this machine; the rounding of dot products is the platform's)."""
    parameters = {"Omega": 2.75, "k": 0.049787068367863944, "c": 0.0078125}
    settings = {
        "table.Jr": 0.25, "table.cr": 0.125, "table.Tcr": 0.0, "pid.Kp": 1.0, "pid.Kd": 13.0,
        "pid.Ki": 6.0, "pid.umax": 15.0, "bit.Jb": 0.1353352832366127, "bit.cb": 0.0,
        "bit.Dv": 6.14421235332821e-06, "bit.Rb": 1.0, "bit.mu_sb": 1.0, "bit.mu_cb": 0.5,
        "bit.gamma_b": 1.0,
    }  # fmt: skip
    model = drillstring_graph(2, parameters=parameters).compose()

    def breakaway(backend, rtol, atol):
        run = simulate(model, 8.0, parameters=settings, backend=backend, rtol=rtol, atol=atol)
        return run, run.trace.times("bit.stick->transition")[0]

    reference = breakaway("scipy", 1e-13, 1e-15)[1]
    scipy_run, scipy_time = breakaway("scipy", 1e-10, 1e-12)
    compiled_run, compiled_time = breakaway("compiled", 1e-10, 1e-12)
    assert scipy_run.trajectory.t[1] == compiled_run.trajectory.t[1]  # the same first step
    # where they part depends on how the platform's dot products round (here from the second
    # step); both stay within the integration error of the reference (1.2e-6 s measured)
    assert [v.edge for v in scipy_run.trace] == [v.edge for v in compiled_run.trace]
    assert abs(compiled_time - reference) < 2e-6
    assert abs(scipy_time - reference) < 2e-6


def test_a_long_run_pauses_the_loop_and_goes_on_unchanged(drillstring):
    """After ``CHUNK`` steps the loop returns at a checkpoint, so that its records do not pile
    up in memory; the run goes on from there as if nothing had happened."""
    from hybridrill.engine.state import CHUNK

    settings = dict(parameters={"Omega": 16.0}, t_end=1400.0, rtol=1e-8, atol=1e-10)
    compiled_run = drillstring.simulate(backend="compiled", **settings)
    assert compiled_run.counters.n_steps > CHUNK
    assert compiled_run.counters.n_calls >= 2  # it paused
    scipy_run = drillstring.simulate(backend="scipy", **settings)
    a, b = _events(scipy_run), _events(compiled_run)
    assert [e for _, e in b] == [e for _, e in a]
    assert max(abs(x - y) for (x, _), (y, _) in zip(a, b)) < 1e-5
