"""Embedded and hardening builds: Cortex-M4F cross compile, stack bound, sanitizers (issue 7)."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
from conftest import (
    ROOT,
    STRICT_C_FLAGS,
    compilers,
    require_sanitizers,
    require_tool,
    robot_params,
    run_generate,
)

from dyngen.check import CORTEX_M4F_FLAGS, stack_usage
from dyngen.load import load_robot

ARM_GCC = "arm-none-eabi-gcc"
CORTEX_M4F = list(CORTEX_M4F_FLAGS)
STACK_LIMIT = 2048  # bytes, per function, for the Panda (issue 7)


def arm_gcc() -> str:
    return require_tool(ARM_GCC)


def static_stack(su_file: Path) -> dict[str, int]:
    """function → bytes of stack, all of them static (no variable-length arrays, no alloca)."""
    usage = stack_usage(su_file)
    assert all(kind == "static" for _, kind in usage.values()), usage
    return {name: size for name, (size, _) in usage.items()}


@pytest.mark.parametrize("precision", ["float", "double"])
@pytest.mark.parametrize("robot", robot_params())
def test_cortex_m4f_build(robot, precision, tmp_path):
    compiler = arm_gcc()
    run_generate(robot, tmp_path, "--target", "c", "--precision", precision)
    name = load_robot(robot).robot.name
    source = tmp_path / f"{name}_dynamics.c"
    cmd = [compiler, *CORTEX_M4F, "-fstack-usage", "-c", str(source), "-o", str(tmp_path / "dyn.o")]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    usage = static_stack(tmp_path / "dyn.su")
    assert f"{name}_inverse_dynamics" in usage and len(usage) >= 9
    if robot.stem == "panda":
        worst = max(usage.items(), key=lambda kv: kv[1])
        assert worst[1] <= STACK_LIMIT, f"{worst[0]} needs {worst[1]} bytes of stack"


DRIVER = """
#include <stdio.h>
#include "{name}_dynamics.h"
int main(void) {{
    double q[N], qd[N], qdd[N], tau[N], v[N], m[N * N], y[N * {np}];
    double t = 0.0;
    int i, k;
    for (k = 0; k < 50; ++k) {{
        for (i = 0; i < N; ++i) {{
            q[i] = 0.37 * (i + 1) * (k - 25); qd[i] = 0.11 * (k % 7 - 3) * (i + 1); qdd[i] = 0.05 * (k - i);
        }}
        if (k == 0) for (i = 0; i < N; ++i) qd[i] = 0.0;  /* friction at rest */
        {prefix}_mass_matrix(q, m); t += m[0];
        {prefix}_coriolis_matrix(q, qd, m); t += m[N * N - 1];
        {prefix}_coriolis_vector(q, qd, v); t += v[0];
        {prefix}_gravity(q, v); t += v[N - 1];
        {prefix}_friction(qd, v); t += v[0];
        {prefix}_inverse_dynamics(q, qd, qdd, tau); t += tau[0];
        {prefix}_forward_dynamics(q, qd, tau, v); t += v[0];
        {prefix}_regressor(q, qd, qdd, y); t += y[0];
        t += {prefix}_kinetic_energy(q, qd) + {prefix}_potential_energy(q);
    }}
    printf("%g\\n", t);
    return 0;
}}
"""


@pytest.mark.parametrize("compiler", compilers())
@pytest.mark.parametrize(
    "robot",
    ["cylindrical3", *(pytest.param(r, marks=pytest.mark.slow) for r in ("panda", "stanford"))],
)
def test_sanitizers(robot, compiler, tmp_path):
    """Every function under AddressSanitizer and UndefinedBehaviorSanitizer, errors fatal."""
    compiler = require_sanitizers(compiler)
    path = ROOT / "robots" / f"{robot}.yaml"
    run_generate(path, tmp_path, "--target", "c")
    dof = load_robot(path).robot.dof
    (tmp_path / "driver.c").write_text(
        DRIVER.format(name=robot, prefix=robot, np=14 * dof)
        .replace("N]", f"{robot.upper()}_DOF]")
        .replace("N *", f"{robot.upper()}_DOF *")
        .replace("* N", f"* {robot.upper()}_DOF")
        .replace("< N", f"< {robot.upper()}_DOF")
        .replace("N - 1", f"{robot.upper()}_DOF - 1")
    )
    exe = tmp_path / "driver"
    flags = ["-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-g", "-O1"]
    cmd = [
        compiler,
        *STRICT_C_FLAGS,
        *flags,
        f"-I{tmp_path}",
        str(tmp_path / "driver.c"),
        str(tmp_path / f"{robot}_dynamics.c"),
        "-lm",
        "-o",
        str(exe),
    ]
    build = subprocess.run(cmd, capture_output=True, text=True)
    assert build.returncode == 0, build.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True)
    assert run.returncode == 0 and "runtime error" not in run.stderr, run.stderr
    assert float(run.stdout) == float(run.stdout)  # finite result printed
