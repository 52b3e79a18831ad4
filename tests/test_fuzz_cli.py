"""Hostile and broken input at the command line (issue 16): saved runs given to ``analyze``,
files that cannot be written, pictures matplotlib cannot draw, schedulers that are not there,
and two runs writing one ``--csv`` file. Every case ends in exit code 2 and one line of
hybridrill's own words naming the file (and the key), never a traceback."""

import copy
import errno
import json
import os

import pytest
from conftest import EXAMPLES
from hypothesis import given, settings
from hypothesis import strategies as st

import hybridrill.io.files
from hybridrill import load_model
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
