"""A second opinion on the generated C: cppcheck --enable=all and its MISRA C:2012 addon.

cppcheck finds nothing but unusedFunction (a library's functions are called by its user), for
every bundled robot (double; float for two of them). The MISRA addon finds none of the rules
the printer and templates are written to keep (12.1 explicit precedence, 10.x essential types,
12.3 no comma operator, 2.5 no unused macro, 18.4 no pointer arithmetic); the deviations that
remain are listed in README.md with their reasons and are the only ones allowed here.
cppcheck analyses the default preprocessor configuration only (--max-configs=1: a*b + c for
the FMA macro, no __FAST_MATH__). Its time is nearly all ValueFlow (98 % for the PUMA, whose
straight-line functions have hundreds of temporaries), which no option of cppcheck 2.10
shortens without dropping analysis; so each test case keeps a cppcheck build folder in
pytest's cache (.pytest_cache), from which cppcheck replays a file's findings when the file's
hash (its content, cppcheck's version and options) is unchanged, and the one file both tests
read (the PUMA in double) is analysed once, with --enable=all and the MISRA addon together.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest
from conftest import ROBOTS, require_tool, run_generate, slow_unless_fast

from dyngen.load import load_robot

# rule -> why it remains (README.md, "MISRA C:2012")
MISRA_DEVIATIONS = {
    "19.2": "the union that reads a float's bits (sincos quadrant and range tests)",
    "8.14": "restrict on the sincos helper's arrays, which lets compilers vectorise its loop",
}


@pytest.fixture
def build_dir(request, tmp_path) -> Path:
    """cppcheck's build folder for this test case: in pytest's cache, so that a rerun on an
    unchanged file replays its findings (cppcheck compares the file's hash); one folder per
    case, as the same file name (puma560_dynamics.c) has other content in float."""
    cache = getattr(request.config, "cache", None)
    if cache is None:  # -p no:cacheprovider
        folder = tmp_path / "cppcheck-build"
        folder.mkdir()
        return folder
    return Path(cache.mkdir("cppcheck-" + re.sub(r"[^\w-]", "_", request.node.name)))


def cppcheck(*args: str, cwd, build: Path) -> str:
    program = require_tool("cppcheck")
    proc = subprocess.run(
        [
            program,
            "--std=c99",
            "--quiet",
            "--max-configs=1",
            f"--cppcheck-build-dir={build}",
            *args,
        ],
        capture_output=True,
        text=True,
        cwd=cwd,
    )
    assert proc.returncode == 0, proc.stderr
    return proc.stderr


def findings(report: str) -> list[str]:
    return re.findall(r"\[([\w.-]+)\]$", report, flags=re.MULTILINE)


# every robot in double; float (the same statements with f-suffixed literals and float calls)
# for two of them, which keeps the test at a few minutes (the Panda takes the longest)
CASES = [(p, "double") for p in ROBOTS] + [
    (p, "float") for p in ROBOTS if p.stem in ("puma560", "cylindrical3")
]


# the MISRA test's case that is also here: the addon rides on this --enable=all run (one
# ValueFlow pass over the PUMA instead of two)
MISRA_WITH_ALL_CHECKS = {("puma560", "double")}


def assert_misra(report: str, trig: str) -> None:
    """Only the listed deviations; all of them where the sincos helper (the union) is there."""
    rules = {f.removeprefix("misra-c2012-") for f in findings(report) if f.startswith("misra")}
    assert rules <= set(MISRA_DEVIATIONS), report
    if trig != "libm":
        assert rules == set(MISRA_DEVIATIONS), report  # the addon ran and sees the union


@pytest.mark.parametrize(
    "robot, precision",
    # cppcheck's ValueFlow takes minutes on the large files (cold): the edit loop keeps the
    # fast robots, CI runs every case
    [pytest.param(p, x, id=f"{p.stem}-{x}", marks=slow_unless_fast(p.stem)) for p, x in CASES],
)
def test_cppcheck_all_checks_clean(robot, precision, tmp_path, build_dir):
    run_generate(robot, tmp_path, "--target", "c", "--precision", precision)
    name = load_robot(robot).robot.name
    misra = (robot.stem, precision) in MISRA_WITH_ALL_CHECKS
    report = cppcheck(
        "--enable=all",
        "--suppress=missingIncludeSystem",
        "--suppress=toomanyconfigs",
        "--suppress=unmatchedSuppression",  # a replay from the build folder matches none
        *(["--addon=misra"] if misra else []),
        f"{name}_dynamics.c",
        cwd=tmp_path,
        build=build_dir,
    )
    found = [f for f in findings(report) if not f.startswith("misra")]
    assert found and set(found) == {"unusedFunction"}, report  # found: cppcheck did run
    if misra:
        assert_misra(report, "inline")


@pytest.mark.parametrize(
    "robot, precision, trig",
    [
        # and the PUMA in double, inline: in test_cppcheck_all_checks_clean
        pytest.param("stanford", "float", "inline", marks=slow_unless_fast("stanford")),
        ("planar2r", "float", "nolibm"),
        ("planar2r", "double", "nolibm"),
        pytest.param("scara", "double", "libm", marks=slow_unless_fast("scara")),
    ],
)
def test_misra_only_the_listed_deviations(robot, precision, trig, tmp_path, build_dir):
    path = next(p for p in ROBOTS if p.stem == robot)
    run_generate(path, tmp_path, "--target", "c", "--precision", precision, "--trig", trig)
    report = cppcheck("--addon=misra", f"{robot}_dynamics.c", cwd=tmp_path, build=build_dir)
    assert_misra(report, trig)
