"""The geometry of a field string (Aarsnes & Shor 2018): closed forms written for the test."""

import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import quad

from hybridrill.components import field_string, synthetic_geometry
from hybridrill.components.well import G_EARTH, Section, WellProfile
from hybridrill.errors import ModelError

RHO = 7850.0
PIPE_OD, PIPE_ID = 0.146529, 0.123024
J_C, A_C, R_C = 8.4937e-5, 1.55634e-2, 0.0835906


def test_the_pipe_section_has_the_spec_s_moment_area_and_impedance():
    pipe = Section("pipe", 2270.0, PIPE_OD, PIPE_ID, 61e9, RHO)
    assert pipe.polar_moment == pytest.approx(2.2769e-5, rel=2e-4)  # spec: 2.2769e-5 m^4
    assert pipe.area == pytest.approx(4.9762e-3, rel=2e-4)  # spec: 4.9762e-3 m^2
    assert pipe.impedance == pytest.approx(498, rel=2e-3)  # spec: about 498 N m s/rad


def test_the_sine_integral_is_exact_on_a_piecewise_linear_profile():
    well = WellProfile([0, 1500, 2100, 2600], [0, 0, 60, 75])

    def sine(x):
        return math.sin(math.radians(np.interp(x, well.md, well.inclination)))

    for a, b in [(0, 1000), (1200, 1800), (1499.5, 2100.5), (1700, 2900), (0, 3000)]:
        expected = quad(sine, a, b, points=[1500, 2100, 2600], limit=200, epsabs=1e-12)[0]
        assert well.sin_integral(a, b) == pytest.approx(expected, rel=1e-11, abs=1e-9)


def test_the_break_off_torque_of_the_synthetic_case_is_the_spec_s_9640_n_m():
    # by hand: the pipe on the build-up (0 to 60 degrees over 600 m) and 170 m at 60 degrees,
    # the collars 230 m at 60 degrees
    build_up = 600 / (math.pi / 3) * (1 - math.cos(math.pi / 3))
    s60 = math.sin(math.pi / 3)
    a_p = math.pi * (PIPE_OD**2 - PIPE_ID**2) / 4
    hand = (
        0.3 * RHO * G_EARTH * (a_p * PIPE_OD / 2 * (build_up + 170 * s60) + A_C * R_C * 230 * s60)
    )
    geometry = synthetic_geometry(2500.0)
    assert geometry.breakoff_torque(0.3) == pytest.approx(hand, rel=1e-12)
    assert round(hand) == 9640  # the spec's number


@pytest.mark.parametrize("cells", [1, 7, 100])
def test_the_cells_add_up_to_the_string_whatever_their_number(cells):
    geometry = synthetic_geometry(2500.0)
    graph = field_string(geometry, cells)
    mu = graph.parameters["mu"]
    values = [graph.graph.nodes[f"cell{i}"]["values"] for i in range(1, cells + 1)]
    parameters = {**graph.parameters}

    def number(value):  # a number, or a sympy expression of the model's parameters
        return float(sp.sympify(value).subs({sp.Symbol(k): v for k, v in parameters.items()}))

    friction = sum(number(v.get("Fs", 0.0)) for v in values)  # vertical cells: inertias
    inertia = sum(number(v["J"]) for v in values)
    assert friction == pytest.approx(geometry.breakoff_torque(mu), rel=1e-12)
    dx = 2500.0 / cells
    for i in range(1, cells + 1):  # a cell touches the wall if any of it is below 1,500 m
        expected = "contact_cell" if i * dx > 1500.0 else "inertia"
        assert graph.graph.nodes[f"cell{i}"]["type"] == expected
    assert inertia == pytest.approx(RHO * (2.2769e-5 * 2270 + J_C * 230), rel=2e-4)
    # springs in series, top drive to the last cell's middle
    compliance = sum(1 / number(graph.graph.nodes[f"pipe{i}"]["values"]["k"]) for i in range(cells))
    lp = 2270.0
    pipe_jg = math.pi * (PIPE_OD**4 - PIPE_ID**4) / 32 * 61e9
    end = 2500.0 - dx / 2
    hand = min(end, lp) / pipe_jg + max(0.0, end - lp) / (J_C * 67e9)
    assert compliance == pytest.approx(hand, rel=1e-12)


@pytest.mark.parametrize(
    ("md", "inclination", "message"),
    [
        ([100, 200], [0, 10], "starts at measured depth 0"),
        ([0, 200, 100], [0, 10, 20], "must increase"),
        ([0, 100], [0, 200], "between 0 and 180"),
        ([0, 100], [0], "as many inclinations as depths"),
    ],
)
def test_a_bad_profile_is_refused_with_what_is_wrong(md, inclination, message):
    with pytest.raises(ModelError, match=message):
        WellProfile(md, inclination)


def test_a_survey_is_read_from_csv_and_a_bad_one_named(tmp_path):
    good = tmp_path / "survey.csv"
    good.write_text("md,inclination\n0,0\n1500,0\n2100,60\n")
    assert WellProfile.from_csv(good) == WellProfile([0, 1500, 2100], [0, 0, 60])
    bad = tmp_path / "bad.csv"
    bad.write_text("depth,angle\n0,0\n")
    with pytest.raises(ModelError, match="bad.csv: a survey has a header line"):
        WellProfile.from_csv(bad)


def test_bad_cells_and_parameters_are_refused():
    geometry = synthetic_geometry()
    with pytest.raises(ModelError, match="at least 1"):
        field_string(geometry, 0)
    with pytest.raises(ModelError, match="unknown field-string parameter 'mue'"):
        field_string(geometry, 3, parameters={"mue": 0.2})
