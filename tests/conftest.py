"""Shared test helpers: run the real pipeline, compile its C, load its NumPy module.

Tools. Every test that runs a program besides the Python running pytest gets it from
``require_tool`` (and an optional pip package from ``require_module``): outside CI a missing
one skips the test with a reason naming the Debian (or pip) package that provides it;
inside CI (``CI=true``, as ``.ci/run`` sets) it fails the test, since CI installs them all.
Nothing else is looked up on PATH: dyngen itself runs as ``sys.executable -m dyngen``.

Tiers. Compiler-heavy tests are marked ``slow``; ``python -m pytest -m "not slow"`` is the
edit loop (it still generates, compiles and checks the robots in ``FAST_ROBOTS`` end to
end), ``python -m pytest`` the full suite that CI runs.  The bundled robots are generated
and compiled at most once per session (the ``bundled`` fixture), whichever modules use them.
Tests measured slow in the quick tier are listed in ``tests/slow_tests.txt`` and marked slow
at collection (:func:`pytest_collection_modifyitems`), so the edit loop stays near a minute.
"""

from __future__ import annotations

import functools
import importlib
import importlib.util
import itertools
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from types import ModuleType
from typing import NoReturn

import numpy as np
import pytest

from dyngen import check
from dyngen.check import STRICT_C_FLAGS, CDynamics  # noqa: F401  (re-exported for the tests)

ROOT = Path(__file__).resolve().parent.parent
ROBOTS = sorted((ROOT / "robots").glob("*.yaml"))
IN_CI = os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no")

sys.path.insert(0, str(Path(__file__).resolve().parent))

# The program each test may run → the Debian 12 package that provides it. .ci/run installs
# every one of these (tests/test_ci.py checks that it names them all).
TOOL_PACKAGES = {
    "gcc": "gcc",
    "g++": "g++",
    "clang": "clang",
    "make": "make",
    "cmake": "cmake",
    "arm-none-eabi-gcc": "gcc-arm-none-eabi",
    "qemu-system-arm": "qemu-system-arm",
    "cppcheck": "cppcheck",
    "objdump": "binutils",
}

# Generated, compiled and compared in the quick tier; the other bundled robots only in the
# full suite. planar2r has a textbook closed form, cylindrical3 a prismatic joint.
FAST_ROBOTS = ("planar2r", "cylindrical3")


def missing(what: str) -> NoReturn:
    """A required tool or package is absent: skip outside CI, fail inside it."""
    if IN_CI:
        pytest.fail(f"{what} (CI=true: .ci/run installs it, so this is a failure)", pytrace=False)
    pytest.skip(what, allow_module_level=True)  # also from a module's top level


def require_tool(program: str, package: str | None = None) -> str:
    """The path of ``program``; a missing one skips (outside CI) or fails (inside CI) the test,
    naming the Debian package that provides it (``TOOL_PACKAGES`` unless ``package`` is given)."""
    package = package or TOOL_PACKAGES[program]
    path = shutil.which(program)
    if path is None:
        missing(f"{program} not found: install the Debian package {package}")
    return path


def require_module(name: str, package: str | None = None) -> ModuleType:
    """Import an optional pip package, or skip (outside CI) / fail (inside CI) naming it."""
    try:
        return importlib.import_module(name)
    except ImportError:
        missing(f"Python package {name} not importable: pip install {package or name}")


@functools.cache
def _sanitizer_link_error(compiler: str) -> str | None:
    """Why ``compiler -fsanitize=address,undefined`` cannot link a program (None: it can).
    clang's runtimes are a separate Debian package that clang only recommends."""
    with tempfile.TemporaryDirectory() as folder:
        source = Path(folder) / "probe.c"
        source.write_text("int main(void) { return 0; }\n")
        proc = subprocess.run(
            [
                compiler,
                "-fsanitize=address,undefined",
                str(source),
                "-o",
                str(source.with_suffix("")),
            ],
            capture_output=True,
            text=True,
        )
    return None if proc.returncode == 0 else proc.stderr.strip().splitlines()[-1]


def require_sanitizers(compiler: str) -> str:
    """``require_tool(compiler)``, and its AddressSanitizer and UBSan runtimes."""
    path = require_tool(compiler)
    error = _sanitizer_link_error(path)
    if error is not None:
        if compiler == "clang":
            version = subprocess.run([path, "-dumpversion"], capture_output=True, text=True)
            package = f"libclang-rt-{version.stdout.split('.')[0]}-dev"
        else:
            package = "libgcc-12-dev (libasan8, libubsan1)"
        missing(f"{compiler} cannot link sanitized programs ({error}): install {package}")
    return path


def compilers() -> list[str]:
    """The host C compilers every C test runs with; a test gets each through require_tool."""
    return ["gcc", "clang"]


def slow_unless_fast(name: str) -> tuple[pytest.MarkDecorator, ...]:
    return () if name in FAST_ROBOTS else (pytest.mark.slow,)


def robot_params() -> list:
    """The bundled robots' paths as parameters: the ones outside FAST_ROBOTS marked slow."""
    return [pytest.param(p, id=p.stem, marks=slow_unless_fast(p.stem)) for p in ROBOTS]


def robot_names() -> list:
    """The bundled robots' names as parameters, marked like ``robot_params``."""
    return [pytest.param(p.stem, id=p.stem, marks=slow_unless_fast(p.stem)) for p in ROBOTS]


def require_tools(missing: list[str]) -> None:
    """Skip when optional tools are missing (the reason names their packages); in CI, fail."""
    if missing:
        if IN_CI:
            raise RuntimeError(f"required in CI (.ci/run installs them): {', '.join(missing)}")
        pytest.skip(f"not installed: {', '.join(missing)}")


def run_generate(robot: Path | str, out: Path, *args: str) -> Path:
    """Run ``dyngen generate`` through its Click entry point; returns the output folder."""
    from click.testing import CliRunner

    from dyngen.cli import main

    result = CliRunner().invoke(main, ["generate", str(robot), "-o", str(out), "--quiet", *args])
    assert result.exit_code == 0, result.output
    return out


def compile_shared(source: Path, compiler: str = "gcc", extra: tuple[str, ...] = ()) -> Path:
    """Compile with the strict warning flags (any warning fails) into a uniquely named library."""
    return check.compile_shared(
        source,
        require_tool(compiler),
        extra,
        source.with_suffix(f".{compiler}{abs(hash(extra))}.so"),
    )


def load_module(path: Path):
    spec = importlib.util.spec_from_file_location(path.stem + f"_{abs(hash(str(path)))}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def build(robot: Path | str, out: Path, compiler: str = "gcc", *args: str):
    """Generate both targets for ``robot`` into ``out``; return (CDynamics, numpy module)."""
    from dyngen.load import load_robot

    run_generate(robot, out, *args)
    loaded = load_robot(robot).robot
    prefix = loaded.name
    for a, b in itertools.pairwise(args):
        if a == "--prefix":
            prefix = b
    lib = compile_shared(out / f"{prefix}_dynamics.c", compiler)
    return CDynamics(lib, prefix, loaded.dof), load_module(out / f"{prefix}_dynamics.py")


class Bundled:
    """The bundled robots generated (both targets, default options) and compiled with gcc, each
    on first use and then kept for the session: ``bundled("puma560")`` → (CDynamics, module).
    Tests only read them (and write nothing into ``bundled.folder(name)``)."""

    def __init__(self, factory: pytest.TempPathFactory) -> None:
        self._factory = factory
        self._built: dict[str, tuple[CDynamics, ModuleType]] = {}
        self._folders: dict[str, Path] = {}

    def folder(self, name: str) -> Path:
        """The folder holding ``name``'s generated files."""
        self(name)
        return self._folders[name]

    def __call__(self, name: str) -> tuple[CDynamics, ModuleType]:
        if name not in self._built:
            folder = self._factory.mktemp(f"bundled-{name}")
            self._built[name] = build(ROOT / "robots" / f"{name}.yaml", folder)
            self._folders[name] = folder
        return self._built[name]


@pytest.fixture(scope="session")
def bundled(tmp_path_factory) -> Bundled:
    return Bundled(tmp_path_factory)


def assert_close(actual, expected, rtol: float, what: str = "") -> None:
    """max |a − e| ≤ rtol · max(1, max |e|): relative to the quantity's scale."""
    actual, expected = np.asarray(actual), np.asarray(expected)
    scale = max(1.0, float(np.max(np.abs(expected))))
    err = float(np.max(np.abs(actual - expected)))
    assert err <= rtol * scale, (
        f"{what}: error {err:.3e} > {rtol:.1e} x scale {scale:.3g}\n{actual}\n{expected}"
    )


def random_state(rng: np.random.Generator, dof: int):
    return rng.uniform(-np.pi, np.pi, dof), rng.uniform(-2, 2, dof), rng.uniform(-3, 3, dof)


@pytest.fixture(params=robot_params())
def robot_path(request) -> Path:
    return request.param


def reference_standard_parameters(reference) -> np.ndarray:
    """π from the definitions: per link [m, m c, I_O (xx, xy, xz, yy, yz, zz)], then per joint
    [k_r² I_m, F_v, F_c⁺, F_c⁻]; I_O = I_C + m(‖c‖² 1 − c cᵀ)."""
    links, joints = [], []
    for link in reference.links:
        m, c, i_c = link.mass, np.asarray(link.com), np.asarray(link.inertia)
        i_o = i_c + m * (c @ c * np.eye(3) - np.outer(c, c))
        links += [m, *(m * c), i_o[0, 0], i_o[0, 1], i_o[0, 2], i_o[1, 1], i_o[1, 2], i_o[2, 2]]
        joints += [
            link.gear_ratio**2 * link.motor_inertia,
            link.viscous,
            link.coulomb_pos,
            link.coulomb_neg,
        ]
    return np.array(links + joints)


def optional_module(name: str, package: str):
    """``import name``, or skip naming the pip package that provides it (outside CI); in CI
    (env CI=true) a missing optional package is an error: the test extras install it."""
    import importlib

    try:
        return importlib.import_module(name)
    except ImportError:
        if IN_CI:
            raise RuntimeError(
                f"{name} is required in CI (pip install '.[test]' installs {package})"
            ) from None
        pytest.skip(f"{name} not installed (pip install {package})")


SLOW_TESTS = Path(__file__).with_name("slow_tests.txt")


def slow_test_ids() -> set[str]:
    """The node ids in tests/slow_tests.txt (comments and blank lines left out)."""
    lines = SLOW_TESTS.read_text(encoding="utf-8").splitlines()
    return {line.strip() for line in lines if line.strip() and not line.startswith("#")}


def pytest_collection_modifyitems(config, items):
    """Mark the tests listed in tests/slow_tests.txt slow (measured: see that file)."""
    slow = slow_test_ids()
    for item in items:
        if item.nodeid in slow:
            item.add_marker(pytest.mark.slow)
