"""Safe parsing of expression strings into sympy.

Model files are data, never code. An expression string is parsed by Python's own parser
(:func:`ast.parse`, which only builds a syntax tree and executes nothing), and the tree is then
walked node by node: only whitelisted node types, operators, names and functions are turned into
sympy objects; anything else is refused with an :class:`~hybridrill.errors.ExpressionError` that
names the offending construct. Neither :func:`eval` nor :func:`sympy.sympify` ever sees the text.

The grammar is Python's expression syntax restricted to

* numbers (integers and finite floats), names of known symbols, and the constant ``pi``;
* ``+ - * / **`` and unary ``-`` / ``+``;
* the functions in :data:`FUNCTIONS`;
* conditions (in ``where(cond, a, b)``, ``a if cond else b`` and invariants): the comparisons
  ``< <= > >=`` (chains allowed) combined with ``and``, ``or``, ``not``.

Sizes are bounded (:data:`MAX_LENGTH`, :data:`MAX_DEPTH`, :data:`MAX_NODES`,
:data:`MAX_EXPONENT`), so that parsing always ends quickly.
"""

from __future__ import annotations

import ast
import keyword
import math
import re
import unicodedata
from collections.abc import Callable, Mapping, Sequence

import sympy as sp

from ..errors import ExpressionError

__all__ = [
    "FUNCTIONS",
    "CONSTANTS",
    "MAX_LENGTH",
    "MAX_DEPTH",
    "MAX_NODES",
    "MAX_EXPONENT",
    "MAX_ARGUMENTS",
    "NAME_PATTERN",
    "is_valid_name",
    "is_valid_identifier",
    "parse_expression",
    "parse_condition",
]

MAX_LENGTH = 10_000
"""Longest expression string accepted, in characters."""
MAX_DEPTH = 200
"""Deepest nesting of expression nodes accepted (a sum of n terms nests n deep)."""
MAX_NODES = 4_000
"""Largest number of syntax-tree nodes accepted."""
MAX_EXPONENT = 1_000
"""Largest absolute value of a numeric exponent accepted."""
MAX_ARGUMENTS = 16
"""Most arguments of ``min`` and ``max`` (sympy compares them pairwise)."""

NAME_PATTERN = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z|_[A-Za-z0-9][A-Za-z0-9_]*\Z")
"""Valid names of states, parameters and modes: identifiers that do not start with ``__``."""


def is_valid_name(name: object) -> bool:
    """Tell whether ``name`` is a valid symbol name: an identifier that does not start with
    ``__``, is not a Python keyword (it could not be written in an expression), and is not ``t``
    (time)."""
    return is_valid_identifier(name) and name != "t"


def is_valid_identifier(name: object) -> bool:
    """Tell whether ``name`` is an identifier that does not start with ``__`` and is not a
    Python keyword (the rule for mode and component names)."""
    return (
        isinstance(name, str)
        and NAME_PATTERN.match(name) is not None
        and not keyword.iskeyword(name)
    )


def _where(cond: sp.Basic, a: sp.Expr, b: sp.Expr) -> sp.Expr:
    return sp.Piecewise((a, cond), (b, True))


# name -> (sympy constructor, minimum arity, maximum arity or None, argument kinds)
FUNCTIONS: dict[str, tuple[Callable[..., sp.Basic], int, int | None]] = {
    "sin": (sp.sin, 1, 1),
    "cos": (sp.cos, 1, 1),
    "tan": (sp.tan, 1, 1),
    "asin": (sp.asin, 1, 1),
    "acos": (sp.acos, 1, 1),
    "atan": (sp.atan, 1, 1),
    "atan2": (sp.atan2, 2, 2),
    "sinh": (sp.sinh, 1, 1),
    "cosh": (sp.cosh, 1, 1),
    "tanh": (sp.tanh, 1, 1),
    "exp": (sp.exp, 1, 1),
    "log": (sp.log, 1, 1),
    "sqrt": (sp.sqrt, 1, 1),
    "abs": (sp.Abs, 1, 1),
    "Abs": (sp.Abs, 1, 1),
    "sign": (sp.sign, 1, 1),
    "sgn": (sp.sign, 1, 1),
    "heaviside": (sp.Heaviside, 1, 1),
    "Heaviside": (sp.Heaviside, 1, 1),
    "min": (sp.Min, 2, MAX_ARGUMENTS),
    "Min": (sp.Min, 2, MAX_ARGUMENTS),
    "max": (sp.Max, 2, MAX_ARGUMENTS),
    "Max": (sp.Max, 2, MAX_ARGUMENTS),
    "where": (_where, 3, 3),
}
"""The whitelisted functions: name -> (constructor, minimum and maximum number of arguments).
``where(cond, a, b)`` is ``a`` where ``cond`` holds and ``b`` elsewhere."""

CONSTANTS: dict[str, sp.Expr] = {"pi": sp.pi}
"""Named constants; a state or parameter of the same name takes precedence."""

_BINARY = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
}
_COMPARE = {ast.Lt: sp.Lt, ast.LtE: sp.Le, ast.Gt: sp.Gt, ast.GtE: sp.Ge}
_NON_FINITE = (sp.zoo, sp.oo, -sp.oo, sp.nan)

_HINTS = {
    ast.Attribute: "attribute access is not allowed",
    ast.Subscript: "indexing is not allowed",
    ast.Lambda: "lambdas are not allowed",
    ast.NamedExpr: "assignment expressions are not allowed",
    ast.ListComp: "comprehensions are not allowed",
    ast.GeneratorExp: "comprehensions are not allowed",
    ast.DictComp: "comprehensions are not allowed",
    ast.SetComp: "comprehensions are not allowed",
    ast.Await: "await is not allowed",
    ast.JoinedStr: "strings are not allowed",
    ast.List: "lists are not allowed",
    ast.Tuple: "tuples are not allowed",
    ast.Dict: "dicts are not allowed",
    ast.Set: "sets are not allowed",
    ast.Starred: "starred arguments are not allowed",
}


class _Builder:
    """Walk a checked syntax tree and build the sympy object."""

    def __init__(self, text: str, symbols: Mapping[str, sp.Symbol] | None, path, file):
        self.text = text
        self.symbols = symbols
        self.path = tuple(path)
        self.file = file

    def fail(self, reason: str) -> ExpressionError:
        return ExpressionError(f"cannot parse {self.text!r}: {reason}", self.path, self.file)

    # -- values ------------------------------------------------------------------------------
    def value(self, node: ast.AST) -> sp.Expr:
        if isinstance(node, ast.Constant):
            return self.number(node.value)
        if isinstance(node, ast.Name):
            return self.name(node.id)
        if isinstance(node, ast.UnaryOp):
            if isinstance(node.op, ast.USub):
                return -self.value(node.operand)
            if isinstance(node.op, ast.UAdd):
                return self.value(node.operand)
            if isinstance(node.op, ast.Not):
                raise self.fail("'not' is only allowed in a condition")
            raise self.fail(f"operator {type(node.op).__name__} is not allowed")
        if isinstance(node, ast.BinOp):
            return self.binary(node)
        if isinstance(node, ast.Call):
            return self.call(node)
        if isinstance(node, ast.IfExp):
            return _where(self.condition(node.test), self.value(node.body), self.value(node.orelse))
        if isinstance(node, (ast.Compare, ast.BoolOp)):
            raise self.fail("a condition was found where a value is expected")
        raise self.fail(_HINTS.get(type(node), f"{type(node).__name__} is not allowed"))

    def number(self, value: object) -> sp.Expr:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(f"{type(value).__name__} literals are not allowed; expected a number")
        if isinstance(value, int):
            if abs(value) <= 10**15:
                return sp.Integer(value)
            value = float(value)
        if not math.isfinite(value):
            raise self.fail("numbers must be finite")
        return sp.Float(value)

    def name(self, name: str) -> sp.Expr:
        if name.startswith("__"):
            raise self.fail(f"dunder names such as {name!r} are not allowed")
        if self.symbols is not None and name in self.symbols:
            return self.symbols[name]
        if name in CONSTANTS:
            return CONSTANTS[name]
        if name in FUNCTIONS:
            raise self.fail(f"{name!r} is a function; call it with arguments")
        if self.symbols is None:
            return sp.Symbol(name)
        known = ", ".join(sorted(self.symbols)) or "none"
        raise self.fail(f"unknown symbol {name!r}; known symbols: {known}")

    def binary(self, node: ast.BinOp) -> sp.Expr:
        op = type(node.op)
        if op is ast.Pow:
            return self.power(self.value(node.left), self.value(node.right))
        if op is ast.BitXor:
            raise self.fail("'^' is not a power here; write '**'")
        if op not in _BINARY:
            raise self.fail(f"operator {op.__name__} is not allowed")
        return _BINARY[op](self.value(node.left), self.value(node.right))

    def power(self, base: sp.Expr, exponent: sp.Expr) -> sp.Expr:
        if exponent.is_Number:
            if abs(float(exponent)) > MAX_EXPONENT:
                raise self.fail(f"exponent {exponent} is larger than {MAX_EXPONENT} in size")
            if base.is_Number and base != 0:
                magnitude = float(exponent) * math.log10(abs(float(base)))
                if magnitude > 300:
                    raise self.fail("the power overflows")
        return base**exponent

    def call(self, node: ast.Call) -> sp.Expr:
        if not isinstance(node.func, ast.Name):
            raise self.fail("only calls of whitelisted functions by name are allowed")
        name = node.func.id
        if name.startswith("__"):
            raise self.fail(f"dunder names such as {name!r} are not allowed")
        if name not in FUNCTIONS:
            allowed = ", ".join(sorted(FUNCTIONS))
            raise self.fail(f"function {name!r} is not allowed; allowed functions: {allowed}")
        if node.keywords:
            raise self.fail(f"keyword arguments are not allowed in {name}()")
        constructor, low, high = FUNCTIONS[name]
        n = len(node.args)
        if n < low or (high is not None and n > high):
            expected = (
                f"{low}"
                if low == high
                else f"at least {low}"
                if high is None
                else f"{low} to {high}"
            )
            raise self.fail(f"{name}() takes {expected} argument(s), got {n}")
        if name == "where":
            cond, a, b = node.args
            return constructor(self.condition(cond), self.value(a), self.value(b))
        return constructor(*(self.value(arg) for arg in node.args))

    # -- conditions --------------------------------------------------------------------------
    def condition(self, node: ast.AST) -> sp.Basic:
        if isinstance(node, ast.Compare):
            terms = [self.value(node.left), *(self.value(c) for c in node.comparators)]
            parts = []
            for op, left, right in zip(node.ops, terms, terms[1:]):
                if type(op) not in _COMPARE:
                    raise self.fail("only the comparisons < <= > >= are allowed")
                parts.append(_COMPARE[type(op)](left, right))
            return sp.And(*parts)
        if isinstance(node, ast.BoolOp):
            combine = sp.And if isinstance(node.op, ast.And) else sp.Or
            return combine(*(self.condition(v) for v in node.values))
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.Not):
            return sp.Not(self.condition(node.operand))
        raise self.fail("expected a condition (a comparison such as 'x < 1')")


def _syntax_tree(text: object, builder: _Builder) -> ast.AST:
    if not isinstance(text, str):
        raise builder.fail(f"expected a string, got {type(text).__name__}")
    if len(text) > MAX_LENGTH:
        raise builder.fail(f"longer than {MAX_LENGTH} characters")
    if not text.strip():
        raise builder.fail("the expression is empty")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise builder.fail(f"syntax error ({exc.msg})") from None
    except (RecursionError, MemoryError, ValueError) as exc:
        raise builder.fail(f"too complex to parse ({type(exc).__name__})") from None
    _check_as_written(text, builder)
    count = 0
    stack: list[tuple[ast.AST, int]] = [(tree.body, 1)]
    while stack:
        node, depth = stack.pop()
        count += 1
        if depth > MAX_DEPTH:
            raise builder.fail(f"nested deeper than {MAX_DEPTH} levels")
        if count > MAX_NODES:
            raise builder.fail(f"more than {MAX_NODES} syntax nodes")
        for child in ast.iter_child_nodes(node):
            if isinstance(
                child, (ast.operator, ast.unaryop, ast.cmpop, ast.boolop, ast.expr_context)
            ):
                continue
            stack.append((child, depth + 1))
    return tree.body


_WORD = re.compile(r"[^\W\d]\w*")
"""A run of word characters that starts as an identifier does (any script)."""


def _check_as_written(text: str, builder: _Builder) -> None:
    """Refuse a name that Python's parser would fold (NFKC normalisation: ``ﬁ`` to ``fi``,
    ``𝐱`` to ``x``, a full-width ``ｘ`` to ``x``): the expression would silently use another
    name than the one written."""
    if text.isascii():
        return
    for match in _WORD.finditer(text):
        word = match.group()
        folded = unicodedata.normalize("NFKC", word)
        if folded != word:
            raise builder.fail(
                f"the name {ascii(word)} is not taken as written: Python reads it as "
                f"{folded!r} (NFKC normalisation); write {folded!r} in plain letters"
            )


def _check_result(expr: sp.Basic, builder: _Builder) -> None:
    if expr.has(*_NON_FINITE):
        raise builder.fail("the expression divides by zero or is not finite")
    if expr.has(sp.I):
        raise builder.fail("the expression is not real (it has the imaginary unit)")
    for power in expr.atoms(sp.Pow):
        if power.exp.is_Number and abs(float(power.exp)) > MAX_EXPONENT:
            raise builder.fail(f"exponent {power.exp} is larger than {MAX_EXPONENT} in size")
    for number in expr.atoms(sp.Number):
        if not math.isfinite(float(number)):
            raise builder.fail(f"the number {number} is too large for a float")
    # children before their parents: a constant is evaluated only once its arguments are known
    # to be finite floats, so that evalf never works on a number beyond the float range (the
    # sine of exp(exp(100)) would take sympy's evalf forever, at growing precision)
    for node in sp.postorder_traversal(expr):
        if isinstance(node, sp.Expr) and not node.free_symbols and not node.is_Atom:
            try:
                value = complex(node.evalf(17))
            except (ArithmeticError, ValueError, TypeError):  # overflow, decimal errors
                value = complex(math.inf)
            if value.imag != 0 or not math.isfinite(value.real):
                raise builder.fail(f"the constant {node} is not a finite real number")


def _real(expr: sp.Basic) -> sp.Basic:
    """``expr`` with sympy's real and imaginary parts taken back: every quantity of a model is
    real, but sympy, whose symbols may be complex, writes ``abs(exp(x))`` as ``exp(re(x))``."""
    if not expr.has(sp.re, sp.im):
        return expr
    return expr.replace(sp.re, lambda a: a).replace(sp.im, lambda a: sp.Integer(0))


def _parse(text, symbols, path, file, build) -> sp.Basic:
    builder = _Builder(text if isinstance(text, str) else repr(text), symbols, path, file)
    node = _syntax_tree(text, builder)
    try:
        result = _real(build(builder, node))
        _check_result(result, builder)
    except ExpressionError:
        raise
    except (RecursionError, MemoryError, ArithmeticError, TypeError, ValueError) as exc:
        raise builder.fail(f"cannot be built ({type(exc).__name__}: {exc})") from None
    return result


def parse_expression(
    text: str,
    symbols: Mapping[str, sp.Symbol] | None = None,
    *,
    path: Sequence[str] = (),
    file: str | None = None,
) -> sp.Expr:
    """Parse an expression string into a sympy expression, safely.

    Parameters
    ----------
    text : str
        The expression, in Python syntax restricted to the whitelist (see the module docstring).
    symbols : mapping of str to sympy.Symbol, optional
        The names the expression may use. With ``None`` every valid name becomes a plain
        :class:`sympy.Symbol` (validation of names is then left to the caller).
    path, file : optional
        Where the expression comes from; used in error messages.

    Returns
    -------
    sympy.Expr

    Raises
    ------
    ExpressionError
        If the text is not an expression of the whitelisted grammar, uses an unknown name, or
        exceeds a size limit. The message names ``file`` and ``path``.

    Examples
    --------
    >>> import sympy as sp
    >>> x = sp.Symbol("x")
    >>> parse_expression("2*x**2 + sign(x)", {"x": x})
    2*x**2 + sign(x)
    """
    return _parse(text, symbols, path, file, lambda b, node: b.value(node))


def parse_condition(
    text: str,
    symbols: Mapping[str, sp.Symbol] | None = None,
    *,
    path: Sequence[str] = (),
    file: str | None = None,
) -> sp.Basic:
    """Parse a condition string (comparisons joined by ``and``/``or``/``not``) into sympy.

    Parameters and errors are those of :func:`parse_expression`; the result is a sympy boolean
    (a relational, or ``And``/``Or``/``Not`` of relationals).

    Examples
    --------
    >>> import sympy as sp
    >>> w = sp.Symbol("w")
    >>> parse_condition("-1 < w < 1", {"w": w})
    (-1 < w) & (w < 1)
    """
    return _parse(text, symbols, path, file, lambda b, node: b.condition(node))
