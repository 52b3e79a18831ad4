"""The exceptions of hybridrill.

Two families:

* :class:`ModelError` and its subclasses report input that is wrong: an automaton that does not
  validate, an expression that does not parse, a model file with a bad key. They carry the
  location of the fault (``path``, and ``file`` for model files) so that the message can name it.
* :class:`SimulationStopped` and its subclasses report a run that could not go on (Zeno
  behaviour, chattering, a solver failure). They carry the partial :class:`~hybridrill.Result`
  computed up to the stop, so that nothing computed is lost.
"""

from __future__ import annotations

import difflib
import json
import re
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from .result import Result

__all__ = [
    "HybridrillError",
    "ModelError",
    "ExpressionError",
    "ModelFileError",
    "PortGraphError",
    "SimulationStopped",
    "ZenoError",
    "ChatteringError",
    "SolverError",
    "TimeLimitError",
    "RecordLimitError",
    "Interrupted",
    "closest",
    "did_you_mean",
    "printable",
]


class HybridrillError(Exception):
    """Base class of every error raised by hybridrill on purpose."""


class ModelError(HybridrillError, ValueError):
    """A model (automaton, expression, model file) is invalid.

    Parameters
    ----------
    message : str
        What is wrong and what was expected.
    path : sequence of str, optional
        Where the fault is, as keys from the top of the model, e.g.
        ``("modes", "slip", "flow", "w_b")``.
    file : str, optional
        The model file the fault is in.
    """

    def __init__(self, message: str, path: Sequence[str] = (), file: str | None = None):
        self.message = message
        self.path = tuple(str(p) for p in path)
        self.file = file
        super().__init__(self._render())

    @property
    def key(self) -> str:
        """The dotted key of the fault (``"modes.slip.flow.w_b"``), or ``""``.

        Parts are written as in TOML: a part that is not a bare key (``a.b``, an empty key) is
        quoted (``parameters."a.b"``), so the key names one place in the file.
        """
        return ".".join(_key_part(part) for part in self.path)

    def _render(self) -> str:
        where = ": ".join(part for part in (self.file, self.key) if part)
        return f"{where}: {self.message}" if where else self.message

    def located(self, prefix: Sequence[str] = (), file: str | None = None) -> ModelError:
        """Return a copy of this error moved under ``prefix`` and into ``file``."""
        return type(self)(self.message, (*prefix, *self.path), file or self.file)


_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+(\[[^\]]*\])*")


def _key_part(part: str) -> str:
    """One part of a dotted key: bare (``flow``, ``edges[1]``) or quoted (``"a.b"``)."""
    return part if _BARE_KEY.fullmatch(part) else json.dumps(part, ensure_ascii=False)


def closest(name: str, known: Iterable[str], cutoff: float = 0.6) -> str | None:
    """The known name most like ``name`` (:func:`difflib.get_close_matches`), or ``None``.

    Parameters
    ----------
    name : str
        A name that is not known (a misspelt key, parameter or type).
    known : iterable of str
        The names that are.
    cutoff : float, optional
        The least similarity, from 0 to 1, of a match.

    Examples
    --------
    >>> closest("dirction", ["source", "target", "direction"])
    'direction'
    >>> closest("xyz", ["source", "target"]) is None
    True
    """
    matches = difflib.get_close_matches(name, [str(k) for k in known], n=1, cutoff=cutoff)
    return matches[0] if matches else None


def did_you_mean(name: str, known: Iterable[str]) -> str:
    """``" (did you mean 'NAME'?)"`` for the known name closest to ``name``, or ``""``: the
    hint that follows an unknown name in a message.

    Examples
    --------
    >>> "unknown key 'dirction'" + did_you_mean("dirction", ["direction", "guard"])
    "unknown key 'dirction' (did you mean 'direction'?)"
    >>> did_you_mean("zzz", ["direction", "guard"])
    ''
    """
    match = closest(name, known)
    return f" (did you mean {match!r}?)" if match is not None else ""


def printable(text: str) -> str:
    r"""``text`` safe for a terminal: every character that is not printable (a control character
    such as ESC, a format character such as a right-to-left override, a line separator), except
    the line break and the tab, written as Python's ``repr`` writes it (``\x1b``, ``\u202e``),
    so that a name in a model file cannot clear the screen or forge output.

    Examples
    --------
    >>> print(printable("mode \x1b[2J on"))
    mode \x1b[2J on
    >>> print(printable("right-to-left \u202e override"))
    right-to-left \u202e override
    """
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() or c in "\n\t" else _escape(c) for c in text)


def _escape(character: str) -> str:
    code = ord(character)
    if code < 0x100:
        return f"\\x{code:02x}"
    return f"\\u{code:04x}" if code < 0x10000 else f"\\U{code:08x}"


class ExpressionError(ModelError):
    """An expression does not parse, or uses something outside the whitelist."""


class ModelFileError(ModelError):
    """A model file cannot be read or does not follow the schema."""


class PortGraphError(ModelError):
    """A port graph is ill-formed: an unknown component or port, an input driven twice or not at
    all, a kind mismatch, an algebraic loop."""


class SimulationStopped(HybridrillError):
    """A simulation stopped before its end time.

    Parameters
    ----------
    message : str
        The diagnosis.
    result : Result
        Everything computed up to the stop; ``result.status`` says why it stopped.
    """

    status = "failed"

    def __init__(self, message: str, result: Result):
        self.message = message
        self.result = result
        super().__init__(message)


class ZenoError(SimulationStopped):
    """Too many events in too little simulated time (Zeno behaviour), or in total."""

    status = "zeno"


class ChatteringError(ZenoError):
    """The flow pushes the state onto a discontinuity surface from both sides (sliding)."""


class SolverError(SimulationStopped):
    """The numerical integrator failed, or a flow could not be evaluated."""

    status = "failed"


class TimeLimitError(SimulationStopped):
    """The run took longer than its wall-clock budget
    (:attr:`~hybridrill.options.SimulationOptions.max_wall_s`)."""

    status = "timeout"


class RecordLimitError(SimulationStopped):
    """What the run recorded outgrew its memory budget
    (:attr:`~hybridrill.options.SimulationOptions.max_record_mb`)."""

    status = "memory"


class Interrupted(SimulationStopped):
    """The run was stopped by a signal (Ctrl-C's ``SIGINT``, or ``SIGTERM``) at a safe point
    between two calls of the compiled loop (:mod:`hybridrill.interrupts`).

    Parameters
    ----------
    message : str
        Where it stopped.
    result : Result
        Everything computed up to the stop.
    signum : int, optional
        The signal (default 2, ``SIGINT``).
    """

    status = "interrupted"

    def __init__(self, message: str, result: Result, signum: int = 2):
        self.signum = signum
        super().__init__(message, result)
