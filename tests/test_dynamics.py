"""Generated C and NumPy code against the independent numeric Lagrangian (tests/reference.py).

Tolerances are relative to max(1, max |expected|) and are set from the reference's measured
accuracy (see its docstring): B and G are exact to rounding there, C q̇ and the Christoffel
C come from fourth-order finite differences (≈1e-9).
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT, assert_close, build, random_state

from dyngen.reference import ReferenceRobot, random_robot_yaml

TOLERANCE = {
    "mass_matrix": 1e-10,
    "gravity": 1e-10,
    "coriolis_vector": 1e-7,
    "coriolis_matrix": 1e-7,
    "inverse_dynamics": 1e-7,
    "bias_torques": 1e-7,
}
STATES = 4


def compare_with_reference(dynamics, reference: ReferenceRobot, seed: int, what: str) -> None:
    rng = np.random.default_rng(seed)
    for _ in range(STATES):
        q, qd, qdd = random_state(rng, reference.dof)
        checks = {
            "mass_matrix": (dynamics.mass_matrix(q), reference.mass_matrix(q)),
            "gravity": (dynamics.gravity(q), reference.gravity(q)),
            "coriolis_vector": (dynamics.coriolis_vector(q, qd), reference.coriolis_vector(q, qd)),
            "coriolis_matrix": (dynamics.coriolis_matrix(q, qd), reference.coriolis_matrix(q, qd)),
            "inverse_dynamics": (
                dynamics.inverse_dynamics(q, qd, qdd),
                reference.inverse_dynamics(q, qd, qdd),
            ),
            "bias_torques": (
                dynamics.bias_torques(q, qd),
                reference.inverse_dynamics(q, qd, 0 * qdd),
            ),
        }
        for name, (actual, expected) in checks.items():
            assert_close(actual, expected, TOLERANCE[name], f"{what} {name}")


def test_bundled_robot_matches_reference(robot_path, bundled):
    c_code, numpy_module = bundled(robot_path.stem)
    reference = ReferenceRobot.from_file(robot_path)
    compare_with_reference(c_code, reference, 1, f"{robot_path.stem} C")
    compare_with_reference(numpy_module, reference, 2, f"{robot_path.stem} NumPy")


@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize(
    "seed, dof",
    [
        (11, 1),
        (12, 2),
        *(pytest.param(*p, marks=pytest.mark.slow) for p in ((13, 3), (14, 4), (15, 6))),
    ],
)
def test_random_robot_matches_reference(convention, seed, dof, tmp_path):
    rng = np.random.default_rng(seed)
    text = random_robot_yaml(rng, dof, convention)  # mixed revolute and prismatic joints
    path = tmp_path / "robot.yaml"
    path.write_text(text)
    c_code, numpy_module = build(path, tmp_path)
    reference = ReferenceRobot.from_yaml(text)
    compare_with_reference(c_code, reference, seed, f"random {dof}-DOF {convention} C")
    compare_with_reference(
        numpy_module, reference, seed + 100, f"random {dof}-DOF {convention} NumPy"
    )


@pytest.mark.slow
@pytest.mark.parametrize("method", ["recursive", "lagrange"])
def test_each_route_matches_reference(method, tmp_path):
    """Both derivation routes, not only the per-function cheapest mix, produce correct code."""
    rng = np.random.default_rng(5)
    text = random_robot_yaml(rng, 4, "modified", ["revolute", "prismatic", "revolute", "revolute"])
    path = tmp_path / "robot.yaml"
    path.write_text(text)
    c_code, _ = build(path, tmp_path, "gcc", "--method", method)
    compare_with_reference(c_code, ReferenceRobot.from_yaml(text), 5, method)


@pytest.mark.slow
def test_other_compiler(tmp_path):
    """clang as well as gcc: the same code, the same results."""
    compiler = "clang"
    c_code, _ = build(ROOT / "robots" / "stanford.yaml", tmp_path, compiler)
    reference = ReferenceRobot.from_file(ROOT / "robots" / "stanford.yaml")
    compare_with_reference(c_code, reference, 3, compiler)


def test_wrong_parameter_is_detected(bundled):
    """The comparison can fail: a reference with one mass changed by 1 % must not pass."""
    path = ROOT / "robots" / "planar2r.yaml"
    c_code, _ = bundled("planar2r")
    text = path.read_text().replace("mass: 5.0", "mass: 5.05", 1)
    assert text != path.read_text()
    with pytest.raises(AssertionError):
        compare_with_reference(c_code, ReferenceRobot.from_yaml(text), 4, "perturbed")


def test_reference_shares_no_code_with_the_derivation():
    """dyngen.reference imports only numpy, yaml and the standard library; the one exception,
    the lazy forward of the moved random-robot generator to dyngen.testing, is a module that
    itself imports nothing from dyngen."""
    import ast

    import dyngen.reference
    import dyngen.testing

    def imports(module) -> set[str]:
        with open(module.__file__) as handle:
            tree = ast.parse(handle.read())
        found = {
            alias.name
            for node in ast.walk(tree)
            if isinstance(node, ast.Import)
            for alias in node.names
        }
        found |= {node.module or "" for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
        return found

    imported = imports(dyngen.reference)
    with open(dyngen.reference.__file__) as handle:
        tree = ast.parse(handle.read())
    (forward,) = [
        n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "__getattr__"
    ]
    inside = {
        alias.name for n in ast.walk(forward) if isinstance(n, ast.Import) for alias in n.names
    }
    assert {name for name in imported if name.startswith("dyngen")} <= inside <= {"dyngen.testing"}
    testing = imports(dyngen.testing)
    assert not any(name.split(".")[0] in ("dyngen", "") for name in testing), testing
    roots = {name.split(".")[0] for name in imported - {"dyngen.testing"}}
    assert "dyngen" not in roots and "" not in roots  # no relative imports either
    assert roots | {n.split(".")[0] for n in testing} <= {
        "__future__",
        "ast",
        "difflib",
        "math",
        "operator",
        "collections",
        "dataclasses",
        "pathlib",
        "typing",
        "xml",  # xml.parsers.expat reads URDF files
        "numpy",
        "yaml",
    }
