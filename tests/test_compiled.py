"""The compiled backend: the same mode trace as scipy's, the closed forms, its errors.

The guard-semantics and closed-form suites are collected here a second time and run on the
compiled backend (``HYBRIDRILL_BACKEND=compiled``), so that both backends are held to the same
tests. Skipped without numba (``pip install "hybridrill[fast]"``).
"""

import math

import numpy as np
import pytest

pytest.importorskip("numba")

from conftest import EXAMPLES  # noqa: E402
from test_closed_forms import *  # noqa: E402,F403 - run again on the compiled backend
from test_semantics import *  # noqa: E402,F403

from hybridrill import Edge, HybridAutomaton, Mode, ModelError, SolverError, load_model  # noqa: E402
from hybridrill.analysis import component_phases, stick_onsets  # noqa: E402
from hybridrill.options import SimulationOptions  # noqa: E402

# where scipy's flow raises, the kernel's returns NaN: the message differs (see below)
del test_flow_that_cannot_be_evaluated_keeps_the_run_so_far  # noqa: F821


@pytest.fixture(autouse=True)
def compiled_backend(monkeypatch):
    """Every simulation in this module runs on the compiled backend by default."""
    monkeypatch.setenv("HYBRIDRILL_BACKEND", "compiled")


def _events(result):
    return [(s.t_end, s.edge) for s in result.trace if s.edge is not None]


@pytest.fixture(scope="module")
def drillstring():
    return load_model(EXAMPLES / "navarro2004.toml")


@pytest.mark.parametrize("omega", [16.0, 17.0, 5.0])
def test_same_mode_trace_as_scipy(drillstring, omega):
    """Same modes, same edges, event times within 1e-6 s at rtol 1e-8 (the issue's target);
    and, as the integrator is scipy's step for step, about the same work. (The trajectories
    are compared with a tight reference below: pointwise, two runs whose events differ by
    1e-7 s differ a lot right at the events.)"""
    runs = {
        backend: drillstring.simulate(
            parameters={"Omega": omega}, rtol=1e-8, atol=1e-10, backend=backend
        )
        for backend in ("scipy", "compiled")
    }
    scipy_run, compiled_run = runs["scipy"], runs["compiled"]
    assert compiled_run.status == scipy_run.status == "completed"
    assert compiled_run.trace.modes == scipy_run.trace.modes
    a, b = _events(scipy_run), _events(compiled_run)
    assert [e for _, e in a] == [e for _, e in b]
    assert max(abs(x - y) for (x, _), (y, _) in zip(a, b)) < 1e-6
    # the same steps but for rounding: over long segments the step sequences drift apart a
    # little (a few steps in hundreds)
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


def test_unsupported_method_is_a_clear_error():
    with pytest.raises(ModelError, match="compiled backend integrates with RK45 or DOP853"):
        SimulationOptions(backend="compiled", method="LSODA")
    with pytest.raises(ModelError, match="unknown backend 'fortran'"):
        SimulationOptions(backend="fortran")


def test_missing_numba_is_a_clear_error(monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "numba" else real(name, *a)
    )
    with pytest.raises(ModelError, match=r"pip install 'hybridrill\[fast\]'"):
        SimulationOptions(backend="compiled")


def test_flow_that_cannot_be_evaluated_stops_with_the_run_so_far():
    """Where scipy's flow raises (``log`` of a negative number), the kernel's gives NaN: the
    integrator rejects the steps until it cannot go on, and the run is kept up to there."""
    from hybridrill import simulate

    system = HybridAutomaton(
        ["x", "y"], [Mode("m", {"x": "-1", "y": "log(x)"})], initial_state={"x": 1.0, "y": 0.0}
    )
    with pytest.raises(SolverError, match="step size") as caught:
        simulate(system, 3.0, backend="compiled")
    result = caught.value.result
    assert result.status == "failed"
    assert result.t_final == pytest.approx(1.0, abs=1e-6)
    assert result.trajectory(0.5)[0] == pytest.approx(0.5)


def test_kernels_are_cached_on_disk(tmp_path):
    """A second process loads the model's numba callbacks from the cache, not compiles them."""
    import json
    import os
    import subprocess
    import sys

    script = (
        "import json; from hybridrill import load_model;"
        "from hybridrill.compile import compile_automaton;"
        "from hybridrill.compiled import kernel;"
        f"m = load_model({str(EXAMPLES / 'spring_bit.toml')!r});"
        "m.simulate(backend='compiled', t_end=5.0);"
        "k = kernel(compile_automaton(m.automaton), m.automaton.initial_mode);"
        "print(json.dumps([k.module.flow.cache_hits, k.module.event_values.cache_hits]))"
    )
    env = {**os.environ, "HYBRIDRILL_CACHE": str(tmp_path)}
    hits = [
        json.loads(
            subprocess.run(
                [sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True
            ).stdout
        )
        for _ in range(2)
    ]
    assert hits == [[0, 0], [1, 1]]  # compiled by the first process, loaded by the second
    kernels = tmp_path / "kernels"
    assert len(list(kernels.glob("hybridrill_kernel_*.py"))) == 1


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
