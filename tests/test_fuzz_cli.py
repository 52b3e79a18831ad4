"""Hostile and broken input at the command line (issue 16): saved runs given to ``analyze``,
files that cannot be written, pictures matplotlib cannot draw, schedulers that are not there,
two runs writing one ``--csv`` file, and sizes beyond their bounds (samples, grids, steps,
files read, workers), refused before anything is allocated. Every case ends in exit code 2 and
one line of hybridrill's own words naming the file (and the key), never a traceback."""

import copy
import errno
import json
import os
import pathlib

import pytest
from conftest import EXAMPLES, time_limit
from hypothesis import given, settings
from hypothesis import strategies as st

import hybridrill.io.files
import hybridrill.reading
import hybridrill.result
import hybridrill.sweep
from hybridrill import ModelError, load_model
from hybridrill.cli import main
from hybridrill.io.results import write_csv

THERMOSTAT = str(EXAMPLES / "thermostat.toml")


def run(capsys, *args):
    """The command's exit code, standard output and standard error."""
    try:
        code = main([str(a) for a in args])
    except SystemExit as exit:  # argparse's own errors
        code = exit.code
    out, err = capsys.readouterr()
    return code, out, err


def refused(capsys, message, *args):
    """Assert that the command exits 2 with one line holding ``message``; return the line."""
    code, _, err = run(capsys, *args)
    assert code == 2, err
    assert "Traceback" not in err and ": None" not in err
    assert len(err.strip().splitlines()) == 1
    assert message in err
    return err.strip()


@pytest.fixture(scope="module")
def document():
    """A saved run of the thermostat (``hybridrill run --json``)."""
    from hybridrill.io.results import run_document

    model = load_model(THERMOSTAT)
    return run_document(model.name, model.simulate(t_end=5.0, backend="scipy"))


# -- analyze: malformed saved runs ---------------------------------------------------------------
@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda d: d["segments"][0].update(t_start=True), "segments[0].t_start: expected a finite"),
        (lambda d: d.update(segments=[]), "segments: expected an array of at least one segment"),
        (lambda d: d.update(segments={"a": 1}), "segments: expected an array of at least one"),
        (
            lambda d: d["segments"][1]["mode"].update(main=["on"]),
            "segments[1].mode.main: expected a mode name, got an array",
        ),
        (lambda d: d.update(metrics=[1, 2]), "metrics: expected an object, got an array"),
        (lambda d: d.update(status={"a": 1}), "status: expected a string, got an object"),
        (
            lambda d: d["segments"][2].update(mode={"other": "on"}),
            "segments[2].mode: expected the components of segments[0] (main), got other",
        ),
        (lambda d: d["segments"][0].update(t_end=-1.0), "segments[0].t_end: expected t_end >="),
        (lambda d: d["segments"][0].update(mode={}), "segments[0].mode: expected an object of"),
    ],
)
def test_analyze_names_the_key_at_fault(tmp_path, capsys, document, edit, message):
    broken = copy.deepcopy(document)
    edit(broken)
    path = tmp_path / "run.json"
    path.write_text(json.dumps(broken))
    for args in ([str(path)], [str(path), "--json"], [str(path), str(path)]):
        line = refused(capsys, message, "analyze", *args)
        assert line.startswith(f"hybridrill: error: {path}: ")


@pytest.mark.parametrize(
    "content, message",
    [
        (b"[" * 100_000, "not a JSON document: nested too deeply to read"),
        (b'{"segments": "\xff\xfe"}', "not a JSON document: byte 14 is not UTF-8 text"),
        (b"1" * 5000, "not a JSON document: Exceeds the limit"),
        (b"[1, 2]", "not a result of `hybridrill run --json` (no segments)"),
    ],
)
def test_analyze_of_what_is_not_json(tmp_path, capsys, content, message):
    path = tmp_path / "run.json"
    path.write_bytes(content)
    assert refused(capsys, message, "analyze", str(path)).startswith(f"hybridrill: error: {path}: ")


JSON = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=4),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=8), inner),
    max_leaves=6,
)


def _places(value, where=()):
    """Every place in a JSON value, as the keys from its top."""
    yield where
    if isinstance(value, (dict, list)):
        items = value.items() if isinstance(value, dict) else enumerate(value)
        for key, inner in items:
            yield from _places(inner, (*where, key))


@settings(max_examples=150, deadline=None)
@given(data=st.data())
def test_analyze_of_a_mutated_run_exits_0_or_2(tmp_path_factory, document, data):
    """Any value put anywhere in a saved run: analyzed, or refused in hybridrill's words."""
    broken = copy.deepcopy(document)
    places = [p for p in _places(broken) if p]
    where = data.draw(st.sampled_from(places))
    parent = broken
    for key in where[:-1]:
        parent = parent[key]
    if data.draw(st.booleans()) and isinstance(parent, dict):
        del parent[where[-1]]
    else:
        parent[where[-1]] = data.draw(JSON)
    path = tmp_path_factory.mktemp("mutated") / "run.json"
    path.write_text(json.dumps(broken))
    for args in ([str(path), "--json"], [str(path), str(path)]):
        code = main(["analyze", *args])  # anything but ModelError and OSError escapes
        assert code in (0, 2)


# -- pictures, schedulers, files that cannot be written -------------------------------------------
def test_plot_to_a_format_matplotlib_cannot_write(tmp_path, capsys):
    for name in ("x.txt", "x"):
        out = tmp_path / name
        line = refused(
            capsys, f"--out {out}: cannot write a", "plot", THERMOSTAT, "--out", str(out)
        )
        assert "expected a name ending in one of" in line and ".png" in line
        assert not out.exists()
    csv = tmp_path / "r.csv"
    refused(
        capsys,
        "--plot map.txt: cannot write a .txt picture",
        *("sweep", THERMOSTAT, "--grid", "q=10:12:2", "--out", str(csv), "--plot", "map.txt"),
    )
    assert not csv.exists()  # refused before the sweep began


@pytest.mark.parametrize(
    "address, message",
    [
        ("not a url", "missing port number"),
        ("tcp://127.0.0.1:9", "Timed out trying to connect"),
    ],
)
def test_a_scheduler_that_is_not_there(tmp_path, capsys, address, message):
    dask = pytest.importorskip("dask")
    pytest.importorskip("distributed")
    out = tmp_path / "r.csv"
    args = ["sweep", THERMOSTAT, "--grid", "q=10:12:2", "--t-end", "1", "--out", str(out)]
    with dask.config.set({"distributed.comm.timeouts.connect": "0.2s"}):
        line = refused(
            capsys, f"--scheduler {address!r}: cannot connect", *args, "--scheduler", address
        )
    assert message in line
    assert not out.exists()  # nothing written before the scheduler answered


def test_an_error_without_a_file_name_names_the_file_written(tmp_path, capsys, monkeypatch):
    real_open = open

    class Full:
        """A file whose writes fail as on a full disk (an OSError naming no file)."""

        def __init__(self, handle):
            self.handle = handle

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.handle.close()

        def write(self, text):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    def full_open(path, mode="r", *args, **kwargs):
        handle = real_open(path, mode, *args, **kwargs)
        return Full(handle) if "w" in mode and str(path).endswith(".dot") else handle

    monkeypatch.setattr("builtins.open", full_open)
    out = tmp_path / "m.dot"
    line = refused(capsys, "", "export", THERMOSTAT, "--format", "dot", "--out", str(out))
    assert line == f"hybridrill: error: {out}: No space left on device"


def test_an_os_error_of_no_file_names_the_command(capsys, monkeypatch):
    def unreachable(path):  # as a socket's timeout: an OSError with no file and no strerror
        raise TimeoutError("Timed out trying to connect to tcp://10.0.0.1:8786 after 30 s")

    monkeypatch.setattr("hybridrill.cli.load_model", unreachable)
    line = refused(capsys, "", "check", THERMOSTAT)
    assert line == (
        "hybridrill: error: hybridrill check: Timed out trying to connect to tcp://10.0.0.1:8786 "
        "after 30 s"
    )


# -- run --csv: two runs of one file ------------------------------------------------------------
def test_two_runs_writing_one_csv_never_share_a_temporary_file(tmp_path, monkeypatch):
    model = load_model(THERMOSTAT)
    short, long = (model.simulate(t_end=t, backend="scipy") for t in (1.0, 2.0))
    target = tmp_path / "run.csv"
    (tmp_path / "run.csv.partial").write_text("another program's file\n")
    real_replace = os.replace
    renamed = []

    def replace(source, destination):
        if not renamed:  # the first run is about to rename: a second run writes meanwhile
            renamed.append(source)
            assert write_csv(target, long, 0.1) == 21
        renamed.append(source)
        real_replace(source, destination)

    monkeypatch.setattr(hybridrill.io.files.os, "replace", replace)
    assert write_csv(target, short, 0.1) == 11
    first, second, _ = renamed
    assert first != second and first != str(tmp_path / "run.csv.partial")
    assert os.path.dirname(first) == str(tmp_path) and first.endswith(".partial")
    rows = target.read_text().splitlines()
    assert len(rows) == 12 and rows[0] == "t,T,mode"  # the last to finish: whole, not mixed
    assert (tmp_path / "run.csv.partial").read_text() == "another program's file\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.csv", "run.csv.partial"]
    assert oct(target.stat().st_mode & 0o777) == oct(0o666 & ~_umask())


def _umask():
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def test_csv_to_a_link_or_a_device(tmp_path, capfd):
    model = load_model(THERMOSTAT)
    result = model.simulate(t_end=1.0, backend="scipy")
    real, link = tmp_path / "real.csv", tmp_path / "link.csv"
    real.write_text("old\n")
    link.symlink_to(real)
    assert write_csv(link, result, 0.5) == 3  # written through the link, not replaced
    assert link.is_symlink() and len(real.read_text().splitlines()) == 4
    capfd.readouterr()
    assert write_csv("/dev/stdout", result, 0.5) == 3
    assert capfd.readouterr().out.splitlines() == real.read_text().splitlines()
    assert os.path.islink("/dev/stdout")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.csv", "real.csv"]


def test_failed_csv_write_leaves_no_temporary_file(tmp_path, monkeypatch):
    model = load_model(THERMOSTAT)
    result = model.simulate(t_end=1.0, backend="scipy")

    def fail(*args):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(hybridrill.io.files.os, "replace", fail)
    with pytest.raises(OSError) as caught:
        write_csv(tmp_path / "run.csv", result, 0.5)
    assert caught.value.filename == str(tmp_path / "run.csv")
    assert list(tmp_path.iterdir()) == []


# -- sizes: refused before anything is allocated ---------------------------------------------------
@pytest.fixture
def no_run(monkeypatch):
    """Fail if a model is simulated: a refusal must come before the run."""

    def simulate(*args, **kwargs):
        raise AssertionError("the model was simulated before the refusal")

    monkeypatch.setattr("hybridrill.model.Model.simulate", simulate)


def test_csv_samples_beyond_the_bound_are_refused_before_the_run(tmp_path, capsys, no_run):
    out = tmp_path / "run.csv"
    with time_limit(10):
        line = refused(
            capsys, "--dt 1e-12: a span of 60 s sampled every 1e-12 s is 6e+13 samples", "run",
            THERMOSTAT, "--csv", out, "--dt", "1e-12",
        )  # fmt: skip
    assert "more than 10,000,000 (hybridrill.result.MAX_SAMPLES)" in line
    assert not out.exists()
    refused(capsys, "--dt 1e-06: a span of 1e+06 s", *("run", THERMOSTAT, "--t-end", "1e6"),
            *("--csv", out, "--dt", "1e-6"))  # fmt: skip


def test_result_sample_counts_before_allocating(monkeypatch):
    result = load_model(THERMOSTAT).simulate(t_end=1.0, backend="scipy")
    with time_limit(5), pytest.raises(ValueError, match="more than 10,000,000"):
        result.sample(1e-300)  # 1e300 samples: refused before numpy is asked
    monkeypatch.setattr(hybridrill.result, "MAX_SAMPLES", 11)
    assert len(result.sample(0.1)[0]) == 11  # at the bound
    with pytest.raises(ValueError, match="12 samples, more than 11"):
        result.sample(0.09)


def test_a_grid_beyond_the_bound_is_refused_before_its_points_are_built(
    tmp_path, capsys, monkeypatch, no_run
):
    out = tmp_path / "r.csv"
    with time_limit(10):
        line = refused(
            capsys, "--grid 'q=4:20:1000000000': 1,000,000,000 points, more than 1,000,000",
            "sweep", THERMOSTAT, "--grid", "q=4:20:1000000000", "--out", out,
        )  # fmt: skip
    assert "hybridrill.sweep.MAX_GRID_POINTS" in line
    monkeypatch.setattr(hybridrill.sweep, "MAX_GRID_POINTS", 12)
    monkeypatch.setattr(hybridrill.sweep.Sweep, "points", None)  # never built
    assert len(hybridrill.sweep.parse_grid("q=1:2:12").values) == 12
    refused(capsys, "--grid q 3 x a 5: 15 points, more than 12", "sweep", THERMOSTAT,
            *("--grid", "q=1:2:3", "--grid", "a=0.1:0.2:5", "--out", out))  # fmt: skip
    assert sorted(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "setting, args, message",
    [
        ("max_step = 1e-300", [], "max_step: a span of 60 s (t_start 0 to t_end 60) over "
         "max_step = 1e-300 s is 6e+301 steps, more than 1e+09 (hybridrill.options.MAX_STEPS)"),
        ("max_step = 1e-3", ["--t-end", "1e300"], "max_step: a span of 1e+300 s"),
        ("", ["--solver", "stepping", "--step", "1e-12"], "dt: a span of 60 s (t_start 0 to "
         "t_end 60) over dt = 1e-12 s is 6e+13 steps"),
    ],
)  # fmt: skip
def test_a_span_of_too_many_steps_is_refused_naming_the_setting(
    tmp_path, capsys, setting, args, message
):
    path = tmp_path / "m.toml"
    path.write_text(open(THERMOSTAT).read().replace("t_end = 60.0", f"t_end = 60.0\n{setting}"))
    with time_limit(10):
        refused(capsys, message, "run", path, "--backend", "scipy", *args)


def test_simulate_refuses_a_span_of_too_many_steps():
    model = load_model(THERMOSTAT)
    with time_limit(10), pytest.raises(ModelError, match="MAX_STEPS") as caught:
        model.simulate(t_end=1e300, max_step=1.0, backend="scipy")
    assert caught.value.key == "max_step"
    with pytest.raises(ModelError, match=r"1e-12 s is 6e\+13 steps") as caught:
        model.simulate(solver="stepping", dt=1e-12)
    assert caught.value.key == "dt"


@pytest.mark.parametrize("backend", ["compiled", "scipy"])
def test_a_run_past_its_record_budget_stops_and_keeps_it(backend):
    """t_end = 1e300 with max_step = inf: no span check can bound it; its records do."""
    from hybridrill import RecordLimitError

    model = load_model(THERMOSTAT)
    with time_limit(20), pytest.raises(RecordLimitError, match="max_record_mb = 2 MiB") as caught:
        model.simulate(t_end=1e300, max_record_mb=2, backend=backend)
    result = caught.value.result
    assert result.status == "memory" and 0 < result.t_final < 1e300
    assert result.trajectory.t[-1] == result.t_final  # kept up to the stop


@pytest.fixture
def no_open(monkeypatch):
    """Fail if a file is opened: a refusal must come from its status alone."""

    def opened(*args, **kwargs):
        raise AssertionError(f"opened {args[0]}")

    monkeypatch.setattr(hybridrill.reading.os, "open", opened)


def _fifo(tmp_path):
    path = tmp_path / "fifo"
    os.mkfifo(path)
    return str(path)


@pytest.mark.parametrize(
    "where, message",
    [
        (lambda tmp: "/dev/zero", "not a regular file"),
        (_fifo, "not a regular file"),
        (lambda tmp: str(tmp), "not a regular file"),
    ],
    ids=["device", "fifo", "folder"],
)
@pytest.mark.parametrize(
    "command, what",
    [(["check"], "the model file"), (["run"], "the model file"), (["analyze"], "the result")],
)
def test_files_that_are_not_regular_are_refused_unread(tmp_path, capsys, where, message,
                                                       command, what, no_open):  # fmt: skip
    path = where(tmp_path)
    with time_limit(10):  # a FIFO read would block, /dev/zero would fill memory
        line = refused(capsys, message, *command, path)
    assert line == f"hybridrill: error: {path}: cannot read {what}: {line.split(': ', 4)[-1]}"


@pytest.mark.parametrize(
    "command, size, what",
    [("check", 16 << 20, "the model file"), ("analyze", 256 << 20, "the result")],
)
def test_files_beyond_their_bound_are_refused_unread(tmp_path, capsys, command, size, what):
    path = tmp_path / "big"
    with open(path, "wb") as handle:  # sparse: no data written
        handle.truncate(size + 1)
    line = refused(capsys, f"cannot read {what}: larger than {size} bytes ({size + 1})",
                   command, path)  # fmt: skip
    assert line.startswith(f"hybridrill: error: {path}: ") and line.endswith(
        f"the limit is {size >> 20} MiB"
    )


def test_a_file_that_grows_past_its_bound_is_read_no_further(tmp_path, monkeypatch):
    path = tmp_path / "m.toml"
    path.write_text("x" * 100)
    real_stat = os.stat
    monkeypatch.setattr(hybridrill.reading.os, "stat", lambda p: real_stat(tmp_path / "empty"))
    (tmp_path / "empty").write_text("")  # its size as measured: 0
    with pytest.raises(ModelError, match="larger than 10 bytes") as caught:
        hybridrill.reading.read_limited(path, 10, "the model file")
    assert caught.value.file == str(path)


def test_more_jobs_than_processors_are_clamped_with_a_warning(tmp_path, capsys, monkeypatch):
    started = []
    real = hybridrill.sweep.Sweep.run

    def counted(self, jobs=1, scheduler=None, progress=None):
        started.append(jobs)
        return real(self, jobs, scheduler, progress)

    monkeypatch.setattr(hybridrill.sweep.Sweep, "run", counted)
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0}, raising=False)
    monkeypatch.setattr(os, "cpu_count", lambda: 1)
    out = tmp_path / "r.csv"
    code, _, err = run(capsys, "sweep", THERMOSTAT, "--grid", "q=10:12:2", "--t-end", "1",
                       "--backend", "scipy", "--jobs", "40", "--out", out)  # fmt: skip
    assert code == 0, err
    assert started == [1]
    assert err.splitlines()[0] == (
        "hybridrill: warning: --jobs 40: more than the 1 processors this process may use; "
        "running 1 local processes"
    )
    assert len(out.read_text().splitlines()) == 3


# -- names escaped, identifiers as written, a byte-order mark -----------------------------------
ESCAPES = (
    pathlib.Path(THERMOSTAT)
    .read_text()
    .replace('name = "thermostat"', 'name = "\\u001b[2Jevil\\u202e"')
)
"""The thermostat named with ESC [2J (clear the screen) and a right-to-left override."""


@pytest.mark.parametrize("command", ["run", "show", "check"])
def test_names_reach_the_terminal_escaped(tmp_path, capsys, command):
    model = tmp_path / "escapes.toml"
    model.write_text(ESCAPES)
    args = ["--t-end", "5", "--backend", "scipy"] if command == "run" else []
    code, out, err = run(capsys, command, model, *args)
    assert code == 0, err
    assert "\x1b" not in out + err and "\u202e" not in out + err
    assert "\\x1b[2Jevil\\u202e" in out


def test_an_error_with_a_control_character_is_one_escaped_line(capsys):
    line = refused(capsys, "unknown parameter", "run", THERMOSTAT, "--set", "\x1b[2Ja=1")
    assert "\x1b" not in line and "--set \\x1b[2Ja: unknown parameter" in line


@pytest.mark.parametrize("name", ["\ufb01x", "\uff54", "\U0001d42d"])  # fi ligature, full-width t
def test_an_identifier_that_folds_is_refused_at_its_key(tmp_path, capsys, name):
    model = tmp_path / "folds.toml"
    model.write_text(
        pathlib.Path(THERMOSTAT).read_text().replace('"-a*(T - env)"', f'"-a*({name} - env)"')
    )
    line = refused(capsys, "NFKC", "check", model)
    assert f"{model}: automaton.modes.off.flow.T: cannot parse" in line
    assert ascii(name) in line


def test_a_byte_order_mark_is_skipped(tmp_path, capsys):
    model = tmp_path / "bom.toml"
    model.write_bytes(b"\xef\xbb\xbf" + pathlib.Path(THERMOSTAT).read_bytes())
    code, out, err = run(capsys, "check", model)
    assert code == 0, err
    assert "ok: model 'thermostat'" in out


# -- library warnings in hybridrill's words -------------------------------------------------------
def test_a_library_warning_is_one_line_of_hybridrills_words_once(capsys):
    code, out, err = run(capsys, "run", THERMOSTAT, "--backend", "scipy", "--rtol", "1e-20")
    lines = [line for line in err.splitlines() if "compiling" not in line]
    assert code == 0 and lines == [
        f"hybridrill: warning: {THERMOSTAT}: rtol is below what the solver can reach (it ran "
        "with rtol = 2.22e-14); give --rtol or [simulation] rtol of 1e-13 or more"
    ]  # one line, though every segment's solver warned


def test_numpy_and_numba_warnings_are_translated_and_deprecations_dropped(capsys, monkeypatch):
    import warnings

    import numpy as np
    from numba.core.errors import NumbaWarning
    from sympy.utilities.exceptions import SymPyDeprecationWarning

    import hybridrill.cli

    measure = hybridrill.cli.model_metrics

    def noisy(*args, **kwargs):
        for _ in range(3):
            np.float64(1e308) * np.float64(10.0)
            np.array([0.0]) / np.array([0.0])
            warnings.warn("Cannot cache compiled function 'kernel'", NumbaWarning, stacklevel=2)
            deprecated = SymPyDeprecationWarning(
                "old", deprecated_since_version="1.0", active_deprecations_target="x"
            )
            warnings.warn(deprecated, stacklevel=2)
        return measure(*args, **kwargs)

    monkeypatch.setattr(hybridrill.cli, "model_metrics", noisy)
    code, out, err = run(capsys, "run", THERMOSTAT)
    lines = [line for line in err.splitlines() if "compiling" not in line]
    assert code == 0 and len(lines) == 3 and "Traceback" not in err, err
    assert all(line.startswith(f"hybridrill: warning: {THERMOSTAT}: ") for line in lines)
    assert "passed the largest float (overflow in scalar multiply)" in lines[0]
    assert "not a number (NaN, from an invalid divide" in lines[1]
    assert "could not be kept in the cache" in lines[2]  # (sympy's deprecation: not said)


def test_a_cache_another_user_may_write_is_not_used(tmp_path, monkeypatch, capsys):
    import hybridrill.kernels.cache as cache

    monkeypatch.setenv("HYBRIDRILL_CACHE", str(tmp_path / "shared"))
    monkeypatch.setattr(hybridrill.reading, "_TRUSTED", {})
    monkeypatch.setattr(cache, "_TEMPORARY", [])
    (tmp_path / "shared").mkdir()
    os.chmod(tmp_path / "shared", 0o777)
    assert cache.kernel_dir() == tmp_path / "shared" / "kernels"  # one's own: made private
    assert not os.stat(tmp_path / "shared").st_mode & 0o022
    monkeypatch.setattr(hybridrill.reading, "_TRUSTED", {})
    other = os.getuid() + 1
    monkeypatch.setattr(hybridrill.reading.os, "getuid", lambda: other)  # another user's
    first, second = cache.kernel_dir(), cache.kernel_dir()
    assert first == second and not str(first).startswith(str(tmp_path))
    err = capsys.readouterr().err.splitlines()  # (the temporary one is "another's" too here)
    assert f"the cache {tmp_path / 'shared'} is not this user's own (another user may" in err[0]


def test_guard_tol_has_an_upper_bound(tmp_path, capsys):
    path = tmp_path / "m.toml"
    path.write_text(
        open(THERMOSTAT).read().replace("t_end = 60.0", "t_end = 60.0\nguard_tol = 1e300")
    )
    refused(
        capsys,
        f"{path}: simulation.guard_tol: expected a relative tolerance of at most 0.01",
        "check",
        path,
    )
