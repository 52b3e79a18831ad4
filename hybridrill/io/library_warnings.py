"""The warnings of the libraries hybridrill runs on, said in hybridrill's words.

numpy, scipy, sympy, numba and matplotlib warn in their own terms and with their own source
lines (``RuntimeWarning: overflow encountered in multiply``, ``UserWarning: At least one element
of `rtol` is too small``). At the command line :func:`translated` takes them over: each is said
once, as one line on standard error that names the model file, what hybridrill was doing and
what to do (``hybridrill: warning: m.toml: rtol is below what the solver can reach (it ran with
rtol = 2.22e-14); give --rtol or [simulation] rtol of 1e-13 or more``). hybridrill's own
warnings pass through as ``hybridrill: warning: ...``; deprecations (meant for the authors of
code, not for its users) are not said.
"""

from __future__ import annotations

import contextlib
import re
import warnings
from collections.abc import Callable, Iterator

__all__ = ["translated", "translate"]

_DOING = (  # where the warning was raised (the caller's file): what hybridrill was doing
    ("scipy/integrate", "integrating the flow (scipy's solver)"),
    ("scipy/optimize", "solving for the steady state"),
    ("hybridrill/simulate", "integrating the flow"),
    ("hybridrill/engine", "integrating the flow"),
    ("hybridrill/analysis", "measuring the run (its metrics)"),
    ("hybridrill/signals", "sampling the run's signals"),
    ("hybridrill/stability", "the stability analysis of steady slip"),
    ("hybridrill/plotting", "drawing the picture"),
    ("matplotlib", "drawing the picture"),
    ("hybridrill/io", "writing the results"),
    ("hybridrill/sweep", "running the sweep"),
    ("hybridrill/kernels", "compiling the model"),
    ("numba", "compiling the model"),
    ("sympy", "the symbolic work on the model's expressions"),
    ("hybridrill/symbolic", "the symbolic work on the model's expressions"),
)

_LIBRARIES = ("numpy", "scipy", "sympy", "numba", "matplotlib", "llvmlite", "dask", "distributed")

_RULES: tuple[tuple[re.Pattern[str], str], ...] = tuple(
    (re.compile(pattern, re.S), text)
    for pattern, text in (
        (
            r"overflow encountered in (\w[\w ]*)",
            "a value passed the largest float (overflow in {0}) while {doing}: what depends on "
            "it is infinite; check the sizes of the parameters and of the initial state",
        ),
        (
            r"invalid value encountered in (\w[\w ]*)",
            "a value was not a number (NaN, from an invalid {0}: 0/0, inf - inf) while "
            "{doing}: what depends on it is NaN",
        ),
        (
            r"divide by zero encountered in (\w[\w ]*)",
            "a division by zero (in {0}) while {doing}: what depends on it is infinite",
        ),
        (
            r"underflow encountered in (\w[\w ]*)",
            "a value fell below the smallest float (in {0}) while {doing}; it was taken as 0",
        ),
        (
            r"`rtol` is too small.*np\.maximum\(rtol, ([0-9.eE+-]+)\)",
            "rtol is below what the solver can reach (it ran with rtol = {0:.3g}); give --rtol "
            "or [simulation] rtol of 1e-13 or more",
        ),
        (
            r"(Mean of empty slice|Degrees of freedom <= 0)",
            "a statistic over no values while {doing} (an empty window?): it is NaN; widen "
            "--window or run longer",
        ),
        (
            r"(not making good progress|calls to function has reached maxfev)",
            "the solver did not converge while {doing}: the point found is not reliable",
        ),
        (
            r"[Cc]annot cache",
            "the compiled code could not be kept in the cache while {doing}; it is compiled "
            "again next time (is HYBRIDRILL_CACHE writable?)",
        ),
    )
)


def _doing(filename: str) -> str:
    path = filename.replace("\\", "/")
    for part, doing in _DOING:
        if part in path:
            return doing
    return "running"


def _library(category: type[Warning], filename: str) -> str:
    """The library that warned: the category's package, else the one in the file's path."""
    package = category.__module__.split(".")[0]
    if package in _LIBRARIES:
        return package
    path = filename.replace("\\", "/")
    return next((name for name in _LIBRARIES if f"/{name}/" in path), "Python")


def translate(message: str, category: type[Warning], filename: str) -> str:
    """One warning in hybridrill's words: what happened, while doing what, what to do.

    Parameters
    ----------
    message : str
        The library's message.
    category : type of Warning
    filename : str
        The file the warning is attributed to (the caller of the library, or the library).

    Returns
    -------
    str
        One line, without the ``hybridrill: warning:`` prefix.
    """
    if category.__module__.startswith("hybridrill"):  # its own: as it is
        return message.removeprefix("hybridrill: ").removeprefix("warning: ")
    doing = _doing(filename)
    for pattern, text in _RULES:
        found = pattern.search(message)
        if found:
            groups = [_number(g) for g in found.groups()]
            return text.format(*groups, doing=doing)
    first = message.strip().splitlines()[0] if message.strip() else category.__name__
    return f"{_library(category, filename)} warned while {doing}: {first}"


def _number(text: str) -> object:
    try:
        return float(text)
    except ValueError:
        return text


@contextlib.contextmanager
def translated(where: str, say: Callable[[str], None]) -> Iterator[None]:
    """Take over the warnings raised in the block: each distinct one is said once, through
    ``say``, as ``hybridrill: warning: WHERE: WHAT`` (:func:`translate`).

    Parameters
    ----------
    where : str
        What the command works on (the model file), or ``""``.
    say : callable
        Prints one line (on standard error).
    """
    said: set[str] = set()

    def show(message, category, filename, lineno, file=None, line=None) -> None:
        if issubclass(category, _DEVELOPERS):  # for the authors of code, not its users
            return
        text = translate(str(message), category, str(filename))
        if text in said:
            return
        said.add(text)
        say(f"hybridrill: warning: {where}: {text}" if where else f"hybridrill: warning: {text}")

    with warnings.catch_warnings():
        warnings.simplefilter("default")  # once per place; show says each text once
        warnings.showwarning = show
        yield


_DEVELOPERS = (DeprecationWarning, PendingDeprecationWarning, ImportWarning, ResourceWarning)
"""Warnings meant for the authors of the code that raised them (a library's deprecations): not
said to the user of the command line."""
