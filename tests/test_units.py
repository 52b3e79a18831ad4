"""Units: the components' and the [units] table's, on the axes of `hybridrill plot` and of the
paper's figures; the figures' y ranges, insets and titles."""

import numpy as np
import pytest
from conftest import EXAMPLES

from hybridrill import ModelFileError
from hybridrill.io.modelfile import load_model, loads_model
from hybridrill.paper import CASES, FIGURES, START_UP, load_paper_model, run_case
from hybridrill.plotting import INSET_SHARE, plot_panels, plot_run
from hybridrill.units import signal_units

NAVARRO = EXAMPLES / "navarro2004.toml"
THERMOSTAT = EXAMPLES / "thermostat.toml"


def test_units_of_the_library_come_from_the_ports_and_the_components():
    units = signal_units(load_model(NAVARRO))
    assert units["t"] == "s"
    assert (units["bit.omega"], units["table.phi"], units["bit.T_b"]) == ("rad/s", "rad", "N m")
    assert (units["omega_b"], units["u"], units["Wob"]) == ("rad/s", "N m", "N")  # aliases
    assert units["Omega"] == "rad/s"  # the PID's reference, which the model's Omega drives
    assert "Kw" not in units  # no component says it


def test_a_units_table_names_time_states_and_parameters():
    units = signal_units(load_model(THERMOSTAT))
    assert (units["t"], units["T"], units["q"]) == ("min", "°C", "K/min")
    text = NAVARRO.read_text() + '\n[units]\nomega_b = "rpm-ish"\nKw = "N s/rad"\n'
    units = signal_units(loads_model(text))
    assert (units["omega_b"], units["bit.omega"], units["Kw"]) == ("rpm-ish", "rad/s", "N s/rad")


@pytest.mark.parametrize(
    "entry, key, message",
    [
        ('hihg = "K"', "units.hihg", "unknown name 'hihg' (did you mean 'high'?); expected t, a"),
        ("T = 3", "units.T", "expected a unit, a string of 1 to 40 characters"),
        ('T = ""', "units.T", "expected a unit"),
    ],
)
def test_a_units_table_is_checked_at_its_key(entry, key, message):
    text = THERMOSTAT.read_text().replace('T = "°C"', entry)
    with pytest.raises(ModelFileError) as info:
        loads_model(text, file="thermostat.toml")
    assert str(info.value).startswith(f"thermostat.toml: {key}: ")
    assert message in str(info.value)


def test_plot_of_a_raw_automaton_has_units_shading_and_no_empty_panel(tmp_path):
    model = load_model(THERMOSTAT)
    result = model.simulate()
    fig = plot_run(model, result, tmp_path / "thermostat.png")
    signal, timeline = fig.axes  # one state: no phase portrait
    assert (signal.get_ylabel(), signal.get_xlabel()) == ("T (°C)", "time (min)")
    assert timeline.get_title() == "mode timeline" and timeline.get_xlabel() == "time (min)"
    phases = len(result.trace)
    assert len(signal.patches) == phases and phases > 30  # every visit of on and off shaded
    colours = {tuple(p.get_facecolor()[:3]) for p in signal.patches}
    assert len(colours) == 2
    assert all(ax.has_data() for ax in fig.axes)


def test_plot_of_the_paper_model_labels_every_axis_with_its_unit(tmp_path):
    model = load_model(NAVARRO)
    fig = plot_run(model, model.simulate(t_end=20.0), tmp_path / "navarro.png")
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels[:3] == ["speed (rad/s)", "torque (N m)", "force (N)"]
    portrait = fig.axes[-1]
    assert (portrait.get_xlabel(), portrait.get_ylabel()) == ("omega_b (rad/s)", "T_b (N m)")
    assert "the mode of bit (stick, transition, slip)" in fig.axes[0].get_title(loc="left")


@pytest.fixture(scope="module")
def paper_runs():
    models = {}
    runs = {c.name: run_case(c, models) for c in CASES if c.name in ("3.2", "4.1", "5.1")}
    return runs, models


def _figure(name, paper_runs, tmp_path):
    runs, models = paper_runs
    figure = next(f for f in FIGURES if f.name == name)
    run = runs[figure.case]
    model = models[run.case.model]
    title = f"Fig. {figure.name}: {run.case.setting}"
    fig = plot_panels(
        run.result,
        figure.panels,
        tmp_path / "fig.png",
        title=title,
        aliases=model.outputs,
        units=signal_units(model),
    )
    return fig, run


def test_torque_panels_are_scaled_to_the_data_after_the_start_up(paper_runs, tmp_path):
    fig, run = _figure("4.2", paper_runs, tmp_path)
    ax = fig.axes[0]
    assert ax.get_ylabel() == "Control u, bit torque (N m)"
    assert fig._suptitle.get_text() == "Fig. 4.2: Section III law, Ω = 5, Wob0 = 10"
    t, u = (np.asarray(a) for a in ax.get_lines()[1].get_data())  # u, saturated at t = 0
    assert u[0] == pytest.approx(20.0)
    top = max(line.get_ydata()[t >= START_UP].max() for line in ax.get_lines())
    low, high = ax.get_ylim()
    assert top < high < 0.25 * u[0]  # the range is the data's after the start-up: u < 3.1
    assert high == pytest.approx(top + 0.06 * (top - low - 0.06 * (high - low)), rel=0.02)
    assert any("u up to 20 N m at t = 0" in text.get_text() for text in ax.texts)


def test_the_inset_hides_no_curve(paper_runs, tmp_path):
    fig, run = _figure("5.2", paper_runs, tmp_path)
    ax = fig.axes[0]
    assert fig._suptitle.get_text() == "Fig. 5.2: Ω = 16, Wob0 = 1, Kw = 0.1"
    (inset,) = ax.child_axes
    x0, y0, width, height = inset.get_position().bounds  # figure fraction
    box = ax.get_position()
    for line in ax.get_lines():  # T_b and u, in the axes' fraction
        points = ax.transAxes.inverted().transform(ax.transData.transform(line.get_xydata()))
        fx = box.x0 + points[:, 0] * box.width
        fy = box.y0 + points[:, 1] * box.height
        inside = (fx > x0) & (fx < x0 + width) & (fy > y0) & (fy < y0 + height)
        assert not inside.any(), line.get_label()
        after = line.get_xdata() >= START_UP  # (the start-up spike is off the scale, at left)
        assert points[after, 1].max() < 1 - INSET_SHARE  # below the inset's band
    assert [line.get_label() for line in ax.get_lines()] == ["T_b", "u"]
    assert inset.get_xlabel() == "ω_b (rad/s)" and inset.get_ylabel() == "T_b (N m)"


def test_paper_settings_are_written_in_unicode():
    assert [c.setting for c in CASES if c.name == "3.2"] == ["Ω = 16, Wob = 1"]
    assert not any("Omega" in c.setting or "omega" in c.setting for c in CASES)
    assert not any("omega" in f.caption for f in FIGURES)
    assert load_paper_model(CASES[0].model).name == "navarro2004"
