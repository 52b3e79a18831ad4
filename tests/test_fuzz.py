"""Hostile and malformed input: the model-file loader and the expression parser, fuzzed.

Every case must end in a model or in hybridrill's own error (a ``ModelError``: a
``ModelFileError`` or an ``ExpressionError``) whose message starts with the file and names the
key, without a chained traceback, without running code (an audit hook watches for ``exec``,
writes, processes and sockets while parsing; a canary file must never appear), and within a
time bound.

The cases: arbitrary text; the example files parsed, mutated (values replaced by wrong types,
NaN, infinities, negative or huge numbers, dates, hostile expressions; keys deleted, emptied or
added; tables emptied) and written back as TOML; hostile expressions (attribute access, dunder
names, lambdas, imports, calls of non-whitelisted functions, enormous exponents, deep nesting)
alone and at every expression key of a file.

``python tests/test_fuzz.py [--examples N] [--seed S]`` (and ``test_fuzz_report`` with ``-s``)
runs a fixed number of examples with a fixed seed and prints examples tried, models accepted,
distinct errors seen and crashes. Crashes of known bugs (marked ``xfail(strict=True)`` below)
are counted apart; any other crash fails.
"""

from __future__ import annotations

import argparse
import atexit
import collections
import contextlib
import datetime
import io
import math
import os
import re
import shutil
import sys
import tempfile
import time
import tomllib
import traceback
from dataclasses import dataclass, field

import pytest
import sympy as sp
from conftest import EXAMPLES, time_limit
from hypothesis import HealthCheck, Phase, given, seed, settings
from hypothesis import strategies as st
from sympy.logic.boolalg import Boolean

from hybridrill import (
    ExpressionError,
    ModelError,
    ModelFileError,
    loads_model,
    simulate,
)
from hybridrill.components import drillstring
from hybridrill.symbolic.expressions import FUNCTIONS, parse_condition, parse_expression

FILE = "fuzz.toml"
TIME_LIMIT = 5.0
"""Seconds one case may take (loading one file, or parsing one expression both ways); the
slowest seen is far below (``test_fuzz_report`` prints it)."""
WHOLE_FILE = ("invalid TOML", "a model file has either")
"""Messages of errors of the file as a whole, which have no key."""

BASES = {
    name: (EXAMPLES / f"{name}.toml").read_text()
    for name in ("spring_bit", "thermostat", "bouncing_ball", "navarro2004", "navarro2004_harmonic")
}
DOCS = {name: tomllib.loads(text) for name, text in BASES.items()}


# -- TOML written back --------------------------------------------------------------------------
def toml_string(text: str) -> str:
    out = []
    for c in text:
        if c in '"\\':
            out.append("\\" + c)
        elif ord(c) < 0x20 or ord(c) == 0x7F:
            out.append(f"\\u{ord(c):04x}")
        else:
            out.append(c)
    return '"' + "".join(out) + '"'


def toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return toml_string(value)
    if isinstance(value, (datetime.datetime, datetime.date, datetime.time)):
        return value.isoformat()
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        items = ", ".join(f"{toml_string(str(k))} = {toml_value(v)}" for k, v in value.items())
        return "{" + items + "}"
    raise TypeError(type(value))


def to_toml(doc: dict) -> str:
    """A TOML document with the same data: every top-level key on one line, inline."""
    return "\n".join(f"{toml_string(str(k))} = {toml_value(v)}" for k, v in doc.items()) + "\n"


def test_the_toml_writer_round_trips():
    for doc in DOCS.values():
        assert tomllib.loads(to_toml(doc)) == doc


# -- watching for side effects --------------------------------------------------------------------
_WATCHING: list[list[str]] = []
_FORBIDDEN_PREFIXES = (
    "os.system", "os.exec", "os.spawn", "os.posix_spawn", "os.fork", "os.forkpty", "os.kill",
    "os.remove", "os.unlink", "os.rename", "os.rmdir", "os.mkdir", "os.chmod", "os.truncate",
    "os.putenv", "os.unsetenv", "os.startfile", "subprocess.", "shutil.", "socket.", "ctypes.",
    "urllib.", "webbrowser.", "pty.", "winreg.",
)  # fmt: skip
_WRITE_FLAGS = os.O_WRONLY | os.O_RDWR | os.O_CREAT | os.O_APPEND | os.O_TRUNC


def _audit(event: str, args: tuple) -> None:
    if not _WATCHING:
        return
    bad = event.startswith(_FORBIDDEN_PREFIXES)
    if event == "exec":
        # fine: importing a module (lazily, inside sympy) executes its file, and networkx's
        # argmap decorator compiles its own wrappers on first use; code from anywhere else is not
        filename = getattr(args[0], "co_filename", "") if args else ""
        bad = not (
            (getattr(args[0], "co_name", "") == "<module>" and os.path.isfile(filename))
            or filename.startswith("<class 'networkx.utils.decorators.argmap'> compilation")
        )
    if event == "open" and len(args) >= 3:
        mode, flags = args[1], args[2]
        bad = bool(isinstance(mode, str) and set(mode) & set("wax+")) or bool(
            isinstance(flags, int) and flags & _WRITE_FLAGS
        )
    if bad:
        _WATCHING[-1].append(f"{event}{args!r:.200}")


sys.addaudithook(_audit)


@contextlib.contextmanager
def no_side_effects():
    """Fail if, inside the block, code is executed (``exec``), a file is opened for writing, or
    a process, socket or file-system change is made."""
    seen: list[str] = []
    _WATCHING.append(seen)
    try:
        yield
    finally:
        _WATCHING.pop()
    assert not seen, f"side effects while parsing: {seen}"


# -- hostile expressions --------------------------------------------------------------------------
KNOWN = ["x", "y", "k", "t", "pi"]
UNKNOWN = [
    "z", "os", "sys", "e", "E", "I", "oo", "nan", "inf", "None", "True", "Symbol", "S",
    "open", "eval", "exec", "getattr", "globals", "vars", "compile", "input", "print",
    "breakpoint", "sympify", "lambdify", "exit", "type", "object", "self",
]  # fmt: skip
DUNDERS = ["__import__", "__builtins__", "__class__", "__globals__", "__subclasses__", "__dict__"]
FUNCTION_NAMES = [*FUNCTIONS, *UNKNOWN, *DUNDERS]
NUMBERS = [
    "0", "1", "-1", "2", "0.5", "1e-300", "1e308", "1.7976931348623157e308", "1e999", "1e-999",
    "10**15", "10**16", "123456789012345678901234567890", "0x10", "0b1", "0o7", "1_000",
    "1j", ".5", "5.", "1e3", "2**1023", "9" * 30,
]  # fmt: skip
ATTRIBUTES = ["real", "__class__", "__globals__", "imag", "subs", "evalf", "func", "args"]
BINARY = ["+", "-", "*", "/", "**", "%", "//", "^", "@", "&", "|", "<<", ">>", "<", "<=", ">",
          ">=", "==", "!=", "and", "or", "in", "is", "if 1 else"]  # fmt: skip

atoms = st.one_of(
    st.sampled_from(KNOWN),
    st.sampled_from(UNKNOWN + DUNDERS),
    st.sampled_from(NUMBERS),
    st.sampled_from(["'text'", 'b"bytes"', "f'{x}'", "...", "[]", "()", "{}", "[x]", "{x: 1}"]),
)


UNARY = ["-", "+", "~", "not ", "await "]
EXPONENTS = ["1000", "1001", "-1001", "1e6", "0.5", "2**20", "x"]


def _compound(inner):
    call = st.builds(
        lambda f, args, kw: f"{f}({', '.join(args + kw)})",
        st.sampled_from(FUNCTION_NAMES),
        st.lists(inner, max_size=4),
        st.lists(st.sampled_from(["x=1", "*x", "**x"]), max_size=1),
    )
    return st.one_of(
        st.builds(lambda a, op, b: f"({a} {op} {b})", inner, st.sampled_from(BINARY), inner),
        st.builds(lambda op, a: f"{op}{a}", st.sampled_from(UNARY), inner),
        call,
        st.builds(lambda a, attr: f"{a}.{attr}", inner, st.sampled_from(ATTRIBUTES)),
        st.builds(lambda a, b: f"{a}[{b}]", inner, inner),
        st.builds(lambda a: f"(lambda: {a})", inner),
        st.builds(lambda a: f"(lambda q: {a})(1)", inner),
        st.builds(lambda a, b, c: f"({a} if {b} else {c})", inner, inner, inner),
        st.builds(lambda a, b: f"[{a} for x in {b}]", inner, inner),
        st.builds(lambda a: f"(x := {a})", inner),
        st.builds(lambda a: f"where({a} < 1, {a}, 0)", inner),
        st.builds(lambda a, n: f"({a})**{n}", inner, st.sampled_from(EXPONENTS)),
    )  # fmt: skip


def _special():
    """Deep, long and enormous expressions, and statements."""
    n = st.integers(1, 6000)
    return st.one_of(
        n.map(lambda k: "(" * k + "x" + ")" * k),
        n.map(lambda k: "sin(" * k + "x" + ")" * k),
        n.map(lambda k: "-" * k + "x"),
        n.map(lambda k: "+".join(["x"] * k)),
        n.map(lambda k: "x" + "**2" * k),
        st.integers(1, 40).map(lambda k: "**".join(["2"] * k)),
        st.integers(1, 5000).map(lambda k: "9" * k),
        st.integers(1, 400).map(lambda k: "x**1" + "0" * k),
        st.integers(9990, 10010).map(lambda k: ("x+" * k)[:k] + "1"),
        st.sampled_from(
            [
                "import os", "x = 1", "del x", "exec('1')", "pass", "lambda: 1", "yield x",
                "x\n+1", "x;1", "# comment", "\\x", "x\0", "\ufeffx", "ℌ", "ﬁ", "x\u200b",
                "(x**100)**100", "exp(exp(exp(1000)))", "exp(1e308)", "cosh(1e308)",
                "exp(1000)", "10.0**400", "1/0", "log(0)", "sqrt(-1)", "asin(2)",
                "sin(exp(exp(100)))", "x + cos(exp(exp(50)))", "where(x < 1, tan(exp(exp(9))), 0)",
                "atan2(0, 0)", "tan(pi/2)", "0**-1", "(-8)**(1/3)", "x/0.0",
            ]
        ),
    )  # fmt: skip


def hostile_expressions():
    """Expression text meant to break the parser."""
    return st.one_of(
        st.recursive(atoms, _compound, max_leaves=12),
        _special(),
        st.text(max_size=40),
    )


# -- tallies --------------------------------------------------------------------------------------
def kind(exc: BaseException) -> str:
    """The kind of an error, for counting distinct errors: the exception type and the first
    words of its message without quoted names, numbers and the file/key prefix."""
    message = getattr(exc, "message", str(exc))
    message = re.sub(r"'(?:[^'\\]|\\.)*'|\"(?:[^\"\\]|\\.)*\"", "…", message)
    message = re.sub(r"\d+(?:\.\d+)?(?:e[+-]?\d+)?", "#", message)
    message = re.split(r"[;(\n]", message)[0]
    return f"{type(exc).__name__}: {' '.join(message.split()[:9])}"


@dataclass
class Tally:
    """What one fuzz target saw."""

    tried: int = 0
    accepted: int = 0
    errors: collections.Counter = field(default_factory=collections.Counter)
    known_bugs: collections.Counter = field(default_factory=collections.Counter)
    crashes: list = field(default_factory=list)  # exceptions not hybridrill's own
    violations: list = field(default_factory=list)  # hybridrill errors that break a rule
    slowest: float = 0.0


def known_bug(exc: BaseException) -> str | None:
    """The known bug (see the xfail tests) that ``exc`` is, or ``None``."""
    frames = [f.name for f in traceback.extract_tb(exc.__traceback__)]
    if "_check_result" in frames and type(exc).__name__ in ("OverflowError", "InvalidOperation"):
        return f"{type(exc).__name__} from _check_result (expressions.py)"
    if isinstance(exc, ValueError) and "loads_model" in frames and "int" in str(exc):
        return "ValueError of tomllib for a very long integer (modelfile.py)"
    if isinstance(exc, OverflowError) and "number" in frames:
        return "OverflowError of Table.number for an integer beyond the float range (schema.py)"
    return None


# -- the checks of one case ---------------------------------------------------------------------
def assert_clean(exc: ModelError, file: str = FILE) -> None:
    """The error names the file, says where, and carries no chained traceback."""
    assert isinstance(exc, ModelError), type(exc)
    assert exc.file == file, (exc.file, str(exc))
    assert str(exc).startswith(f"{file}: "), str(exc)
    if exc.key:
        assert str(exc).startswith(f"{file}: {exc.key}: "), str(exc)
    else:
        assert exc.message.startswith(WHOLE_FILE), f"an error without a key: {exc}"
    assert exc.__cause__ is None and (exc.__context__ is None or exc.__suppress_context__), (
        f"a chained traceback behind {exc!r}"
    )
    assert "Traceback" not in str(exc)


def load_case(text: str, doc: dict | None = None) -> tuple[str, BaseException | None]:
    """Load ``text``; ``("model", None)`` or ``("error", exc)``; raise on a violation."""
    start = time.perf_counter()
    try:
        with no_side_effects():
            loads_model(text, file=FILE)
    except ModelError as exc:
        assert_clean(exc)
        assert isinstance(exc, (ModelFileError, ExpressionError)), type(exc)
        if doc is not None and exc.key:
            top = re.split(r"\[", exc.path[0])[0]
            graph = top == "connections" and "components" in doc  # the wiring as a whole
            assert top in doc or graph, f"{exc.key!r} names no table of the file ({list(doc)})"
        outcome = ("error", exc)
    else:
        outcome = ("model", None)
    elapsed = time.perf_counter() - start
    assert elapsed < TIME_LIMIT, f"loading took {elapsed:.1f} s"
    return outcome


KEY = ("automaton", "modes", "slip", "flow", "w_b")
SYMBOLS = {name: sp.Symbol(name) for name in ("x", "y", "k", "t")}


def expression_case(text: str) -> list[tuple[str, BaseException | None]]:
    """Parse ``text`` as an expression and as a condition; raise on a violation."""
    outcomes = []
    start = time.perf_counter()
    for parse in (parse_expression, parse_condition):
        try:
            with no_side_effects():
                result = parse(text, SYMBOLS, path=KEY, file=FILE)
        except ExpressionError as exc:
            assert_clean(exc)
            assert exc.key == ".".join(KEY)
            assert exc.message.startswith("cannot parse "), exc.message
            outcomes.append(("error", exc))
        else:
            if parse is parse_expression:
                assert isinstance(result, sp.Expr), result
                assert result.free_symbols <= set(SYMBOLS.values()) | {sp.pi}, result
            else:
                assert isinstance(result, Boolean), result
            outcomes.append(("model", None))
    elapsed = time.perf_counter() - start
    assert elapsed < TIME_LIMIT, f"parsing took {elapsed:.1f} s"
    return outcomes


# -- mutations of the example files ---------------------------------------------------------------
def paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for key, value in node.items():
            yield from paths(value, (*prefix, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from paths(value, (*prefix, i))


def at(doc, path):
    for part in path:
        doc = doc[part]
    return doc


hostile_values = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, -1.0, 0.0, -0.0, -1e-300, 1e308, 5e-324]),
    st.sampled_from([0, -1, 2**63 - 1, -(2**63), 10**30, 10**400, True, False, "", " ", "nan"]),
    st.floats(),
    st.integers(),
    st.text(max_size=12),
    hostile_expressions(),
    st.lists(st.one_of(st.integers(), st.text(max_size=4)), max_size=3),
    st.dictionaries(st.text(max_size=4), st.integers(), max_size=2),
    st.datetimes(timezones=st.just(datetime.UTC)),
    st.dates(),
    st.times(),
)  # fmt: skip
hostile_keys = st.one_of(
    st.sampled_from(["nmae", "flw", "__class__", "", "type", "law", "x y", "ü", "a.b", "t",
                     "lambda", "inputs", "outputs", "reset", "guard", "connections"]),
    st.text(max_size=8),
)  # fmt: skip


def mutate(data, doc: dict) -> dict:
    """Apply 1-3 random mutations to a copy of ``doc``."""
    doc = tomllib.loads(to_toml(doc))  # a deep copy
    for _ in range(data.draw(st.integers(1, 3), label="mutations")):
        everything = [p for p in paths(doc)]
        path = data.draw(st.sampled_from(everything), label="path")
        target = at(doc, path)
        choices = ["set", "delete", "add", "empty"] if path else ["add", "empty"]
        if isinstance(target, str):
            choices.append("expression")
        op = data.draw(st.sampled_from(choices), label="operation")
        parent = at(doc, path[:-1]) if path else None
        if op == "set":
            parent[path[-1]] = data.draw(hostile_values, label="value")
        elif op == "expression":
            parent[path[-1]] = data.draw(hostile_expressions(), label="expression")
        elif op == "delete":
            del parent[path[-1]]
        elif op == "add":
            holder = target if isinstance(target, dict) else parent
            if isinstance(holder, dict):
                holder[data.draw(hostile_keys, label="key")] = data.draw(hostile_values)
            elif isinstance(holder, list):
                holder.append(data.draw(hostile_values))
        elif op == "empty":
            if path:
                parent[path[-1]] = {} if isinstance(target, dict) else []
            else:
                doc.clear()
    return doc


@st.composite
def mutated_files(draw):
    name = draw(st.sampled_from(sorted(DOCS)))
    doc = mutate(draw(st.data()), DOCS[name])
    return to_toml(doc), doc


@st.composite
def raw_text(draw):
    """Arbitrary text, or an example file with characters inserted, deleted or repeated."""
    if draw(st.booleans()):
        return draw(st.text(max_size=300))
    text = BASES[draw(st.sampled_from(sorted(BASES)))]
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(text)))
        j = draw(st.integers(i, min(len(text), i + 20)))
        text = (
            text[:i]
            + draw(
                st.sampled_from(["", "[", "]", "=", '"', "\n", "{", "}", ",", "\\", text[i:j] * 2])
            )
            + text[j:]
        )
    return text


EXPRESSION_KEYS = []
"""(example, path to an expression string) for every expression of the example files."""
for _name, _doc in DOCS.items():
    for _path in paths(_doc):
        _value = at(_doc, _path)
        if isinstance(_value, str) and _path and _path[0] == "automaton":
            if (
                _path[-1] in ("guard", "invariant", "condition")
                or "flow" in _path
                or "reset" in _path
            ):
                EXPRESSION_KEYS.append((_name, _path))
        if isinstance(_value, str) and _path[:1] == ("components",) and len(_path) == 3:
            if _path[-1] not in ("type", "law"):
                EXPRESSION_KEYS.append((_name, _path))


def dotted(path) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


# -- the tests ------------------------------------------------------------------------------------
@given(raw_text())
def test_arbitrary_and_damaged_text_ends_in_a_model_or_a_located_error(text):
    load_case(text)


@given(mutated_files())
def test_mutated_model_files_end_in_a_model_or_an_error_that_names_the_key(case):
    text, doc = case
    try:
        load_case(text, doc)
    except BaseException as exc:
        if known_bug(exc):
            return  # documented below (test_constants_too_large_for_floats_are_refused)
        raise


@given(hostile_expressions())
def test_hostile_expressions_end_in_an_expression_error(text):
    try:
        expression_case(text)
    except BaseException as exc:
        if known_bug(exc):
            return
        raise


@given(st.sampled_from(EXPRESSION_KEYS), hostile_expressions())
def test_a_hostile_expression_in_a_file_is_reported_at_its_key(where, text):
    """The error of a bad expression names exactly the key it is at."""
    name, path = where
    doc = tomllib.loads(BASES[name])
    at(doc, path[:-1])[path[-1]] = text
    try:
        outcome, exc = load_case(to_toml(doc), doc)
    except BaseException as error:
        if known_bug(error):
            return
        raise
    if outcome == "error" and isinstance(exc, ExpressionError):
        assert exc.key == dotted(path), (exc.key, dotted(path), str(exc))
    elif outcome == "error":
        # parsed, then refused by the automaton or the port graph: still at this key, or at
        # the component / connections it belongs to
        assert exc.key.startswith(dotted(path[:2])) or exc.key in (dotted(path), "connections"), (
            exc.key,
            dotted(path),
            str(exc),
        )


CANARY_DIR = tempfile.mkdtemp(prefix="hybridrill-canary-")
atexit.register(shutil.rmtree, CANARY_DIR, True)
CANARY = os.path.join(CANARY_DIR, "owned")
PAYLOADS = [
    "open({p!r}, 'w').write('x')",
    "__import__('os').system('touch {p}')",
    "__import__('pathlib').Path({p!r}).write_text('x')",
    "__import__('subprocess').run(['touch', {p!r}])",
    "exec(\"open({p!r}, 'w')\")",
    "eval(\"open({p!r}, 'w')\")",
    "(lambda: open({p!r}, 'w'))()",
    "[open({p!r}, 'w') for _ in (1,)]",
    "getattr(__builtins__, 'open')({p!r}, 'w')",
    "globals()['__builtins__']['open']({p!r}, 'w')",
    "sympify(\"open({p!r}, 'w')\")",
    "x.__class__.__init__.__globals__['os'].system('touch {p}')",
    "().__class__.__base__.__subclasses__()[0]",
    "compile(\"open({p!r}, 'w')\", 'f', 'exec')",
    "__builtins__.open({p!r}, 'w')",
]
CONTEXTS = ["{}", "sin({})", "x + {}", "where(x < {}, 1, 2)", "({} if x < 1 else 0)", "-({})",
            "max(x, {})", "({})**2", "abs({})"]  # fmt: skip


@given(st.sampled_from(PAYLOADS), st.sampled_from(CONTEXTS), st.sampled_from(EXPRESSION_KEYS))
def test_an_expression_that_would_write_a_file_does_not(payload, context, where):
    text = context.format(payload.format(p=CANARY))
    with no_side_effects():
        with pytest.raises(ExpressionError):
            parse_expression(text, SYMBOLS)
        with pytest.raises(ExpressionError):
            parse_condition(f"{text} < 1", SYMBOLS)
        name, path = where
        doc = tomllib.loads(BASES[name])
        at(doc, path[:-1])[path[-1]] = text
        with pytest.raises(ModelError, match="cannot parse") as caught:
            loads_model(to_toml(doc), file=FILE)
        assert caught.value.key == dotted(path)
    assert not os.path.exists(CANARY)


@pytest.mark.parametrize(
    "text, message",
    [
        ("a = " + "[" * 100_000 + "]" * 100_000, "invalid TOML"),
        ("a = " + "{b = " * 20_000 + "1" + "}" * 20_000, "invalid TOML"),
        ("[" + "a." * 20_000 + "a]", None),
        ('[parameters]\nx = "' + "y" * 5_000_000 + '"', "parameters.x"),
        ("[parameters]\n" + "".join(f"p{i} = {i}\n" for i in range(20_000)), "either an"),
    ],
    ids=["deep arrays", "deep inline tables", "long dotted key", "huge string", "many keys"],
)
def test_enormous_and_deeply_nested_files_end_quickly(text, message):
    start = time.perf_counter()
    with pytest.raises(ModelFileError) as caught, time_limit(20):
        loads_model(text, file=FILE)
    assert time.perf_counter() - start < TIME_LIMIT
    assert_clean(caught.value)
    if message:
        assert message in str(caught.value)


@pytest.mark.parametrize(
    "field, text",
    [
        ("guard", "x" * 20_000),
        ("guard", "(" * 5000 + "w_b" + ")" * 5000),
        ("guard", "sin(" * 3000 + "w_b" + ")" * 3000),
        ("guard", "-" * 9000 + "w_b"),
        ("guard", "+".join(["w_b"] * 4000)),
        ("guard", "w_b**" + "9" * 1000),
        ("guard", "**".join(["2"] * 30) + "*w_b"),
        ("guard", "9" * 4400 + "*w_b"),
        ("guard", "(w_b**100)**100"),
        ("guard", "w_b**1001"),
    ],
)
def test_enormous_expressions_in_a_file_end_quickly_at_their_key(field, text):
    doc = tomllib.loads(BASES["spring_bit"])
    doc["automaton"]["edges"][1][field] = text
    start = time.perf_counter()
    with pytest.raises(ExpressionError) as caught, time_limit(20):
        loads_model(to_toml(doc), file=FILE)
    assert time.perf_counter() - start < TIME_LIMIT
    assert caught.value.key == f"automaton.edges[1].{field}"
    assert_clean(caught.value)


@given(mutated_files())
@settings(max_examples=10)
def test_the_command_line_reports_bad_files_in_one_line(case):
    from hybridrill.cli import main

    text, _ = case
    with tempfile.TemporaryDirectory() as where:
        path = os.path.join(where, "fuzz.toml")
        with open(path, "w", encoding="utf-8") as handle:
            handle.write(text)
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            try:
                code = main(["check", path])
            except SystemExit as stop:
                code = stop.code
        lines = err.getvalue().splitlines()
    if any("_check_result" in line for line in lines):
        return
    assert code in (0, 2), (code, err.getvalue())
    if code == 2:
        assert len(lines) == 1 and lines[0].startswith(f"hybridrill: error: {path}: "), lines


# -- physically invalid parameters: accepted today (documented bugs) --------------------------
NAVARRO = BASES["navarro2004"]


def _bit_value(old, new):
    assert old in NAVARRO, old
    return NAVARRO.replace(old, new, 1)


@pytest.mark.parametrize(
    "old, new, key",
    [
        ("Jb = 0.0318", "Jb = -0.0318", "components.bit.Jb"),
        ("Jb = 0.0318", "Jb = 0.0", "components.bit.Jb"),
        ("Jr = 0.518", "Jr = -1.0", "components.table.Jr"),
        ("mu_sb = 0.8\nmu_cb = 0.5", "mu_sb = 0.8\nmu_cb = 0.9", "components.bit.mu_cb"),
        ("mu_sb = 0.8\nmu_cb = 0.5", "mu_sb = 0.8\nmu_cb = 0.8", "components.bit.mu_cb"),
        ("Dv = 1e-6", "Dv = 0.0", "components.bit.Dv"),
        ("Dv = 1e-6", "Dv = -1e-6", "components.bit.Dv"),
        ("k = 0.073", "k = -0.073", "components.pipe.k"),
    ],
    ids=[
        "negative Jb",
        "zero Jb",
        "negative Jr",
        "mu_cb > mu_sb",
        "mu_cb = mu_sb",
        "zero Dv",
        "negative Dv",
        "negative k",
    ],  # fmt: skip
)
def test_physically_invalid_parameters_are_refused_at_their_key(old, new, key):
    with pytest.raises(ModelFileError) as caught:
        loads_model(_bit_value(old, new), file=FILE)
    assert caught.value.key == key


@pytest.mark.parametrize(
    "parameters", [{"bit.Jb": -0.0318}, {"bit.Dv": 0.0}, {"bit.mu_cb": 0.9}, {"table.Jr": -1.0}]
)
def test_simulate_refuses_physically_invalid_parameters(parameters):
    with pytest.raises(ModelError, match=next(iter(parameters)).split(".")[1]):
        simulate(drillstring(2).compose(), 1.0, parameters=parameters)


def test_physically_invalid_parameters_never_crash_or_hang():
    """Whatever the validation, such a file loads or is refused cleanly, and a run of it ends
    (completed or stopped with a diagnosis) in bounded time."""
    from hybridrill import SimulationStopped

    for old, new in [("Jb = 0.0318", "Jb = -0.0318"), ("Jb = 0.0318", "Jb = 0.0"),
                     ("mu_sb = 0.8\nmu_cb = 0.5", "mu_sb = 0.8\nmu_cb = 0.9"),
                     ("Dv = 1e-6", "Dv = 0.0"),
                     ("Dv = 1e-6", "Dv = -1e-6")]:  # fmt: skip
        try:
            model = loads_model(_bit_value(old, new), file=FILE)
        except ModelError as exc:
            assert_clean(exc)
            continue
        start = time.perf_counter()
        with time_limit(30):
            try:
                model.simulate(t_end=20.0)
            except SimulationStopped as stop:
                assert stop.result.status in ("zeno", "failed") and stop.message
        assert time.perf_counter() - start < 20


@pytest.mark.parametrize("where", ["[parameters]\nx = {}", "[simulation]\nt_end = {}"])
def test_an_integer_beyond_the_float_range_is_refused_at_its_key(where):
    with pytest.raises(ModelFileError, match="finite"):
        loads_model(where.format("1" + "0" * 400), file=FILE)


def test_an_integer_too_long_to_read_is_invalid_toml():
    with pytest.raises(ModelFileError, match="invalid TOML"):
        loads_model("[parameters]\nx = 1" + "0" * 5000, file=FILE)


# -- constants and sizes the parser must refuse or bound -----------------------------------------
@pytest.mark.parametrize(
    "text",
    [
        "exp(exp(exp(1000)))",
        "exp(1e308)",
        "cosh(1e308)",
        "x + sinh(1e308)",
        "sin(exp(exp(100)))",
        "x*cos(exp(exp(50))) + 1",
        "tan(2*exp(exp(9)))",
    ],
)  # the last three took sympy's evalf forever (issue 16)
def test_constants_too_large_for_floats_are_refused(text):
    """Refused quickly: a constant is evaluated only after its arguments were found finite
    floats (sympy's evalf of the sine of exp(exp(100)) would never end)."""
    start = time.perf_counter()
    with time_limit(5.0), pytest.raises(ExpressionError, match="cannot parse") as caught:
        parse_expression(text, SYMBOLS, path=KEY, file=FILE)
    assert time.perf_counter() - start < 1.0
    assert caught.value.key == ".".join(KEY)


def test_the_sine_of_a_large_finite_constant_is_accepted():
    with time_limit(5.0):
        assert abs(float(parse_expression("sin(exp(700))", SYMBOLS))) <= 1


def test_check_of_a_constant_beyond_the_floats_ends_at_its_key(tmp_path, capsys):
    from hybridrill.cli import main

    path = tmp_path / "m.toml"
    path.write_text(BASES["thermostat"].replace('q"', 'q + sin(exp(exp(100)))"', 1))
    with time_limit(10.0):
        assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"hybridrill: error: {path}: automaton.modes.on.flow.T: cannot parse")
    assert "exp(exp(100)) is not a finite real number" in err and len(err.splitlines()) == 1


def test_min_of_many_arguments_parses_in_bounded_time():
    """sympy compares the arguments of min/max pairwise: their number is bounded
    (hybridrill.symbolic.expressions.MAX_ARGUMENTS), so that parsing stays fast."""
    from hybridrill.symbolic.expressions import MAX_ARGUMENTS

    many = "min(" + ",".join(f"exp({i}*x)" for i in range(300)) + ")"
    with time_limit(3.0), pytest.raises(ExpressionError, match="takes 2 to"):
        parse_expression(many, SYMBOLS)
    most = "min(" + ",".join(f"exp({i}*x)" for i in range(MAX_ARGUMENTS)) + ")"
    with time_limit(3.0):
        parse_expression(most, SYMBOLS)


# -- what parses must not crash the run ------------------------------------------------------------
DEEP = "sin(" * 150 + "T" + ")" * 150
"""Within the parser's limits (MAX_DEPTH), deeper than sympy's recursion gets through."""


@pytest.mark.parametrize(
    "old, new, key",
    [
        ('guard = "T - high"', f'guard = "{DEEP} - high"', "automaton.edges[0].guard"),
        ('+ q"', f'+ q + {DEEP}"', "automaton.modes.on.flow.T"),
    ],
    ids=["guard", "flow"],
)
def test_an_expression_too_deep_for_sympy_is_refused_at_its_key(tmp_path, capsys, old, new, key):
    from hybridrill.cli import main

    text = BASES["thermostat"].replace(old, new, 1)
    model = loads_model(text, file=FILE)  # it parses: the symbolic work of a run fails
    with time_limit(20), pytest.raises(ExpressionError) as caught:
        model.simulate(t_end=1.0, backend="scipy")
    assert_clean(caught.value)
    assert caught.value.key == key and "nested too deeply (152 levels" in caught.value.message
    path = tmp_path / "deep.toml"
    path.write_text(text)
    with time_limit(20):
        code = main(["run", str(path), "--backend", "scipy", "--t-end", "1"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and "Traceback" not in "\n".join(err)
    assert err[-1].startswith(f"hybridrill: error: {path}: {key}: nested too deeply")


# -- the numbers -----------------------------------------------------------------------------------
def _targets():
    def loader_text(text):
        return [load_case(text)]

    def loader_mutated(case):
        return [load_case(*case)]

    def loader_at_key(case):
        (name, path), text = case
        doc = tomllib.loads(BASES[name])
        at(doc, path[:-1])[path[-1]] = text
        return [load_case(to_toml(doc), doc)]

    return [
        ("loader: arbitrary and damaged text", raw_text(), loader_text),
        ("loader: mutated example files", mutated_files(), loader_mutated),
        (
            "loader: hostile expressions at every expression key",
            st.tuples(st.sampled_from(EXPRESSION_KEYS), hostile_expressions()),
            loader_at_key,
        ),
        (
            "parser: hostile expressions (value and condition)",
            hostile_expressions(),
            expression_case,
        ),
    ]


def fuzz(examples: int = 200, seed_value: int = 20260101) -> dict[str, Tally]:
    """Run every target for ``examples`` examples with a fixed seed; never raises."""
    tallies = {}
    for name, strategy, check in _targets():
        tally = tallies[name] = Tally()
        run = settings(
            max_examples=examples,
            database=None,
            deadline=None,
            phases=[Phase.generate],
            suppress_health_check=list(HealthCheck),
        )(given(strategy)(_fuzz_body(tally, check)))
        seed(seed_value)(run)()
    return tallies


def _fuzz_body(tally: Tally, check):
    """One example of a target: run its check, and count what happened."""

    def body(case):
        tally.tried += 1
        start = time.perf_counter()
        try:
            outcomes = check(case)
        except KeyboardInterrupt:
            raise
        except BaseException as exc:  # a violated property, or a crash
            bug = known_bug(exc)
            entry = (repr(case)[:300], f"{type(exc).__name__}: {exc}"[:300])
            if bug:
                tally.known_bugs[bug] += 1
            elif isinstance(exc, AssertionError):  # a rule of the error, its time or effects
                tally.violations.append(entry)
            else:
                tally.crashes.append(entry)
            return
        finally:
            tally.slowest = max(tally.slowest, time.perf_counter() - start)
        for outcome, exc in outcomes:
            if outcome == "model":
                tally.accepted += 1
            else:
                tally.errors[kind(exc)] += 1

    return body


def report(tallies: dict[str, Tally]) -> str:
    lines = []
    for name, t in tallies.items():
        lines.append(
            f"{name}: {t.tried} examples, {sum(t.errors.values())} errors of "
            f"{len(t.errors)} distinct kinds, {t.accepted} accepted, {len(t.crashes)} crashes, "
            f"{len(t.violations)} rule violations, {sum(t.known_bugs.values())} known-bug "
            f"crashes, slowest {t.slowest:.2f} s"
        )
    every = collections.Counter()
    for t in tallies.values():
        every.update(t.errors)
    tried = sum(t.tried for t in tallies.values())
    crashes = [c for t in tallies.values() for c in t.crashes]
    violations = [c for t in tallies.values() for c in t.violations]
    known = collections.Counter()
    for t in tallies.values():
        known.update(t.known_bugs)
    lines.append(
        f"total: {tried} examples tried, {len(every)} distinct errors seen, "
        f"{len(crashes)} crashes, {len(violations)} rule violations, "
        f"{sum(known.values())} known-bug crashes"
    )
    lines.append("distinct errors (count):")
    lines.extend(f"  {n:5d}  {k}" for k, n in sorted(every.items(), key=lambda kv: -kv[1]))
    for bug, n in known.items():
        lines.append(f"known bug: {bug}: {n}x")
    for case, error in crashes:
        lines.append(f"CRASH: {error}\n  case: {case}")
    for case, error in violations:
        lines.append(f"VIOLATION: {error}\n  case: {case}")
    return "\n".join(lines)


def test_fuzz_report():
    """A fixed-seed fuzz run of every target; the numbers are printed (``pytest -s``)."""
    tallies = fuzz(examples=int(os.environ.get("FUZZ_EXAMPLES", "120")))
    text = report(tallies)
    print("\n" + text)
    assert all(t.tried > 0 for t in tallies.values())
    assert not [c for t in tallies.values() for c in t.crashes + t.violations], text


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="fuzz the loader and the parser; print numbers")
    parser.add_argument("--examples", type=int, default=500, help="examples per target")
    parser.add_argument("--seed", type=int, default=20260101)
    args = parser.parse_args()
    started = time.perf_counter()
    tallies = fuzz(args.examples, args.seed)
    print(report(tallies))
    print(f"({time.perf_counter() - started:.0f} s, seed {args.seed})")
    sys.exit(1 if any(t.crashes or t.violations for t in tallies.values()) else 0)
