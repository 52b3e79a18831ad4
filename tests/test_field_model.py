"""The field string as a model file (``examples/aarsnes2018.toml``): its ``[string]`` table,
structural parameters, errors, and what analysis reads from its runs without dense output."""

import json
import math

import numpy as np
import pytest
from conftest import EXAMPLES

import hybridrill.trace as trace_module
from hybridrill import load_model, loads_model
from hybridrill.analysis import model_metrics, stuck_fraction, stuck_mask
from hybridrill.analysis.field import STRING_METRICS
from hybridrill.cli import main
from hybridrill.components import field_string, synthetic_geometry
from hybridrill.components.field import stable_step
from hybridrill.errors import ModelError, ModelFileError
from hybridrill.signals import stored_signals

AARSNES = EXAMPLES / "aarsnes2018.toml"
TEXT = AARSNES.read_text()


@pytest.fixture(scope="module")
def small():
    """40 cells, 6 s at 60 rpm: the start-up and the first release of the deviated part."""
    model = load_model(AARSNES, parameters={"cells": 40})
    return model, model.simulate(t_end=6.0)


def test_the_example_builds_the_synthetic_string():
    model = load_model(AARSNES, parameters={"cells": 40})
    layout = model.string
    assert layout.cells == tuple(f"cell{i}" for i in range(1, 41))
    assert model.structural == {"cells", "MD"}
    assert model.outputs["w_bit"] == "cell40.omega"
    assert layout.geometry.length == 2500.0
    assert layout.x[0] == pytest.approx(2500.0 / 80) and layout.x[-1] == pytest.approx(2500 - 31.25)
    geometry = synthetic_geometry(2500.0)
    assert layout.geometry.breakoff_torque(0.3) == pytest.approx(geometry.breakoff_torque(0.3))
    assert model.settings["dt"] == stable_step(geometry, 40, mu=0.3, w_c=1.0)


def test_the_file_and_the_python_builder_make_the_same_components():
    model = load_model(AARSNES, parameters={"cells": 25, "MD": 2000.0})
    graph = field_string(synthetic_geometry(2000.0), 25)
    assert model.string.geometry.length == 2000.0
    assert set(model.graph.components) == set(graph.components)
    parameters = {**model.parameters}
    for name in ("cell7", "cell25", "pipe0", "pipe24"):  # numbers or expressions of parameters
        a, b = model.graph.values(name), graph.values(name)
        assert a.keys() == b.keys()
        for key in a:
            x = float(a[key].subs(parameters)) if hasattr(a[key], "subs") else a[key]
            y = float(b[key].subs(parameters)) if hasattr(b[key], "subs") else b[key]
            assert x == pytest.approx(y, rel=1e-12), (name, key)


def test_a_structural_parameter_is_refused_by_simulate_and_rebuilt_by_load():
    model = load_model(AARSNES, parameters={"cells": 10})
    with pytest.raises(ModelError, match="cells shapes the model.*load_model"):
        model.simulate(parameters={"cells": 20}, t_end=0.1)
    assert len(load_model(AARSNES, parameters={"cells": 12}).string.cells) == 12
    with pytest.raises(ModelError, match="unknown parameter 'cels'"):
        load_model(AARSNES, parameters={"cels": 12})


def test_set_cells_on_the_command_line_rebuilds_the_string(capsys):
    code = main(
        ["run", str(AARSNES), "--set", "cells=30", "--set", "rpm=20", "--t-end", "1", "--json"]
    )
    assert code == 0
    document = json.loads(capsys.readouterr().out)
    final = document["final_state"]
    assert "cell30.omega" in final and "cell31.omega" not in final
    assert document["parameters"]["rpm"] == 20.0


def test_the_run_summary_of_a_thousand_states_stays_short(capsys):
    assert main(["run", str(AARSNES), "--set", "cells=200", "--t-end", "1"]) == 0
    out = capsys.readouterr().out
    assert len(out) < 6000
    assert "more states: --json has them all" in out
    assert "stick 80" in out  # a census of the modes: 80 cells of the deviated part stuck


def _with(old: str, new: str) -> str:
    assert old in TEXT
    return TEXT.replace(old, new)


@pytest.mark.parametrize(
    "text, where, what",
    [
        (_with('cells = "cells"', "cells = 0"), "string.cells", "whole number of cells"),
        (_with('cells = "cells"', "cells = 2.5"), "string.cells", "whole number of cells"),
        (_with('cells = "cells"', 'cells = "cells*1e9"'), "string.cells", "from 1 to"),
        (_with('cells = "cells"', 'cells = "cells"\ncelss = 3'), "string", "celss"),
        (_with('length = "MD - 230"', 'length = "MDD - 230"'), "length", "MDD"),
        (_with('length = "MD - 230"', 'length = "230 - MD"'), "length", "positive"),
        (_with("od = 0.146529\n", ""), "od", "missing required key 'od'"),
        (_with('top = "top"', 'top = "tower"'), "string", "tower"),
        (_with("md = [0.0, 1500.0, 2100.0]", "md = [0.0, 1500.0]"), "string.well", "as many"),
        (_with("md = [0.0, 1500.0, 2100.0]", 'md = "deep"'), "string.well.md", "array"),
        (_with("md = [0.0", 'survey = "w.csv"\nmd = [0.0'), "string.well", "either survey"),
        (_with('mu = "mu"', 'mu = "nu"'), "string.mu", "nu"),
        (_with('mu = "mu"\n', ""), "string", "missing required key 'mu'"),
    ],
)
def test_a_bad_string_table_names_the_file_and_the_key(text, where, what):
    with pytest.raises(ModelError) as caught:  # a ModelFileError, or an ExpressionError
        loads_model(text, file="field.toml")
    message = str(caught.value)
    assert message.startswith("field.toml") and where in message and what in message, message


def test_a_string_needs_components_to_hang_from():
    text = """
[automaton]
states = ["x"]
initial_mode = "a"
initial_state = { x = 0.0 }
[automaton.modes.a]
flow = { x = "1" }
[string]
cells = 3
"""
    with pytest.raises(ModelFileError, match="needs \\[components"):
        loads_model(text, file="raw.toml")


def test_a_survey_file_gives_the_same_well(tmp_path):
    (tmp_path / "well.csv").write_text("md,inclination\n0,0\n1500,0\n2100,60\n")
    text = _with(
        "md = [0.0, 1500.0, 2100.0]\ninclination = [0.0, 0.0, 60.0]", 'survey = "well.csv"'
    )
    path = tmp_path / "model.toml"
    path.write_text(text)
    model = load_model(path, parameters={"cells": 8})
    assert model.string.geometry.friction(0, 2500) == pytest.approx(
        synthetic_geometry(2500.0).friction(0, 2500), rel=1e-14
    )
    (tmp_path / "well.csv").write_text("depth,inc\n0,0\n")
    with pytest.raises(ModelFileError, match="string.well.survey.*md and inclination"):
        load_model(path, parameters={"cells": 8})


def test_signals_from_stored_points_without_dense_output(small):
    """The motor torque evaluated from the stored states, by hand, is what the model's output
    kernels give at the stored points (the stepping solver keeps no dense output)."""
    model, result = small
    assert result.trajectory.interpolants is None
    names = ["tau_m", "speed_control.w_sp", "speed_control.z", "top.omega"]
    times, values = stored_signals(result, names, (1.0, 6.0), model.outputs)
    assert times.min() >= 1.0 and times.max() <= 6.0 and len(times) > 100
    kp, ki = model.parameters["kp"], model.parameters["ki"]
    by_hand = (
        kp * (values["speed_control.w_sp"] - values["top.omega"]) + ki * values["speed_control.z"]
    )
    assert np.allclose(values["tau_m"], by_hand, rtol=1e-12, atol=1e-9)


def test_the_stuck_fraction_counts_the_cells_in_stick(small):
    model, result = small
    layout = model.string
    times, fraction = stuck_fraction(result, layout)
    probe = np.array([0.0, 0.5, 1.7, 3.3, 5.9])
    expected = []
    for t in probe:
        count = sum(
            1
            for cell in layout.cells
            if "stick" in (visits := result.trace.component(cell)).modes
            and visits.modes[int(np.searchsorted(visits.t_start, t, side="right")) - 1] == "stick"
        )
        expected.append(count / len(layout.cells))
    got = fraction[np.searchsorted(times, probe, side="right") - 1]
    assert np.allclose(got, expected)
    assert np.allclose(stuck_mask(result, layout, probe).mean(axis=1), expected)
    assert fraction[0] == pytest.approx(16 / 40)  # the deviated part (below 1,500 m) at rest


def test_mode_vectors_from_checkpoints_are_those_replayed(small, monkeypatch):
    """A trace keeps the mode vector only every few events (bounded memory): any visit's is
    its checkpoint and the transitions since, the same as replaying from the start."""
    _, result = small
    trace = result.trace
    rows = trace.transition_table
    for entries in (37, 1000, 10**7):
        monkeypatch.setattr(trace_module, "CHECKPOINT_ENTRIES", entries)
        trace.__dict__.pop("_checkpoints", None)
        visits = np.random.default_rng(entries).integers(0, len(trace), 200)
        got = trace._visits(visits)
        for k, v in enumerate(visits.tolist()):
            vector = trace.initial.copy()
            for i, target in rows[: trace._first[v], [0, 3]].tolist():
                vector[i] = target
            assert (got[k] == vector).all()
    trace.__dict__.pop("_checkpoints", None)


def test_metrics_of_the_string(small):
    model, result = small
    metrics = model_metrics(model, result, (3.0, 6.0))
    assert set(metrics) == {"window", "classification", *STRING_METRICS}  # the sweep's columns
    times, values = stored_signals(result, ["tau_m"], (3.0, 6.0), model.outputs)
    assert metrics["torque_max"] == values["tau_m"].max()
    assert metrics["torque_min"] == values["tau_m"].min()
    assert metrics["window"] == [3.0, 6.0]
    assert metrics["classification"] in ("stick_slip", "irregular", "steady_slip", "stuck")
    assert 0.0 <= metrics["stuck_fraction_mean"] <= metrics["stuck_fraction_max"] <= 1.0
    assert math.isfinite(metrics["breakoff_torque"])


BIT = """
[components.bit]            # the bit of Navarro-Lopez & Suarez (2004) at field scale
type = "bit"
law = "constant"
Jb = 40.0
cb = 0.0
Dv = 0.05
Rb = 0.1
Tsb = 1500.0                # N m, static
mu_b = 0.5                  # slip torque mu_b Wob Rb = 1,000 N m

[components.wob]
type = "constant_wob"
Wob0 = 2e4

[[connections]]
from = "wob.force"
to = "bit.wob"
"""


def test_the_2004_bit_as_the_bottom_end(tmp_path):
    text = _with("[string]                    #", BIT + "\n[string]                    #")
    text = text.replace('top = "top"\n', 'top = "top"\nbottom = "bit"\n', 1)
    text = text.replace('w_bit = "last_cell.omega"', 'w_bit = "bit.omega"')
    model = loads_model(text, file="bit.toml", parameters={"cells": 20})
    layout = model.string
    assert layout.bottom == "bit" and "pipe20" in model.graph.components
    # the last spring spans the lowest half cell: its compliance is that of the collars
    collars = layout.geometry.sections[-1]
    k = model.graph.values("pipe20")["k"]
    assert k == pytest.approx(collars.polar_moment * collars.G / (2500 / 40), rel=1e-12)
    result = model.simulate(t_end=8.0)
    assert result.status == "completed"
    modes = set(result.trace.component("bit").modes)
    assert modes >= {"stick", "transition"}  # the bit breaks free (static torque 1,500 N m)
    metrics = model_metrics(model, result, (4.0, 8.0))
    times, values = stored_signals(result, ["bit.omega"], (4.0, 8.0))
    assert metrics["bit_speed_max"] == values["bit.omega"].max()


def test_the_reproduction_writes_every_figure_and_table(tmp_path):
    """``hybridrill reproduce aarsnes2018`` on a small string and short runs: every figure,
    the maps' results and the table are written; a setting two figures share runs once."""
    from hybridrill.aarsnes2018 import reproduce

    lines = []
    runs = reproduce(
        str(tmp_path),
        lines.append,
        cells=24,
        trend_cells=24,
        map_cells=24,
        map_rpm=(20.0, 60.0),
        map_f_rat=(0.65, 1.0),
        jobs=1,
        t_end=12.0,
    )
    for name in (
        "fig5_startup",
        "fig6_7_profiles",
        "space_time",
        "fig9_11_trends",
        "map_rpm_f_rat",
    ):
        assert (tmp_path / f"{name}.png").stat().st_size > 10_000
    table = (tmp_path / "aarsnes2018.md").read_text()
    assert "| 20 rpm |" in table and "## Map: soft" in table
    assert runs["mu 0.3"].result is runs["rpm 20 (24 cells)"].result  # run once
    assert len((tmp_path / "map_stiff.csv").read_text().splitlines()) == 5  # header + 4 points
    assert any(line.startswith("wrote ") for line in lines)


def test_plot_of_a_field_string_and_of_a_run_without_dense_output(tmp_path, capsys):
    """``hybridrill plot`` draws a string's surface torque, speeds and stuck fraction from the
    points the run stored; any other model's figure, from a run that kept no dense output,
    is drawn from its stored points too."""
    from hybridrill.plotting import plot_run

    out = tmp_path / "field.png"
    code = main(["plot", str(AARSNES), "--set", "cells=20", "--t-end", "3", "--out", str(out)])
    assert code == 0 and out.stat().st_size > 10_000
    ball = load_model(EXAMPLES / "bouncing_ball.toml")
    result = ball.simulate(t_end=2.0, solver="stepping", dt=1e-3)
    assert result.trajectory.interpolants is None
    plot_run(ball, result, tmp_path / "ball.png")
    assert (tmp_path / "ball.png").stat().st_size > 10_000


def test_show_of_a_field_string_is_short(capsys):
    """``show`` describes the top drive, one component of each kind in the string, and the
    string in a few lines, not 2,000 components."""
    assert main(["show", str(AARSNES)]) == 0
    out = capsys.readouterr().out
    assert len(out.splitlines()) < 150
    assert "string: 1000 cells (cell1 ... cell1000, 2.5 m each)" in out
    assert "break-off torque (integral Fc dx): 9639.5 N m at mu = 0.3" in out
    assert "[cell601" in out and "[cell602" not in out  # the first contact cell, and no more


def test_a_long_run_says_how_far_it_is(capsys):
    """``hybridrill run`` says on stderr how far a run is after 2 s, then every 5 s, and how it
    ended; a short run says nothing."""
    from hybridrill.cli import _Progress

    progress = _Progress("field", 60.0)
    for t, wall in ((1.0, 0.5), (5.0, 2.1), (6.0, 3.0), (30.0, 7.2), (31.0, 8.0)):
        progress(t, wall)
    err = capsys.readouterr().err.splitlines()
    assert err == [
        "hybridrill: field: t = 5 of 60 s after 2.1 s",
        "hybridrill: field: t = 30 of 60 s after 7.2 s",
    ]
    quiet = _Progress("short", 1.0)
    quiet(0.5, 0.1)
    assert capsys.readouterr().err == ""
