"""The safe expression parser: the whitelist, the refusals, the bounds."""

import time

import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st

from hybridrill import ExpressionError
from hybridrill.symbolic.expressions import MAX_DEPTH, parse_condition, parse_expression

x, y, k = sp.symbols("x y k")
SYMBOLS = {"x": x, "y": y, "k": k, "t": sp.Symbol("t")}


@pytest.mark.parametrize(
    "text, expected",
    [
        ("k*(x - y)", k * (x - y)),
        ("-x + +y", -x + y),
        ("x**2 / 2", x**2 / 2),
        ("2.5e-3*x", sp.Float(2.5e-3) * x),
        (
            "sin(x) + cos(y) + exp(-x) + log(k) + sqrt(x)",
            sp.sin(x) + sp.cos(y) + sp.exp(-x) + sp.log(k) + sp.sqrt(x),
        ),
        ("abs(x) + Abs(y) + sign(x) + sgn(y)", sp.Abs(x) + sp.Abs(y) + sp.sign(x) + sp.sign(y)),
        ("min(x, y, 1) + max(x, 0)", sp.Min(x, y, 1) + sp.Max(x, 0)),
        ("atan2(y, x) + tanh(x)", sp.atan2(y, x) + sp.tanh(x)),
        ("heaviside(x - 1)", sp.Heaviside(x - 1)),
        ("where(x < 1, 1, 2 - x)", sp.Piecewise((1, x < 1), (2 - x, True))),
        ("1 if x < 1 else 2 - x", sp.Piecewise((1, x < 1), (2 - x, True))),
        ("pi*t", sp.pi * sp.Symbol("t")),
    ],
)
def test_whitelisted_expressions(text, expected):
    assert parse_expression(text, SYMBOLS) == expected


def test_conditions():
    assert parse_condition("-1 < x < 1", SYMBOLS) == sp.And(sp.Lt(-1, x), sp.Lt(x, 1))
    assert parse_condition("x >= 1 or not y <= 0", SYMBOLS) == sp.Or(x >= 1, sp.Not(y <= 0))


def test_symbols_shadow_constants():
    pi = sp.Symbol("pi")
    assert parse_expression("pi", {"pi": pi}) == pi


@pytest.mark.parametrize(
    "text, reason",
    [
        ("x.real", "attribute access"),
        ("().__class__", "attribute access"),
        ("__import__('os')", "dunder"),
        ("__builtins__", "dunder"),
        ("(lambda: 1)()", "calls of whitelisted functions by name"),
        ("lambda: 1", "lambdas"),
        ("open('f', 'w')", "function 'open' is not allowed"),
        ("eval('1')", "function 'eval' is not allowed"),
        ("exec('1')", "function 'exec' is not allowed"),
        ("sympify('x')", "function 'sympify' is not allowed"),
        ("x[0]", "indexing"),
        ("[x for x in y]", "comprehensions"),
        ("'text'", "str literals"),
        ("True", "bool literals"),
        ("1j", "complex literals"),
        ("x ^ 2", "write '**'"),
        ("x % 2", "operator Mod"),
        ("x // 2", "operator FloorDiv"),
        ("x < 1", "condition was found where a value"),
        ("x == 1", "condition was found where a value"),
        ("sin(x, y)", "takes 1 argument"),
        ("min(x)", "takes 2 to 16 argument"),
        ("sin(x=1)", "keyword arguments"),
        ("z + 1", "unknown symbol 'z'"),
        ("sin", "is a function"),
        ("x = 1", "syntax error"),
        ("import os", "syntax error"),
        ("", "empty"),
        ("   ", "empty"),
        ("1e999", "finite"),
        ("1/0", "not finite"),
        ("x**100000", "exponent"),
        ("2**10**10", "exponent"),
        ("10.0**400", "overflows"),
        ("(x**100)**100", "exponent"),
        ("where(x == 1, 1, 0)", "only the comparisons"),
        ("(x := 1)", "assignment"),
        ("f'{x}'", "strings"),
        ("{1: 2}", "dicts"),
        ("*x", "syntax error"),
    ],
)
def test_refused_expressions(text, reason):
    with pytest.raises(
        ExpressionError, match=reason.replace("(", r"\(").replace("*", r"\*")
    ) as caught:
        parse_expression(text, SYMBOLS, path=("modes", "slip", "flow", "w_b"), file="m.toml")
    assert str(caught.value).startswith("m.toml: modes.slip.flow.w_b: cannot parse")


def test_expression_that_would_write_a_file_writes_nothing(tmp_path):
    target = tmp_path / "owned"
    for text in (
        f"open({str(target)!r}, 'w').write('x')",
        f"__import__('pathlib').Path({str(target)!r}).write_text('x')",
        "().__class__.__base__.__subclasses__()",
    ):
        with pytest.raises(ExpressionError):
            parse_expression(text, SYMBOLS)
    assert not target.exists()


def test_non_string_input():
    with pytest.raises(ExpressionError, match="expected a string"):
        parse_expression(3, SYMBOLS)


@pytest.mark.parametrize(
    "text",
    [
        "(" * 300 + "x" + ")" * 300,
        "-" * 5000 + "x",
        "+".join(["x"] * 5000),
        "sin(" * 200 + "x" + ")" * 200,
        "x" * 20000,
    ],
)
def test_deep_and_large_expressions_end_quickly_with_an_error(text):
    start = time.perf_counter()
    with pytest.raises(ExpressionError):
        parse_expression(text, SYMBOLS)
    assert time.perf_counter() - start < 2.0


def test_nesting_just_inside_the_limit_parses():
    depth = MAX_DEPTH // 2 - 2
    text = "sin(" * depth + "x" + ")" * depth
    assert parse_expression(text, SYMBOLS).has(sp.sin)


@given(st.text(max_size=60))
def test_arbitrary_text_parses_or_raises_expression_error(text):
    try:
        result = parse_expression(text, SYMBOLS)
    except ExpressionError:
        return
    assert isinstance(result, sp.Expr)
    assert result.free_symbols <= set(SYMBOLS.values())


@pytest.mark.parametrize(
    "text, reason",
    [
        ("1e308*10", "too large for a float"),
        ("(-8)**(1/3)", "not a finite real number"),
        ("sqrt(-1)*x", "not real"),
        ("log(-1)", "not real"),
    ],
)
def test_constants_must_be_finite_reals(text, reason):
    with pytest.raises(ExpressionError, match=reason):
        parse_expression(text, SYMBOLS)


def test_long_sums_are_not_deep():
    assert parse_expression("+".join(["x"] * 150), SYMBOLS) == 150 * x


def test_keywords_are_not_names():
    from hybridrill.symbolic.expressions import is_valid_identifier, is_valid_name

    assert not is_valid_name("lambda") and not is_valid_name("t") and is_valid_name("x_1")
    assert is_valid_identifier("t") and not is_valid_identifier("class")
