"""Subsystems, port graphs and the component library."""

import json

import numpy as np
import pytest
from conftest import EXAMPLES

from hybridrill import (
    HybridAutomaton,
    Mode,
    ModelError,
    PortGraphError,
    simulate,
)
from hybridrill.cli import main
from hybridrill.components import (
    TYPES,
    bit,
    drillstring,
    pid,
    pipe,
    rotary_table,
    wob_feedback,
)
from hybridrill.graph import PortGraph
from hybridrill.io.modelfile import load_model, loads_model
from hybridrill.ports import Subsystem, inputs, outputs

NAVARRO = (EXAMPLES / "navarro2004.toml").read_text()


def source(value: float, kind: str = "torque") -> Subsystem:
    """A constant source of any kind."""
    automaton = HybridAutomaton([], [Mode("run", {})], outputs={"out": value}, name="source")
    return Subsystem(automaton, outputs(out=kind), type_name="source")


def test_karnopp_modes_are_named_exactly():
    b = bit().automaton
    assert list(b.modes) == ["stick", "transition", "slip"]
    assert b.initial_mode == "stick"
    assert {e.label for e in b.edges} == {
        "stick->transition",
        "transition->slip",
        "transition->stick",
        "slip->stick",
        "slip->transition",
    }
    assert set(bit(law="constant").automaton.parameters) >= {"mu_b", "Rb", "Tsb"}
    with pytest.raises(ModelError, match="unknown slip law"):
        bit(law="coulomb")


def test_pid_saturation_modes_and_anti_windup():
    assert list(pid().automaton.modes) == ["linear", "high", "low"]
    plain, anti = pid().automaton, pid(anti_windup=True).automaton
    assert str(plain.modes["high"].flow["y"]) == "Omega*t - angle"
    assert anti.modes["high"].flow["y"] == 0 and anti.modes["low"].flow["y"] == 0
    assert anti.modes["linear"].flow["y"] == plain.modes["linear"].flow["y"]


def test_every_type_builds():
    for name, factory in TYPES.items():
        assert factory().type_name == name


# -- port-graph errors -----------------------------------------------------------------------
def small_graph():
    graph = PortGraph({"Omega": 16.0})
    graph.add("table", rotary_table()).add("pid", pid(), Omega="Omega")
    return graph


@pytest.mark.parametrize(
    "build, message",
    [
        (lambda g: g.connect("pdi.torque", "table.drive"), "unknown component 'pdi'"),
        (lambda g: g.connect("pid.torq", "table.drive"), "has no output 'torq'"),
        (lambda g: g.connect("pid.torque", "table.angle"), "'angle' is an output"),
        (
            lambda g: g.connect("table.angle", "table.drive"),
            "kind mismatch: 'table.angle' gives an",
        ),
        (
            lambda g: g.connect("pid.torque", "table.drive").connect("pid.raw", "table.drive"),
            "input 'table.drive' is driven twice: by 'pid.torque' and 'pid.raw'",
        ),
        (lambda g: g.connect("pidtorque", "table.drive"), "not of the form 'component.port'"),
        (lambda g: g.add("table", pipe()), "added twice"),
        (lambda g: g.add("Omega", pipe()), "name of a model parameter"),
        (lambda g: g.add("pipe", pipe(), kk=1.0), "has no parameter 'kk'"),
        (lambda g: g.add("pipe", pipe(), k="Omga"), "unknown symbol 'Omga'"),
        (lambda g: g.add("pipe", pipe(), k="__import__('os')"), "dunder"),
        (lambda g: g.check(), r"input\(s\) not driven: table.drive \(torque\), pid.angle"),
    ],
)
def test_port_graph_errors_name_component_and_port(build, message):
    with pytest.raises(ModelError, match=message):
        build(small_graph())


def test_algebraic_loop_is_found():
    # a.force = Kw*|a.speed| + base feeds c, whose output s = f drives a.speed again: every
    # output on the cycle depends directly on the input before it
    graph = PortGraph()
    graph.add("a", wob_feedback()).add("b", wob_feedback())
    a_speed = Subsystem(
        HybridAutomaton([], [Mode("run", {})], inputs=["f"], outputs={"s": "f"}, name="conv"),
        [*inputs(f="force"), *outputs(s="speed")],
        type_name="convert",
    )
    graph.add("c", a_speed).add("base", source(1.0, "force"))
    graph.connect("base.out", "a.base").connect("a.force", "c.f").connect("c.s", "b.speed")
    graph.connect("c.s", "a.speed").connect("base.out", "b.base")
    with pytest.raises(PortGraphError, match="algebraic loop: .*a.force.*c.f.*c.s.*a.speed"):
        graph.compose()


def test_composition_runs_without_product_modes():
    automaton = drillstring(2).compose()
    result = simulate(automaton, 20.0)
    assert automaton.built_modes == ()  # the run never formed a mode of the product
    reached = {visit.label["bit"] for visit in result.trace}
    assert reached == {"stick", "transition", "slip"}
    assert result.trace[-1].label["table"] == "run"
    assert "table.phi" in automaton.states and "bit.Jb" in automaton.parameters


def test_multi_section_builder():
    graph = drillstring(5)
    assert [c for c in graph.components if c.startswith("node")] == ["node1", "node2", "node3"]
    assert [c for c in graph.components if c.startswith("pipe")] == [
        "pipe1",
        "pipe2",
        "pipe3",
        "pipe4",
    ]
    automaton = graph.compose()
    assert len(automaton.states) == 2 * 5 + 1
    result = simulate(automaton, 30.0)
    assert result.status == "completed"
    assert "slip" in {s.label["bit"] for s in result.trace}
    with pytest.raises(ModelError, match="at least 2 inertias"):
        drillstring(1)


# -- the rotary table's Coulomb friction -----------------------------------------------------
def table_with(drive: str) -> PortGraph:
    motor = Subsystem(
        HybridAutomaton([], [Mode("run", {})], outputs={"torque": drive}, name="motor"),
        outputs(torque="torque"),
        type_name="motor",
    )
    graph = PortGraph()
    graph.add("table", rotary_table()).add("motor", motor)
    return graph.connect("motor.torque", "table.drive")


def test_table_friction_is_never_integrated_across_zero_speed():
    result = simulate(table_with("2*cos(t)").compose(), 20.0, rtol=1e-10, atol=1e-12)
    # the table swings forwards and backwards: each reversal is a located crossing of the
    # sign(omega) surface, and a step boundary
    assert result.counters.n_crossings >= 5
    omega = result.y[1]
    reversals = np.nonzero(np.abs(omega) < 1e-9)[0]
    assert len(reversals) >= result.counters.n_crossings


def test_table_whose_drive_is_below_its_coulomb_friction_stays_stuck():
    # |drive| = 0.3*|cos t| < Tcr = 0.5: the Coulomb friction holds the table (a sliding
    # motion on omega = 0 whose equivalent branch is drive/Tcr)
    result = simulate(table_with("0.3*cos(t)").compose(), 20.0, rtol=1e-10, atol=1e-12)
    assert result.status == "completed"
    times = np.linspace(0.0, 20.0, 201)
    assert np.max(np.abs(result(times)[1])) < 1e-12  # table.omega
    assert np.max(np.abs(result(times)[0])) < 1e-12  # table.phi


def test_stalled_string_is_classified_stuck():
    model = loads_model(NAVARRO)
    # Wob0 = 10: the static torque (80 N m) is far above the drive's limit: the string winds
    # up, the bit never breaks away, and the table stalls against its Coulomb friction
    result = model.simulate(parameters={"Wob0": 10.0}, t_end=60.0)
    assert result.status == "completed"
    assert abs(result.final_state["table.omega"]) < 1e-9
    from hybridrill.analysis import model_metrics

    assert model_metrics(model, result)["classification"] == "stuck"


# -- the component form of model files -------------------------------------------------------
def test_navarro_file_is_the_drillstring_builder():
    model = loads_model(NAVARRO)
    built = drillstring(2).compose()
    assert model.automaton.states == built.states
    assert set(model.outputs) == {"omega_r", "omega_b", "phi_r", "phi_b", "u", "T_b", "Wob"}
    assert dict(model.graph.parameters) == {
        "Omega": 16.0,
        "Wob0": 1.0,
        "Kw": 0.0,
        "ka": 0.0,
        "ca": 0.0,
    }


CUSTOM = """
[model]
name = "custom"
[parameters]
drive = 2.0
[components.motor]
type = "automaton"
states = ["i"]
parameters = { R = 1.0, gain = "drive" }
inputs = { speed = "speed" }
outputs = { torque = { kind = "torque", value = "gain*i" } }
initial_state = { i = 0.0 }
[components.motor.modes.on]
flow = { i = "1 - R*i - 0.1*speed" }
[components.table]
type = "rotary_table"
Tcr = 0.0
[[connections]]
from = "motor.torque"
to = "table.drive"
[[connections]]
from = "table.speed"
to = "motor.speed"
[outputs]
w = "table.omega"
torque = "motor.torque"
[simulation]
t_end = 5.0
"""


def test_custom_automaton_component(tmp_path):
    model = loads_model(CUSTOM)
    assert model.automaton.states == ("motor.i", "table.phi", "table.omega")
    assert (
        "motor.R" in model.automaton.parameters and "motor.gain" not in model.automaton.parameters
    )
    result = model.simulate()
    assert result.status == "completed" and result.final_state["table.omega"] > 0
    path = tmp_path / "custom.toml"
    path.write_text(CUSTOM)
    csv_path = tmp_path / "out.csv"
    assert main(["run", str(path), "--csv", str(csv_path), "--dt", "1"]) == 0
    assert csv_path.read_text().splitlines()[0] == "t,w,torque,mode"


def replace(old, new, text=NAVARRO):
    assert old in text, old
    return text.replace(old, new, 1)


@pytest.mark.parametrize(
    "text, key, message",
    [
        (
            replace('type = "pipe"', 'type = "pipe2"'),
            "components.pipe.type",
            "unknown component type 'pipe2'",
        ),
        (replace('law = "stribeck"', 'law = "coulomb"'), "components.bit", "unknown slip law"),
        (
            replace("Jb = 0.0318", "Jbb = 0.0318"),
            "components.bit.Jbb",
            "has no parameter or option 'Jbb'",
        ),
        (
            replace('Omega = "Omega"', 'Omega = "Omgea"'),
            "components.pid.Omega",
            "unknown symbol 'Omgea'",
        ),
        (
            replace('to = "table.drive"', 'to = "table.drve"'),
            "connections[0]",
            "'table' (rotary_table) has no input 'drve'",
        ),
        (
            replace('from = "pid.torque"', 'from = "pid.angle"'),
            "connections[0]",
            "has no output 'angle'",
        ),
        (
            replace('from = "wob.force"\nto = "bit.wob"', 'from = "wob.force"\nto = "bit.string"'),
            "connections[16]",
            "kind mismatch",
        ),
        (
            replace(
                'from = "pipe.torque"\nto = "bit.string"', 'from = "pid.torque"\nto = "bit.wob"'
            ),
            "connections[8]",
            "kind mismatch",
        ),
        (
            replace(
                'from = "shock.torque"\nto = "bit.absorber"',
                'from = "shock.torque"\nto = "bit.string"',
            ),
            "connections[13]",
            "driven twice",
        ),
        (
            replace('[[connections]]\nfrom = "wob.force"\nto = "bit.wob"\n', ""),
            "connections",
            "not driven: bit.wob (force)",
        ),
        (
            replace('omega_b = "bit.omega"', 'omega_b = "bit.omga"'),
            "outputs.omega_b",
            "is not component.state or component.output",
        ),
        (
            replace("[components.table]", "[automaton]\nstates = []\n[components.table]"),
            "",
            "either an [automaton] table",
        ),
    ],
)
def test_component_file_errors_name_the_key(text, key, message):
    with pytest.raises(ModelError) as caught:
        loads_model(text, file="m.toml")
    assert caught.value.key == key
    assert message in str(caught.value)


def test_component_file_errors_from_the_command_line(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(replace('to = "table.drive"', 'to = "table.drve"'))
    assert main(["check", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"hybridrill: error: {bad}: connections[0]: ")
    assert len(err.splitlines()) == 1


def test_show_draws_the_port_graph(capsys):
    assert main(["show", str(EXAMPLES / "navarro2004.toml")]) == 0
    out = capsys.readouterr().out
    assert "port graph navarro2004: 7 components" in out
    assert ">- drive          torque   <- pid.torque" in out
    assert "component bit (bit)" in out and "mode transition" in out
    assert "outputs: omega_r = table.omega" in out


def test_run_json_has_drillstring_metrics(capsys):
    code = main(["run", str(EXAMPLES / "navarro2004.toml"), "--json", "--window", "40:100"])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    metrics = doc["metrics"]
    assert metrics["window"] == [40.0, 100.0]
    for key in (
        "stick_slip",
        "stick_fraction",
        "bit_speed_max",
        "bit_speed_min",
        "severity",
        "period",
        "n_stick_phases",
    ):
        assert key in metrics
    assert metrics["stick_slip"] is True and metrics["n_stick_phases"] >= 9
    assert doc["segments"][0]["mode"] == {
        "table": "run",
        "pid": "linear",
        "pipe": "run",
        "bit": "stick",
        "wob_base": "run",
        "wob": "run",
        "shock": "run",
    }


def test_metrics_window_past_the_run_is_empty():
    model = load_model(EXAMPLES / "navarro2004.toml")
    result = model.simulate(t_end=10.0)
    from hybridrill.analysis import model_metrics

    assert model_metrics(model, result, (20.0, 30.0)) == {}


def test_harmonic_builder_uses_the_section_iii_weight():
    assert drillstring(2, wob="harmonic").parameters["Wob0"] == 10.0
    assert drillstring(2).parameters["Wob0"] == 1.0


def test_more_component_file_errors():
    with pytest.raises(ModelError) as caught:
        loads_model(NAVARRO.split("[components.table]")[0] + "[components]\n", file="m.toml")
    assert caught.value.key == "components"
    bad = CUSTOM.replace('gain = "drive"', 'gain = "drvie"')
    with pytest.raises(ModelError, match="unknown symbol 'drvie'") as caught:
        loads_model(bad, file="m.toml")
    assert caught.value.key == "components.motor.parameters.gain"
    with pytest.raises(ModelError, match="no parameter or option 'states'") as caught:
        loads_model(replace("Jb = 0.0318", 'states = ["x"]'), file="m.toml")


def test_unwritable_csv_still_prints_the_run(tmp_path, capsys):
    code = main(
        [
            "run",
            str(EXAMPLES / "spring_bit.toml"),
            "--json",
            "--csv",
            str(tmp_path / "missing" / "x.csv"),
            "--dt",
            "1",
        ]
    )
    out, err = capsys.readouterr()
    assert code == 2
    assert json.loads(out)["status"] == "completed"
    assert "cannot write" in err and "No such file" in err


def test_a_bit_takes_a_slip_law_object_with_its_parameters_and_constraints():
    from dataclasses import dataclass, field

    import sympy as sp

    from hybridrill.modes.friction import SlipLaw, slip_law
    from hybridrill.symbolic import condition_text

    @dataclass(frozen=True)
    class Linear(SlipLaw):
        name: str = "linear"
        parameters: dict = field(default_factory=lambda: {"Ts": 8.0, "cv": 0.1})
        constraints: tuple = ("Ts > 0", "cv >= 0")

        def slip_torque(self, speed, wob, p):
            return p["Ts"] * sp.sign(speed) + p["cv"] * speed

        def static_torque(self, wob, p):
            return p["Ts"]

    sub = bit(Linear())
    assert sub.automaton.parameters == {"Jb": 0.0318, "cb": 0.03, "Dv": 1e-6, "Ts": 8.0, "cv": 0.1}
    assert sub.description == "bit with Karnopp friction, linear slip law"
    assert [condition_text(c) for c in sub.automaton.constraints][-2:] == ["Ts > 0", "cv >= 0"]
    with pytest.raises(ModelError, match="must satisfy cv >= 0; got cv = -1"):
        sub.automaton.check_parameter_values({**sub.automaton.parameters, "cv": -1.0})
    assert slip_law("stribeck").name == "stribeck" and slip_law(sub_law := Linear()) is sub_law
    with pytest.raises(
        ModelError, match="unknown slip law 'coulomb'; expected one of: stribeck, constant"
    ):
        bit("coulomb")
