"""Python code generation for numeric kernels (what :func:`sympy.lambdify` does, made lean).

:func:`generate` turns sympy expressions into one plain Python function with common
subexpressions eliminated (:func:`sympy.cse`) and scalar :mod:`math` calls. Unlike ``lambdify``
it

* reads only the vector entries the expressions use (``J = p[0]``), not every one;
* converts the state vector once with ``x.tolist()``, so that the arithmetic runs on Python
  floats rather than NumPy scalars (several times faster for small systems);
* prints floating-point constants with ``repr`` (exact round trip, 17 digits);
* gives every symbol a safe local name, so any symbol name (``bit.omega``) works.

The source is built only from validated sympy trees by sympy's own printer, never from user
text, and then compiled with :func:`exec`, as ``lambdify`` does.
"""

from __future__ import annotations

import itertools
import linecache
import math
from collections.abc import Callable, Sequence
from types import FunctionType
from typing import cast

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

__all__ = ["Argument", "generate", "statements"]


class _Printer(PythonCodePrinter):
    def _print_Float(self, expr: sp.Float) -> str:  # exact round trip
        return repr(float(expr))

    # every quantity is real, but sympy writes abs(exp(x)), rebuilt, as exp(re(x))
    def _print_re(self, expr: sp.re) -> str:
        return self._print(expr.args[0])

    def _print_im(self, expr: sp.im) -> str:
        return "0.0"


_PRINTER = _Printer({"fully_qualified_modules": True, "inline": True})
_COUNTER = itertools.count()


class Argument:
    """One argument of a generated function.

    Parameters
    ----------
    name : str
        The argument's name in the generated code.
    symbols : sympy.Symbol or sequence of sympy.Symbol
        A single symbol (a scalar argument) or the symbols of a vector argument, in order.
    array : bool
        Whether a vector argument is a NumPy array (read with ``tolist()``) rather than a tuple.
    offset : str, optional
        The name of an argument holding where this vector's entries start in a larger one
        (entry ``i`` is then read as ``x[xo + i]``).
    """

    def __init__(self, name: str, symbols, array: bool = False, offset: str | None = None):
        self.name = name
        self.scalar = isinstance(symbols, sp.Basic)
        self.symbols = (symbols,) if self.scalar else tuple(symbols)
        self.array = array
        self.offset = offset


def statements(
    arguments: Sequence[Argument], exprs: Sequence[sp.Basic], prefix: str = ""
) -> tuple[list[str], list[str]]:
    """The body of a function of ``arguments`` evaluating ``exprs``, as source lines; the
    local names start with ``prefix`` (so that several bodies can share one function).

    Returns
    -------
    lines : list of str
        Unindented assignments: the argument entries the expressions use (``_1_0 = x[0]``, or
        from ``x.tolist()`` for an ``array`` argument) and the common subexpressions.
    values : list of str
        The printed expressions, one per entry of ``exprs``, in terms of those names.
    """
    local: dict[sp.Basic, sp.Symbol] = {}
    for a, arg in enumerate(arguments):
        for i, symbol in enumerate(arg.symbols):
            local[symbol] = sp.Symbol(arg.name if arg.scalar else f"{prefix}_{a}_{i}")
    renamed = [e.xreplace(local) for e in exprs]
    replacements, reduced = sp.cse(renamed, symbols=sp.numbered_symbols(f"{prefix}_c"))
    used = set().union(*(e.free_symbols for e in (*reduced, *(v for _, v in replacements))))
    lines = []
    for a, arg in enumerate(arguments):
        if arg.scalar:
            continue
        wanted = [(i, local[s]) for i, s in enumerate(arg.symbols) if local[s] in used]
        if not wanted:
            continue
        source = arg.name
        if arg.array:
            lines.append(f"{prefix}_{a} = {arg.name}.tolist()")
            source = f"{prefix}_{a}"
        for i, symbol in wanted:
            index = f"{arg.offset} + {i}" if arg.offset else f"{i}"
            lines.append(f"{symbol} = {source}[{index}]")
    for symbol, value in replacements:
        lines.append(f"{symbol} = {_PRINTER.doprint(value)}")
    return lines, [_PRINTER.doprint(e) for e in reduced]


def generate(
    arguments: Sequence[Argument],
    exprs: sp.Basic | Sequence[sp.Basic],
    name: str = "kernel",
) -> Callable[..., object]:
    """Generate a Python function evaluating ``exprs``.

    Parameters
    ----------
    arguments : sequence of Argument
        The function's positional arguments.
    exprs : sympy expression or sequence of them
        A single expression (the function returns a float or bool) or a sequence (it returns a
        list).
    name : str
        The function's name, for tracebacks and profiles.

    Returns
    -------
    callable
        With attribute ``source``, the generated code.
    """
    single = isinstance(exprs, sp.Basic)
    exprs = [exprs] if single else list(exprs)
    lines, body = statements(arguments, exprs)
    lines = [f"def {name}({', '.join(a.name for a in arguments)}):", *(f"    {x}" for x in lines)]
    lines.append(f"    return {body[0]}" if single else f"    return [{', '.join(body)}]")
    source = "\n".join(lines) + "\n"

    filename = f"<hybridrill-{name}-{next(_COUNTER)}>"
    namespace: dict[str, object] = {"math": math}
    exec(compile(source, filename, "exec"), namespace)  # generated from sympy trees only
    linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
    function = cast(FunctionType, namespace[name])  # exec ran the one def above
    function.__dict__["source"] = source
    return function
