"""Notes on runs that do not do what their model meant: a controller saturated for the whole
run, a set-point never reached (Omega = 100 meant as rpm)."""

import warnings

import pytest
from conftest import EXAMPLES

from hybridrill.analysis import RunWarning, run_notes
from hybridrill.cli import main
from hybridrill.io.modelfile import load_model

NAVARRO = EXAMPLES / "navarro2004.toml"


@pytest.fixture(scope="module")
def model():
    return load_model(NAVARRO)


def test_a_set_point_in_rpm_is_noted_with_a_hint_about_units(model):
    with pytest.warns(RunWarning) as caught:
        result = model.simulate(parameters={"Omega": 100.0})
    assert [str(w.message) for w in caught] == result.notes
    saturated, missed = result.notes
    assert saturated == (
        "pid (pid) stayed saturated (mode high) for the whole run: its output is held at its "
        "limit, which cannot bring what it controls to its set-point"
    )
    assert missed.startswith(
        "table.omega never reached the set-point Omega = 100 rad/s of pid (at best 69.05 rad/s "
        "in 100 s); is Omega = 100 meant in rpm? hybridrill's speeds are rad/s (100 rpm = "
        "10.47 rad/s; see docs/units.md)"
    )
    assert max(result.trajectory.y[result.states.index("table.omega")]) == pytest.approx(
        69.05, abs=0.005
    )


def test_a_run_that_does_what_it_should_has_no_notes(model):
    with warnings.catch_warnings():
        warnings.simplefilter("error", RunWarning)
        result = model.simulate()
    assert result.notes == [] and run_notes(model, result) == []


def test_a_stuck_bit_saturates_the_drive_without_a_units_hint(model):
    result = model.simulate(parameters={"Wob0": 5.0}, notes=False)
    assert result.notes == []
    (note,) = run_notes(model, result)  # the table reached 16 rad/s: no hint about rpm
    assert note.startswith("pid (pid) stayed saturated (mode high) from t = 14.29 s to the end")


def test_the_command_line_prints_the_notes_as_warnings(capsys):
    assert main(["run", str(NAVARRO), "--set", "Omega=100", "--json"]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("hybridrill: warning: pid (pid) stayed saturated (mode high)")
    assert err[1].startswith("hybridrill: warning: table.omega never reached the set-point")
    assert "100 rpm = 10.47 rad/s" in err[1] and len(err) == 2


def test_a_start_up_cut_short_is_not_a_fault():
    model = load_model(EXAMPLES / "aarsnes2018.toml", parameters={"cells": 20})
    short = model.simulate(t_end=2.0, notes=False)  # the top drive still speeding up
    top = short.trajectory.y[short.states.index("top.omega")]
    assert top.max() < 0.95 * 2 * 3.141592653589793  # below 60 rpm, but still rising
    assert run_notes(model, short) == []
