"""Model files: the schema of the issue works as written; every error names file and key."""

import pytest
from conftest import EXAMPLES

from hybridrill import ExpressionError, ModelError, ModelFileError
from hybridrill.io.modelfile import load_model, loads_model

BASE = (EXAMPLES / "spring_bit.toml").read_text()


def test_schema_as_written_in_the_issue():
    model = load_model(EXAMPLES / "spring_bit.toml")
    assert model.name == "spring-driven-bit"
    a = model.automaton
    assert a.states == ("phi_r", "phi_b", "w_b")
    assert list(a.modes) == ["stick", "slip"]
    assert [e.label for e in a.edges] == ["stick->slip", "slip->stick"]
    assert a.edges[0].direction == "rising" and a.edges[1].direction == "falling"
    assert str(a.edges[1].reset["w_b"]) == "0"
    assert model.t_end == 60.0
    assert model.settings == {"rtol": 1e-10, "atol": 1e-12}
    assert dict(model.parameters) == dict(J=0.0318, k=0.073, Ts=8.0, Tc=5.0, Omega=16.0)


def test_optional_keys():
    text = (
        BASE.replace(
            'reset = { w_b = "0" }',
            'reset = { w_b = "0" }\npriority = 2\nname = "stall"',
        )
        .replace("[automaton.modes.slip]", '[automaton.modes.slip]\ninvariant = "w_b >= 0"')
        .replace("[simulation]", '[simulation]\nmethod = "RK45"\nmax_events = 500\ndense = false')
    )
    model = loads_model(text)
    edge = model.automaton.edges[1]
    assert (edge.label, edge.priority) == ("stall", 2)
    assert model.automaton.modes["slip"].invariant is not None
    result = model.simulate()
    assert result.trace.edges[1] == "stall"
    assert model.options().method == "RK45"


def replace(old, new):
    assert old in BASE, old
    return BASE.replace(old, new, 1)


@pytest.mark.parametrize(
    "text, key, message",
    [
        ("[model\nname = 1", "", "invalid TOML"),
        (replace('name = "spring-driven-bit"', "name = 3"), "model.name", "expected a string"),
        (replace("[model]", "[model]\nnmae = 1"), "model.nmae", "unknown key 'nmae'"),
        (replace("[simulation]", "[simulation]\nrtoll = 1"), "simulation.rtoll", "unknown key"),
        (replace("rtol = 1e-10", "rtol = -1"), "simulation.rtol", "positive number"),
        (replace("rtol = 1e-10", 'rtol = "tight"'), "simulation.rtol", "expected a number"),
        (replace("t_end = 60.0", "t_end = nan"), "simulation.t_end", "finite"),
        (
            replace("[simulation]", '[simulation]\nmethod = "Euler"'),
            "simulation.method",
            "unknown method",
        ),
        (replace("J = 0.0318", "J = inf"), "parameters.J", "finite"),
        (replace("J = 0.0318", "J = nan"), "parameters.J", "finite"),
        (replace("J = 0.0318", 'J = "heavy"'), "parameters.J", "expected a number"),
        (replace("J = 0.0318", "J = true"), "parameters.J", "expected a number"),
        (replace("J = 0.0318", "__class__ = 1.0"), "parameters", "invalid parameter name"),
        (
            replace('states = ["phi_r", "phi_b", "w_b"]', 'states = "phi_r"'),
            "automaton.states",
            "expected an array of strings",
        ),
        (
            replace('states = ["phi_r", "phi_b", "w_b"]', "states = []"),
            "automaton.states",
            "at least one state",
        ),
        (
            replace('states = ["phi_r", "phi_b", "w_b"]', 'states = ["phi_r", "phi_r", "w_b"]'),
            "automaton.states",
            "declared twice",
        ),
        (
            replace('initial_mode = "stick"', 'initial_mode = "stuck"'),
            "automaton.initial_mode",
            "unknown mode 'stuck'",
        ),
        (
            replace("phi_b = 0.0, w_b = 0.0 }", "phi_b = 0.0 }"),
            "automaton.initial_state",
            "no initial value for state(s) 'w_b'",
        ),
        (replace("w_b = 0.0 }", "w_b = nan }"), "automaton.initial_state.w_b", "finite"),
        (
            replace('flow = { phi_r = "Omega", phi_b = "0", w_b = "0" }', "flow = {}"),
            "automaton.modes.stick.flow",
            "no flow for state(s)",
        ),
        (
            replace('phi_b = "0", w_b = "0" }', 'phi_b = "0", w_b = "0", x = "1" }'),
            "automaton.modes.stick.flow.x",
            "unknown state 'x'",
        ),
        (
            replace('w_b = "(k*(phi_r - phi_b) - Tc)/J"', 'w_b = "(k*(phi_r - phi_b) - Tcc)/J"'),
            "automaton.modes.slip.flow.w_b",
            "unknown symbol 'Tcc'",
        ),
        (
            replace('w_b = "(k*(phi_r - phi_b) - Tc)/J"', "w_b = \"__import__('os')\""),
            "automaton.modes.slip.flow.w_b",
            "dunder",
        ),
        (
            replace('w_b = "(k*(phi_r - phi_b) - Tc)/J"', "w_b = true"),
            "automaton.modes.slip.flow.w_b",
            "expected a string",
        ),
        (
            replace("[automaton.modes.slip]", "[automaton.modes.slip]\nflw = 1"),
            "automaton.modes.slip.flw",
            "unknown key 'flw'",
        ),
        (replace('guard = "w_b"', 'guard = "w_b.real"'), "automaton.edges[1].guard", "attribute"),
        (
            replace('guard = "w_b"', 'guard = "omega"'),
            "automaton.edges[1].guard",
            "unknown symbol 'omega'",
        ),
        (replace('guard = "w_b"', 'guard = "0"'), "automaton.edges[1].guard", "constant"),
        (replace('guard = "w_b"\n', ""), "automaton.edges[1]", "missing required key 'guard'"),
        (
            replace('direction = "falling"', 'direction = "down"'),
            "automaton.edges[1].direction",
            "not one of rising, falling, either",
        ),
        (
            replace('target = "stick"', 'target = "stuck"'),
            "automaton.edges[1].target",
            "unknown mode 'stuck'",
        ),
        (
            replace('reset = { w_b = "0" }', 'reset = { v = "0" }'),
            "automaton.edges[1].reset.v",
            "unknown state 'v'",
        ),
        (
            replace('reset = { w_b = "0" }', 'reset = { w_b = "0" }\npriority = 1.5'),
            "automaton.edges[1].priority",
            "expected an integer",
        ),
        (
            replace("[[automaton.edges]]", "[[automaton.edges]]\nwhen = 1"),
            "automaton.edges[0].when",
            "unknown key 'when'",
        ),
        (BASE.split("[automaton]")[0], "", "either an [automaton] table"),
        (
            replace("[automaton.modes.stick]", "[automaton.modes.__init__]"),
            "automaton.modes",
            "invalid mode name",
        ),
    ],
)
def test_errors_name_the_file_and_the_key(text, key, message):
    with pytest.raises(ModelError) as caught:
        loads_model(text, file="bad.toml")
    error = caught.value
    assert isinstance(error, (ModelFileError, ExpressionError))
    assert error.file == "bad.toml"
    assert error.key == key
    assert message in str(error)
    assert str(error).startswith("bad.toml: ")


def test_unreadable_files(tmp_path):
    with pytest.raises(ModelFileError, match="cannot read"):
        load_model(tmp_path / "missing.toml")
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(ModelFileError, match="not UTF-8"):
        load_model(binary)


def test_no_end_time():
    model = loads_model(replace("t_end = 60.0\n", ""), file="m.toml")
    with pytest.raises(ModelError, match="no end time"):
        model.simulate()
    assert model.simulate(t_end=1.0).status == "completed"


def test_numbers_in_flows_and_resets_are_accepted():
    model = loads_model(replace('phi_b = "0", w_b = "0" }', "phi_b = 0, w_b = 0.0 }"))
    assert float(model.automaton.modes["stick"].flow["w_b"]) == 0.0


def test_simulation_span_and_infinite_max_step():
    with pytest.raises(ModelFileError, match="must be later than t_start") as caught:
        loads_model(replace("t_end = 60.0", "t_end = 60.0\nt_start = 70.0"), file="m.toml")
    assert caught.value.key == "simulation.t_end"
    model = loads_model(replace("rtol = 1e-10", "rtol = 1e-10\nmax_step = inf"))
    assert model.options().max_step == float("inf")


def test_raw_form_outputs():
    text = replace(
        'initial_mode = "stick"',
        'initial_mode = "stick"\noutputs = { twist = "phi_r - phi_b", T_f = "Ts" }',
    ).replace("[automaton.modes.slip]\n", '[automaton.modes.slip]\noutputs = { T_f = "Tc" }\n')
    model = loads_model(text)
    assert model.automaton.output_names == ("twist", "T_f")
    assert str(model.automaton.modes["slip"].outputs["T_f"]) == "Tc"
    with pytest.raises(ModelError, match="unknown symbol") as caught:
        loads_model(text.replace('"phi_r - phi_b"', '"phi_r - q"'), file="m.toml")
    assert caught.value.key == "automaton.outputs.twist"


def test_keys_that_are_not_bare_are_quoted_in_errors():
    """An error's key names one place of the file, written as TOML writes it."""
    base = (EXAMPLES / "spring_bit.toml").read_text()
    with pytest.raises(ModelFileError) as caught:
        loads_model('"" = 1\n' + base, file="e.toml")
    assert caught.value.key == '""'
    assert str(caught.value).startswith('e.toml: "": unknown key')
    error = ModelError("bad", ("automaton", "edges[slip->stick]", "a.b", "x"))
    assert error.key == 'automaton.edges[slip->stick]."a.b".x'


NAVARRO = (EXAMPLES / "navarro2004.toml").read_text()


@pytest.mark.parametrize(
    "text, key, message",
    [
        (  # a misspelt required key is the unknown key, not a missing one
            replace('direction = "falling"', 'dirction = "falling"'),
            "automaton.edges[1].dirction",
            "unknown key 'dirction' (did you mean 'direction'?); 'direction' is required and "
            "missing",
        ),
        (
            replace('guard = "w_b"', 'gaurd = "w_b"'),
            "automaton.edges[1].gaurd",
            "unknown key 'gaurd' (did you mean 'guard'?)",
        ),
        (  # a misspelt optional key: finish() suggests the closest expected key
            replace('reset = { w_b = "0" }', 'rest = { w_b = "0" }'),
            "automaton.edges[1].rest",
            "unknown key 'rest' (did you mean 'reset'?); expected one of: condition, direction",
        ),
        (
            replace("rtol = 1e-10", "rtoll = 1e-10"),
            "simulation.rtoll",
            "unknown key 'rtoll' (did you mean 'rtol'?)",
        ),
        (
            replace('target = "stick"', 'target = "stik"'),
            "automaton.edges[1].target",
            "unknown mode 'stik' (did you mean 'stick'?); expected one of: stick, slip",
        ),
        (  # nothing alike: no suggestion, the list of what is expected
            replace("[[automaton.edges]]", "[[automaton.edges]]\nwhen = 1"),
            "automaton.edges[0].when",
            "unknown key 'when'; expected one of:",
        ),
        (
            NAVARRO.replace("Jb = 0.0318", "Jbb = 0.0318"),
            "components.bit.Jbb",
            "bit has no parameter or option 'Jbb' (did you mean 'Jb'?); its parameters: Jb,",
        ),
        (
            NAVARRO.replace('type = "rotary_table"', 'type = "rotary_tabel"'),
            "components.table.type",
            "unknown component type 'rotary_tabel' (did you mean 'rotary_table'?); expected "
            "one of: rotary_table,",
        ),
        (
            NAVARRO.replace('to = "pid.speed"', 'to = "pid.sped"'),
            "connections[2]",
            "'pid' (pid) has no input 'sped' (did you mean 'speed'?); its inputs: angle, speed",
        ),
        (
            NAVARRO.replace('from = "pid.torque"', 'from = "pdi.torque"'),
            "connections[0]",
            "unknown component 'pdi' (did you mean 'pid'?)",
        ),
        (
            BASE.replace("[automaton", "[automata"),  # also [[automaton.edges]]
            "",
            "this one has neither; is [automata] meant to be [automaton]?",
        ),
    ],
)
def test_unknown_names_come_with_the_closest_known_one(text, key, message):
    with pytest.raises(ModelFileError) as caught:
        loads_model(text, file="bad.toml")
    assert caught.value.key == key
    assert message in caught.value.message


def test_a_schema_key_is_not_taken_for_a_misspelt_required_one():
    # 'edges' is as alike to 'modes' (0.6) as a suggestion needs, but it is a key of the schema:
    # a file without modes is missing 'modes', it has no unknown key 'edges'
    no_modes = (
        BASE.split("[automaton.modes.stick]")[0]
        + "[[automaton.edges]]"
        + (BASE.split("[[automaton.edges]]", 1)[1])
    )
    with pytest.raises(ModelFileError) as caught:
        loads_model(no_modes, file="bad.toml")
    assert (caught.value.key, caught.value.message) == ("automaton", "missing required key 'modes'")
    without = replace('direction = "falling"\n', "")
    with pytest.raises(ModelFileError) as caught:
        loads_model(without, file="bad.toml")
    assert (caught.value.key, caught.value.message) == (
        "automaton.edges[1]",
        "missing required key 'direction'",
    )


def test_an_unknown_override_suggests_the_parameter():
    with pytest.raises(ModelError, match=r"unknown parameter 'Omga' \(did you mean 'Omega'\?\)"):
        loads_model(BASE, parameters={"Omga": 3.0})


# -- initial states of components ----------------------------------------------------------------
NAVARRO = (EXAMPLES / "navarro2004.toml").read_text()
BIT_KEYS = "gamma_b = 0.9"


def test_components_start_from_the_initial_values_and_mode_of_their_tables():
    text = NAVARRO.replace(
        BIT_KEYS, f'{BIT_KEYS}\ninitial = {{ omega = 16.0 }}\ninitial_mode = "slip"'
    )
    text = text.replace("Tcr = 0.5", "Tcr = 0.5\ninitial = { omega = 16.0, phi = 0.25 }")
    model = loads_model(text, file="start.toml")
    a = model.automaton
    assert a.initial_state == {
        "table.phi": 0.25,
        "table.omega": 16.0,
        "pid.y": 0.0,
        "bit.phi": 0.0,
        "bit.omega": 16.0,
    }
    assert a.mode_label(a.initial_mode)["bit"] == "slip"
    result = model.simulate(t_end=0.05)
    assert result.trace.modes[0] == a.initial_mode
    start = result.trajectory(0.0)
    assert start[a.states.index("bit.omega")] == 16.0 and start[a.states.index("table.phi")] == 0.25
    assert loads_model(NAVARRO).automaton.initial_state["bit.omega"] == 0.0  # the default: rest


@pytest.mark.parametrize(
    "entry, key, message",
    [
        (
            "initial = { omgea = 1.0 }",
            "components.bit.initial.omgea",
            "component 'bit' (bit) has no state 'omgea' (did you mean 'omega'?); its states: phi, "
            "omega",
        ),
        (
            "initial = { omega = inf }",
            "components.bit.initial.omega",
            "the initial value of bit.omega must be a finite number, got inf",
        ),
        (
            "initial = { omega = nan }",
            "components.bit.initial.omega",
            "the initial value of bit.omega must be a finite number, got nan",
        ),
        (
            'initial = { omega = "16" }',
            "components.bit.initial.omega",
            "must be a finite number, got '16'",
        ),
        ("initial = 16.0", "components.bit.initial", "expected a table, got the number 16.0"),
        (
            'initial_mode = "slp"',
            "components.bit.initial_mode",
            "component 'bit' has no mode 'slp' (did you mean 'slip'?); its modes: stick, "
            "transition, slip",
        ),
    ],
)
def test_initial_states_of_components_are_checked_at_their_key(entry, key, message):
    with pytest.raises(ModelFileError) as info:
        loads_model(NAVARRO.replace(BIT_KEYS, f"{BIT_KEYS}\n{entry}"), file="start.toml")
    assert str(info.value).startswith(f"start.toml: {key}: ")
    assert message in str(info.value)
