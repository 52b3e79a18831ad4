"""Proof that the property tests bite: deliberate faults, one at a time, each caught.

For each fault below the script copies the package (``hybridrill/``) and the property test
files into a temporary directory, edits the source text of the copy (each edit must match
exactly once, so a fault that no longer applies is reported, not skipped), and runs pytest on
``tests/test_properties_friction.py`` and then, if that one passes,
``tests/test_properties_hybrid.py`` (both with ``--both``) against the copy (``PYTHONPATH``
puts it first; the script checks that the copy is what gets imported), with the ``ci``
hypothesis profile, without shrinking and with a fixed seed, ``-x``. A fault of the event rules
(:mod:`hybridrill.engine.rules`, :mod:`hybridrill.guards`), which both backends run, is checked
on both backends, and must be caught on each; the others on the default, compiled one. The copy
has a cache of its own: the faulty engine, or the faulty kernels, are compiled for it and
thrown away with it. The unmodified copy must pass first. It prints the table

    fault | tests that failed | caught?

and exits with 1 if a fault is not caught (2 if the unmodified code fails). Run it from
anywhere::

    python tests/mutation_check.py            # all faults, two at a time
    python tests/mutation_check.py --both     # both test files for every fault (slower)
    python tests/mutation_check.py --list     # the faults
    python tests/mutation_check.py --only 1 4 --workers 1
"""

from __future__ import annotations

import argparse
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

ROOT = pathlib.Path(__file__).resolve().parent.parent
TEST_FILES = ("tests/test_properties_friction.py", "tests/test_properties_hybrid.py")
FRICTION = "hybridrill/modes/friction.py"

MUTATION_PROFILE = """

# -- added by tests/mutation_check.py: the ci profile, without shrinking, reproducible --------
from hypothesis import Phase as _Phase

settings.register_profile(
    "mutation",
    parent=settings.get_profile("ci"),
    phases=[_Phase.explicit, _Phase.reuse, _Phase.generate],
    database=None,
    derandomize=True,
    print_blob=False,
)
settings.load_profile("mutation")
"""


BOTH = ("compiled", "scipy")
"""The backends a fault of the event rules is checked on: the rules are one compiled
implementation that both run (:mod:`hybridrill.engine.rules`), so both must catch it."""


@dataclass(frozen=True)
class Fault:
    """One deliberate fault: replace ``old`` by ``new`` in ``path`` (each exactly once); the
    property tests run on each of ``backends``."""

    name: str
    edits: tuple[tuple[str, str, str], ...]  # (path, old, new)
    backends: tuple[str, ...] = ("compiled",)

    @property
    def engine(self) -> bool:
        """Whether the fault is in the compiled engine (which is then compiled for it)."""
        return any(
            path.startswith(("hybridrill/engine/", "hybridrill/guards/")) for path, *_ in self.edits
        )


FAULTS = (
    Fault(
        "flip the sign of the slip friction",
        ((FRICTION, '"slip": slip},', '"slip": -slip},'),),
    ),
    Fault(
        "swap mu_cb and mu_sb (Stribeck law)",
        (
            (
                FRICTION,
                'mu = p["mu_cb"] + (p["mu_sb"] - p["mu_cb"]) * sp.exp(',
                'mu = p["mu_sb"] + (p["mu_cb"] - p["mu_sb"]) * sp.exp(',
            ),
            (FRICTION, 'return p["Rb"] * wob * p["mu_sb"]', 'return p["Rb"] * wob * p["mu_cb"]'),
        ),
    ),
    Fault(
        "drop the Dv band",
        (
            (
                FRICTION,
                "    moving = sp.Abs(speed) - band\n",
                "    band = sp.Integer(0)\n    moving = sp.Abs(speed) - band\n",
            ),
        ),
    ),
    Fault(
        "let a reset skip the target's condition (slip->stick)",
        (
            (
                FRICTION,
                '"stick",\n                moving,\n                "falling",\n'
                "                reset=at_rest,\n"
                "                condition=sp.Abs(applied) <= static,\n",
                '"stick",\n                moving,\n                "falling",\n'
                "                reset=at_rest,\n",
            ),
        ),
    ),
    Fault(
        "drop a guard direction (stick->transition: either)",
        (
            (
                FRICTION,
                'Edge("stick", "transition", excess, "rising")',
                'Edge("stick", "transition", excess, "either")',
            ),
        ),
    ),
    Fault(
        "transition friction follows the speed, not Te",
        (
            (
                FRICTION,
                '"transition": static * sp.sign(applied)',
                '"transition": static * sp.sign(speed)',
            ),
        ),
    ),
    Fault(
        "Stribeck friction grows with the speed (exponent sign)",
        ((FRICTION, 'sp.exp(-p["gamma_b"]', 'sp.exp(p["gamma_b"]'),),
    ),
    Fault(
        "the event rules forget resets",
        (
            (
                "hybridrill/engine/rules.py",
                "        if dedge[inst[i, I_DEF], m[i], j, E_RESET]:\n",
                "        if False:\n",
            ),
        ),
        BOTH,
    ),
    Fault(
        "the event rules never take an edge at entry",
        (
            (
                "hybridrill/guards/events.py",
                "    return (direction > 0 and value > delta) or "
                "(direction < 0 and value < -delta)",
                "    return False",
            ),
        ),
        BOTH,
    ),
)


def make_copy(fault: Fault | None) -> pathlib.Path:
    """A temporary copy of the package and the property tests, with ``fault`` applied."""
    where = pathlib.Path(tempfile.mkdtemp(prefix="hybridrill-mutant-"))
    shutil.copytree(
        ROOT / "hybridrill", where / "hybridrill", ignore=shutil.ignore_patterns("__pycache__")
    )
    (where / "tests").mkdir()
    for name in ("conftest.py", *(pathlib.Path(f).name for f in TEST_FILES)):
        shutil.copy2(ROOT / "tests" / name, where / "tests" / name)
    (where / "docs").mkdir()  # the friction tests run the example of docs/testing.md
    shutil.copy2(ROOT / "docs" / "testing.md", where / "docs" / "testing.md")
    with open(where / "tests" / "conftest.py", "a") as handle:
        handle.write(MUTATION_PROFILE)
    (where / "pytest.ini").write_text("[pytest]\naddopts =\n")
    for path, old, new in fault.edits if fault else ():
        target = where / path
        text = target.read_text()
        count = text.count(old)
        if count != 1:
            raise SystemExit(f"fault {fault.name!r}: {old!r} occurs {count} times in {path}")
        target.write_text(text.replace(old, new))
    return where


def user_cache() -> pathlib.Path:
    """The cache of compiled code the tests use (``$HYBRIDRILL_CACHE``)."""
    base = os.environ.get("HYBRIDRILL_CACHE")
    return pathlib.Path(base) if base else pathlib.Path.home() / ".cache" / "hybridrill"


def make_cache(copy: pathlib.Path, fault: Fault | None) -> pathlib.Path:
    """A cache for the copy: the user's compiled engine unless the fault is in it, the user's
    kernels only if the fault is in the engine (so that no faulty code is kept for later)."""
    cache = copy / "cache"
    cache.mkdir()
    for part, shared in (
        ("engine", fault is None or not fault.engine),
        ("kernels", fault is None or fault.engine),
    ):
        if shared:
            (user_cache() / part).mkdir(parents=True, exist_ok=True)
            (cache / part).symlink_to(user_cache() / part)
    return cache


def environment(copy: pathlib.Path, backend: str = "compiled") -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(copy), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    env["HYPOTHESIS_PROFILE"] = "ci"
    env["HYBRIDRILL_CACHE"] = str(copy / "cache")
    env["HYBRIDRILL_BACKEND"] = backend
    env["HYBRIDRILL_QUIET"] = "1"
    return env


def check_import(copy: pathlib.Path) -> None:
    done = subprocess.run(
        [sys.executable, "-c", "import hybridrill; print(hybridrill.__file__)"],
        capture_output=True,
        text=True,
        env=environment(copy),
        cwd=copy,
    )
    imported = done.stdout.strip()
    if not imported.startswith(str(copy)):
        raise SystemExit(f"the copy is not what gets imported: {imported or done.stderr}")


def run_tests(copy: pathlib.Path, test_file: str, backend: str) -> tuple[int, list[str], str]:
    """pytest on one test file of the copy, on ``backend``: exit code, failed test names,
    output."""
    command = [
        sys.executable,
        "-m",
        "pytest",
        "-x",
        "-q",
        "-rfE",
        "-p",
        "no:cacheprovider",
        "-m",
        "not xfail",
        "--rootdir",
        str(copy),
        test_file,
    ]
    done = subprocess.run(
        command,
        capture_output=True,
        text=True,
        env=environment(copy, backend),
        cwd=copy,
        timeout=900,
    )
    failed = re.findall(r"^(?:FAILED|ERROR) \S+::(\S+)", done.stdout, flags=re.M)
    return done.returncode, failed, done.stdout + done.stderr


def check(fault: Fault | None, both: bool = False):
    """Run the property test files on a copy with ``fault``, on each of its backends: both
    files at once (for the unmodified code, or with ``both``), else one after the other until
    one fails. Returns ``(fault, results, output)``, ``results`` rows ``(backend, file, exit
    code, failed tests)``."""
    copy = make_copy(fault)
    results, outputs = [], []
    try:
        make_cache(copy, fault)
        check_import(copy)
        for backend in fault.backends if fault else ("compiled",):
            if fault is None or both:
                with ThreadPoolExecutor(max_workers=len(TEST_FILES)) as pool:
                    n = len(TEST_FILES)
                    runs = list(pool.map(run_tests, [copy] * n, TEST_FILES, [backend] * n))
                files = list(TEST_FILES)
            else:
                runs, files = [], []
                for test_file in TEST_FILES:
                    runs.append(run_tests(copy, test_file, backend))
                    files.append(test_file)
                    if runs[-1][0] != 0:
                        break
            results += [(backend, f, code, failed) for f, (code, failed, _) in zip(files, runs)]
            outputs += [out for _, _, out in runs]
    finally:
        shutil.rmtree(copy, ignore_errors=True)
    return fault, results, "\n".join(outputs)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--list", action="store_true", help="list the faults and exit")
    parser.add_argument("--only", type=int, nargs="+", help="run only these faults (1-based)")
    parser.add_argument("--workers", type=int, default=2, help="faults checked at once")
    parser.add_argument(
        "--both",
        action="store_true",
        help="run both test files for every fault (default: stop at the first that fails)",
    )
    args = parser.parse_args(argv)
    if args.list:
        for i, fault in enumerate(FAULTS, 1):
            print(f"{i}. {fault.name}")
        return 0
    faults = [FAULTS[i - 1] for i in args.only] if args.only else list(FAULTS)
    start = time.perf_counter()
    _, baseline, output = check(None)
    if any(code != 0 for _, _, code, _ in baseline):
        print(output)
        print("mutation check: the unmodified code fails the property tests; nothing to compare")
        return 2
    print(f"unmodified code: both property test files pass ({time.perf_counter() - start:.0f} s)")
    rows = []
    with ThreadPoolExecutor(max_workers=max(args.workers, 1)) as pool:
        for fault, results, output in pool.map(lambda f: check(f, args.both), faults):
            failed = [
                f"{b}: {pathlib.Path(f).stem}::{name}"
                for b, f, _, names in results
                for name in names
            ]
            crashed = [
                f for _, f, code, names in results if code not in (0, 1) or (code and not names)
            ]
            if crashed:
                print(output)
            caught = all(
                any(names for b, _, _, names in results if b == backend)
                for backend in fault.backends
            )
            rows.append((fault.name, failed, caught))
            print(f"  checked: {fault.name}: {'caught' if caught else 'NOT CAUGHT'}", flush=True)
    print()
    print("| fault | tests that failed | caught? |")
    print("|---|---|---|")
    for name, failed, caught in rows:
        print(f"| {name} | {'<br>'.join(failed) or '-'} | {'yes' if caught else 'NO'} |")
    missed = [name for name, _, caught in rows if not caught]
    print()
    print(
        f"{len(rows) - len(missed)} of {len(rows)} faults caught in "
        f"{time.perf_counter() - start:.0f} s"
    )
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
