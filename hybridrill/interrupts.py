"""Ctrl-C and ``SIGTERM``: a run stops at its next safe point and keeps what it computed.

The command line installs :func:`handled` for ``SIGINT`` and ``SIGTERM``. While a run is under
way (:func:`checking`, entered by :meth:`hybridrill.simulate._Run.execute`) a signal only
*requests* a stop (:func:`requested`): the run loop looks between the calls of the compiled
loop (and between the steps of scipy's solvers) and stops there with an
:class:`~hybridrill.errors.Interrupted` that carries the partial result, built like that of any
stopped run. Outside a run, and for a second signal while a stop is requested, the signal
raises :class:`Interrupt` (a :class:`KeyboardInterrupt` that knows its signal) where the
program is. ``hybridrill run`` keeps its whole report under :func:`checking`, so that a signal
after the run's last safe point still leaves its result printed and written.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Callable, Iterator

__all__ = ["Interrupt", "cancelled_when", "checking", "exit_code", "handled", "requested"]

_state: dict[str, int] = {"checking": 0, "requested": 0}


class Interrupt(KeyboardInterrupt):
    """A :class:`KeyboardInterrupt` raised by the signal ``signum`` (``SIGINT`` or
    ``SIGTERM``).

    Parameters
    ----------
    signum : int
        The signal's number.
    """

    def __init__(self, signum: int = signal.SIGINT):
        self.signum = int(signum)
        super().__init__(signal.Signals(self.signum).name)


def exit_code(exc: BaseException) -> int:
    """The exit code of a process stopped by ``exc``: 128 plus its signal's number (130 for
    ``SIGINT``, 143 for ``SIGTERM``), as a shell reports a process killed by it."""
    return 128 + int(getattr(exc, "signum", signal.SIGINT))


def _handler(signum: int, frame: object) -> None:
    if _state["checking"] and not _state["requested"]:  # it stops at its next safe point
        _state["requested"] = signum
        return
    raise Interrupt(signum)  # outside a run, or a second signal: at once


_local = threading.local()  # .check: this thread's test that its work was cancelled


def requested() -> int:
    """The signal whose stop was requested during the current run (0: none); ``SIGTERM``
    where the work of this thread was cancelled (:func:`cancelled_when`)."""
    if _state["requested"]:
        return _state["requested"]
    check = getattr(_local, "check", None)
    return int(signal.SIGTERM) if check is not None and check() else 0


@contextlib.contextmanager
def cancelled_when(check: Callable[[], bool]) -> Iterator[None]:
    """In the block, a run in this thread stops at its next safe point, as for ``SIGTERM``,
    once ``check()`` says its work was cancelled (a sweep's batch on a Dask worker, whose
    threads no signal reaches)."""
    previous = getattr(_local, "check", None)
    _local.check = check
    try:
        yield
    finally:
        _local.check = previous


@contextlib.contextmanager
def checking() -> Iterator[None]:
    """Mark a run under way: the signals of :func:`handled` only request its stop; a request
    left when the outermost run ends is raised as :class:`Interrupt`."""
    _state["checking"] += 1
    try:
        yield
    finally:
        _state["checking"] -= 1
        signum = _state["requested"]
        if signum and not _state["checking"]:
            _state["requested"] = 0
            raise Interrupt(signum)


def clear() -> int:
    """Take the request of the current run (return its signal, 0 if none): the run stops for
    it and reports it itself."""
    signum, _state["requested"] = requested(), 0
    return signum


@contextlib.contextmanager
def handled(signums: tuple[int, ...] = (signal.SIGINT, signal.SIGTERM)) -> Iterator[None]:
    """Install the handler of ``signums`` for the block (in the main thread; elsewhere the
    block runs unchanged) and restore the previous handlers after it."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.signal(s, _handler) for s in signums}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
