"""The ``hybridrill`` command.

::

    hybridrill run MODEL.toml [--set NAME=VALUE]... [--t-end T] [--rtol R] [--atol A]
                              [--method M] [--backend scipy|compiled]
                              [--solver events|stepping] [--step DT] [--json]
                              [--csv FILE --dt DT] [--window T0:T1]
    hybridrill check MODEL.toml
    hybridrill show MODEL.toml
    hybridrill analyze RESULT.json [OTHER.json] [--window T0:T1] [--tol RTOL] [--json]
    hybridrill export MODEL.toml --format dot|spaceex|latex [--out FILE]
    hybridrill plot MODEL.toml [--set NAME=VALUE]... [--t-end T] --out run.png
    hybridrill sweep MODEL.toml --grid NAME=A:B:N [--grid ...] [--set NAME=VALUE]... [--t-end T]
                     [--window T0:T1] [--jobs N] [--scheduler ADDRESS]
                     [--backend scipy|compiled] --out results.csv [--plot map.png]
                     [--metric COLUMN] [--against OTHER.csv]
    hybridrill sweep MODEL.xml --cfg MODEL.cfg [--initial POINT] --grid NAME=A:B:N ...
    hybridrill reproduce [navarro2004|aarsnes2018] [--out DIR]
    hybridrill --version

Exit codes: 0 success, 2 bad input (the message names the file and key), 3 a run that stopped
early (Zeno behaviour, chattering, solver failure, ``max_wall_s``, ``max_record_mb``; what was
computed is still printed/written), 130 Ctrl-C (``SIGINT``) and 143 ``SIGTERM`` (one line on
standard error; a run stops at its next safe point and what it computed is printed/written as
for a stopped run; a sweep keeps the rows written).
Errors are printed as one line on standard error that begins ``hybridrill: error:`` (argparse's
own included), without a traceback; the arguments are checked before any work starts. A bare
``hybridrill`` prints the usage and the commands on standard error and exits 2.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import signal
import sys
import warnings
from collections.abc import Sequence
from importlib import metadata
from typing import cast

from . import interrupts
from .analysis import (
    DIVERGENCE_RTOL,
    Recorder,
    RunWarning,
    analyze_document,
    compare_documents,
    load_run_document,
    model_metrics,
    stick_modes,
    unfired_guards,
)
from .compose import Composition
from .errors import Interrupted, ModelError, SimulationStopped, did_you_mean, printable
from .graph import PortGraph
from .io.exports import FORMATS, export, spaceex_config
from .io.files import naming
from .io.library_warnings import translated
from .io.modelfile import load_model
from .io.results import run_document, write_csv
from .options import BACKENDS, METHODS, SOLVERS
from .result import sample_count
from .trace import mode_text

__all__ = ["main", "build_parser"]

EXIT_OK, EXIT_BAD_INPUT, EXIT_STOPPED = 0, 2, 3


PREFIX = "hybridrill: error: "
"""How every error the command prints begins (argparse's own included)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, one prefix, exit code 2
        command = self.prog.removeprefix("hybridrill").strip()  # "run" for "hybridrill run"
        where = f"{command}: " if command else ""
        self.exit(EXIT_BAD_INPUT, printable(f"{PREFIX}{where}{message}\n"))


def _print(*parts: object, file=None, flush: bool = False) -> None:
    """:func:`print` of text that may hold what a model file or a saved run says (its names,
    messages with them): through :func:`~hybridrill.errors.printable`, so that no control
    character reaches the terminal raw. Every line the command prints goes through it."""
    text = " ".join(map(str, parts))
    print(printable(text), file=sys.stdout if file is None else file, flush=flush)


def version() -> str:
    """The installed package's version (:func:`importlib.metadata.version`), else
    ``hybridrill.__version__``."""
    try:
        return metadata.version("hybridrill")
    except metadata.PackageNotFoundError:
        from . import __version__

        return __version__


def _assignment(text: str) -> tuple[str, float]:
    name, sep, value = text.partition("=")
    try:
        number = float(value)
    except ValueError:
        number = math.nan
    if not sep or not name.strip() or not math.isfinite(number):
        raise argparse.ArgumentTypeError(f"{text!r}: expected NAME=NUMBER with a finite number")
    return name.strip(), number


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (value > 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"{text!r}: expected a positive number")
    return value


def _fraction(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (0 <= value < 1):
        raise argparse.ArgumentTypeError(f"{text!r}: expected a number from 0 to less than 1")
    return value


def _window(text: str) -> tuple[float, float]:
    start, sep, end = text.partition(":")
    try:
        window = (float(start), float(end))
    except ValueError:
        window = (math.nan, math.nan)
    if not sep or not all(map(math.isfinite, window)) or not window[1] > window[0]:
        raise argparse.ArgumentTypeError(f"{text!r}: expected T0:T1 with T0 < T1")
    return window


def _with_model(
    parser: argparse.ArgumentParser, set_help: str = "override a parameter (repeatable)"
) -> argparse.ArgumentParser:
    """Add the model file, ``--set NAME=VALUE`` and ``--t-end`` to a subcommand."""
    _with_file(parser)
    parser.add_argument(
        "--set",
        dest="assignments",
        action="append",
        type=_assignment,
        default=[],
        metavar="NAME=VALUE",
        help=set_help,
    )
    parser.add_argument("--t-end", type=float, help="end time (default: the file's)")
    return parser


def _with_file(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the model file and, for a SpaceEx model, ``--cfg`` and ``--initial``."""
    parser.add_argument("model", help="the model file (TOML, or SpaceEx XML with --cfg)")
    parser.add_argument("--cfg", metavar="CFG", help="the configuration of a SpaceEx model")
    parser.add_argument(
        "--initial",
        default="centre",  # the default of load_model, which _read leaves to it
        metavar="POINT",
        help="the point of a SpaceEx model's initial set: centre (default), corner:K or "
        "random:SEED",
    )
    return parser


def _read(args):
    """The model of ``args.model`` (with ``--cfg`` and ``--initial`` for SpaceEx)."""
    given = {"cfg": args.cfg} if args.cfg is not None else {}
    if args.initial != "centre":
        given["point"] = args.initial
    return load_model(args.model, **given)


def _with_backend(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    parser.add_argument(
        "--backend",
        choices=BACKENDS,
        help="what integrates the segments between events: the compiled integrator (a "
        "whole run in one compiled call; RK45 and DOP853) or scipy's solvers (every method); "
        "the event rules are the same; default: the file's, else compiled where the method "
        "allows",
    )
    return parser


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``hybridrill`` command."""
    parser = _Parser(prog="hybridrill", description="Hybrid-automaton drillstring models.")
    parser.add_argument(
        "--version", action="version", version=f"hybridrill {version()}", help="print the version"
    )
    # not required: a bare `hybridrill` prints the usage and the commands (main)
    commands = parser.add_subparsers(
        title="commands", dest="command", metavar="COMMAND", parser_class=_Parser
    )

    run = _with_model(commands.add_parser("run", help="simulate a model file"))
    run.add_argument("--rtol", type=_positive, help="relative tolerance")
    run.add_argument("--atol", type=_positive, help="absolute tolerance")
    run.add_argument("--method", choices=METHODS, help="integration method")
    _with_backend(run)
    run.add_argument(
        "--solver",
        choices=SOLVERS,
        help="events (default): every event located; stepping: fixed steps of --step, events "
        "captured at the step ends (many switching components: a field string)",
    )
    run.add_argument(
        "--step", type=_positive, metavar="DT", help="the step of --solver stepping (s)"
    )
    run.add_argument("--json", action="store_true", help="print the result as JSON")
    run.add_argument(
        "--no-trajectory",
        action="store_true",
        help="keep the mode trace and the metrics but not the dense trajectory (long runs)",
    )
    run.add_argument(
        "--csv", metavar="FILE", help="write the outputs (or the states) sampled every --dt"
    )
    run.add_argument("--dt", type=_positive, help="sampling interval of --csv")
    run.add_argument(
        "--window",
        type=_window,
        metavar="T0:T1",
        help="time window of the drillstring metrics (default: the second half of the run)",
    )
    run.set_defaults(handler=_run)

    check = _with_file(commands.add_parser("check", help="validate a model file"))
    check.set_defaults(handler=_check)

    show = _with_file(commands.add_parser("show", help="print modes, flows, guards and resets"))
    show.set_defaults(handler=_show)

    analyze = commands.add_parser(
        "analyze", help="mode-trace analysis of a saved run (hybridrill run --json > RESULT.json)"
    )
    analyze.add_argument("result", help="a result of hybridrill run --json")
    analyze.add_argument("other", nargs="?", help="a second result, to compare with the first")
    analyze.add_argument("--window", type=_window, metavar="T0:T1", help="restrict to a window")
    analyze.add_argument(
        "--tol",
        type=_fraction,
        metavar="RTOL",
        help="with two results: event times closer than RTOL times the runs' span are the same "
        f"(default {DIVERGENCE_RTOL:g}; 0 compares them exactly)",
    )
    analyze.add_argument("--json", action="store_true", help="print the analysis as JSON")
    analyze.set_defaults(handler=_analyze)

    export = _with_file(
        commands.add_parser("export", help="write the model as DOT, SpaceEx XML or LaTeX")
    )
    export.add_argument("--format", required=True, choices=FORMATS, help="the format")
    export.add_argument("--out", metavar="FILE", help="the file to write (default: stdout)")
    export.set_defaults(handler=_export)

    plot = _with_model(
        commands.add_parser("plot", help="draw a run: signals, mode timeline, phase portrait")
    )
    plot.add_argument("--out", required=True, metavar="PNG", help="the picture to write")
    plot.set_defaults(handler=_plot)

    sweep = _with_model(
        commands.add_parser("sweep", help="run a model over a parameter grid"),
        set_help="fix a parameter for every point (repeatable)",
    )
    sweep.add_argument(
        "--grid",
        action="append",
        required=True,
        metavar="NAME=A:B:N",
        help="a parameter and N evenly spaced values from A to B, or NAME=V (repeatable)",
    )
    sweep.add_argument("--window", type=_window, metavar="T0:T1", help="metrics window")
    sweep.add_argument("--jobs", type=int, default=1, help="local processes (default 1)")
    sweep.add_argument(
        "--point-timeout",
        type=_positive,
        metavar="SECONDS",
        help="the wall-clock budget of each point's run (compilation not counted); a point "
        "beyond it is recorded with status timeout and the sweep goes on (default: none)",
    )
    _with_backend(sweep)
    sweep.add_argument("--scheduler", metavar="ADDRESS", help="a dask.distributed scheduler")
    sweep.add_argument("--out", required=True, help="the results CSV (resumed if it exists)")
    sweep.add_argument("--plot", metavar="PNG", help="draw the stability map of the results")
    sweep.add_argument(
        "--metric",
        metavar="COLUMN",
        help="with --plot: the metric of the map's second panel (default stick_fraction, if "
        "the results have it; 'none': no second panel), or the metric --against compares",
    )
    sweep.add_argument(
        "--against",
        metavar="CSV",
        help="with --plot: draw the difference map of the results (--out) against another "
        "sweep's over the same grid (a controller off against on): where the class changes, "
        "and the change of --metric",
    )
    sweep.set_defaults(handler=_sweep)

    reproduce = commands.add_parser(
        "reproduce",
        help="reproduce a paper: every case and figure of Navarro-Lopez & Suarez (2004), or "
        "the field string of Aarsnes & Shor (2018)",
    )
    reproduce.add_argument(
        "paper",
        nargs="?",
        choices=("navarro2004", "aarsnes2018"),
        default="navarro2004",
        help="which paper (default: navarro2004; aarsnes2018 takes some 10 minutes on 2 cores)",
    )
    reproduce.add_argument(
        "--out",
        help="output folder (default: figures for navarro2004, figures/aarsnes2018 for "
        "aarsnes2018)",
    )
    reproduce.set_defaults(handler=_reproduce)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:  # a bare `hybridrill`: what it can do, on stderr
        parser.print_help(sys.stderr)
        _print(
            f"{PREFIX}a command is needed (hybridrill COMMAND --help for its options)",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    where = str(getattr(args, "model", None) or "")
    try:
        with interrupts.handled(), translated(where, lambda line: _print(line, file=sys.stderr)):
            return args.handler(args)
    except KeyboardInterrupt as exc:  # Ctrl-C or SIGTERM outside a run: one line, 130 or 143
        _print(f"hybridrill: interrupted ({_signal_name(exc)})", file=sys.stderr)
        return interrupts.exit_code(exc)
    except BrokenPipeError:  # the reader went away (| head): stop quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_OK
    except ModelError as exc:
        _print(f"{PREFIX}{exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:  # the file's name, else the command's (never ": None")
        what = exc.filename if exc.filename is not None else f"hybridrill {args.command}"
        reason = exc.strerror or str(exc) or type(exc).__name__
        _print(f"{PREFIX}{what}: {reason}", file=sys.stderr)
        return EXIT_BAD_INPUT


def _signal_name(exc: BaseException) -> str:
    return signal.Signals(getattr(exc, "signum", signal.SIGINT)).name


def _load(args):
    """The model file of ``args``, built with the ``--set`` values of its structural
    parameters (the number of cells of a string, ...)."""
    model = _read(args)
    structural = {n: v for n, v in args.assignments if n in model.structural}
    return load_model(args.model, parameters=structural) if structural else model


def _parameters(model, assignments) -> dict[str, float]:
    values = {}
    for name, value in assignments:
        if name not in model.parameters:
            known = ", ".join(model.parameters) or "none"
            hint = did_you_mean(name, model.parameters)
            raise ModelError(
                f"--set {name}: unknown parameter{hint}; the model's parameters: {known}"
            )
        values[name] = value
    if values:  # the constraints, with what --set changed (named as given on the line)
        try:
            model.automaton.check_parameter_values({**model.parameters, **values})
        except ModelError as exc:
            changed = ", ".join(f"{name}={value:g}" for name, value in values.items())
            raise ModelError(f"--set {changed}: {exc.message}") from None
    return values


def _run(args) -> int:
    if args.csv and args.dt is None:
        raise ModelError("--csv needs --dt, the sampling interval")
    if args.dt is not None and not args.csv:
        raise ModelError("--dt goes with --csv FILE")
    model = _load(args)
    parameters = _parameters(model, args.assignments)
    t_end = args.t_end if args.t_end is not None else model.t_end
    if args.csv and t_end is not None and math.isfinite(t_end):  # before a long run
        try:
            sample_count(max(t_end - model.t_start, 0.0), args.dt)
        except ValueError as exc:
            raise ModelError(f"--dt {args.dt:g}: {exc}") from None
    if args.no_trajectory and args.csv:
        raise ModelError("--csv needs the trajectory; it cannot go with --no-trajectory")
    recorder = None
    stepping = args.solver == "stepping" or (
        args.solver is None and model.settings.get("solver") == "stepping"
    )
    if args.no_trajectory and stick_modes(model) is not None and not stepping:
        recorder = Recorder(model, parameters, args.t_end, args.window)
    # a signal from here on stops the run at a safe point; one after the run's last safe point
    # waits until what it computed is measured, printed and written (a second one does not)
    with interrupts.checking():
        code = _report(args, model, parameters, t_end, recorder)
        signum = interrupts.clear()
    if signum:
        name = signal.Signals(signum).name
        _print(
            f"hybridrill: interrupted ({name}) after the run ended; its result is kept",
            file=sys.stderr,
        )
        return 128 + signum
    return code


def _report(args, model, parameters, t_end, recorder) -> int:
    """Run the model of ``args`` and print and write its result; the exit code."""
    code = EXIT_OK
    progress = _Progress(model.name, t_end)
    try:
        with _notes_on_stderr():
            result = model.simulate(
                parameters=parameters,
                t_end=args.t_end,
                rtol=args.rtol,
                atol=args.atol,
                method=args.method,
                backend=args.backend,
                solver=args.solver,
                dt=args.step,
                dense=False if args.no_trajectory else None,
                observe=recorder,
                progress=progress,
            )
    except Interrupted as stop:  # what was computed is still printed/written
        result, code = stop.result, interrupts.exit_code(stop)
    except SimulationStopped as stop:
        result, code = stop.result, EXIT_STOPPED
    progress.done(result)
    for line in unfired_guards(result, model.options().guard_tol):
        _print(f"hybridrill: warning: {args.model}: {line}", file=sys.stderr)
    metrics = model_metrics(model, result, args.window, recorder)
    if args.csv:
        try:
            write_csv(args.csv, result, args.dt, list(model.outputs) or None, model.outputs)
        except (ValueError, OSError) as exc:
            reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
            _print(f"{PREFIX}cannot write {args.csv}: {reason}", file=sys.stderr)
            code = max(code, EXIT_BAD_INPUT)
    if args.json:
        _print(json.dumps(run_document(model.name, result, metrics), allow_nan=False))
    else:
        _print_summary(model.name, result, metrics)
    if code == EXIT_STOPPED:
        _print(
            f"hybridrill: run stopped early ({result.status}): {result.message}", file=sys.stderr
        )
    elif result.status == Interrupted.status:
        _print(f"hybridrill: {result.message}", file=sys.stderr)
    return code


@contextlib.contextmanager
def _notes_on_stderr():
    """Around a run: its notes (:func:`~hybridrill.analysis.run_notes`, a controller saturated
    for the whole run, a set-point never reached) printed on standard error as
    ``hybridrill: warning: ...`` lines, in place of Python's warnings."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", RunWarning)
        yield
    for warning in caught:
        if issubclass(warning.category, RunWarning):
            _print(f"hybridrill: warning: {warning.message}", file=sys.stderr)
        else:  # not ours: as Python would have shown it
            warnings.showwarning(
                warning.message, warning.category, warning.filename, warning.lineno
            )


class _Progress:
    """Says on standard error how far a long run is: after :data:`SAY_AFTER` seconds of
    wall-clock time, then every :data:`SAY_EVERY` seconds, and once more when it ends."""

    def __init__(self, name: str, t_end: float | None):
        self.name, self.t_end = name, t_end
        self.said = -math.inf

    def __call__(self, t: float, wall: float) -> None:
        if wall >= SAY_AFTER and wall - self.said >= SAY_EVERY:
            of = f" of {self.t_end:g}" if self.t_end is not None else ""
            _print(
                f"hybridrill: {self.name}: t = {t:.4g}{of} s after {wall:.1f} s", file=sys.stderr
            )
            self.said = wall

    def done(self, result) -> None:
        if self.said > -math.inf:  # (a long run: its metrics may take a while too)
            simulate_s = result.timing["simulate_s"]
            _print(
                f"hybridrill: {self.name}: {result.status} at t = {result.t_final:.6g} s, "
                f"{simulate_s:.1f} s; measuring it",
                file=sys.stderr,
            )


SAY_AFTER = 2.0
"""Seconds of a run before the command line says how far it is."""
SAY_EVERY = 5.0
"""Seconds between two such lines."""


def _stopped(result) -> None:
    """The line on standard error of a run that stopped early (exit code 3)."""
    _print(f"hybridrill: run stopped early ({result.status}): {result.message}", file=sys.stderr)


FINAL_SHOWN = 12
"""The most final state values the run summary prints."""


def _print_summary(name: str, result, metrics: dict) -> None:
    c, timing = result.counters, result.timing
    _print(f"model {name}: {result.status} at t = {result.t_final:.12g}")
    _print(
        f"  {c.n_events} events ({c.n_transitions} edges, {c.n_crossings} surface crossings), "
        f"{c.n_rhs} rhs evaluations, {c.n_steps} steps; "
        f"compile {timing['compile_s']:.3f} s, simulate {timing['simulate_s']:.3f} s"
    )
    _print(f"mode trace: {len(result.trace)} segments")
    _print(result.trace.table())
    state = list(result.final_state.items())
    final = ", ".join(f"{k} = {v:.12g}" for k, v in state[:FINAL_SHOWN])
    if len(state) > FINAL_SHOWN:
        final += f", ... ({len(state) - FINAL_SHOWN} more states: --json has them all)"
    mode = mode_text(result.automaton.mode_label(result.final_mode))
    _print(f"final: mode {mode}; {final}")
    if metrics:
        t0, t1 = metrics["window"]
        values = ", ".join(
            f"{k} = {v:.6g}" if isinstance(v, float) else f"{k} = {v}"
            for k, v in metrics.items()
            if k != "window"
        )
        _print(f"drillstring metrics over [{t0:g}, {t1:g}]: {values}")


def _check(args) -> int:
    model = _read(args)
    _print(f"{args.model}: ok: model {model.name!r}, {model.summary()}")
    return EXIT_OK


def _show(args) -> int:
    model = _read(args)
    layout = model.string
    if layout is None:
        _print(model.automaton.describe())
    else:  # the string in a few lines, and one component of each kind in it
        graph, composition = cast(PortGraph, model.graph), cast(Composition, model.automaton)
        inside = {*layout.cells, *layout.springs}
        shown = [c for c in graph.components if c not in inside]
        kinds: dict[str, str] = {}
        for name in (*layout.cells, layout.springs[0]):
            kinds.setdefault(graph.subsystem(name).type_name, name)
        _print(composition.describe([*shown, *kinds.values()]))
        _print("\n".join(layout.summary(model.parameters.get("mu", 0.0))))
        _print(f"  (shown above: {', '.join(kinds.values())}, one component of each kind)")
    if model.outputs:
        _print("outputs: " + ", ".join(f"{k} = {v}" for k, v in model.outputs.items()))
    return EXIT_OK


def _analyze(args) -> int:
    if args.other is not None and args.window is not None:
        raise ModelError("--window goes with one result; a comparison uses the runs' own metrics")
    if args.other is None and args.tol is not None:
        raise ModelError("--tol goes with two results: it is the tolerance of their comparison")
    first = load_run_document(args.result)
    if args.other is not None:
        rtol = DIVERGENCE_RTOL if args.tol is None else args.tol
        report = compare_documents(first, load_run_document(args.other), rtol=rtol)
        if args.json:
            _print(json.dumps(report, allow_nan=False))
            return EXIT_OK
        _print(f"{'metric':<28} {'first':>14} {'second':>14} {'second - first':>16}")
        for key in report["a"]:
            if key in report["difference"]:
                a, b, d = report["a"][key], report["b"][key], report["difference"][key]
                _print(f"{key:<28} {a:>14.6g} {b:>14.6g} {d:>16.6g}")
        when = report["first_divergence"]
        if report["component"] is None:
            _print("the two runs have no component with modes in common to compare")
        else:
            part = "never part" if when is None else f"part at t = {when:.9g}"
            _print(
                f"the mode traces of {report['component']} {part} (event times within "
                f"{rtol:g} of the runs' span taken as equal)"
            )
        return EXIT_OK
    report = analyze_document(first, args.window)
    if args.json:
        _print(json.dumps(report, allow_nan=False))
        return EXIT_OK
    _print(f"model {report['model']}: {report['status']}")
    for component, stats in report["components"].items():
        _print(f"component {component}")
        for mode, time in stats["time_in_mode"].items():
            share = stats["fraction_in_mode"].get(mode, 0.0)
            dwell = stats["dwell"].get(mode)
            extra = (
                f"; {dwell['count']} complete visits of {dwell['mean']:.6g} s on average "
                f"({dwell['min']:.6g} to {dwell['max']:.6g})"
                if dwell
                else ""
            )
            _print(f"  {mode:<12} {time:12.6g} s ({100 * share:5.1f} %){extra}")
        for source, row in stats["transitions"].items():
            _print("  " + ", ".join(f"{source} -> {target}: {n}" for target, n in row.items()))
        if stats["stick_onsets"]:
            period = stats["period"]
            text = f", period {period['mean']:.6g} s (cv {period['cv']:.2g})" if period else ""
            _print(f"  {len(stats['stick_onsets'])} stick onsets{text}")
    metrics = report["metrics"]
    if metrics:
        _print("metrics: " + ", ".join(f"{k} = {v}" for k, v in metrics.items()))
    return EXIT_OK


def _export(args) -> int:
    model = _read(args)
    text = export(model, args.format)
    if args.out:
        files = {args.out: text}
        if args.format == "spaceex":  # its configuration beside it: MODEL.xml -> MODEL.cfg
            files[os.path.splitext(args.out)[0] + ".cfg"] = spaceex_config(model)
        for name, content in files.items():
            with naming(name), open(name, "w", encoding="utf-8") as handle:
                handle.write(content)
        _print(f"wrote {' and '.join(files)}")
    else:
        sys.stdout.write(text)
    return EXIT_OK


def _plot(args) -> int:
    from .plotting import check_picture_path, plot_run

    check_picture_path(args.out)
    model = _load(args)
    code = EXIT_OK
    try:
        with _notes_on_stderr():
            result = model.simulate(
                parameters=_parameters(model, args.assignments), t_end=args.t_end
            )
    except SimulationStopped as stop:
        result, code = stop.result, EXIT_STOPPED
        _print(
            f"hybridrill: run stopped early ({result.status}): {result.message}", file=sys.stderr
        )
    if not result.trajectory.pieces:
        raise ModelError("the run stopped at its start: there is nothing to draw")
    with naming(args.out):
        if model.string is not None:  # a field string: its own figure
            from .plotting_field import plot_string_run

            plot_string_run(model, result, args.out)
        else:
            plot_run(model, result, args.out)
    _print(f"wrote {args.out}")
    return code


def _processors() -> int:
    """The processors this process may run on (its CPU affinity where the system tells it):
    the most local processes ``sweep --jobs`` starts."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return os.cpu_count() or 1


def _sweep(args) -> int:
    from tqdm import tqdm

    from .sweep import Sweep, parse_grid

    grids = [parse_grid(g) for g in args.grid]  # the arguments first: no point runs in vain
    if args.jobs < 1:
        raise ModelError("--jobs must be at least 1")
    processors = _processors()
    if args.jobs > processors and not args.scheduler:
        _print(
            f"hybridrill: warning: --jobs {args.jobs}: more than the {processors} processors "
            f"this process may use; running {processors} local processes",
            file=sys.stderr,
        )
        args.jobs = processors
    if (args.against or args.metric) and not args.plot:
        raise ModelError("--against and --metric go with --plot")
    if args.plot:
        from .plotting import check_picture_path

        check_picture_path(args.plot, "--plot")
        if len(grids) != 2:
            names = ", ".join(g.name for g in grids)
            raise ModelError(
                f"--plot {args.plot}: a stability map needs a sweep over two grid parameters "
                f"(--grid X=A:B:N --grid Y=A:B:N), got {len(grids)} ({names})"
            )
    model = _load(args)
    if args.plot and model.string is None and stick_modes(model) is None:
        print(
            f"hybridrill: warning: --plot {args.plot}: {args.model} names no stuck modes "
            "([analysis] stick_modes): every point is not_applicable, the map has no stick-slip "
            "metrics",
            file=sys.stderr,
        )
    sweep = Sweep(
        args.model,
        grids,
        args.out,
        fixed=_parameters(model, args.assignments),
        t_end=args.t_end,
        window=args.window,
        settings={"backend": args.backend} if args.backend else {},
        point_timeout=args.point_timeout,
        cfg=args.cfg,
        point=args.initial,
    )
    pending, total = len(sweep.pending()), len(sweep.points())
    bar = tqdm(total=total, initial=total - pending, unit="point", file=sys.stderr, delay=0.5)
    try:
        with bar:  # shown after half a second: an error at the start (a lock, ...) is one line
            ran, _ = sweep.run(args.jobs, args.scheduler, lambda done, _: bar.update(1))
    except (KeyboardInterrupt, Interrupted) as exc:  # the rows written are kept
        _print(
            f"hybridrill: interrupted ({_signal_name(exc)}): {args.out} keeps {bar.n} of "
            f"{total} points; the same command resumes the sweep",
            file=sys.stderr,
        )
        return interrupts.exit_code(exc)
    others = {k: n for k, n in sweep.statuses().items() if k != "completed"}
    stopped = "".join(f", {n} {status}" for status, n in others.items())  # blocked, zeno, ...
    _print(f"{args.out}: {total} points ({ran} run now, {total - ran} already there){stopped}")
    if args.plot:
        _sweep_map(args, model, sweep.fixed)
    return EXIT_OK


def _sweep_map(args, model, fixed) -> None:
    """``sweep --plot``: the stability map (with ``--metric``'s panel), or with ``--against``
    the difference map."""
    from .plotting_map import difference_map, read_grid, stability_map

    try:
        with naming(args.plot):
            if args.against:
                with naming(args.against):
                    labels = (os.path.basename(args.against), os.path.basename(args.out))
                    counts = difference_map(args.against, args.out, args.plot,
                                            metric=args.metric or "stick_fraction", labels=labels,
                                            model=model, parameters=fixed)  # fmt: skip
                _print(f"{counts['changed']} of {counts['points']} points changed class")
            else:
                metric = args.metric or "stick_fraction"
                columns = next(iter(read_grid(args.out).rows.values()), {})
                if metric == "none" or (args.metric is None and metric not in columns):
                    metric = None
                stability_map(args.out, args.plot, model=model, parameters=fixed, metric=metric)
    except ValueError as exc:
        raise ModelError(f"--plot: {exc}") from None
    _print(f"wrote {args.plot}")


def _reproduce(args) -> int:
    if args.paper == "aarsnes2018":
        from .aarsnes2018 import reproduce as field

        out = args.out or os.path.join("figures", "aarsnes2018")
        field(out, lambda line: _print(line, flush=True))
        return EXIT_OK
    from .paper import reproduce  # matplotlib is imported only for this command

    runs = reproduce(args.out or "figures")
    agree = sum(run.agrees for run in runs.values())
    details = [text for run in runs.values() for text, ok in run.checks[1:] if not ok]
    _print(f"{agree} of {len(runs)} cases agree with the paper on stick-slip")
    for text in details:
        _print(f"  a detail of the paper's claim that hybridrill does not reproduce: {text}")
    return EXIT_OK


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
