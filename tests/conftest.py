"""Shared test configuration: hypothesis profiles and small automata; the event loop compiled
before the first test, with a line saying so."""

import contextlib
import os
import pathlib
import signal
import time

from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci", max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("thorough", max_examples=300, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

ROOT = pathlib.Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"


@contextlib.contextmanager
def time_limit(seconds: float):
    """Raise ``TimeoutError`` in the block after ``seconds`` (main thread, POSIX)."""

    def expired(signum, frame):
        raise TimeoutError(f"still running after {seconds} s")

    previous = signal.signal(signal.SIGALRM, expired)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def pytest_sessionstart(session):
    """Compile the event loop (every way of running: compiled, scipy, stepping) before the
    first test, if this environment has not yet, with a line on the terminal saying what and
    how long it usually takes: otherwise the first test that runs a model would sit silent
    for minutes."""
    from hybridrill.engine import COMPILE_ESTIMATE, first_compile
    from hybridrill.engine.jit import engine_cache_dir

    kinds = [kind for kind in ("compiled", "scipy", "stepping") if first_compile(kind)]
    if not kinds:
        return
    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    say = reporter.write_line if reporter is not None else print
    say(
        f"hybridrill: compiling the event loop ({', '.join(kinds)}) and the examples' kernels "
        f"before the tests: once per environment, {COMPILE_ESTIMATE}; kept in "
        f"{engine_cache_dir().parent.parent}"
    )
    start = time.perf_counter()
    with _quiet():
        _warm_up(kinds)
    say(f"hybridrill: compiled the event loop in {time.perf_counter() - start:.0f} s")


@contextlib.contextmanager
def _quiet():
    """hybridrill's own compile notices off (the line above says it)."""
    before = os.environ.get("HYBRIDRILL_QUIET")
    os.environ["HYBRIDRILL_QUIET"] = "1"
    try:
        yield
    finally:
        if before is None:
            del os.environ["HYBRIDRILL_QUIET"]
        else:
            os.environ["HYBRIDRILL_QUIET"] = before


def _warm_up(kinds):
    """One short run in each way of running of ``kinds``: every example model on the compiled
    backend (their kernels and evaluators compiled too), a bouncing ball on the others."""
    from hybridrill import Edge, HybridAutomaton, Mode, SimulationStopped, simulate
    from hybridrill.io.modelfile import load_model

    ball = HybridAutomaton(
        ["h", "v"],
        [Mode("fall", {"h": "v", "v": "-9.81"})],
        [Edge("fall", "fall", "h", "falling", reset={"v": "-0.8*v"})],
        initial_state={"h": 1.0, "v": 0.0},
    )
    for kind in kinds:
        if kind == "compiled":
            for path in sorted(EXAMPLES.glob("*.toml")):
                with contextlib.suppress(SimulationStopped):
                    load_model(path).simulate(t_end=1e-3, notes=False)
        elif kind == "scipy":
            simulate(ball, 1.0, backend="scipy")
        else:
            simulate(ball, 1.0, solver="stepping", dt=1e-3)
