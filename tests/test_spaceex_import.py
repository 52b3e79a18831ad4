"""SpaceEx models from public repositories (tests/data/spaceex, SOURCES.md), read and run, each
checked against a closed form or an independent event loop written here with scipy's
``solve_ivp`` (the expected values never come from hybridrill)."""

import csv
import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hybridrill.cli import main
from hybridrill.errors import ModelError, ZenoError
from hybridrill.io.modelfile import load_model
from hybridrill.io.spaceex_model import BlockedError, loads_spaceex

DATA = Path(__file__).parent / "data" / "spaceex"
TIGHT = {"rtol": 1e-11, "atol": 1e-12}


def load(name, **kw):
    return load_model(DATA / f"{name}.xml", cfg=DATA / f"{name}.cfg", **kw)


def jumps(result):
    return np.array(result.trace.transition_times)


def integrate(rhs, span, y0, events=None):
    """``y' = rhs(y)`` over ``span`` by scipy's DOP853 at rtol 1e-12, atol 1e-13."""
    return solve_ivp(
        lambda t, y: rhs(y), span, y0, events=events, method="DOP853", rtol=1e-12, atol=1e-13
    )


def reference(modes, mode, y0, t_end):
    """An event loop: ``modes[m] = (rhs, [(event, direction, next mode, reset)])``; returns
    the jump times, the modes visited and the final state."""
    t, y, times, visited = 0.0, np.array(y0, float), [], [mode]
    while t < t_end:
        rhs, events = modes[mode]
        fns = []
        for event, direction, _, _ in events:
            fn = (lambda e: lambda t, y: e(y))(event)
            fn.terminal, fn.direction = True, direction
            fns.append(fn)
        sol = integrate(rhs, (t, t_end), y, fns)
        t, y = sol.t[-1], sol.y[:, -1]
        hit = [k for k, te in enumerate(sol.t_events) if len(te)]
        if not hit or not events:
            break
        _, _, mode, reset = events[hit[0]]
        y = reset(y) if reset else y
        times.append(t)
        visited.append(mode)
    return np.array(times), visited, y


def test_heater_switches_at_its_closed_form_times():
    r = load("heaterLygeros").simulate(**TIGHT)
    t1 = 10 * math.log(18.2 / 18.1)  # x' = -0.1 x from 18.2 down to 18.1
    t2 = t1 + 10 * math.log((37 - 18.1) / (37 - 29))  # x' = -0.1 (x - 37) up to 29
    t3 = t2 + 10 * math.log(29 / 18.1)
    assert r.trace.modes[:4] == ["off", "on", "off", "on"]
    assert np.allclose(jumps(r)[:3], [t1, t2, t3], rtol=0, atol=1e-8)
    assert r.final_state["t_"] == pytest.approx(25.0)  # the variable t is a state


def test_bouncing_ball_bounces_at_its_closed_form_times_until_zeno():
    model = load("bball")
    assert model.automaton.initial_state == {"x": 10.1, "v": 0.0}  # the centre of 10 <= x <= 10.2
    with pytest.raises(ZenoError) as info:
        model.simulate(**TIGHT)
    result = info.value.result
    t1 = math.sqrt(2 * 10.1)
    expected = t1 + np.concatenate([[0], np.cumsum(2 * t1 * 0.75 ** np.arange(1, 20))])
    assert np.allclose(jumps(result)[:20], expected, rtol=0, atol=1e-7)
    assert result.status == "zeno" and result.t_final == pytest.approx(7 * t1, abs=1e-3)


def test_timed_ball_hops_when_it_reaches_eps():
    r = load("bball_timed").simulate(**TIGHT)
    t1 = math.sqrt(2 * 9.9)  # from x = 10 to x = 0.1
    v = 0.75 * t1
    t2 = t1 + 2 * v  # up from 0.1 and back to it
    assert np.allclose(jumps(r)[:2], [t1, t2], rtol=0, atol=1e-8)
    assert r.final_state["t_"] == pytest.approx(20.0)


@pytest.mark.parametrize(
    ("name", "rhs", "y0", "t_end"),
    [
        (
            "brusselator",
            lambda y: [1 + y[0] ** 2 * y[1] - 2.5 * y[0], 1.5 * y[0] - y[0] ** 2 * y[1]],
            [0.95, 0.05],
            15.0,
        ),
        ("vanderpol", lambda y: [y[1], (1 - y[0] ** 2) * y[1] - y[0]], [1.4, 2.4], 7.0),
        (
            "coupled_vanderpol",
            lambda y: [
                y[1],
                y[1] - y[0] - y[0] ** 2 * y[1],
                y[3],
                y[3] - y[2] - y[2] ** 2 * y[3] + y[1] - y[3],
            ],
            [1.25, 2.4, 2.25, 3.4],
            3.0,
        ),
        (
            "lorenz",
            lambda y: [10 + (y[1] - y[0]), y[0] * (28 - y[2]) - y[1], y[0] * y[1] - 2.6667 * y[2]],
            [15.0, 15.0, 36.0],
            2.0,
        ),
    ],
)
def test_continuous_models_match_solve_ivp(name, rhs, y0, t_end):
    model = load(name)
    assert list(model.automaton.initial_state.values()) == pytest.approx(y0)
    r = model.simulate(t_end=t_end, **TIGHT)
    ref = integrate(rhs, (0, t_end), y0)
    assert np.allclose(list(r.final_state.values()), ref.y[:, -1], rtol=0, atol=1e-7)


def test_buck_converter_switches_38_times_and_stops_at_tmax():
    model = load("buck_dcm_vs1")
    with pytest.raises(BlockedError) as info:
        model.simulate(**TIGHT)
    r = info.value.result
    assert r.status == "blocked" and r.t_final == pytest.approx(0.0375)
    a00c, a01, a10, a11, b0c = -271.6981132075472, -377.3585, 454.5455, -45.45454545454545, 377.3585
    a00o = -196.2264
    charging = lambda y: [a00c * y[0] + a01 * y[1] + b0c * 24, a10 * y[0] + a11 * y[1]]  # noqa: E731
    opened = lambda y: [a00o * y[0] + a01 * y[1], a10 * y[0] + a11 * y[1]]  # noqa: E731
    dcm = lambda y: [0.0, a11 * y[1]]  # noqa: E731
    modes = {
        "charging": (charging, [(lambda y: y[1] - 12.1, 1, "discharging", None)]),
        "discharging": (
            opened,
            [(lambda y: y[0], -1, "dcm", None), (lambda y: y[1] - 11.9, -1, "charging", None)],
        ),
        "dcm": (dcm, [(lambda y: y[1] - 11.9, -1, "charging", None)]),
    }
    times, visited, y = reference(modes, "charging", [0.0, 0.0], 0.0375)
    got = jumps(r)[:-1]  # the last one is the edge into blocked
    assert len(got) == len(times) == 38
    assert np.allclose(got, times, rtol=0, atol=1e-9)
    assert [m.split("__")[0] for m in r.trace.modes[:-1]] == visited
    assert [r.final_state["il"], r.final_state["vc"]] == pytest.approx(y, abs=1e-6)


def test_filtered_oscillator_switches_as_its_oscillator_alone():
    model = load("filtered_oscillator")
    assert model.automaton.initial_mode == "pp"  # the first location whose invariant holds
    r = model.simulate(**TIGHT)
    k = 0.5 / 0.7  # the switching line y = -c/x0 x

    def flow(sx, sy):
        return lambda y: [-2 * y[0] + 2 * sx * 0.7, -y[1] - sy * 0.7]

    modes = {
        "pp": (flow(1, 1), [(lambda y: y[1] + k * y[0], -1, "pn", None)]),
        "pn": (flow(-1, -1), [(lambda y: y[0], -1, "nn", None)]),
        "nn": (flow(-1, -1), [(lambda y: y[1] + k * y[0], 1, "np", None)]),
        "np": (flow(1, 1), [(lambda y: y[0], 1, "pp", None)]),
    }
    times, visited, _ = reference(modes, "pp", [0.25, 0.0], 20.0)
    assert r.trace.modes == visited
    assert np.allclose(jumps(r), times, rtol=0, atol=1e-8)


def test_the_command_line_runs_a_spaceex_model_and_names_a_missing_cfg(capsys):
    assert main(["run", str(DATA / "heaterLygeros.xml")]) == 2
    err = capsys.readouterr().err
    assert "needs its configuration file: --cfg" in err and "Traceback" not in err
    xml, cfg = DATA / "buck_dcm_vs1.xml", DATA / "buck_dcm_vs1.cfg"
    assert main(["run", str(xml), "--cfg", str(cfg)]) == 3
    err = capsys.readouterr().err
    assert "(blocked)" in err and "t_ <= tmax" in err
    assert main(["check", str(DATA / "bball.xml"), "--cfg", str(DATA / "bball.cfg")]) == 0
    assert "ok: model 'system'" in capsys.readouterr().out


def test_initial_points_inputs_and_refusals():
    corner = load("vanderpol", point="corner:3").automaton.initial_state
    assert corner == {"x": 1.55, "y": 2.45}
    cfg = 'system = "s"\ninitially = "x == 0"\ntime-horizon = 1\n'

    def xml(body, params='<param name="x" type="real" local="false" dynamics="any"/>'):
        return (
            '<sspaceex><component id="b">' + params + body + "</component>"
            '<component id="s"><param name="x" type="real" dynamics="any"/>'
            '<bind component="b" as="i"><map key="x">x</map></bind></component></sspaceex>'
        )

    with pytest.raises(ModelError, match="location 'a' flow: .*differential inclusion"):
        loads_spaceex(xml('<location id="1" name="a"><flow>x\' &lt;= 1</flow></location>'), cfg)
    with pytest.raises(ModelError, match="not a comparison"):
        loads_spaceex(xml('<location id="1" name="a"><invariant>x | 1</invariant></location>'), cfg)
    u = '<param name="u" type="real" local="false" dynamics="any"/>'
    body = (
        '<location id="1" name="a"><invariant>-9 &lt;= u &lt;= 1</invariant>'
        "<flow>x' == u</flow></location>"
    )
    model = loads_spaceex(
        xml(body, params='<param name="x" type="real" local="false" dynamics="any"/>' + u), cfg
    )
    assert model.inputs == ("u",) and model.parameters["u"] == -4.0  # the centre of [-9, 1]
    assert model.simulate(parameters={"u": 0.5}).final_state["x"] == pytest.approx(0.5)


def test_gearbox_meshes_after_the_impacts_of_an_independent_event_loop():
    model = load("gearbox")
    with pytest.raises(BlockedError, match="location 'meshed'.*flow is false") as info:
        model.simulate(**TIGHT)
    r = info.value.result
    s, c, k = 0.587785252292473, 0.809016994374947, 0.726542528005361
    ms, mg2, zeta = 3.2, 18.1, 0.9
    m = ms * c**2 + mg2 * s**2

    def impact(sign):  # the reset of transition1 (sign +1) and transition2 (sign -1)
        def reset(y):
            vx, vy, px, py, i = y
            n = vx * s + sign * vy * c
            assert n > 0  # the guard's other conjunct holds at the crossing
            return [
                (vx * (ms * c**2 - mg2 * zeta * s**2) - sign * vy * (zeta + 1) * mg2 * s * c) / m,
                (-sign * vx * (zeta + 1) * ms * s * c + vy * (mg2 * s**2 - ms * zeta * c**2)) / m,
                px,
                py,
                i + n * (zeta + 1) * ms * mg2 / m,
            ]

        return reset

    def mesh(y):
        vx, vy, px, py, i = y
        return [0.0, 0.0, px, py, i + ms * abs(vx) + ms * abs(vy)]

    free = lambda y: [70 / ms, -0.08 / 0.7, y[0], y[1], 0.0]  # noqa: E731
    modes = {
        "move_free": (
            free,
            [
                (lambda y: y[3] + k * y[2], 1, "move_free", impact(1)),
                (lambda y: y[3] - k * y[2], -1, "move_free", impact(-1)),
                (lambda y: y[2] + 0.003, 1, "meshed", mesh),
            ],
        ),
        "meshed": (lambda y: [0.0] * 5, []),
    }
    times, visited, y = reference(modes, "move_free", [0, 0, -0.0167, 0.003, 0], 0.5)
    assert r.trace.modes == visited and len(times) == 4
    assert np.allclose(jumps(r), times, rtol=0, atol=1e-9)
    state = [r.final_state[n] for n in ("vx", "vy", "px", "py", "I")]
    assert np.allclose(state, y, rtol=1e-9, atol=1e-12)
    assert r.final_state["I"] < 20 and r.t_final < 0.2  # ARCH-COMP's specification holds


def test_rendezvous_enters_p3_at_x_minus_100_and_blocks_at_t_200():
    model = load("rendezvous_SRNA01")
    assert model.automaton.initial_mode == "P2"  # no loc() in initially: P2's invariant holds
    cfg = (DATA / "rendezvous_SRNA01.cfg").read_text()
    named = cfg.replace('vy==0 & t==0"', 'vy==0 & t==0 & loc()==P3"')  # the file's comment
    xml = (DATA / "rendezvous_SRNA01.xml").read_text()
    assert loads_spaceex(xml, named).automaton.initial_mode == "P3"
    with pytest.raises(BlockedError, match=r"location 'P3' \(t_ <= 200\)") as info:
        model.simulate(**TIGHT)
    r = info.value.result
    p2 = np.array(
        [
            [-0.057599765881773, 0.000200959896519766, -2.89995083970656, 0.00877200894463775],
            [-0.000174031357370456, -0.0665123984901026, -0.00875351105536225, -2.90300269286856],
        ]
    )
    p3 = np.array(
        [
            [-0.575999943070835, 0.000262486079431672, -19.2299795908647, 0.00876275931760007],
            [-0.000262486080737868, -0.575999940191886, -0.00876276068239993, -19.2299765959399],
        ]
    )

    def flow(a):
        return lambda y: [1.0, y[3], y[4], *(a @ y[1:])]

    modes = {
        "P2": (flow(p2), [(lambda y: y[1] + 100, 1, "P3", None)]),
        "P3": (flow(p3), [(lambda y: y[0] - 200, 1, "blocked", None)]),
        "blocked": (lambda y: [0.0] * 5, []),
    }
    times, visited, y = reference(modes, "P2", [0, -900, -400, 0, 0], 240.0)
    assert r.trace.modes == visited
    assert np.allclose(jumps(r), times, rtol=1e-10, atol=1e-8)
    state = [r.final_state[n] for n in ("t_", "x", "y", "vx", "vy")]
    assert np.allclose(state, y, rtol=0, atol=1e-6)


def test_platoon_breaks_communication_at_t_5_with_the_input_at_its_centre():
    model = load("platoon_PLAD01")
    assert model.inputs == ("aL",) and model.parameters["aL"] == -4.0  # -9 <= aL <= 1
    r = model.simulate(**TIGHT)
    assert r.trace.modes == ["communication__communication", "no_communication__no_communication"]
    assert jumps(r) == pytest.approx([5.0], abs=1e-9)
    comm = np.array(
        [
            [1.6050, 4.8680, -3.5754, -0.8198, 0.4270, -0.0450, -0.1942, 0.3626, -0.0946],
            [0.8718, 3.8140, -0.0754, 1.1936, 3.6258, -3.2396, -0.5950, 0.1294, -0.0796],
            [0.7132, 3.5730, -0.0964, 0.8472, 3.2568, -0.0876, 1.2726, 3.0720, -3.1356],
        ]
    )
    cut = comm.copy()
    cut[0, 3:] = 0  # no communication: a1 from the first car, a2 from the second only
    cut[1, :3] = 0
    cut[1, 6:] = 0

    def flow(k, a_l):
        def rhs(y):
            e1, v1, a1, e2, v2, a2, e3, v3, a3 = y
            acc = k @ y
            return [v1, -a1 + a_l, acc[0], v2, a1 - a2, acc[1], v3, a2 - a3, acc[2]]

        return rhs

    first = integrate(flow(comm, -4.0), (0, 5), [0.0] * 9)
    second = integrate(flow(cut, -4.0), (5, 5.01), first.y[:, -1])
    names = ("e1", "v1", "a1", "e2", "v2", "a2", "e3", "v3", "a3")
    assert np.allclose([r.final_state[n] for n in names], second.y[:, -1], rtol=0, atol=1e-7)
    assert r.final_state["break_pattern_t"] == pytest.approx(0.01)  # reset to 0 at the switch


NAV_CELLS = {  # (column, row) of the unit cells of nav04 -> location, acceleration target
    (0, 2): ("loc9", None),
    (1, 2): ("loc5", (1.2, -0.1)),
    (2, 2): ("loc7", (0.1, -1.2)),
    (0, 1): ("loc1", (1.2, -0.1)),
    (1, 1): ("loc4", (1.2, -0.1)),
    (2, 1): ("loc6", (0.1, -1.2)),
    (0, 0): ("loc2", (0.777821, 0.777821)),
    (1, 0): ("loc3", (0.777821, 0.777821)),
    (2, 0): ("loc8", None),
}


def _line(i, k):
    """The event of the grid line ``x_i = k``."""

    def event(t, y):
        return y[i] - k

    event.terminal, event.direction = True, 0
    return event


def navigate(x, t_end):
    """An independent navigator: the cell from the position (and the direction of motion on
    a grid line), v' = A v + b of the cell, stopped in the two cells without flow."""
    a = np.array([[-1.2, 0.1], [0.1, -1.2]])
    t, x, times, cells = 0.0, np.array(x, float), [], []
    while t < t_end:
        ahead = x[:2] + 1e-9 * np.sign(x[2:])
        cell = NAV_CELLS[tuple(int(c) for c in np.floor(ahead))]
        cells.append(cell[0])
        if cell[1] is None:
            break
        b = np.array(cell[1])

        lines = [_line(i, k) for i in (0, 1) for k in (1, 2) if abs(x[i] - k) > 1e-9]
        sol = integrate(lambda y, b=b: [y[2], y[3], *(a @ y[2:] + b)], (t, t_end), x, lines)
        t, x = sol.t[-1], sol.y[:, -1]
        if sol.status == 1:
            times.append(t)
    return np.array(times), cells, x


@pytest.mark.parametrize("x2", [None, 0.25])
def test_navigation_crosses_the_cells_of_an_independent_navigator(x2):
    cfg = (DATA / "nav04.cfg").read_text()
    if x2 is not None:  # a start off the diagonal, which the file's leads into a corner
        cfg = cfg.replace("0.5<=x2<=0.5", f"{x2}<=x2<={x2}")
    model = loads_spaceex((DATA / "nav04.xml").read_text(), cfg)
    r = model.simulate(**TIGHT)
    start = [0.5, 0.5 if x2 is None else x2, 0.0, 0.0]
    times, cells, x = navigate(start, 10.0)
    visits = [v for v in r.trace if v.t_end > v.t_start or v is r.trace[len(r.trace) - 1]]
    assert [v.label["main"] for v in visits] == cells
    assert np.allclose([v.t_start for v in visits[1:]], times, rtol=0, atol=1e-8)
    state = [r.final_state[n] for n in ("x1", "x2", "v1", "v2")]
    assert np.allclose(state, x, rtol=0, atol=1e-7)


def test_hostile_networks_are_refused_naming_the_bind():
    cfg = 'system = "a"\ninitially = "x == 0"\n'
    cycle = (
        '<sspaceex><component id="a"><param name="x" type="real" dynamics="any"/>'
        '<bind component="b" as="i"><map key="x">x</map></bind></component>'
        '<component id="b"><param name="x" type="real" dynamics="any"/>'
        '<bind component="a" as="j"><map key="x">x</map></bind></component></sspaceex>'
    )
    with pytest.raises(ModelError, match=r"component 'b' bind 'j': the binds form a cycle"):
        loads_spaceex(cycle, cfg)
    unknown = cycle.replace('component="a" as="j"', 'component="c" as="j"')
    with pytest.raises(ModelError, match="unknown component 'c'"):
        loads_spaceex(unknown, cfg)
    with pytest.raises(ModelError, match="document type declaration"):
        loads_spaceex('<!DOCTYPE s [<!ENTITY e "x">]>' + cycle, cfg)
    with pytest.raises(ModelError, match="system 'nope' is not a component"):
        loads_spaceex(cycle, cfg.replace('"a"', '"nope"'))


def test_a_transition_enabled_everywhere_fires_at_entry_and_an_urgent_location_is_left():
    params = '<param name="x" type="real" local="false" dynamics="any"/>'
    body = (
        '<location id="1" name="a"><flow>x\' == 1</flow></location>'
        '<location id="2" name="u"><flow>false</flow></location>'
        '<location id="3" name="b"><flow>x\' == -1</flow></location>'
        '<transition source="1" target="2"><guard>x &gt;= 1</guard></transition>'
        '<transition source="2" target="3"><guard>true</guard><assignment>x := 2*x</assignment>'
        "</transition>"
    )
    xml = (
        f'<sspaceex><component id="b">{params}{body}</component>'
        '<component id="s"><param name="x" type="real" dynamics="any"/>'
        '<bind component="b" as="i"><map key="x">x</map></bind></component></sspaceex>'
    )
    r = loads_spaceex(xml, 'system = "s"\ninitially = "loc(i)==a & x == 0"\n').simulate(t_end=3.0)
    assert r.trace.modes == ["a", "u", "b"] and jumps(r) == pytest.approx([1.0, 1.0])
    assert r.final_state["x"] == pytest.approx(2.0 - 2.0)  # doubled at t = 1, then x' = -1


def test_a_blocked_run_is_blocked_without_invariant_checks_and_stepping_is_refused():
    model = load("buck_dcm_vs1")
    with pytest.raises(BlockedError) as info:
        model.simulate(check_invariants=False)  # the run goes on in blocked, frozen
    assert info.value.result.status == "blocked"
    assert info.value.result.t_final == pytest.approx(0.0375)
    with pytest.raises(ModelError, match="solver: a SpaceEx model runs with the event-driven"):
        model.simulate(solver="stepping", dt=1e-5)


def heater_switches(t_end):
    """The heater's closed-form switch times up to ``t_end`` and its location there: down from
    18.2 to 18.1 by ``x' = -0.1 x``, then between 18.1 and 29."""
    up, down = 10 * math.log((37 - 18.1) / (37 - 29)), 10 * math.log(29 / 18.1)
    times, t, heating = [], 10 * math.log(18.2 / 18.1), True
    while t < t_end:
        times.append(t)
        t += up if heating else down
        heating = not heating
    return times, ("off", "on")[len(times) % 2]


def test_a_sweep_of_a_spaceex_model_records_blocked_points_and_is_bound_to_its_cfg(
    tmp_path, capsys
):
    cfg, out = tmp_path / "heaterLygeros.cfg", tmp_path / "h.csv"
    shutil.copy(DATA / "heaterLygeros.cfg", cfg)

    def sweep(config=cfg, grid="Tmax=10:25:4", *more):
        return main(["sweep", str(DATA / "heaterLygeros.xml"), "--cfg", str(config),
                     "--grid", grid, "--out", str(out), *more])  # fmt: skip

    assert sweep() == 0
    assert "4 points (4 run now, 0 already there), 3 blocked" in capsys.readouterr().out
    with open(out, newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert [float(r["Tmax"]) for r in rows] == [10.0, 15.0, 20.0, 25.0]
    for row in rows:  # the invariant t <= Tmax blocks the run at Tmax, unless the horizon is first
        t_max = float(row["Tmax"])
        end = min(t_max, 25.0)
        times, location = heater_switches(end)
        blocked = t_max < 25.0
        assert row["status"] == ("blocked" if blocked else "completed")
        assert float(row["t_final"]) == pytest.approx(end, abs=1e-9)
        assert int(row["n_events"]) == len(times) + blocked  # the switches, and the boundary
        if blocked:
            assert (
                f"invariant of location {location!r} (t_ <= Tmax) at t = {t_max:g}"
                in (row["message"])
            )
    description = json.loads((tmp_path / "h.csv.sweep.json").read_text())
    assert description["cfg"] == str(cfg) and description["initial"] == "centre"
    other = tmp_path / "other.cfg"  # another horizon: a resume with it is refused
    other.write_text(cfg.read_text().replace("time-horizon = 25", "time-horizon = 30"))
    for given, says in [
        ((other,), f"began with --cfg {cfg} ({out}.sweep.json); this sweep has --cfg {other}"),
        ((cfg, "Tmax=10:25:4", "--initial", "corner:1"), "began with --initial centre"),
        ((cfg,), f"began with the configuration {cfg}, which has changed since"),
    ]:
        if given == (cfg,):  # the same file, edited
            cfg.write_text(cfg.read_text() + "# edited\n")
        assert sweep(*given) == 2
        err = capsys.readouterr().err
        assert says in err and "the rows would mix two models" in err
    assert sweep(cfg, "Tmx=10:25:4") == 2
    assert "unknown parameter 'Tmx' in the sweep (did you mean 'Tmax'?)" in capsys.readouterr().err
