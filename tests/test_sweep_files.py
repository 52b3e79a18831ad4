"""Sweep results files that never lose or mix rows (issue 16): read as CSV, not by lines; junk
refused with the file and the line named; bound to the model file's content; locked while a
sweep writes them."""

import csv
import fcntl
import io
import json
import shutil

import pytest
from conftest import EXAMPLES

from hybridrill import ModelError
from hybridrill.cli import main
from hybridrill.sweep import Sweep, parse_grid, read_rows

THERMOSTAT = EXAMPLES / "thermostat.toml"


@pytest.fixture
def model(tmp_path):
    """A copy of the thermostat, to edit."""
    path = tmp_path / "thermostat.toml"
    shutil.copy(THERMOSTAT, path)
    return path


def sweep_args(model, out, *more):
    return ["sweep", str(model), "--grid", "q=10:12:3", "--t-end", "2", "--backend", "scipy"] + [
        "--out",
        str(out),
        *more,
    ]


def sweep(capsys, model, out):
    """Run the sweep command: its exit code, standard output and error."""
    code = main(sweep_args(model, out))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.fixture
def done(tmp_path, model, capsys):
    """A finished sweep of three points: (model, results file)."""
    out = tmp_path / "r.csv"
    code, text, _ = sweep(capsys, model, out)
    assert code == 0 and "3 points (3 run now, 0 already there)" in text
    return model, out


def rewrite(out, edit):
    """Rewrite the rows of a results file through ``edit(rows)`` with the csv module."""
    rows = list(csv.reader(io.StringIO(out.read_text(encoding="utf-8"), newline="")))
    buffer = io.StringIO(newline="")
    csv.writer(buffer).writerows(edit(rows))
    out.write_bytes(buffer.getvalue().encode("utf-8"))


def test_a_quoted_field_with_line_breaks_is_one_field(done, capsys):
    model, out = done

    def newline_in_message(rows):
        rows[1][3] = "Zeno behaviour: cycling:\nedge 'a\r\nb' (50x)"
        return rows[:-1]  # and the last point not done yet

    rewrite(out, newline_in_message)
    before = out.read_bytes()
    header, rows = read_rows(out)
    assert len(rows) == 2 and rows[0]["message"] == "Zeno behaviour: cycling:\nedge 'a\r\nb' (50x)"
    code, text, err = sweep(capsys, model, out)
    assert code == 0, err
    assert "3 points (1 run now, 2 already there)" in text
    after = out.read_bytes()
    assert after.startswith(before)  # nothing cut, nothing rewritten
    assert [r["q"] for r in read_rows(out)[1]] == ["10.0", "11.0", "12.0"]
    code, text, _ = sweep(capsys, model, out)
    assert "(0 run now, 3 already there)" in text and out.read_bytes() == after


def test_blank_lines_are_skipped_not_a_cut(done, capsys):
    model, out = done
    lines = out.read_bytes().split(b"\r\n")
    out.write_bytes(b"\r\n".join([lines[0], lines[1], b"", b"", *lines[2:]]) + b"\n")
    before = out.read_bytes()
    assert len(read_rows(out)[1]) == 3
    code, text, _ = sweep(capsys, model, out)
    assert code == 0 and "(0 run now, 3 already there)" in text
    assert out.read_bytes() == before


def test_a_row_cut_short_is_the_only_thing_removed(done, capsys):
    model, out = done
    complete = out.read_bytes()
    lines = complete.split(b"\r\n")
    cut = b"\r\n".join(lines[:3]) + b"\r\n"  # two complete rows
    for tail in (b"12.0,compl", b'12.0,zeno,unfinished,"Zeno behaviour:\r\nedge'):
        out.write_bytes(cut + tail)
        assert len(read_rows(out, repair=False)[1]) == 2
        assert out.read_bytes() == cut + tail  # read, not changed
        code, text, _ = sweep(capsys, model, out)
        assert code == 0 and "(1 run now, 2 already there)" in text
        assert out.read_bytes().startswith(cut) and b"compl12" not in out.read_bytes()
        assert len(read_rows(out)[1]) == 3
        assert out.with_name("r.csv.cut").read_bytes().endswith(tail + b"\n")  # kept
    assert out.with_name("r.csv.cut").read_bytes() == (
        b'12.0,compl\n12.0,zeno,unfinished,"Zeno behaviour:\r\nedge\n'
    )


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda rows: [*rows, ["junk"]], "r.csv: line 5: expected a row of 22 fields"),
        (lambda rows: [*rows[:2], rows[0], *rows[2:]], "r.csv: line 3 repeats the header"),
        (lambda rows: [*rows, ['"10"x', *rows[1][1:]]], "r.csv: line 5: not valid CSV"),
        (
            lambda rows: [rows[0], ["ten", *rows[1][1:]], *rows[2:]],
            "r.csv: line 2: expected numbers in the grid columns, got q = 'ten'",
        ),
    ],
)
def test_junk_in_the_results_is_refused_and_kept(done, capsys, edit, message):
    model, out = done
    rewrite(out, edit)
    if "not valid CSV" in message:  # the csv module would quote it: written by hand
        out.write_bytes(out.read_bytes().replace(b'"""10""x"', b'"10"x'))
    before = out.read_bytes()
    code, text, err = sweep(capsys, model, out)
    assert code == 2 and text == ""
    assert message in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert out.read_bytes() == before


def test_a_binary_results_file_is_refused(done, capsys):
    model, out = done
    out.write_bytes(out.read_bytes() + b"\xff\xfe\x00\r\n")
    code, _, err = sweep(capsys, model, out)
    assert code == 2
    assert f"{out}: not a results file: byte" in err and "is not UTF-8 text" in err


@pytest.mark.parametrize(
    "content, message",
    [
        (b"{ not json", "not valid JSON"),
        (b"\x89PNG\r\n\x1a\n\x00\xff", "not text (byte 0 is not UTF-8)"),
        (b"[1, 2]", "holds a JSON array, not an object"),
        (b'"a sweep"', "holds a JSON string, not an object"),
        (b"[" * 100_000, "nested too deeply to read"),
    ],
)
def test_a_broken_description_is_refused(done, capsys, content, message):
    model, out = done
    description = out.with_name("r.csv.sweep.json")
    description.write_bytes(content)
    before = out.read_bytes()
    code, text, err = sweep(capsys, model, out)
    assert code == 2 and text == "" and "Traceback" not in err
    assert err.startswith(f"hybridrill: error: {description}: {message}")
    assert "remove both files or give another --out" in err
    assert out.read_bytes() == before and description.read_bytes() == content


def test_the_results_are_bound_to_the_model_files_content(done, capsys):
    model, out = done
    description = json.loads(out.with_name("r.csv.sweep.json").read_text())
    assert len(description["model_sha256"]) == 64
    before = out.read_bytes()
    model.write_text(model.read_text().replace("q = 12.0", "q = 13.0"))  # same path, edited
    code, text, err = sweep(capsys, model, out)
    assert code == 2 and text == ""
    assert f"the model file {model} has changed since the sweep in {out} began" in err
    assert out.read_bytes() == before
    # a description written before the hash was kept is refused too
    del description["model_sha256"]
    out.with_name("r.csv.sweep.json").write_text(json.dumps(description))
    code, _, err = sweep(capsys, model, out)
    assert code == 2 and "may have changed (the description has no model_sha256)" in err


def test_a_second_sweep_on_the_same_out_is_refused(done, capsys):
    model, out = done
    lines = out.read_bytes().split(b"\r\n")
    out.write_bytes(b"\r\n".join(lines[:3]) + b"\r\n12.0,compl")  # a point left, a row cut
    before = out.read_bytes()
    with open(f"{out}.lock", "a") as held:  # as another sweep holds it
        fcntl.flock(held.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        code, text, err = sweep(capsys, model, out)
        assert code == 2 and text == ""
        assert err.startswith(f"hybridrill: error: another sweep is writing {out} (it holds ")
        assert len(err.strip().splitlines()) == 1
        with pytest.raises(ModelError, match="another sweep is writing"):
            Sweep(str(model), [parse_grid("q=10:12:3")], str(out), t_end=2.0).run()
        assert len(read_rows(out)[1]) == 2  # repair=True: but the writer holds the lock
        assert out.read_bytes() == before
    code, text, _ = sweep(capsys, model, out)  # the lock released: the sweep resumes
    assert code == 0 and "(1 run now, 2 already there)" in text
    assert len(read_rows(out)[1]) == 3
