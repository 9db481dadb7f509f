"""dyngen as a build step: reproducible bytes, --check, --depfile, Make and CMake, C++ (issue 7)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, STRICT_C_FLAGS, require_tool

from dyngen.reference import ReferenceRobot

PUMA = ROOT / "robots" / "puma560.yaml"
PANDA = ROOT / "robots" / "panda.yaml"
PLANAR = ROOT / "robots" / "planar2r.yaml"


def dyngen(
    *args: str, env: dict | None = None, cwd: Path | None = None
) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "dyngen", *map(str, args)],
        capture_output=True,
        text=True,
        env={**os.environ, **(env or {})},
        cwd=cwd,
    )


def tree(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


@pytest.mark.parametrize(
    "robot",
    [
        pytest.param(PLANAR, id="planar2r"),
        *(pytest.param(p, id=p.stem, marks=pytest.mark.slow) for p in (PANDA, PUMA)),
    ],
)
def test_output_is_byte_identical_across_hash_seeds(robot, tmp_path):
    outputs = []
    for seed in ("0", "1", "12345"):
        out = tmp_path / seed
        result = dyngen("generate", robot, "-o", out, "--quiet", env={"PYTHONHASHSEED": seed})
        assert result.returncode == 0, result.stderr
        outputs.append(tree(out))
    assert outputs[0] == outputs[1] == outputs[2]
    assert (
        b"20" not in outputs[0][f"{robot.stem}_dynamics.h"].split(b"*/")[0].split(b"Generated")[0]
    )  # no date


@pytest.mark.slow
def test_check_reports_stale_files_and_writes_nothing(tmp_path):
    out = tmp_path / "gen"
    result = dyngen("generate", PUMA, "-o", out, "--check")
    assert result.returncode == 1 and not out.exists()
    assert "stale: " in result.stderr and "puma560_dynamics.c" in result.stderr
    assert dyngen("generate", PUMA, "-o", out, "--quiet").returncode == 0
    before = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    assert dyngen("generate", PUMA, "-o", out, "--check").returncode == 0
    (out / "puma560_dynamics.h").write_text("/* edited by hand */\n")
    result = dyngen("generate", PUMA, "-o", out, "--check")
    assert result.returncode == 1
    assert "puma560_dynamics.h" in result.stderr and "puma560_dynamics.c" not in result.stderr
    assert (out / "puma560_dynamics.h").read_text() == "/* edited by hand */\n"
    assert (out / "puma560_dynamics.c").stat().st_mtime_ns == before["puma560_dynamics.c"]


def test_depfile_lists_every_output(tmp_path):
    out = tmp_path / "gen dir"  # a space, escaped for make
    result = dyngen("generate", PLANAR, "-o", out, "--depfile", tmp_path / "robot.d", "--quiet")
    assert result.returncode == 0, result.stderr
    rule = (tmp_path / "robot.d").read_text().splitlines()[0]
    targets, deps = rule.split(": ")
    names = sorted(p.name for p in out.iterdir())
    assert [t.rsplit("/", 1)[-1] for t in targets.split(" ") if t.endswith(tuple(names))] == names
    assert "gen\\ dir/" in targets and deps == str(PLANAR)


def controller_tau() -> np.ndarray:
    """The control step of examples/controller.c, computed with the independent reference."""
    q = np.array([0.1, -0.5, 0.3, 0.2, -0.4, 0.6])
    qd = np.array([0.2, 0.1, -0.3, 0.5, 0.0, -0.1])
    q_d = np.array([0.15, -0.45, 0.25, 0.2, -0.35, 0.65])
    qdd_d = np.array([0.5, -0.2, 0.1, 0.0, 0.3, 0.0])
    v = qdd_d + 20.0 * (0.0 - qd) + 100.0 * (q_d - q)
    return ReferenceRobot.from_file(PUMA).inverse_dynamics(q, qd, v)


def parse_tau(stdout: str) -> np.ndarray:
    return np.array(
        [float(line.split("=")[1]) for line in stdout.splitlines() if line.startswith("tau")]
    )


@pytest.fixture
def examples(tmp_path) -> Path:
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    return tmp_path / "examples"


@pytest.mark.slow
def test_makefile_example(examples):
    make = [
        require_tool("make"),
        "-C",
        str(examples / "make"),
        f"ROBOT={PUMA}",
        f"DYNGEN={sys.executable} -m dyngen",
        f"CC={require_tool('gcc')}",
    ]
    run = subprocess.run([*make, "run"], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
    np.testing.assert_allclose(parse_tau(run.stdout), controller_tau(), rtol=1e-9, atol=1e-9)
    binary = examples / "make" / "build" / "controller"
    stamp = binary.stat().st_mtime_ns
    assert subprocess.run([*make, "-q", "all"]).returncode == 0  # up to date: nothing to do
    time.sleep(0.01)
    (examples / "copy").mkdir()
    robot_copy = examples / "copy" / PUMA.name
    shutil.copy(PUMA, robot_copy)  # a newer robot file with the same content (and name)
    rebuild = subprocess.run(
        [*make[:3], f"ROBOT={robot_copy}", *make[4:], "all"], capture_output=True, text=True
    )
    assert rebuild.returncode == 0, rebuild.stderr
    assert binary.stat().st_mtime_ns == stamp, (
        "unchanged generated code must not relink the controller"
    )


@pytest.mark.slow
def test_cmake_example(examples):
    """The CMake example, with dyngen run by this interpreter (a CMake list: program, -m,
    dyngen), not a console script looked up on PATH."""
    cmake = require_tool("cmake")
    require_tool("make")  # the default generator's build tool
    build = examples / "cmake" / "build"
    configure = subprocess.run(
        [
            cmake,
            "-S",
            str(examples / "cmake"),
            "-B",
            str(build),
            f"-DROBOT={PUMA}",
            f"-DDYNGEN={sys.executable};-m;dyngen",
            f"-DCMAKE_C_COMPILER={require_tool('gcc')}",
        ],
        capture_output=True,
        text=True,
    )
    assert configure.returncode == 0, configure.stdout + configure.stderr
    compile_ = subprocess.run([cmake, "--build", str(build)], capture_output=True, text=True)
    assert compile_.returncode == 0, compile_.stdout + compile_.stderr
    run = subprocess.run([str(build / "controller")], capture_output=True, text=True)
    np.testing.assert_allclose(parse_tau(run.stdout), controller_tau(), rtol=1e-9, atol=1e-9)
    assert (build / "puma560.d").exists()


@pytest.mark.slow
def test_header_is_usable_from_cpp(tmp_path):
    gcc, gxx = require_tool("gcc"), require_tool("g++")
    assert dyngen("generate", PUMA, "-o", tmp_path, "--target", "c", "--quiet").returncode == 0
    (tmp_path / "use.cpp").write_text(
        '#include "puma560_dynamics.h"\n#include <cstdio>\n'
        "int main() { double q[PUMA560_DOF] = {0}, G[PUMA560_DOF];\n"
        '  puma560_gravity(q, G); std::printf("%.6f\\n", G[1]); return 0; }\n'
    )
    obj = tmp_path / "dyn.o"
    subprocess.run(
        [gcc, *STRICT_C_FLAGS, "-c", str(tmp_path / "puma560_dynamics.c"), "-o", str(obj)],
        check=True,
    )
    build = subprocess.run(
        [
            gxx,
            "-std=c++11",
            "-Wall",
            "-Wextra",
            "-Wpedantic",
            "-Werror",
            f"-I{tmp_path}",
            str(tmp_path / "use.cpp"),
            str(obj),
            "-lm",
            "-o",
            str(tmp_path / "use"),
        ],
        capture_output=True,
        text=True,
    )
    assert build.returncode == 0, build.stderr
    out = subprocess.run([str(tmp_path / "use")], capture_output=True, text=True).stdout
    assert float(out) == pytest.approx(
        ReferenceRobot.from_file(PUMA).gravity(np.zeros(6))[1], rel=1e-6
    )
