"""Exports: DOT of the automaton and the port graph, SpaceEx XML and its round trip, LaTeX."""

import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
from collections import deque

import pytest
import sympy as sp
from conftest import EXAMPLES

from hybridrill import Edge, HybridAutomaton, Mode, ModelError, PortGraph
from hybridrill.components import rotary_table
from hybridrill.io.exports import (
    FORMATS,
    LABEL_WIDTH,
    SPACEEX_NAMESPACE,
    export,
    mode_name,
    original_label,
    original_name,
    port_graph_dot,
    reachable,
    safe_label,
    safe_name,
    spaceex_config,
    to_dot,
    to_latex,
    to_spaceex,
    to_spaceex_config,
)
from hybridrill.io.modelfile import load_model
from hybridrill.io.spaceex import read_document
from hybridrill.io.spaceex_model import loads_spaceex
from hybridrill.modes import saturation
from hybridrill.ports import Subsystem, inputs, outputs
from hybridrill.symbolic import t as TIME

RAW = ["spring_bit", "thermostat", "bouncing_ball"]


@pytest.fixture(scope="module")
def navarro():
    return load_model(EXAMPLES / "navarro2004.toml")


def model(name):
    return load_model(EXAMPLES / f"{name}.toml")


def drive_graph() -> PortGraph:
    """A saturated P drive turning a damped inertia: a flattened automaton SpaceEx can take."""
    speed, Kp, Omega, umax = sp.symbols("speed Kp Omega umax")
    family = saturation(Kp * (Omega - speed), -umax, umax)
    modes = [Mode(n, {}, family.invariants[n], {"torque": v}) for n, v in family.values.items()]
    drive = HybridAutomaton(
        [],
        modes,
        family.edges,
        parameters={"Kp": 5.0, "Omega": 10.0, "umax": 20.0},
        initial_mode=family.initial,
        inputs=["speed"],
        outputs={"torque": None},
        name="p_drive",
    )
    mass = HybridAutomaton(
        ["omega"],
        [Mode("run", {"omega": "(torque - c*omega)/J"})],
        parameters={"J": 2.0, "c": 0.5},
        inputs=["torque"],
        outputs={"speed": "omega"},
        name="mass",
    )
    graph = PortGraph({"Omega": 12.0}, name="drive")
    graph.add(
        "drive",
        Subsystem(drive, [*inputs(speed="speed"), *outputs(torque="torque")], type_name="p_drive"),
        Omega="Omega",
    )
    graph.add(
        "mass",
        Subsystem(mass, [*inputs(torque="torque"), *outputs(speed="speed")], type_name="mass"),
    )
    graph.connect("drive.torque", "mass.torque").connect("mass.speed", "drive.speed")
    return graph


def bfs(automaton):
    """The modes reachable from the initial mode and the edges leaving them, independently."""
    seen, queue, edges = [automaton.initial_mode], deque([automaton.initial_mode]), []
    while queue:
        for edge in automaton.edges_from(queue.popleft()):
            edges.append(edge)
            if edge.target not in seen:
                seen.append(edge.target)
                queue.append(edge.target)
    return seen, edges


def same(a, b) -> bool:
    return sp.simplify(a - b) == 0


def relations(condition):
    """A condition as a set of (relation class, lhs - rhs), to compare up to form."""
    if condition is None:
        return None
    parts = condition.args if isinstance(condition, sp.And) else (condition,)
    return {(type(p), sp.expand(p.lhs - p.rhs)) for p in parts}


# -- names ---------------------------------------------------------------------------------------
def test_the_name_mapping_is_reversible():
    for name in ["w_b", "bit.omega", "pid.Kp", "bit.mu_sb", "table._x"]:
        assert re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", safe_name(name))
        assert original_name(safe_name(name)) == name
    assert safe_name("bit.omega") == "bit__omega"
    for label in ["stick->slip", "bit.stick->transition", "impact", "pid.linear->high"]:
        assert original_label(safe_label(label)) == label
    assert safe_label("bit.stick->transition") == "bit__stick___transition"


def test_a_name_that_would_not_come_back_is_refused_by_spaceex_only():
    a = HybridAutomaton(["x__y"], [Mode("m", {"x__y": "1"})])
    with pytest.raises(ModelError, match="'x__y'.*reversibly"):
        to_spaceex(a)
    assert '"m"' in to_dot(a)


def test_export_knows_three_formats():
    assert FORMATS == ("dot", "spaceex", "latex")
    with pytest.raises(ModelError, match="unknown export format 'svg'; expected one of: dot"):
        export(model("spring_bit"), "svg")


# -- DOT -----------------------------------------------------------------------------------------
def test_dot_of_a_raw_automaton_has_every_mode_and_edge():
    text = export(model("spring_bit"), "dot")
    assert text == to_dot(model("spring_bit").automaton)
    assert text.startswith('digraph "spring-driven-bit" {') and text.rstrip().endswith("}")
    assert re.findall(r'^  "(\w+)" \[label="\w+"\];$', text, re.M) == ["stick", "slip"]
    arrows = re.findall(r'^  "(\w+)" -> "(\w+)" \[label="([^"]*)"\];$', text, re.M)
    assert [(s, t) for s, t, _ in arrows] == [("stick", "slip"), ("slip", "stick")]
    assert '"initial mode" -> "stick";' in text
    breakaway, landing = (label for _, _, label in arrows)
    assert breakaway == r"stick->slip\n-Ts + k*(-phi_b + phi_r) crosses 0 (rising)"
    assert landing == r"slip->stick\nw_b crosses 0 (falling)\nw_b := 0"


def test_dot_labels_show_conditions_and_priorities():
    a = HybridAutomaton(
        ["x"],
        [Mode("a", {"x": "1"}), Mode("b", {"x": "-1"})],
        [Edge("a", "b", "x - 1", "either", priority=2, name="go", condition="x > 0")],
    )
    assert r'"a" -> "b" [label="go\nx - 1 crosses 0 (either)\nif x > 0\npriority 2"];' in to_dot(a)


def test_dot_of_the_composition_has_the_reachable_product_modes(navarro):
    flat = navarro.automaton
    modes, edges = bfs(flat)
    assert (len(modes), len(edges)) == (9, 27)  # pid linear/high/low x bit stick/transition/slip
    assert reachable(flat) == (tuple(modes), tuple(edges))
    text = to_dot(flat)
    nodes = re.findall(r'^  "(\w+)" \[label="([^"]*)"\];$', text, re.M)
    assert [n for n, _ in nodes] == [mode_name(flat, k) for k in modes]
    assert ("run__high__run__slip__run__run__run", r"pid=high\nbit=slip") in nodes
    arrows = re.findall(r'^  "(\w+)" -> "(\w+)" \[label="([^"]*)"\];$', text, re.M)
    assert [(s, t) for s, t, _ in arrows] == [
        (mode_name(flat, e.source), mode_name(flat, e.target)) for e in edges
    ]
    for (_, _, label), edge in zip(arrows, edges):
        assert label.startswith(edge.label + r"\n")
        assert f"({edge.direction})" in label
        unwrapped = label.replace(r"\n  ", " ")  # the continuation lines of a wrapped label
        assert sp.sstr(edge.guard) + " crosses 0 (" in unwrapped
        for state, value in edge.reset.items():
            assert f"{state} := {sp.sstr(value)}" in unwrapped
        assert all(len(line) <= LABEL_WIDTH for line in label.split(r"\n")[1:])


def test_dot_of_navarro_is_the_port_graph_and_a_cluster_per_switching_component(navarro):
    graph = navarro.graph
    text = export(navarro, "dot")
    assert "rankdir=TB;" in text
    clusters = re.findall(r'^  subgraph "cluster_(\w+)" \{$', text, re.M)
    assert clusters == ["ports", "pid", "bit"]  # the other five components have one mode
    assert text.count("{") == text.count("}") - text.count(r"\}")
    for source, target in graph.connections:
        (co, po), (ci, pi) = source.split("."), target.split(".")
        assert f'"component.{co}":"out_{po}" -> "component.{ci}":"in_{pi}"' in text
    for component in ("pid", "bit"):  # each component's own modes and edges, local names
        sub = graph.components[component].automaton
        nodes = re.findall(rf'^    "{component}\.(\w+)" \[label="(\w+)"\];$', text, re.M)
        assert [n for n, _ in nodes] == list(sub.modes)
        arrows = re.findall(rf'^    "{component}\.(\w+)" -> "{component}\.(\w+)" \[', text, re.M)
        assert arrows == [(e.source, e.target) for e in sub.edges]
    assert r'"bit.transition" -> "bit.stick" [label="transition->stick\n' in text
    labels = re.findall(r' -> .*\[label="([^"]*)"\];$', text, re.M)  # the arrows' labels
    assert max(len(line) for label in labels for line in label.split(r"\n")) <= LABEL_WIDTH


@pytest.mark.skipif(shutil.which("dot") is None, reason="needs Graphviz (dot)")
def test_dot_of_navarro_renders_compact(navarro):
    svg = subprocess.run(
        ["dot", "-Tsvg"], input=export(navarro, "dot"), capture_output=True, text=True, timeout=60
    ).stdout
    size = re.search(r'width="([\d.]+)pt" height="([\d.]+)pt"', svg)
    width, height = float(size.group(1)), float(size.group(2))
    assert width < 2500 and height < 1000  # 16,028 x 957 pt with the product modes, left to right


def test_port_graph_dot_has_every_component_and_connection(navarro):
    graph = navarro.graph
    text = port_graph_dot(graph)
    records = dict(re.findall(r'^  "(\w+)" \[label="([^"]*)"\];$', text, re.M))
    assert list(records) == list(graph.components)
    assert records["table"] == (
        r"{<in_drive> drive|<in_load> load} | table\n(rotary_table) | "
        "{<out_angle> angle|<out_speed> speed}"
    )
    assert records["wob_base"] == r"wob_base\n(constant_wob) | {<out_force> force}"
    arrows = re.findall(
        r'^  "(\w+)":"out_(\w+)" -> "(\w+)":"in_(\w+)" \[label="(\w+)"\];$', text, re.M
    )
    assert [(f"{a}.{b}", f"{c}.{d}") for a, b, c, d, _ in arrows] == graph.connections
    assert ("pid", "torque", "table", "drive", "torque") in arrows


# -- SpaceEx -------------------------------------------------------------------------------------
def assert_round_trip(automaton):
    """Export to SpaceEx, read back with the importer, and compare: the same states,
    parameters, modes, flows and invariants, and for every edge one of the same label, ends,
    guard surface, direction and reset (the importer adds an edge per other conjunct of a
    guard, and the edges into its location ``blocked``)."""
    text = to_spaceex(automaton)
    root = ET.fromstring(text)
    assert root.tag == f"{{{SPACEEX_NAMESPACE}}}sspaceex" and root.get("version") == "0.2"
    back = loads_spaceex(text, to_spaceex_config(automaton, t_end=1.0)).automaton
    modes, edges = reachable(automaton)
    time = [s for s in back.states if s not in map(safe_name, automaton.states)]
    assert list(back.states) == [*map(safe_name, automaton.states), *time]
    assert time in ([], ["t_"])  # a model that uses the time gets the clock t, read as t_
    assert dict(back.parameters) == {safe_name(k): v for k, v in automaton.parameters.items()}
    assert [m for m in back.modes if m != "blocked"] == [mode_name(automaton, k) for k in modes]
    names = {sp.Symbol(safe_name(s)): sp.Symbol(s) for s in automaton.parameters}
    names.update({sp.Symbol(safe_name(s)): sp.Symbol(s) for s in automaton.states})
    names.update({sp.Symbol(s): TIME for s in time})

    def original(expr):
        return expr.xreplace(names)

    for key in modes:
        mode, location = automaton.mode(key), back.modes[mode_name(automaton, key)]
        assert all(same(original(location.flow[safe_name(s)]), e) for s, e in mode.flow.items())
        invariant = None if location.invariant is None else original(location.invariant)
        assert relations(invariant) == relations(mode.invariant)
    for edge in edges:
        imported = [e for e in back.edges if e.name == safe_label(edge.label)]
        assert len(imported) == 1, edge.label
        (twin,) = imported
        assert (twin.source, twin.target) == (
            mode_name(automaton, edge.source),
            mode_name(automaton, edge.target),
        )
        assert same(original(twin.guard), edge.guard) and twin.direction == edge.direction
        assert {original_name(k): original(v) for k, v in twin.reset.items()} == dict(edge.reset)
    return text, back


@pytest.mark.parametrize("name", RAW)
def test_spaceex_of_a_raw_automaton_round_trips(name):
    m = model(name)
    text, back = assert_round_trip(m.automaton)
    assert text == export(m, "spaceex")
    assert "t_" not in back.states


def test_an_exported_model_runs_as_the_original(tmp_path):
    """The bouncing ball exported (with its configuration) and run from the files: the same
    impacts as the TOML model, to the integrator's tolerance."""
    m = model("bouncing_ball")
    (tmp_path / "b.xml").write_text(export(m, "spaceex"))
    (tmp_path / "b.cfg").write_text(spaceex_config(m))
    back = load_model(tmp_path / "b.xml", cfg=tmp_path / "b.cfg")
    first = m.simulate(t_end=4.0, rtol=1e-11, atol=1e-12)
    second = back.simulate(t_end=4.0, rtol=1e-11, atol=1e-12)
    assert len(first.trace.transition_times) == len(second.trace.transition_times) > 10
    assert first.trace.transition_times == pytest.approx(second.trace.transition_times, abs=1e-9)


def test_an_imported_network_exports_as_the_network_and_reads_back():
    data = EXAMPLES.parent / "tests" / "data" / "spaceex"
    m = load_model(data / "buck_dcm_vs1.xml", cfg=data / "buck_dcm_vs1.cfg")
    text = export(m, "spaceex")
    assert text.count("<bind ") == 2 and '<component id="controller">' in text
    back = loads_spaceex(text, spaceex_config(m))
    assert back.automaton.describe() == m.automaton.describe()


def test_spaceex_writes_guards_as_conditions_and_parameters_as_bound_constants():
    text = to_spaceex(model("spring_bit").automaton)
    assert "<guard>-Ts + k*(-phi_b + phi_r) &gt;= 0</guard>" in text  # rising: g >= 0
    assert "<guard>w_b &lt;= 0</guard>" in text  # falling: g <= 0
    assert "<assignment>w_b' == 0</assignment>" in text
    assert (
        "<flow>phi_r' == Omega &amp; phi_b' == w_b &amp; w_b' == (-Tc + k*(-phi_b + phi_r))/J"
        in text
    )
    assert '<param name="k" type="real" local="false" d1="1" d2="1" dynamics="const" />' in text
    assert '<map key="k">0.073</map>' in text
    assert '<param name="stick___slip" type="label" local="false" />' in text
    assert 'initially = "loc(spring_driven_bit)==stick & phi_r==0.0 & phi_b==0.0' in text


def test_spaceex_either_condition_powers_and_time_round_trip():
    a = HybridAutomaton(
        ["x", "v"],
        [
            Mode("up", {"x": "v", "v": "t - x**3/2"}, "x < 4 and v >= -1"),
            Mode("down", {"x": "-1", "v": "1/x**2"}),
        ],
        [
            Edge("up", "down", "x - 2", "either", condition="v > 0", reset={"v": "0.5*v"}),
            Edge("down", "up", "x", "falling", name="back"),
        ],
        initial_state={"x": 1.0, "v": 0.0},
    )
    text, back = assert_round_trip(a)
    assert "<guard>x - 2 == 0 &amp; v &gt; 0</guard>" in text  # either: g == 0
    assert "x^3" in text and "t' == 1" in text and back.states == ("x", "v", "t_")
    assert 'initially = "loc(automaton)==up & x==1.0 & v==0.0 & t==0.0"' in text


def test_spaceex_writes_pi_as_its_double():
    a = HybridAutomaton(["x"], [Mode("m", {"x": "2*pi"})])
    back = loads_spaceex(to_spaceex(a), to_spaceex_config(a)).automaton
    assert back.modes["m"].flow["x"] == 2 * sp.Float(float(sp.pi))


def test_port_graph_dot_shows_the_default_of_an_undriven_input():
    source = HybridAutomaton([], [Mode("run", {})], outputs={"out": 3.0}, name="source")
    graph = PortGraph(name="alone")
    graph.add("src", Subsystem(source, outputs(out="torque"), type_name="source"))
    graph.add("table", rotary_table()).connect("src.out", "table.drive")
    assert "{<in_drive> drive|<in_load> load = 0} | table" in port_graph_dot(graph)


def test_spaceex_of_a_flattened_automaton_maps_dotted_names_and_round_trips():
    flat = drive_graph().compose()
    text, back = assert_round_trip(flat)
    assert len(back.modes) == 3 + 1  # and blocked
    assert '<param name="mass__omega"' in text and '<param name="drive__Kp"' in text
    assert '<location id="1" name="linear__run">' in text
    assert "<label>drive__linear___high</label>" in text
    assert back.states == ("mass__omega",)
    assert original_label(back.edges[0].name) == "drive.linear->high"


def test_spaceex_refuses_a_flow_with_sign_naming_mode_state_and_function(navarro):
    with pytest.raises(ModelError) as info:
        export(navarro, "spaceex")
    message = str(info.value)
    assert message.startswith(str(EXAMPLES / "navarro2004.toml") + ": cannot export to SpaceEx")
    assert "the flow of state 'table.omega'" in message
    assert "in mode 'pid=linear;bit=stick'" in message
    assert "the function sign (in sign(table.omega))" in message


@pytest.mark.parametrize(
    ("edge", "match"),
    [
        (Edge("a", "a", "abs(x) - 1", "rising"), "the guard of edge 'a->a' uses the function Abs"),
        (Edge("a", "a", "x", "rising", reset={"x": "exp(x)"}), "reset of 'x' .* function exp"),
        (Edge("a", "a", "x", "rising", condition="x < 1 or x > 2"), "has Or in"),
        (Edge("a", "a", "x", "rising", reset={"x": "x**0.5"}), "exponent is not an integer"),
    ],
)
def test_spaceex_refuses_what_it_cannot_express_on_edges(edge, match):
    with pytest.raises(ModelError, match=match):
        to_spaceex(HybridAutomaton(["x"], [Mode("a", {"x": "1"})], [edge]))


def test_the_spaceex_reader_refuses_bad_documents():
    with pytest.raises(ModelError, match="not well-formed XML"):
        read_document("<sspaceex>")
    with pytest.raises(ModelError, match="document type declaration"):
        read_document('<!DOCTYPE x [<!ENTITY a "b">]><sspaceex/>')
    with pytest.raises(ModelError, match="has no component"):
        read_document("<sspaceex/>")


# -- LaTeX ---------------------------------------------------------------------------------------
def latex_state(name):
    component, _, local = name.rpartition(".")
    base = sp.latex(sp.Symbol(local))
    return f"{base}^{{\\mathrm{{{component}}}}}" if component else base


@pytest.mark.parametrize("name", ["spring_bit", "navarro2004"])
def test_latex_has_a_flow_for_every_state_in_every_mode(name):
    m = model(name)
    text = export(m, "latex")
    modes, edges = reachable(m.automaton)
    assert text.startswith("% exported by hybridrill") and text.rstrip().endswith(r"\end{document}")
    assert text.count(r"\begin{align*}") == text.count(r"\end{align*}") == len(modes) + len(edges)
    for state in m.automaton.states:
        assert text.count(rf"\dot{{{latex_state(state)}}} &= ") == len(modes), state
    assert text.count(r"\text{guard: }") == len(edges)


def test_latex_lists_invariants_guards_directions_conditions_and_resets(navarro):
    text = to_latex(model("spring_bit").automaton)
    assert r"\dot{w_{b}} &= \frac{- Tc + k \left(- \phi_{b} + \phi_{r}\right)}{J}" in text
    assert r"w_{b} = 0\text{, crossed falling (from positive to negative)}" in text
    assert r"&\text{reset: } w_{b} := 0" in text
    assert r"\texttt{slip-\textgreater{}stick}" in text
    assert r"&\text{invariant: } T \leq high" in to_latex(model("thermostat").automaton)
    flat = to_latex(navarro.automaton)
    assert r"\dot{\omega^{\mathrm{bit}}} &= 0" in flat
    assert r"Dv^{\mathrm{bit}} = 1 \cdot 10^{-6}" in flat
    assert r"&\text{condition: }" in flat and r"\omega^{\mathrm{bit}} := 0" in flat


# -- the docs ------------------------------------------------------------------------------------
def test_the_examples_in_the_docs_are_what_the_export_writes():
    docs = (EXAMPLES.parent / "docs" / "exports.md").read_text()
    (xml,) = re.findall(r"```xml\n(.*?)```", docs, flags=re.S)
    assert xml == export(model("bouncing_ball"), "spaceex")
    dot = re.search(r'```\n(digraph "thermostat".*?)```', docs, flags=re.S).group(1)
    assert dot == export(model("thermostat"), "dot")
    (latex,) = re.findall(r"```latex\n(.*?)```", docs, flags=re.S)
    assert latex in export(model("bouncing_ball"), "latex")
    refusal = re.search(r"```text\n(.*?)\n```", docs, flags=re.S).group(1)
    with pytest.raises(ModelError) as info:
        export(model("navarro2004"), "spaceex")
    assert refusal == str(info.value).replace(str(EXAMPLES.parent) + "/", "")


def test_export_command(tmp_path, capsys):
    from hybridrill.cli import main

    assert main(["export", str(EXAMPLES / "spring_bit.toml"), "--format", "latex"]) == 0
    assert "\\dot{" in capsys.readouterr().out
    out = tmp_path / "m.dot"
    assert (
        main(["export", str(EXAMPLES / "navarro2004.toml"), "--format", "dot", "--out", str(out)])
        == 0
    )
    assert out.read_text().startswith("digraph")
    assert main(["export", str(EXAMPLES / "navarro2004.toml"), "--format", "spaceex"]) == 2
    err = capsys.readouterr().err
    assert "cannot export to SpaceEx" in err and len(err.strip().splitlines()) == 1
