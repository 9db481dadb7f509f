"""The test suite's own contract (issue 18): tools come from conftest.require_tool, which
skips outside CI and fails inside it; .ci/run installs every tool and runs the README's
test command; no test depends on PATH for dyngen itself; the wheel holds every module and
template."""

from __future__ import annotations

import ast
import re
import shlex
from pathlib import Path

import conftest
import pytest
from conftest import ROOT, TOOL_PACKAGES, require_module, require_tool

CI_RUN = ROOT / ".ci" / "run"
TESTS = sorted((ROOT / "tests").glob("*.py"))


def ci_packages() -> set[str]:
    """The Debian packages in .ci/run's ``packages=( … )`` list (comments left out)."""
    text = CI_RUN.read_text()
    body = re.search(r"^packages=\((.*?)^\)", text, re.S | re.M)
    assert body, ".ci/run has no packages=( ... ) list"
    return {
        word for line in body.group(1).splitlines() for word in shlex.split(line, comments=True)
    }


def test_ci_installs_every_tool_the_tests_use():
    assert set(TOOL_PACKAGES.values()) <= ci_packages()
    # clang's sanitizer runtimes and the cross compiler's C library are only Recommends
    assert {"libclang-rt-14-dev", "libnewlib-arm-none-eabi", "libc6-dev"} <= ci_packages()
    assert "--no-install-recommends" in CI_RUN.read_text()


def test_ci_runs_mypy_then_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    (line,) = [x for x in readme.splitlines() if x.startswith("pip install '.[test]'")]
    command = line.split("&&")[1].split("#")[0].strip()
    assert command == "python3 -m pytest -q"
    steps = [x.strip() for x in CI_RUN.read_text().splitlines() if x.startswith("python3 -m")]
    assert steps[-2:] == ["python3 -m mypy src", command]


@pytest.mark.parametrize("in_ci", [False, True])
def test_a_missing_tool_skips_outside_ci_and_fails_inside(monkeypatch, in_ci):
    monkeypatch.setattr(conftest, "IN_CI", in_ci)
    expected = pytest.fail.Exception if in_ci else pytest.skip.Exception
    with pytest.raises(expected, match="install the Debian package dyngen-test-package"):
        require_tool("dyngen-no-such-program", package="dyngen-test-package")
    with pytest.raises(expected, match="pip install dyngen-test-package"):
        require_module("dyngen_no_such_module", package="dyngen-test-package")


def test_a_present_tool_is_found():
    assert Path(require_tool("gcc")).is_file()


def called_names(path: Path) -> set[str]:
    """Dotted names of every function called in a module (``shutil.which``, ``pytest.skip``)."""

    def dotted(node: ast.expr) -> str:
        if isinstance(node, ast.Attribute):
            return f"{dotted(node.value)}.{node.attr}"
        return node.id if isinstance(node, ast.Name) else "?"

    tree = ast.parse(path.read_text())
    return {dotted(n.func) for n in ast.walk(tree) if isinstance(n, ast.Call)}


@pytest.mark.parametrize(
    "path", [p for p in TESTS if p.name != "conftest.py"], ids=lambda p: p.stem
)
def test_tools_are_looked_up_only_through_conftest(path):
    """No test finds a program on PATH or skips for a missing one by itself: CI would skip
    silently instead of failing, and a program found on the user's PATH (dyngen in an
    activated venv) is not the one under test."""
    found = called_names(path) & {
        "shutil.which",
        "which",
        "pytest.importorskip",
        "importorskip",
        "pytest.skip",
        "pytest.mark.skipif",
        "find_compiler",
    }
    assert not found, f"{path.name} calls {sorted(found)}: use conftest.require_tool/require_module"


def test_the_wheel_holds_every_module_and_template(monkeypatch):
    """What setuptools' build_py puts in the wheel, from pyproject.toml: every module under
    src/dyngen (a new subpackage must be listed) and every template (found by glob)."""
    require_module("setuptools")
    import warnings

    from setuptools.dist import Distribution

    monkeypatch.chdir(ROOT)
    dist = Distribution()
    dist.script_name = "setup.py"  # build_py resolves paths against it
    with warnings.catch_warnings():
        # "[tool.setuptools] is still beta"; "installing dyngen.templates.c as data is
        # deprecated" (template folders are data, not Python packages)
        warnings.simplefilter("ignore")
        dist.parse_config_files()
        build_py = dist.get_command_obj("build_py")
        build_py.ensure_finalized()
        modules = {Path(m[-1]).as_posix() for m in build_py.find_all_modules()}
        data = {
            (Path(src) / name).as_posix()
            for _, src, _, names in build_py.data_files
            for name in names
        }

    def source_files(folder: str, pattern: str) -> set[str]:
        return {
            p.relative_to(ROOT).as_posix()
            for p in (ROOT / folder).rglob(pattern)
            if p.is_file() and "__pycache__" not in p.parts
        }

    assert source_files("src/dyngen", "*.py") <= modules
    templates = source_files("templates", "*") - source_files("templates", "*.py")
    assert templates and templates <= data, sorted(templates - data)


def test_every_listed_slow_test_exists():
    """tests/slow_tests.txt names test functions that are there: a renamed test would drop
    out of the list silently and back into the edit loop."""
    ids = conftest.slow_test_ids()
    assert ids, "tests/slow_tests.txt lists no test"
    functions: dict[str, set[str]] = {}  # test file -> its top-level function names
    missing = []
    for node in sorted(ids):
        path, _, name = node.partition("::")
        if path not in functions:
            file = ROOT / path
            tree = ast.parse(file.read_text(encoding="utf-8")) if file.is_file() else None
            functions[path] = (
                {n.name for n in tree.body if isinstance(n, ast.FunctionDef)} if tree else set()
            )
        function, bracket, parameters = name.partition("[")
        if function not in functions[path] or (bracket and not parameters.endswith("]")):
            missing.append(node)
    assert missing == [], f"tests/slow_tests.txt names tests that do not exist: {missing}"
