"""Motors, friction, runtime parameters, energies, forward dynamics and float C (issue 4).

All numeric checks are against tests/reference.py, an independent model; tolerances as in
test_dynamics.py unless stated.
"""

from __future__ import annotations

import ctypes
import re
import subprocess

import numpy as np
import pytest
from conftest import (
    ROOT,
    STRICT_C_FLAGS,
    CDynamics,
    assert_close,
    build,
    compile_shared,
    random_state,
    require_tool,
    run_generate,
)
from test_dynamics import compare_with_reference

from dyngen.load import load_robot
from dyngen.reference import ReferenceRobot, random_robot_yaml

PUMA = ROOT / "robots" / "puma560.yaml"


def random_full_robot(tmp_path, seed: int, dof: int, convention: str, parameters: bool = False):
    rng = np.random.default_rng(seed)
    text = random_robot_yaml(
        rng, dof, convention, motors=True, friction=True, parameters=parameters
    )
    path = tmp_path / "robot.yaml"
    path.write_text(text)
    return path, text


def compare_additions(impl, reference: ReferenceRobot, seed: int, what: str) -> None:
    """friction, energies, forward dynamics (and, via compare_with_reference, the rest)."""
    rng = np.random.default_rng(seed)
    for _ in range(4):
        q, qd, qdd = random_state(rng, reference.dof)
        assert_close(impl.friction(qd), reference.friction(qd), 1e-12, f"{what} friction")
        assert_close(
            impl.kinetic_energy(q, qd), reference.kinetic_energy(q, qd), 1e-10, f"{what} T"
        )
        assert_close(impl.potential_energy(q), reference.potential_energy(q), 1e-10, f"{what} U")
        tau = reference.inverse_dynamics(q, qd, qdd)
        assert_close(impl.forward_dynamics(q, qd, tau), qdd, 1e-6, f"{what} forward dynamics")
        # round trip within the generated code itself, far tighter
        assert_close(
            impl.forward_dynamics(q, qd, impl.inverse_dynamics(q, qd, qdd)), qdd, 1e-9, what
        )
    compare_with_reference(impl, reference, seed, what)


@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize("seed, dof", [(21, 2), pytest.param(22, 5, marks=pytest.mark.slow)])
def test_motors_and_friction_match_reference(convention, seed, dof, tmp_path):
    path, text = random_full_robot(tmp_path, seed, dof, convention)
    c_code, numpy_module = build(path, tmp_path)
    reference = ReferenceRobot.from_yaml(text)
    compare_additions(c_code, reference, seed, f"C {convention}")
    compare_additions(numpy_module, reference, seed + 1, f"NumPy {convention}")


@pytest.mark.slow
def test_puma_with_published_motors_and_friction(bundled):
    c_code, numpy_module = bundled("puma560")
    reference = ReferenceRobot.from_file(PUMA)
    compare_additions(numpy_module, reference, 31, "puma NumPy")
    assert np.any(reference.friction(np.ones(6)) != 0)  # the file does carry friction
    compare_additions(c_code, reference, 30, "puma C")


@pytest.mark.slow
def test_friction_at_rest_and_each_side(bundled):
    c_code, _ = bundled("puma560")
    reference = ReferenceRobot.from_file(PUMA)
    for qd in (
        np.zeros(6),
        np.full(6, 0.3),
        np.full(6, -0.3),
        np.array([0.0, -0.0, 1e-300, -1e-300, 2.0, -2.0]),
    ):
        assert_close(c_code.friction(qd), reference.friction(qd), 1e-13, f"friction at {qd}")
        # τ and C q̇ + G + τ_f carry their own (nested) form of the same friction
        q, qdd = np.linspace(-1.0, 1.0, 6), np.linspace(0.5, -0.5, 6)
        tau = reference.inverse_dynamics(q, qd, qdd)
        assert_close(c_code.inverse_dynamics(q, qd, qdd), tau, 1e-7, f"tau at {qd}")
        bias = reference.inverse_dynamics(q, qd, np.zeros(6))
        assert_close(c_code.bias_torques(q, qd), bias, 1e-7, f"bias at {qd}")
    assert np.array_equal(c_code.friction(np.zeros(6)), np.zeros(6))


@pytest.mark.slow
@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_runtime_parameters(convention, tmp_path):
    """One build, two parameter vectors, two numeric robots."""
    path, text = random_full_robot(tmp_path, 40, 4, convention, parameters=True)
    run_generate(path, tmp_path)
    robot = load_robot(path).robot
    assert robot.parameters, "the random robot should declare parameters"
    header = (tmp_path / f"{robot.name}_dynamics.h").read_text()
    assert f"#define {robot.name.upper()}_NUM_PARAMS {len(robot.parameters)}" in header
    lib = compile_shared(tmp_path / f"{robot.name}_dynamics.c")
    numpy_module = __import__("conftest").load_module(tmp_path / f"{robot.name}_dynamics.py")
    reference_default = ReferenceRobot.from_yaml(text)
    names = reference_default.parameter_names
    assert list(names) == [p.name for p in robot.parameters]
    defaults = np.array([p.default for p in robot.parameters])
    rng = np.random.default_rng(1)
    other = defaults * rng.uniform(0.7, 1.3, len(defaults))
    for values in (defaults, other):
        reference = ReferenceRobot.from_yaml(text, params=dict(zip(names, values)))
        compare_additions(
            CDynamics(lib, robot.name, robot.dof, params=values), reference, 41, "C params"
        )
    q, qd, qdd = random_state(rng, robot.dof)
    assert_close(
        numpy_module.inverse_dynamics(q, qd, qdd),
        ReferenceRobot.from_yaml(text).inverse_dynamics(q, qd, qdd),
        1e-7,
        "NumPy default params",
    )
    assert_close(
        numpy_module.inverse_dynamics(q, qd, qdd, params=other),
        ReferenceRobot.from_yaml(text, params=dict(zip(names, other))).inverse_dynamics(q, qd, qdd),
        1e-7,
        "NumPy params",
    )
    # the two parameter vectors really give different dynamics
    assert not np.allclose(
        numpy_module.inverse_dynamics(q, qd, qdd), numpy_module.inverse_dynamics(q, qd, qdd, other)
    )


def rk4(f, x, dt):
    k1 = f(x)
    k2 = f(x + dt / 2 * k1)
    k3 = f(x + dt / 2 * k2)
    k4 = f(x + dt * k3)
    return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def simulate_energy(c_code, q0, seconds: float, dt: float):
    n = c_code.dof
    tau = np.zeros(n)

    def f(x):
        return np.concatenate([x[n:], c_code.forward_dynamics(x[:n], x[n:], tau)])

    x = np.concatenate([q0, np.zeros(n)])
    energy = []
    for _ in range(int(seconds / dt)):
        x = rk4(f, x, dt)
        energy.append(c_code.kinetic_energy(x[:n], x[n:]) + c_code.potential_energy(x[:n]))
    return np.array(energy)


@pytest.mark.slow
def test_energy_is_conserved_without_friction_and_dissipated_with_it(tmp_path):
    """RK4 (dt = 1 ms, 2 s) of a torque-free 3-DOF robot: with no friction T + U stays
    within 1e-6 of its scale; with friction it never rises (beyond 1e-9) and falls."""
    rng = np.random.default_rng(50)
    text = random_robot_yaml(rng, 3, "standard", ["revolute"] * 3, motors=True)
    (tmp_path / "free").mkdir()
    (tmp_path / "free" / "robot.yaml").write_text(text)
    c_free, _ = build(tmp_path / "free" / "robot.yaml", tmp_path / "free")
    q0 = np.array([0.3, -0.8, 1.1])
    energy = simulate_energy(c_free, q0, 2.0, 1e-3)
    scale = np.abs(energy).max() + abs(c_free.kinetic_energy(q0, np.ones(3)))
    assert np.abs(energy - energy[0]).max() <= 1e-6 * scale

    rng = np.random.default_rng(50)
    text = random_robot_yaml(rng, 3, "standard", ["revolute"] * 3, motors=True, friction=True)
    (tmp_path / "damped").mkdir()
    (tmp_path / "damped" / "robot.yaml").write_text(text)
    c_damped, _ = build(tmp_path / "damped" / "robot.yaml", tmp_path / "damped")
    energy = simulate_energy(c_damped, q0, 2.0, 1e-3)
    assert np.diff(energy).max() <= 1e-9 * scale
    assert energy[-1] < energy[0] - 1e-3 * scale


FLOAT_FLAGS = ["-Wdouble-promotion", "-Wfloat-conversion", "-Wconversion"]


@pytest.mark.slow
@pytest.mark.parametrize("robot", ["panda", "puma560", "stanford"])
def test_float_build(robot, tmp_path, bundled):
    """--precision float: compiles with promotion/conversion warnings as errors, and agrees
    with the double build to a relative 1e-4 of each quantity's scale (float ε ≈ 6e-8, times
    the growth through a few hundred operations)."""
    path = ROOT / "robots" / f"{robot}.yaml"
    run_generate(path, tmp_path / "f", "--target", "c", "--precision", "float")
    source = (tmp_path / "f" / f"{robot}_dynamics.c").read_text()
    code = re.sub(r"/\*.*?\*/", "", source, flags=re.S)  # comments may say "double"
    assert not re.search(r"\bdouble\b|\b(sin|cos|sqrt|fabs)\(", code)
    lib = compile_shared(tmp_path / "f" / f"{robot}_dynamics.c", "gcc", tuple(FLOAT_FLAGS))
    dof = load_robot(path).robot.dof
    single = CDynamics(lib, robot, dof, real=ctypes.c_float)
    double, _ = bundled(robot)
    rng = np.random.default_rng(60)
    for _ in range(5):
        q, qd, qdd = (x.astype(np.float32).astype(np.float64) for x in random_state(rng, dof))
        for name, args in (
            ("mass_matrix", (q,)),
            ("gravity", (q,)),
            ("coriolis_vector", (q, qd)),
            ("coriolis_matrix", (q, qd)),
            ("inverse_dynamics", (q, qd, qdd)),
            ("bias_torques", (q, qd)),
            ("friction", (qd,)),
            ("kinetic_energy", (q, qd)),
            ("potential_energy", (q,)),
        ):
            assert_close(
                getattr(single, name)(*args), getattr(double, name)(*args), 1e-4, f"float {name}"
            )
        tau = double.inverse_dynamics(q, qd, qdd)
        assert_close(
            single.forward_dynamics(q, qd, tau),
            double.forward_dynamics(q, qd, tau),
            1e-2,
            "float forward dynamics",
        )


def test_float_literals_are_single_precision(tmp_path):
    """No unsuffixed literal survives in float code: gcc would promote silently otherwise."""
    run_generate(PUMA, tmp_path, "--target", "c", "--precision", "float")
    source = (tmp_path / "puma560_dynamics.c").read_text()
    cmd = [
        require_tool("gcc"),
        *STRICT_C_FLAGS,
        *FLOAT_FLAGS,
        "-fsyntax-only",
        str(tmp_path / "puma560_dynamics.c"),
    ]
    assert subprocess.run(cmd, capture_output=True).returncode == 0
    import re

    body = source.split("#include <math.h>", 1)[1]
    body = re.sub(r"/\*.*?\*/", "", body, flags=re.S)
    literals = re.findall(r"(?<![\w.\[])(\d+\.\d*(?:e[-+]?\d+)?|\d+e[-+]?\d+)(f?)", body)
    assert literals and all(suffix == "f" for _, suffix in literals), [
        x for x in literals if not x[1]
    ][:5]
