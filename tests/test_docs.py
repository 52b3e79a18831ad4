"""The README, the docs and CI stay true to the code."""

import pathlib
import re
import subprocess
import sys

import pytest
from conftest import EXAMPLES, ROOT

from hybridrill.components import TYPES
from hybridrill.paper import CASES, run_case

README = (ROOT / "README.md").read_text()
CI = (ROOT / ".ci" / "run").read_text()
TEST_COMMAND = 'pip install ".[test]" && python -m pytest -q'
MAIN_COMMAND = "pip install . && hybridrill reproduce --out figures"


def test_the_two_commands_are_on_the_first_screen():
    first_screen = "\n".join(README.splitlines()[:24])
    assert MAIN_COMMAND in first_screen
    assert TEST_COMMAND in first_screen


def test_ci_runs_the_readme_test_command():
    assert TEST_COMMAND in CI


def python_blocks(text):
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


def test_readme_python_example_runs():
    (block,) = python_blocks(README)
    assert len(block.strip().splitlines()) == 5
    done = subprocess.run(
        [sys.executable, "-c", block], capture_output=True, text=True, cwd=ROOT, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert "fall->fall" in done.stdout


def test_files_named_in_the_readme_exist():
    for path in re.findall(r"\]\(((?:examples|docs)/[^)]+)\)", README):
        assert (ROOT / path).exists(), path
    for command in re.findall(r"hybridrill run (examples/\S+)", README):
        assert (ROOT / command).exists(), command


@pytest.mark.parametrize("case", [c for c in CASES if c.stick_slip], ids=lambda c: c.name)
def test_readme_table_is_what_the_code_measures(case):
    metrics = run_case(case).metrics
    row = next(line for line in README.splitlines() if line.startswith(f"| Fig. {case.name}"))
    assert f"| {metrics['stick_fraction']:.3f} |" in row
    assert f"| {metrics['period']:.3f} |" in row
    assert f"| {metrics['bit_speed_max']:.2f} |" in row


def test_every_component_type_is_documented():
    components = (ROOT / "docs" / "components.md").read_text()
    for name in TYPES:
        assert f"`{name}`" in components, name


def test_example_files_check(capsys):
    from hybridrill.cli import main

    for path in sorted(pathlib.Path(EXAMPLES).glob("*.toml")):
        assert main(["check", str(path)]) == 0, path
    capsys.readouterr()
