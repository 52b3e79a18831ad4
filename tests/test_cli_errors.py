"""The command line's conventions: --version, usage on a bare command, one error prefix,
arguments checked before any work, errors that suggest the closest known name; `analyze`
comparing runs up to rounding; `show` telling set parameters from defaults."""

import json
from importlib import metadata

import pytest
from conftest import EXAMPLES

import hybridrill
from hybridrill.analysis import DIVERGENCE_RTOL, compare_documents, first_divergence
from hybridrill.analysis.phases import Phase
from hybridrill.cli import main

MODEL = str(EXAMPLES / "spring_bit.toml")
NAVARRO = (EXAMPLES / "navarro2004.toml").read_text()


def run(capsys, *args):
    try:
        code = main(list(args))
    except SystemExit as exit:  # argparse's own exits (--version, its errors)
        code = exit.code
    out, err = capsys.readouterr()
    return code, out, err


# -- --version, a bare command ---------------------------------------------------------------
def test_version_prints_the_package_version(capsys):
    code, out, err = run(capsys, "--version")
    assert (code, err) == (0, "")
    assert out == f"hybridrill {metadata.version('hybridrill')}\n"
    assert out.split()[1].count(".") == 2  # X.Y.Z


def test_version_falls_back_to_the_module_attribute(capsys, monkeypatch):
    def not_installed(name):
        raise metadata.PackageNotFoundError(name)

    monkeypatch.setattr(metadata, "version", not_installed)
    code, out, _ = run(capsys, "--version")
    assert (code, out) == (0, f"hybridrill {hybridrill.__version__}\n")


def test_a_bare_command_prints_the_usage_and_the_commands(capsys):
    code, out, err = run(capsys)
    assert code == 2 and out == ""
    assert err.startswith("usage: hybridrill [-h] [--version] COMMAND ...")
    for command in ("run", "check", "show", "analyze", "export", "plot", "sweep", "reproduce"):
        assert f"\n    {command} " in err or f"\n    {command}\n" in err, command
    assert err.splitlines()[-1] == (
        "hybridrill: error: a command is needed (hybridrill COMMAND --help for its options)"
    )
    assert "the following arguments are required" not in err


# -- one prefix --------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "args, message",
    [
        (["run"], "hybridrill: error: run: the following arguments are required: model"),
        (
            ["run", MODEL, "--t-end", "soon"],
            "hybridrill: error: run: argument --t-end: invalid float value: 'soon'",
        ),
        (["--frobnicate"], "hybridrill: error: unrecognized arguments: --frobnicate"),
        (["rn"], "hybridrill: error: argument COMMAND: invalid choice: 'rn'"),
        (
            ["analyze", "a.json", "b.json", "--tol", "2"],
            "hybridrill: error: analyze: argument --tol: '2': expected a number from 0 to "
            "less than 1",
        ),
        (
            ["run", MODEL, "--set", "Omga=3"],
            "hybridrill: error: --set Omga: unknown parameter (did you mean 'Omega'?); the "
            "model's parameters: J, k, Ts, Tc, Omega",
        ),
    ],
)
def test_every_error_has_one_prefix_on_one_line(capsys, args, message):
    code, out, err = run(capsys, *args)
    assert (code, out) == (2, "")
    assert len(err.splitlines()) == 1 and err.startswith(message)
    assert "Traceback" not in err


def test_a_misspelt_key_is_named_with_the_key_it_stands_for(capsys, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text((EXAMPLES / "spring_bit.toml").read_text().replace("direction =", "dirction ="))
    code, _, err = run(capsys, "check", str(bad))
    assert code == 2
    assert err == (
        f"hybridrill: error: {bad}: automaton.edges[0].dirction: unknown key 'dirction' (did "
        "you mean 'direction'?); 'direction' is required and missing\n"
    )


# -- sweep --plot: two grid parameters, checked first ----------------------------------------
@pytest.mark.parametrize("grids", [["Omega=1:2:3"], ["Omega=1:2:2", "k=0.07:0.08:2", "J=0.03"]])
def test_sweep_plot_needs_two_grid_parameters_before_any_point_runs(capsys, tmp_path, grids):
    out = tmp_path / "s.csv"
    args = [f"--grid={g}" for g in grids]
    code, stdout, err = run(
        capsys, "sweep", MODEL, *args, "--out", str(out), "--plot", str(tmp_path / "m.png")
    )
    assert (code, stdout) == (2, "")
    names = ", ".join(g.split("=")[0] for g in grids)
    assert err == (
        f"hybridrill: error: --plot {tmp_path / 'm.png'}: a stability map needs a sweep over two "
        f"grid parameters (--grid X=A:B:N --grid Y=A:B:N), got {len(grids)} ({names})\n"
    )
    assert not out.exists()  # nothing ran, nothing was written


# -- analyze A B: equal up to rounding -------------------------------------------------------
def _document(ends, modes=("stick", "slip", "stick", "slip", "stick"), t_end=20.0):
    bounds = [0.0, *ends, t_end]
    return {
        "model": "spring-driven-bit",
        "status": "completed",
        "segments": [
            {"t_start": a, "t_end": b, "mode": {"main": m}, "edge": None}
            for a, b, m in zip(bounds, bounds[1:], modes)
        ],
        "metrics": {},
    }


ENDS = [6.849315092493155, 9.254821986273623, 14.391808287706219, 16.797315181508786]


def test_runs_equal_up_to_rounding_never_part():
    a, b = _document(ENDS), _document([t + 2.4e-8 for t in ENDS])
    assert compare_documents(a, b)["first_divergence"] is None
    assert compare_documents(a, b)["rtol"] == DIVERGENCE_RTOL == 1e-6
    # compared exactly, they part at the first event
    assert compare_documents(a, b, rtol=0.0)["first_divergence"] == ENDS[0]
    # a difference larger than 1e-6 of the span (20 s) is a parting
    later = _document([ENDS[0], ENDS[1] + 1e-4, ENDS[2], ENDS[3]])
    assert compare_documents(a, later)["first_divergence"] == ENDS[1]


def test_first_divergence_tolerance_is_relative_to_the_span():
    a = [Phase("stick", 0.0, 1.0), Phase("slip", 1.0, 1000.0)]
    b = [Phase("stick", 0.0, 1.0 + 5e-4), Phase("slip", 1.0 + 5e-4, 1000.0)]
    assert first_divergence(a, b) is None  # 5e-4 s < 1e-6 of 1000 s
    assert first_divergence(a, b, rtol=1e-7) == 1.0
    assert first_divergence(a, [Phase("slip", 0.0, 1000.0)]) == 0.0  # other modes: parted


def test_analyze_two_results_equal_up_to_rounding(capsys, tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    a.write_text(json.dumps(_document(ENDS)))
    b.write_text(json.dumps(_document([t + 2.4e-8 for t in ENDS])))
    code, out, err = run(capsys, "analyze", str(a), str(b))
    assert (code, err) == (0, "")
    assert out.splitlines()[-1] == (
        "the mode traces of main never part (event times within 1e-06 of the runs' span taken "
        "as equal)"
    )
    code, out, _ = run(capsys, "analyze", str(a), str(b), "--tol", "0")
    assert code == 0
    assert out.splitlines()[-1].startswith("the mode traces of main part at t = 6.84931509")
    code, out, err = run(capsys, "analyze", str(a), str(b), "--json")
    assert code == 0 and json.loads(out)["first_divergence"] is None


def test_analyze_tol_goes_with_two_results(capsys, tmp_path):
    code, out, err = run(capsys, "analyze", str(tmp_path / "missing.json"), "--tol", "0")
    assert (code, out) == (2, "")  # refused before the file is read
    assert err == (
        "hybridrill: error: --tol goes with two results: it is the tolerance of their comparison\n"
    )


# -- show: set values apart from defaults ----------------------------------------------------
def test_show_separates_set_parameters_from_defaults(capsys, tmp_path):
    path = tmp_path / "m.toml"
    path.write_text(NAVARRO.replace("cb = 0.03\n", "").replace("Dv = 1e-6\n", ""))
    code, out, _ = run(capsys, "show", str(path))
    assert code == 0
    lines = [line.strip() for line in out.splitlines()]
    bit = lines.index("component bit (bit)")
    assert lines[bit + 2 : bit + 4] == [
        "parameters set: Jb = 0.0318, Rb = 10, mu_sb = 0.8, mu_cb = 0.5, gamma_b = 0.9",
        "parameters left at their defaults: cb = 0.03, Dv = 1e-06",
    ]
    pid = lines.index("component pid (pid)")
    assert (
        lines[pid + 2] == "parameters set: Omega = Omega (= 16), Kp = 3, Kd = 10, Ki = 4, umax = 20"
    )
    assert not lines[pid + 3].startswith("parameters left")  # the file sets all of them
    assert not any(":=" in line and line.startswith(("Jb", "Omega")) for line in lines)
