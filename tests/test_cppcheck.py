"""A second opinion on the generated C: cppcheck --enable=all and its MISRA C:2012 addon.

cppcheck finds nothing but unusedFunction (a library's functions are called by its user), for
every bundled robot (double; float for two of them). The MISRA addon finds none of the rules
the printer and templates are written to keep (12.1 explicit precedence, 10.x essential types,
12.3 no comma operator, 2.5 no unused macro, 18.4 no pointer arithmetic); the deviations that
remain are listed in README.md with their reasons and are the only ones allowed here.
cppcheck analyses the default preprocessor configuration only (--max-configs=1: a*b + c for
the FMA macro, no __FAST_MATH__); the Panda still takes minutes on a loaded machine.
"""

from __future__ import annotations

import re
import subprocess

import pytest
from conftest import ROBOTS, require_tool, run_generate

from dyngen.load import load_robot

# rule -> why it remains (README.md, "MISRA C:2012")
MISRA_DEVIATIONS = {
    "19.2": "the union that reads a float's bits (sincos quadrant and range tests)",
    "8.14": "restrict on the sincos helper's arrays, which lets compilers vectorise its loop",
}


def cppcheck(*args: str, cwd) -> str:
    program = require_tool("cppcheck")
    proc = subprocess.run(
        [program, "--std=c99", "--quiet", "--max-configs=1", *args],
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


@pytest.mark.parametrize("robot, precision", CASES, ids=[f"{p.stem}-{x}" for p, x in CASES])
def test_cppcheck_all_checks_clean(robot, precision, tmp_path):
    run_generate(robot, tmp_path, "--target", "c", "--precision", precision)
    name = load_robot(robot).robot.name
    report = cppcheck(
        "--enable=all",
        "--suppress=missingIncludeSystem",
        "--suppress=toomanyconfigs",
        f"{name}_dynamics.c",
        cwd=tmp_path,
    )
    found = findings(report)
    assert found and set(found) == {"unusedFunction"}, report  # found: cppcheck did run


@pytest.mark.parametrize(
    "robot, precision, trig",
    [
        ("puma560", "double", "inline"),
        ("stanford", "float", "inline"),
        ("planar2r", "float", "nolibm"),
        ("planar2r", "double", "nolibm"),
        ("scara", "double", "libm"),
    ],
)
def test_misra_only_the_listed_deviations(robot, precision, trig, tmp_path):
    path = next(p for p in ROBOTS if p.stem == robot)
    run_generate(path, tmp_path, "--target", "c", "--precision", precision, "--trig", trig)
    report = cppcheck("--addon=misra", f"{robot}_dynamics.c", cwd=tmp_path)
    rules = {f.removeprefix("misra-c2012-") for f in findings(report) if f.startswith("misra")}
    assert rules <= set(MISRA_DEVIATIONS), report
    if trig != "libm":
        assert rules == set(MISRA_DEVIATIONS), report  # the addon ran and sees the union
