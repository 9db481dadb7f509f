"""Tests of the independent numeric reference (src/dyngen/reference.py) itself.

Each test compares the reference against a closed form or a property that
must hold exactly, with a stated tolerance, and contains a negative control
showing that the same comparison fails for a slightly wrong robot or a wrong
formula (so the assertion is not vacuous).
"""

from __future__ import annotations

import dataclasses
import math
import string
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))

from dyngen.reference import DEFAULT_GRAVITY, Link, ReferenceRobot, parse_number
from dyngen.testing import random_robot_dict, random_robot_yaml

# Tolerances, relative to the natural scale of each quantity (see reference.py).
TOL_EXACT = 1e-13  # kinematics, energies, B, G (complex step: ~1e-16 measured)
TOL_FD = 1e-9  # C, c, tau (fourth-order finite differences: ~1e-12 measured)


def err(actual: np.ndarray, expected: np.ndarray, scale: float) -> float:
    """Frobenius norm of the difference divided by ``scale``."""
    return float(np.linalg.norm(np.asarray(actual) - np.asarray(expected)) / scale)


def fd_along(f: Callable[[np.ndarray], np.ndarray], q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """d/dt f(q + t v) at t = 0, fourth-order central difference (test-side)."""
    h = 1e-3 / max(float(np.max(np.abs(v))), 1e-300)
    return (f(q - 2 * h * v) - 8 * f(q - h * v) + 8 * f(q + h * v) - f(q + 2 * h * v)) / (12 * h)


def rx(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rz(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


# ---------------------------------------------------------------------------
# Parsing
# ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("pi/2", math.pi / 2),
        ("-3*pi/4", -3 * math.pi / 4),
        ("1e-3", 1e-3),
        (" (1 + 2) * pi ", 3 * math.pi),
        ("-(pi - 1)/2", -(math.pi - 1) / 2),
        ("2.5", 2.5),
        (3, 3.0),
        (-0.25, -0.25),
    ],
)
def test_parse_number_accepts_arithmetic(text: object, value: float) -> None:
    assert parse_number(text) == pytest.approx(value, rel=1e-15, abs=0)


@pytest.mark.parametrize(
    "text",
    [
        "__import__('os')",
        "2**3",
        "abs(-1)",
        "x",
        "e",
        "1j",
        "pi()",
        "[1]",
        "1/0",
        "1 if 1 else 2",
        "lambda: 1",
        "",
        "nan",
        "1e400",
        True,
        None,
        [1.0],
    ],
)
def test_parse_number_rejects_everything_else(text: object) -> None:
    with pytest.raises(ValueError):
        parse_number(text)


SPEC_EXAMPLE = """
name: puma560
convention: standard
gravity: [0, 0, -9.81]
links:
  - joint: revolute
    a: 0
    alpha: pi/2
    d: 0.6718
    theta: 0
    mass: 17.4
    com: [-0.3638, 0.006, 0.2275]
    inertia: {ixx: 0.13, iyy: 0.524, izz: 0.539, ixy: 0, ixz: 0, iyz: 0}
"""


def test_spec_example_parses() -> None:
    robot = ReferenceRobot.from_yaml(SPEC_EXAMPLE)
    (link,) = robot.links
    assert robot.dof == 1 and robot.convention == "standard" and robot.name == "puma560"
    assert link.alpha == math.pi / 2 and link.d == 0.6718 and link.mass == 17.4
    np.testing.assert_array_equal(link.inertia, np.diag([0.13, 0.524, 0.539]))
    np.testing.assert_array_equal(robot.g, [0, 0, -9.81])


def test_defaults_string_numbers_and_inertia_forms(tmp_path: Path) -> None:
    # PyYAML reads 1e-3 (no dot) as a string: the reference must evaluate it.
    assert isinstance(yaml.safe_load("x: 1e-3")["x"], str)
    mapping = """
links:
  - {mass: 2, d: 1e-3, alpha: "-pi/3", com: [0.1, "1/10", 0],
     inertia: {ixx: 0.3, iyy: 0.2, izz: 0.25, ixy: 0.01, iyz: "-0.02"}}
  - {joint: prismatic, mass: 1, a: 0.3, inertia: {ixx: 0.1, iyy: 0.1, izz: 0.1}}
"""
    nested = """
convention: standard
gravity: [0, 0, -9.81]
links:
  - joint: revolute
    a: 0
    alpha: -1.0471975511965976
    d: 0.001
    theta: 0
    mass: 2
    com: [0.1, 0.1, 0]
    inertia: [[0.3, 0.01, 0], [0.01, 0.2, -0.02], [0, -0.02, 0.25]]
  - {joint: prismatic, mass: 1, a: 0.3, inertia: [[0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]]}
"""
    path = tmp_path / "robot.yaml"
    path.write_text(nested, encoding="utf-8")
    r1, r2 = ReferenceRobot.from_yaml(mapping), ReferenceRobot.from_file(path)
    assert r1.convention == "standard" and r1.links[0].joint == "revolute"
    np.testing.assert_array_equal(r1.g, DEFAULT_GRAVITY)
    assert r1.links[0].d == 1e-3
    q, qd = np.array([0.4, -0.2]), np.array([1.0, -0.5])
    np.testing.assert_allclose(r1.mass_matrix(q), r2.mass_matrix(q), rtol=0, atol=1e-15)
    np.testing.assert_allclose(r1.gravity(q), r2.gravity(q), rtol=0, atol=1e-14)
    # Negative control: a different product of inertia changes B (axis n = [0, sin a, cos a]).
    r3 = ReferenceRobot.from_yaml(mapping.replace('iyz: "-0.02"', "iyz: 0.02"))
    assert np.abs(r3.mass_matrix(q) - r1.mass_matrix(q)).max() > 1e-3
    assert r1.kinetic_energy(q, qd) != pytest.approx(r3.kinetic_energy(q, qd), rel=1e-6)


@pytest.mark.parametrize(
    "text",
    [
        "links: []",
        "links: [{mass: 1}]\nconvention: craig",
        "links: [{mass: 1, joint: spherical}]",
        "links: [{mass: -1}]",
        "links: [{mass: 1, mas: 2}]",
        "links: [{mass: 1}]\nextra: 1",
        "links: [{mass: 1, inertia: [[1, 0.1, 0], [0, 1, 0], [0, 0, 1]]}]",
        "links: [{mass: 1, inertia: {ixx: 1, iyy: 1}}]",
        "links: [{mass: 1, inertia: {ixx: 1, iyy: 1, izz: 1, ixq: 0}}]",
        "links: [{mass: 1, com: [0, 0]}]",
        "links: [{mass: 1, alpha: 'sin(1)'}]",
        "links: [{mass: 1}]\ngravity: [0, -9.81]",
        "- 1\n- 2",
        # motors
        "links: [{mass: 1, motor: {gear_ratio: 10}}]",
        "links: [{mass: 1, motor: {inertia: -1e-4}}]",
        "links: [{mass: 1, motor: {inertia: 1e-4, ratio: 10}}]",
        "links: [{mass: 1, motor: 1e-4}]",
        # friction
        "links: [{mass: 1, friction: {viscous: -1}}]",
        "links: [{mass: 1, friction: {coulomb: [1, 2, 3]}}]",
        "links: [{mass: 1, friction: {coulomb: [1, -2]}}]",
        "links: [{mass: 1, friction: {coulomb: 1, stiction: 2}}]",
        "links: [{mass: 1, friction: 0.5}]",
        # parameters
        "links: [{mass: m1}]",
        "parameters: {m1: 1}\nlinks: [{mass: m2}]",
        "parameters: {m1: 1}\nlinks: [{mass: 2*m1}]",
        "parameters: {l1: 1}\nlinks: [{mass: 1, a: -l1}]",
        "parameters: {l1: 1}\nlinks: [{mass: 1, a: (l1)}]",
        "parameters: {pi: 3}\nlinks: [{mass: 1}]",
        "parameters: {2m: 3}\nlinks: [{mass: 1}]",
        "parameters: {m1: x}\nlinks: [{mass: m1}]",
        "parameters: {m1: m0, m0: 1}\nlinks: [{mass: m1}]",
        "parameters: [m1]\nlinks: [{mass: 1}]",
        "parameters: {m1: -1}\nlinks: [{mass: m1}]",
        "links: [{mass: 1, name: [1]}]",
    ],
)
def test_invalid_descriptions_are_rejected(text: str) -> None:
    with pytest.raises(ValueError):
        ReferenceRobot.from_yaml(text)


def test_non_strict_mode() -> None:
    robot = ReferenceRobot.from_yaml(
        "links: [{mass: 1, note: x, inertia: {izz: 0.5}, motor: {gear_ratio: 3, x: 1},"
        " friction: {viscous: 2, x: 1}}]\nextra: 1",
        strict=False,
    )
    np.testing.assert_array_equal(robot.links[0].inertia, np.diag([0.0, 0.0, 0.5]))
    link = robot.links[0]
    assert (link.motor_inertia, link.gear_ratio, link.viscous) == (0.0, 3.0, 2.0)


def test_motor_friction_and_name_fields_parse() -> None:
    robot = ReferenceRobot.from_yaml(
        """
links:
  - {name: shoulder, mass: 1, motor: {inertia: 200e-6, gear_ratio: -62.61},
     friction: {viscous: 5.8, coulomb: [2.47, 2.72]}}
  - {mass: 1, motor: {inertia: "1/1000"}, friction: {coulomb: 0.5}}
  - {mass: 1, friction: {viscous: 1}}
  - {mass: 1}
"""
    )
    l1, l2, l3, l4 = robot.links
    assert l1.name == "shoulder" and l2.name is None
    assert (l1.motor_inertia, l1.gear_ratio) == (200e-6, -62.61)
    assert (l1.viscous, l1.coulomb_pos, l1.coulomb_neg) == (5.8, 2.47, 2.72)
    assert (l2.motor_inertia, l2.gear_ratio) == (1e-3, 1.0)  # default gear ratio 1
    assert (l2.viscous, l2.coulomb_pos, l2.coulomb_neg) == (0.0, 0.5, 0.5)  # one magnitude
    assert (l3.viscous, l3.coulomb_pos, l3.coulomb_neg) == (1.0, 0.0, 0.0)
    assert (l4.motor_inertia, l4.gear_ratio, l4.viscous, l4.coulomb_pos) == (0.0, 1.0, 0.0, 0.0)
    assert robot.parameter_names == () and robot.parameter_defaults == {}


# ---------------------------------------------------------------------------
# Planar 2R arm against the textbook closed form (Siciliano et al., eq. 7.82)
# ---------------------------------------------------------------------------


def planar_2r_params(rng: np.random.Generator) -> dict[str, float]:
    a1, a2 = (float(x) for x in rng.uniform(0.3, 1.2, size=2))
    return {
        "a1": a1,
        "a2": a2,
        "l1": float(rng.uniform(0.1, 0.9)) * a1,
        "l2": float(rng.uniform(0.1, 0.9)) * a2,
        "m1": float(rng.uniform(0.5, 5)),
        "m2": float(rng.uniform(0.5, 5)),
        "I1": float(rng.uniform(0.01, 0.5)),
        "I2": float(rng.uniform(0.01, 0.5)),
        "g": float(rng.uniform(5, 15)),
    }


def planar_2r_yaml(p: dict[str, float], rng: np.random.Generator) -> str:
    """Standard DH, alpha = 0; other inertia entries random (they must not matter)."""
    rows = []
    for i in (1, 2):
        ixx, iyy, ixy, ixz, iyz = (float(x) for x in rng.uniform(-0.05, 0.3, size=5))
        rows.append(
            f"  - {{joint: revolute, a: {p[f'a{i}']!r}, alpha: 0, d: 0, theta: 0, "
            f"mass: {p[f'm{i}']!r}, com: [{p[f'l{i}'] - p[f'a{i}']!r}, 0, 0], "
            f"inertia: {{ixx: {ixx!r}, iyy: {iyy!r}, izz: {p[f'I{i}']!r}, "
            f"ixy: {ixy!r}, ixz: {ixz!r}, iyz: {iyz!r}}}}}"
        )
    return f"name: planar2r\ngravity: [0, {-p['g']!r}, 0]\nlinks:\n" + "\n".join(rows) + "\n"


def planar_2r_closed_form(
    p: dict[str, float], q: np.ndarray, qd: np.ndarray
) -> dict[str, np.ndarray]:
    a1, a2, l1, l2, m1, m2, i1, i2, g = (
        p[k] for k in ("a1", "a2", "l1", "l2", "m1", "m2", "I1", "I2", "g")
    )
    c1, s1, c2, s2 = math.cos(q[0]), math.sin(q[0]), math.cos(q[1]), math.sin(q[1])
    c12, s12 = math.cos(q[0] + q[1]), math.sin(q[0] + q[1])
    b11 = i1 + m1 * l1**2 + i2 + m2 * (a1**2 + l2**2 + 2 * a1 * l2 * c2)
    b12 = i2 + m2 * (l2**2 + a1 * l2 * c2)
    b22 = i2 + m2 * l2**2
    h = -m2 * a1 * l2 * s2
    B = np.array([[b11, b12], [b12, b22]])
    C = np.array([[h * qd[1], h * (qd[0] + qd[1])], [-h * qd[0], 0.0]])
    G = np.array([(m1 * l1 + m2 * a1) * g * c1 + m2 * l2 * g * c12, m2 * l2 * g * c12])
    frames = [
        (rz(q[0]), np.array([a1 * c1, a1 * s1, 0.0])),
        (rz(q[0] + q[1]), np.array([a1 * c1 + a2 * c12, a1 * s1 + a2 * s12, 0.0])),
    ]
    coms = [
        np.array([l1 * c1, l1 * s1, 0.0]),
        np.array([a1 * c1 + l2 * c12, a1 * s1 + l2 * s12, 0.0]),
    ]
    U = g * (m1 * l1 * s1 + m2 * (a1 * s1 + l2 * s12))
    return {"B": B, "C": C, "G": G, "frames": frames, "coms": coms, "U": U, "T": 0.5 * qd @ B @ qd}


def planar_2r_errors(
    robot: ReferenceRobot, p: dict[str, float], q: np.ndarray, qd: np.ndarray, qdd: np.ndarray
) -> dict[str, float]:
    """Scaled errors of every reference quantity against the closed form."""
    ex = planar_2r_closed_form(p, q, qd)
    nb, nqd = np.linalg.norm(ex["B"]), np.linalg.norm(qd)
    g_scale = (p["m1"] + p["m2"]) * p["g"] * (p["a1"] + p["a2"])
    tau = ex["B"] @ qdd + ex["C"] @ qd + ex["G"]
    frame_err = 0.0
    for frame, (rot, origin) in zip(robot.link_frames(q), ex["frames"]):
        frame_err = max(
            frame_err,
            err(frame[:3, :3], rot, 1.0),
            err(frame[:3, 3], origin, p["a1"]),
            err(frame[3], [0, 0, 0, 1], 1.0),
        )
    return {
        "frames": frame_err,
        "coms": max(err(c, e, p["a1"]) for c, e in zip(robot.com_positions(q), ex["coms"])),
        "B": err(robot.mass_matrix(q), ex["B"], nb),
        "T": abs(robot.kinetic_energy(q, qd) - ex["T"]) / (nb * nqd**2),
        "U": abs(robot.potential_energy(q) - ex["U"]) / g_scale,
        "G": err(robot.gravity(q), ex["G"], g_scale),
        "C": err(robot.coriolis_matrix(q, qd), ex["C"], nb * nqd),
        "c": err(robot.coriolis_vector(q, qd), ex["C"] @ qd, nb * nqd**2),
        "tau": err(
            robot.inverse_dynamics(q, qd, qdd), tau, nb * (np.linalg.norm(qdd) + nqd**2) + g_scale
        ),
    }


PLANAR_TOL = {
    "frames": TOL_EXACT,
    "coms": TOL_EXACT,
    "B": TOL_EXACT,
    "T": TOL_EXACT,
    "U": TOL_EXACT,
    "G": TOL_EXACT,
    "C": TOL_FD,
    "c": TOL_FD,
    "tau": TOL_FD,
}


@pytest.mark.parametrize("seed", range(4))
def test_planar_2r_matches_closed_form(seed: int) -> None:
    rng = np.random.default_rng(seed)
    p = planar_2r_params(rng)
    robot = ReferenceRobot.from_yaml(planar_2r_yaml(p, rng))
    for _ in range(5):
        q, qd, qdd = rng.uniform(-np.pi, np.pi, 2), rng.uniform(-3, 3, 2), rng.uniform(-5, 5, 2)
        errors = planar_2r_errors(robot, p, q, qd, qdd)
        bad = {k: v for k, v in errors.items() if not v <= PLANAR_TOL[k]}
        assert not bad, f"errors above tolerance: {bad}"


def test_planar_2r_comparison_detects_wrong_parameters() -> None:
    rng = np.random.default_rng(100)
    p = planar_2r_params(rng)
    q, qd, qdd = np.array([0.7, -1.1]), np.array([1.3, -0.4]), np.array([0.5, 2.0])
    # A 1e-4 relative change of m2 (or of a1) must be visible in every dynamic quantity.
    for key in ("m2", "a1"):
        wrong = dict(p, **{key: p[key] * (1 + 1e-4)})
        errors = planar_2r_errors(
            ReferenceRobot.from_yaml(planar_2r_yaml(wrong, rng)), p, q, qd, qdd
        )
        for name in ("B", "G", "C", "c", "tau"):
            assert errors[name] > 100 * PLANAR_TOL[name], (key, name, errors[name])


# ---------------------------------------------------------------------------
# One-link robots with exactly known dynamics
# ---------------------------------------------------------------------------


def one_link_yaml(
    convention: str,
    joint: str,
    rng: np.random.Generator,
    mass: float,
    gravity: str = "[0, 0, -9.81]",
) -> str:
    a, d = (float(x) for x in rng.uniform(-0.5, 0.5, 2))
    theta, alpha = (float(x) for x in rng.uniform(-3, 3, 2))
    com = [float(x) for x in rng.uniform(-0.2, 0.2, 3)]
    i = {k: float(v) for k, v in zip(("ixx", "iyy", "izz"), rng.uniform(0.1, 0.2, 3))}
    i.update({k: float(v) for k, v in zip(("ixy", "ixz", "iyz"), rng.uniform(-0.03, 0.03, 3))})
    return yaml.safe_dump(
        {
            "convention": convention,
            "gravity": yaml.safe_load(gravity),
            "links": [
                {
                    "joint": joint,
                    "a": a,
                    "alpha": alpha,
                    "d": d,
                    "theta": theta,
                    "mass": mass,
                    "com": com,
                    "inertia": i,
                }
            ],
        }
    )


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_single_prismatic_joint(convention: str) -> None:
    """Pure translation along z_0 (standard) or Rx(alpha_0) z (modified): B = m, C = 0,
    G = -m g^T axis (= m*9.81 for the standard axis z_0)."""
    rng = np.random.default_rng(7)
    m = 2.7
    robot = ReferenceRobot.from_yaml(one_link_yaml(convention, "prismatic", rng, m))
    axis = np.array([0.0, 0.0, 1.0]) if convention == "standard" else rx(robot.links[0].alpha)[:, 2]
    g_expected = -m * np.array([0.0, 0.0, -9.81]) @ axis
    if convention == "standard":
        assert g_expected == pytest.approx(m * 9.81, rel=1e-15)
    for _ in range(5):
        q, qd = rng.uniform(-1, 1, 1), rng.uniform(-2, 2, 1)
        assert err(robot.mass_matrix(q), [[m]], m) <= TOL_EXACT
        assert err(robot.gravity(q), [g_expected], m * 9.81) <= TOL_EXACT
        assert err(robot.coriolis_matrix(q, qd), [[0.0]], m * abs(qd[0])) <= TOL_FD
        assert err(robot.coriolis_vector(q, qd), [0.0], m * qd[0] ** 2) <= TOL_FD
        assert robot.kinetic_energy(q, qd) == pytest.approx(0.5 * m * qd[0] ** 2, rel=TOL_EXACT)
        p0, p1 = robot.com_positions(q)[0], robot.com_positions(q + 0.25)[0]
        assert err(p1 - p0, 0.25 * axis, 0.25) <= TOL_EXACT
    # Negative controls: another mass, or gravity orthogonal to the axis.
    q = np.array([0.3])
    other = ReferenceRobot.from_yaml(
        one_link_yaml(convention, "prismatic", np.random.default_rng(7), 1.1 * m)
    )
    assert err(other.mass_matrix(q), [[m]], m) > 0.05
    sideways = ReferenceRobot.from_yaml(
        one_link_yaml(convention, "prismatic", np.random.default_rng(7), m, "[9.81, 0, 0]")
    )
    assert err(sideways.gravity(q), [g_expected], m * 9.81) > 0.05


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_single_revolute_joint_full_inertia(convention: str) -> None:
    """B = I_axis + m rho^2 (parallel axes), G = -m g^T (z_0 x p_c) (standard) with

    standard: axis z_0 through the origin; the link frame is Rz(theta+q) Rx(alpha),
      I_axis = n^T I n with n = Rx(alpha)^T z = [0, sin a, cos a],
      rho^2 = (a + r_x)^2 + (r_y cos a - r_z sin a)^2;
    modified: the axis is the link z axis itself: I_axis = izz, rho^2 = r_x^2 + r_y^2.
    """
    rng = np.random.default_rng(11)
    m = 1.9
    robot = ReferenceRobot.from_yaml(
        one_link_yaml(convention, "revolute", rng, m, "[1.5, -2.0, -9.0]")
    )
    link = robot.links[0]
    r, inertia, al = link.com, link.inertia, link.alpha
    if convention == "standard":
        n = np.array([0.0, math.sin(al), math.cos(al)])
        rho2 = (link.a + r[0]) ** 2 + (r[1] * math.cos(al) - r[2] * math.sin(al)) ** 2
        b_expected = n @ inertia @ n + m * rho2
        axis, axis_point = np.array([0.0, 0.0, 1.0]), np.zeros(3)
    else:
        b_expected = inertia[2, 2] + m * (r[0] ** 2 + r[1] ** 2)
        axis, axis_point = rx(al)[:, 2], np.array([link.a, 0.0, 0.0])
    for _ in range(5):
        q, qd = rng.uniform(-np.pi, np.pi, 1), rng.uniform(-2, 2, 1)
        pc = robot.com_positions(q)[0]
        g_expected = -m * robot.g @ np.cross(axis, pc - axis_point)
        assert err(robot.mass_matrix(q), [[b_expected]], b_expected) <= TOL_EXACT
        assert err(robot.gravity(q), [g_expected], m * np.linalg.norm(robot.g)) <= TOL_EXACT
        assert err(robot.coriolis_vector(q, qd), [0.0], b_expected * qd[0] ** 2) <= TOL_FD
        # The frame rotates about the joint axis by exactly the joint angle change.
        r0, r1 = robot.link_frames(q)[0][:3, :3], robot.link_frames(q + 0.5)[0][:3, :3]
        rot_axis = np.array([0.0, 0.0, 1.0]) if convention == "standard" else axis
        cosine = (np.trace(r1 @ r0.T) - 1) / 2
        assert cosine == pytest.approx(math.cos(0.5), abs=1e-14)
        assert err((r1 @ r0.T) @ rot_axis, rot_axis, 1.0) <= TOL_EXACT
    # Negative control: using the unrotated izz instead of the rotated inertia is wrong.
    if convention == "standard":
        naive = inertia[2, 2] + m * rho2
        assert err(robot.mass_matrix([0.0]), [[naive]], b_expected) > 1e-3


# ---------------------------------------------------------------------------
# Properties on random 5-DOF robots
# ---------------------------------------------------------------------------

MIXED = ["revolute", "prismatic", "revolute", "revolute", "prismatic"]


@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize("joints", [MIXED, None], ids=["RPRRP", "random"])
def test_random_robot_properties(convention: str, joints: list[str] | None) -> None:
    rng = np.random.default_rng(2024 if convention == "standard" else 4202)
    robot = ReferenceRobot.from_yaml(random_robot_yaml(rng, 5, convention, joints))
    if joints is not None:
        assert [link.joint for link in robot.links] == joints
    for _ in range(3):
        q, qd, qdd = rng.uniform(-np.pi, np.pi, 5), rng.uniform(-2, 2, 5), rng.uniform(-3, 3, 5)
        B = robot.mass_matrix(q)
        nb, nqd = np.linalg.norm(B), np.linalg.norm(qd)
        # B symmetric positive definite and the Hessian of T: T = 1/2 qd^T B qd.
        np.testing.assert_array_equal(B, B.T)
        assert np.linalg.eigvalsh(B).min() > 1e-6 * nb
        t = robot.kinetic_energy(q, qd)
        assert t == pytest.approx(0.5 * qd @ B @ qd, rel=TOL_EXACT)
        assert robot.kinetic_energy(q, 2 * qd) == pytest.approx(4 * t, rel=TOL_EXACT)
        # Bdot - 2C is skew-symmetric (Bdot by a finite difference of B along qd).
        C = robot.coriolis_matrix(q, qd)
        N = fd_along(robot.mass_matrix, q, qd) - 2 * C
        assert err(N + N.T, 0, nb * nqd) <= TOL_FD
        # c from the Lagrange equations equals the Christoffel C times qd.
        c = robot.coriolis_vector(q, qd)
        assert err(c, C @ qd, nb * nqd**2) <= TOL_FD
        # Homogeneity in qd: C linear, c quadratic.
        assert err(robot.coriolis_matrix(q, -2 * qd), -2 * C, nb * nqd) <= TOL_FD
        assert err(robot.coriolis_vector(q, -2 * qd), 4 * c, nb * nqd**2) <= TOL_FD
        # G = dU/dq, checked against a plain central difference of U (test-side).
        G = robot.gravity(q)
        g_scale = 9.81 * sum(link.mass for link in robot.links)
        h = 1e-6
        G_fd = [
            (robot.potential_energy(q + h * e) - robot.potential_energy(q - h * e)) / (2 * h)
            for e in np.eye(5)
        ]
        assert err(G, G_fd, g_scale) <= 1e-8
        # Inverse dynamics assembles B qdd + C qd + G.
        tau = robot.inverse_dynamics(q, qd, qdd)
        assert (
            err(tau, B @ qdd + C @ qd + G, nb * (np.linalg.norm(qdd) + nqd**2) + g_scale) <= TOL_FD
        )
        # Negative controls: wrong factor in the skew property, transposed C, massless robot.
        wrong = fd_along(robot.mass_matrix, q, qd) - C
        assert err(wrong + wrong.T, 0, nb * nqd) > 1e3 * TOL_FD
        assert err(C.T @ qd, c, nb * nqd**2) > 1e3 * TOL_FD
    massless = ReferenceRobot(
        [
            Link(lk.joint, lk.a, lk.alpha, lk.d, lk.theta, 0.0, lk.com, 0 * lk.inertia)
            for lk in robot.links
        ],
        robot.convention,
        robot.g,
    )
    assert np.linalg.eigvalsh(massless.mass_matrix(q)).min() <= 1e-6 * nb
    heavier = ReferenceRobot.from_yaml(
        random_robot_yaml(np.random.default_rng(0), 5, convention, joints)
    )
    assert err(heavier.mass_matrix(q), robot.mass_matrix(q), nb) > 1e-3


# ---------------------------------------------------------------------------
# Conventions
# ---------------------------------------------------------------------------


def test_conventions_differ_for_the_same_rows() -> None:
    rng = np.random.default_rng(5)
    data = random_robot_dict(rng, 4, "standard", "revolute")
    std = ReferenceRobot.from_yaml(yaml.safe_dump(dict(data, convention="standard")))
    mod = ReferenceRobot.from_yaml(yaml.safe_dump(dict(data, convention="modified")))
    q = rng.uniform(-np.pi, np.pi, 4)
    assert max(np.abs(a - b).max() for a, b in zip(std.link_frames(q), mod.link_frames(q))) > 1e-2
    assert err(std.mass_matrix(q), mod.mass_matrix(q), np.linalg.norm(std.mass_matrix(q))) > 1e-2
    # Sanity of the control: the same convention twice gives identical results.
    again = ReferenceRobot.from_yaml(yaml.safe_dump(dict(data, convention="standard")))
    np.testing.assert_array_equal(again.mass_matrix(q), std.mass_matrix(q))


def test_modified_planar_arm_with_tip_matches_standard_frames() -> None:
    """Standard rows (a1, 0), (a2, 0) vs modified rows (0, 0), (a1, 0), (a2, 0).

    Modified frame i+1 sits on joint i+1, i.e. where standard frame i sits:
    T_mod_{0,i+1} = T_std_{0,i} Rz(q_{i+1}) (q_3 being the tip's dummy joint), so
    the origins coincide for any q and the tip frame equals T_std_02 for q_3 = 0.
    """
    a1, a2 = 0.7, 0.45
    std = ReferenceRobot.from_yaml(f"links: [{{a: {a1}, mass: 1}}, {{a: {a2}, mass: 1}}]")
    mod = ReferenceRobot.from_yaml(
        f"convention: modified\nlinks: [{{a: 0, mass: 1}}, {{a: {a1}, mass: 1}}, {{a: {a2}}}]"
    )
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = rng.uniform(-np.pi, np.pi, 2)
        q3 = rng.uniform(-np.pi, np.pi)
        q_mod = np.append(q, q3)
        fs, fm = std.link_frames(q), mod.link_frames(q_mod)
        for i in range(2):
            assert err(fm[i + 1][:3, 3], fs[i][:3, 3], a1) <= TOL_EXACT
            rot = np.eye(4)
            rot[:3, :3] = rz(q_mod[i + 1])
            assert err(fm[i + 1], fs[i] @ rot, 1.0) <= TOL_EXACT
        assert err(mod.link_frames(np.append(q, 0.0))[2], fs[1], 1.0) <= TOL_EXACT
        # Negative control: the modified frame 1 is on joint 1, not at the end of link 1.
        assert err(fm[0][:3, 3], fs[0][:3, 3], a1) > 0.5


def standard_to_modified(robot: ReferenceRobot) -> ReferenceRobot:
    """The same physical robot in modified DH.

    Row i of the modified table takes a_{i-1}, alpha_{i-1} (0 for i = 1) and keeps
    theta_i, d_i.  Then T_mod_0i = T_std_0(i-1) Rz Tz, so T_std_0i = T_mod_0i Tx(a_i) Rx(alpha_i):
    both frames are fixed to link i, and the COM and inertia move by that constant transform:
    r_mod = Tx(a_i) Rx(alpha_i) r_std, I_mod = Rx(alpha_i) I_std Rx(alpha_i)^T.
    """
    links = []
    for i, link in enumerate(robot.links):
        prev = robot.links[i - 1] if i else None
        rot = rx(link.alpha)
        links.append(
            dataclasses.replace(  # motor and friction data carry over unchanged
                link,
                a=prev.a if prev else 0.0,
                alpha=prev.alpha if prev else 0.0,
                com=np.array([link.a, 0.0, 0.0]) + rot @ link.com,
                inertia=rot @ link.inertia @ rot.T,
            )
        )
    return ReferenceRobot(links, "modified", robot.g)


def test_modified_equals_standard_for_the_same_geometry() -> None:
    rng = np.random.default_rng(99)
    std = ReferenceRobot.from_yaml(random_robot_yaml(rng, 5, "standard", MIXED))
    mod = standard_to_modified(std)
    for _ in range(3):
        q, qd, qdd = rng.uniform(-np.pi, np.pi, 5), rng.uniform(-2, 2, 5), rng.uniform(-3, 3, 5)
        for link, fs, fm in zip(std.links, std.link_frames(q), mod.link_frames(q)):
            shift = np.eye(4)
            shift[:3, :3], shift[0, 3] = rx(link.alpha), link.a
            assert err(fm @ shift, fs, 1.0) <= TOL_EXACT
        for ps, pm in zip(std.com_positions(q), mod.com_positions(q)):
            assert err(pm, ps, 1.0) <= TOL_EXACT
        B = std.mass_matrix(q)
        nb, nqd = np.linalg.norm(B), np.linalg.norm(qd)
        assert err(mod.mass_matrix(q), B, nb) <= TOL_EXACT
        assert err(mod.gravity(q), std.gravity(q), np.linalg.norm(std.gravity(q))) <= TOL_EXACT
        assert err(mod.coriolis_matrix(q, qd), std.coriolis_matrix(q, qd), nb * nqd) <= TOL_FD
        assert err(mod.coriolis_vector(q, qd), std.coriolis_vector(q, qd), nb * nqd**2) <= TOL_FD
        tau_s = std.inverse_dynamics(q, qd, qdd)
        assert err(mod.inverse_dynamics(q, qd, qdd), tau_s, np.linalg.norm(tau_s)) <= TOL_FD
    # Negative control: shifting the rows without re-expressing the COM/inertia is a different robot.
    naive = ReferenceRobot(
        [
            Link(m.joint, m.a, m.alpha, m.d, m.theta, s.mass, s.com, s.inertia)
            for m, s in zip(mod.links, std.links)
        ],
        "modified",
        std.g,
    )
    assert err(naive.mass_matrix(q), std.mass_matrix(q), nb) > 1e-3


# ---------------------------------------------------------------------------
# random_robot_yaml
# ---------------------------------------------------------------------------


def test_random_robot_yaml_is_valid_and_reproducible() -> None:
    seen_exact, seen_default_gravity, seen_gravity = set(), False, False
    for seed in range(30):
        convention = ("standard", "modified")[seed % 2]
        text = random_robot_yaml(np.random.default_rng(seed), 6, convention)
        assert text == random_robot_yaml(np.random.default_rng(seed), 6, convention)
        data = yaml.safe_load(text)
        robot = ReferenceRobot.from_yaml(text)
        assert robot.dof == 6 and robot.convention == convention
        if "gravity" in data:
            seen_gravity = True
            assert np.linalg.norm(robot.g) == pytest.approx(9.81, rel=1e-12)
        else:
            seen_default_gravity = True
        for row, link in zip(data["links"], robot.links):
            for key in ("alpha", "theta"):
                if isinstance(row[key], str) or row[key] == 0:
                    seen_exact.add(str(row[key]))
            assert -0.5 <= link.a <= 0.5 and -0.5 <= link.d <= 0.5
            assert 0.5 <= link.mass <= 5
            assert np.all(np.abs(link.com) <= 0.2)
            # Floats round-trip exactly through the YAML text.
            assert link.mass == row["mass"] and list(link.com) == row["com"]
            moments = np.linalg.eigvalsh(link.inertia)
            assert moments.min() > 0
            assert moments[0] + moments[1] > moments[2]  # triangle inequality
            assert np.any(np.abs(link.inertia - np.diag(np.diag(link.inertia))) > 1e-6)  # rotated
    assert seen_exact >= {"pi/2", "-pi/2", "0"}
    assert seen_gravity and seen_default_gravity
    # Joint types: one for all, a list, or random; bad requests fail.
    rng = np.random.default_rng(1)
    prismatic = ReferenceRobot.from_yaml(random_robot_yaml(rng, 4, "standard", "prismatic"))
    assert {link.joint for link in prismatic.links} == {"prismatic"}
    mixed = [
        lk.joint
        for lk in ReferenceRobot.from_yaml(random_robot_yaml(rng, 5, "modified", MIXED)).links
    ]
    assert mixed == MIXED
    with pytest.raises(ValueError):
        random_robot_yaml(rng, 3, "standard", ["revolute", "prismatic"])
    with pytest.raises(ValueError):
        random_robot_yaml(rng, 3, "dh")


def test_state_shapes_are_checked() -> None:
    robot = ReferenceRobot.from_yaml(random_robot_yaml(np.random.default_rng(0), 3, "standard"))
    with pytest.raises(ValueError):
        robot.mass_matrix([0.0, 0.0])
    with pytest.raises(ValueError):
        robot.coriolis_vector([0.0, 0.0, 0.0], [0.0, np.nan, 0.0])
    np.testing.assert_array_equal(robot.coriolis_vector(np.zeros(3), np.zeros(3)), np.zeros(3))


# ---------------------------------------------------------------------------
# Motors (simplified rotor model), friction, forward dynamics
# ---------------------------------------------------------------------------


def with_link_keys(text: str, **keys: Any) -> str:
    """The one-link YAML ``text`` with extra keys (motor, friction) on its link."""
    data = yaml.safe_load(text)
    data["links"][0].update(keys)
    return yaml.safe_dump(data)


@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize("joint", ["revolute", "prismatic"])
def test_motor_adds_k_squared_rotor_inertia(convention: str, joint: str) -> None:
    """One link with rotor I_m, k_r: B = B_rigid + k_r^2 I_m, T = 1/2 qd^T B qd, U, G, C, c unchanged."""
    rigid_text = one_link_yaml(convention, joint, np.random.default_rng(21), 1.7, "[1, -2, -9]")
    i_m, k_r = 3.2e-4, -62.61
    rigid = ReferenceRobot.from_yaml(rigid_text)
    motor = ReferenceRobot.from_yaml(
        with_link_keys(rigid_text, motor={"inertia": i_m, "gear_ratio": k_r})
    )
    rotor = k_r**2 * i_m  # 1.25 kg m^2: comparable to the link's own inertia
    rng = np.random.default_rng(22)
    for _ in range(4):
        q, qd = rng.uniform(-np.pi, np.pi, 1), rng.uniform(-2, 2, 1)
        b_rigid, b = rigid.mass_matrix(q), motor.mass_matrix(q)
        assert err(b, b_rigid + rotor, b[0, 0]) <= TOL_EXACT
        t = motor.kinetic_energy(q, qd)
        assert t == pytest.approx(0.5 * qd @ b @ qd, rel=TOL_EXACT)
        assert t - rigid.kinetic_energy(q, qd) == pytest.approx(
            0.5 * rotor * qd[0] ** 2, rel=TOL_EXACT
        )
        assert motor.potential_energy(q) == rigid.potential_energy(q)
        np.testing.assert_array_equal(motor.gravity(q), rigid.gravity(q))
        scale = b[0, 0] * qd[0] ** 2
        assert err(motor.coriolis_vector(q, qd), rigid.coriolis_vector(q, qd), scale) <= TOL_FD
        c_m, c_r = motor.coriolis_matrix(q, qd), rigid.coriolis_matrix(q, qd)
        assert err(c_m, c_r, b[0, 0] * abs(qd[0])) <= TOL_FD
    # Negative controls: k_r (not k_r^2) I_m, or the rotor left out, is detectably wrong.
    q = np.array([0.4])
    b = motor.mass_matrix(q)
    assert err(b, rigid.mass_matrix(q) + abs(k_r) * i_m, b[0, 0]) > 1e-2
    assert err(b, rigid.mass_matrix(q), b[0, 0]) > 1e-2
    # The sign of k_r does not matter; without gear_ratio, k_r = 1.
    flipped = ReferenceRobot.from_yaml(
        with_link_keys(rigid_text, motor={"inertia": i_m, "gear_ratio": -k_r})
    )
    np.testing.assert_array_equal(flipped.mass_matrix(q), b)
    direct = ReferenceRobot.from_yaml(with_link_keys(rigid_text, motor={"inertia": i_m}))
    assert err(direct.mass_matrix(q), rigid.mass_matrix(q) + i_m, b[0, 0]) <= TOL_EXACT


def test_motors_on_a_random_robot_add_a_constant_diagonal() -> None:
    """Same rigid robot with and without rotors: B differs by diag(k_r^2 I_m), C, c, G do not."""
    rigid = ReferenceRobot.from_yaml(random_robot_yaml(np.random.default_rng(8), 5, "modified"))
    motor = ReferenceRobot.from_yaml(
        random_robot_yaml(np.random.default_rng(8), 5, "modified", motors=True)
    )
    rotor = np.diag([lk.gear_ratio**2 * lk.motor_inertia for lk in motor.links])
    assert np.all(np.diag(rotor) > 0)
    rng = np.random.default_rng(9)
    for _ in range(3):
        q, qd = rng.uniform(-np.pi, np.pi, 5), rng.uniform(-2, 2, 5)
        B = motor.mass_matrix(q)
        nb, nqd = np.linalg.norm(B), np.linalg.norm(qd)
        assert err(B, rigid.mass_matrix(q) + rotor, nb) <= TOL_EXACT
        assert motor.kinetic_energy(q, qd) == pytest.approx(0.5 * qd @ B @ qd, rel=TOL_EXACT)
        np.testing.assert_array_equal(motor.gravity(q), rigid.gravity(q))
        assert (
            err(motor.coriolis_vector(q, qd), rigid.coriolis_vector(q, qd), nb * nqd**2) <= TOL_FD
        )
        assert err(motor.coriolis_matrix(q, qd), rigid.coriolis_matrix(q, qd), nb * nqd) <= TOL_FD
        # Bdot - 2C stays skew-symmetric with the rotors.
        N = fd_along(motor.mass_matrix, q, qd) - 2 * motor.coriolis_matrix(q, qd)
        assert err(N + N.T, 0, nb * nqd) <= TOL_FD
    # Negative control: the rotor diagonal is not negligible at this tolerance.
    assert err(rigid.mass_matrix(q), B, nb) > 1e-3


FRICTION_ROBOT = """
links:
  - {mass: 1, friction: {viscous: 5.8, coulomb: [2.47, 2.72]}}
  - {mass: 1, friction: {viscous: 0.5, coulomb: 1.25}}
  - {mass: 1, friction: {coulomb: [0.3, 0.0]}}
  - {mass: 1, friction: {viscous: 2}}
  - {mass: 1}
"""


@pytest.mark.parametrize(
    ("qd", "expected"),
    [
        # qd > 0: F_v qd + F_c+
        ([2.0, 2.0, 2.0, 2.0, 2.0], [5.8 * 2 + 2.47, 0.5 * 2 + 1.25, 0.3, 4.0, 0.0]),
        # qd < 0: F_v qd - F_c-
        ([-0.5, -0.5, -0.5, -0.5, -0.5], [-5.8 * 0.5 - 2.72, -0.25 - 1.25, 0.0, -1.0, 0.0]),
        # qd == 0 exactly (also -0.0): no force at all
        ([0.0, -0.0, 0.0, -0.0, 0.0], [0.0, 0.0, 0.0, 0.0, 0.0]),
        # the tiniest velocities already carry the full Coulomb magnitude
        ([5e-324, -5e-324, 1e-300, -1e-300, 1.0], [2.47, -1.25, 0.3, -2e-300, 0.0]),
        # mixed signs
        ([1.0, -1.0, 0.0, 3.0, -7.0], [5.8 + 2.47, -0.5 - 1.25, 0.0, 6.0, 0.0]),
    ],
    ids=["positive", "negative", "zero", "tiny", "mixed"],
)
def test_friction_cases(qd: list[float], expected: list[float]) -> None:
    robot = ReferenceRobot.from_yaml(FRICTION_ROBOT)
    tau_f = robot.friction(qd)
    np.testing.assert_allclose(tau_f, expected, rtol=1e-15, atol=0)
    # tau gains exactly tau_f: inverse dynamics minus the frictionless robot's.
    rigid = ReferenceRobot.from_yaml("links: [" + ", ".join(["{mass: 1}"] * 5) + "]")
    q, qdd = np.linspace(-1, 1, 5), np.linspace(2, -1, 5)
    diff = robot.inverse_dynamics(q, qd, qdd) - rigid.inverse_dynamics(q, qd, qdd)
    np.testing.assert_allclose(diff, expected, rtol=1e-12, atol=1e-12)


def test_friction_negative_controls() -> None:
    robot = ReferenceRobot.from_yaml(FRICTION_ROBOT)
    qd = np.array([1.0, 1.0, 1.0, 1.0, 1.0])
    # The pair is [F_c+, F_c-]: swapping it changes the force for qd > 0 and qd < 0.
    swapped = ReferenceRobot.from_yaml(FRICTION_ROBOT.replace("[2.47, 2.72]", "[2.72, 2.47]"))
    assert abs(swapped.friction(qd)[0] - robot.friction(qd)[0]) > 0.2
    assert abs(swapped.friction(-qd)[0] - robot.friction(-qd)[0]) > 0.2
    # Friction opposes the motion: odd in qd for a symmetric coulomb, and dissipative.
    np.testing.assert_array_equal(robot.friction(-qd)[1:], -robot.friction(qd)[1:] * [1, 0, 1, 1])
    assert robot.friction(qd) @ qd > 0 and robot.friction(-qd) @ -qd > 0
    with pytest.raises(ValueError):
        robot.friction([1.0, 2.0])


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_forward_dynamics_inverts_inverse_dynamics(convention: str) -> None:
    rng = np.random.default_rng(31 if convention == "standard" else 13)
    text = random_robot_yaml(rng, 5, convention, MIXED, motors=True, friction=True)
    robot = ReferenceRobot.from_yaml(text)
    assert all(lk.motor_inertia > 0 for lk in robot.links)
    assert all(lk.viscous > 0 or lk.coulomb_pos > 0 for lk in robot.links)
    for k in range(4):
        q, qd, qdd = rng.uniform(-np.pi, np.pi, 5), rng.uniform(-2, 2, 5), rng.uniform(-3, 3, 5)
        if k == 1:
            qd[[0, 3]] = 0.0  # Coulomb friction switched off exactly on these joints
        tau = robot.inverse_dynamics(q, qd, qdd)
        B = robot.mass_matrix(q)
        assembled = B @ qdd + robot.coriolis_vector(q, qd) + robot.gravity(q) + robot.friction(qd)
        assert err(tau, assembled, np.linalg.norm(tau)) <= 1e-15
        qdd_back = robot.forward_dynamics(q, qd, tau)
        assert err(qdd_back, qdd, np.linalg.norm(qdd)) <= 1e-11
        # Negative control: forward dynamics that forgets friction misses qdd.
        no_friction = np.linalg.solve(B, tau - robot.coriolis_vector(q, qd) - robot.gravity(q))
        assert err(no_friction, qdd, np.linalg.norm(qdd)) > 1e-4
    with pytest.raises(ValueError):
        robot.forward_dynamics(q, qd, tau[:4])


def test_forward_dynamics_closed_form_prismatic_with_motor_and_friction() -> None:
    """Vertical prismatic joint: (m + k_r^2 I_m) qdd = tau - m g - F_v qd - sign(qd) F_c."""
    m, i_m, k_r, f_v, f_p, f_n = 2.0, 1e-4, 50.0, 3.0, 1.5, 0.5
    robot = ReferenceRobot.from_yaml(
        f"links: [{{joint: prismatic, mass: {m}, motor: {{inertia: {i_m}, gear_ratio: {k_r}}},"
        f" friction: {{viscous: {f_v}, coulomb: [{f_p}, {f_n}]}}}}]"
    )
    m_eff = m + k_r**2 * i_m
    for qd, coulomb in ((0.7, f_p), (-0.7, -f_n), (0.0, 0.0)):
        tau = 30.0
        expected = (tau - m * 9.81 - f_v * qd - coulomb) / m_eff
        got = robot.forward_dynamics([0.2], [qd], [tau])
        assert got[0] == pytest.approx(expected, rel=1e-13)
    assert robot.forward_dynamics([0.2], [0.7], [30.0])[0] != pytest.approx(
        (30.0 - m * 9.81 - f_v * 0.7 - f_p) / m, rel=1e-3
    )  # negative control: the rotor's k_r^2 I_m must be in the effective mass


# ---------------------------------------------------------------------------
# Parameters
# ---------------------------------------------------------------------------

# $name placeholders: replaced by the name itself (parametric text) or by a number (literal text).
PARAM_TEMPLATE = string.Template(
    """
name: parametric
convention: modified
gravity: [$gx, 0, -9.81]
$block
links:
  - joint: revolute
    a: $len
    alpha: $ang
    d: 0.1
    theta: 0.3
    mass: $m
    com: [$len, 0.01, -0.02]
    inertia: {ixx: $ixx, iyy: 0.02, izz: 0.03, ixy: 0.001, ixz: 0, iyz: 0}
    motor: {inertia: $im, gear_ratio: $kr}
    friction: {viscous: $fv, coulomb: [$fcp, 0.2]}
  - joint: prismatic
    a: 0.4
    alpha: -pi/2
    d: $len
    theta: $ang
    mass: $m
    com: [0, 0, 0.05]
    inertia: [[$ixx, 0, 0], [0, 0.05, 0], [0, 0, 0.04]]
    friction: {coulomb: $fc}
"""
)
PARAM_DEFAULTS: dict[str, Any] = {
    "gx": 0.5, "len": 0.35, "ang": "pi/2", "m": 4.25, "ixx": 0.011, "im": "200e-6",
    "kr": -62.61, "fv": 5.8, "fcp": 2.47, "fc": 0.75,
}  # fmt: skip


def param_text(defaults: dict[str, Any] = PARAM_DEFAULTS) -> str:
    block = "parameters:\n" + "".join(f"  {k}: {v}\n" for k, v in defaults.items())
    return PARAM_TEMPLATE.substitute({k: k for k in defaults}, block=block.rstrip("\n"))


def literal_text(values: dict[str, Any]) -> str:
    return PARAM_TEMPLATE.substitute({k: str(v) for k, v in values.items()}, block="")


def same_robot(r1: ReferenceRobot, r2: ReferenceRobot) -> None:
    """Every parsed field equal, exactly."""
    assert r1.dof == r2.dof and r1.convention == r2.convention
    np.testing.assert_array_equal(r1.g, r2.g)
    for l1, l2 in zip(r1.links, r2.links):
        for field in dataclasses.fields(Link):
            np.testing.assert_array_equal(getattr(l1, field.name), getattr(l2, field.name))


def test_parameters_take_defaults_and_overrides(tmp_path: Path) -> None:
    text = param_text()
    robot = ReferenceRobot.from_yaml(text)
    assert robot.parameter_names == tuple(PARAM_DEFAULTS)
    assert robot.parameter_defaults == {k: parse_number(v) for k, v in PARAM_DEFAULTS.items()}
    assert robot.parameter_defaults["ang"] == math.pi / 2 and robot.parameter_defaults["im"] == 2e-4
    same_robot(robot, ReferenceRobot.from_yaml(literal_text(PARAM_DEFAULTS)))
    # Overrides, numbers or pi expressions, reach every field that names the parameter.
    overrides = {"m": 1.5, "len": -0.2, "ang": "-pi/3", "kr": 10, "fc": 0.1, "gx": -1.25}
    over = ReferenceRobot.from_yaml(text, params=overrides)
    same_robot(over, ReferenceRobot.from_yaml(literal_text({**PARAM_DEFAULTS, **overrides})))
    assert [lk.mass for lk in over.links] == [1.5, 1.5]
    assert over.links[0].a == over.links[0].com[0] == over.links[1].d == -0.2
    assert over.links[0].alpha == over.links[1].theta == -math.pi / 3
    assert over.parameter_defaults == robot.parameter_defaults  # defaults stay the declared ones
    assert over.parameter_values["m"] == 1.5 and over.parameter_values["fv"] == 5.8
    path = tmp_path / "param.yaml"
    path.write_text(text, encoding="utf-8")
    same_robot(ReferenceRobot.from_file(path, overrides), over)
    same_robot(ReferenceRobot.from_file(path), robot)
    q, qd, qdd = np.array([0.3, 0.1]), np.array([0.8, -0.4]), np.array([1.0, 2.0])
    np.testing.assert_array_equal(
        over.inverse_dynamics(q, qd, qdd),
        ReferenceRobot.from_yaml(literal_text({**PARAM_DEFAULTS, **overrides})).inverse_dynamics(
            q, qd, qdd
        ),
    )
    # Negative control: an override is not a no-op, and a different literal is a different robot.
    assert (
        err(over.mass_matrix(q), robot.mass_matrix(q), np.linalg.norm(robot.mass_matrix(q))) > 0.1
    )
    with pytest.raises(AssertionError):
        same_robot(over, ReferenceRobot.from_yaml(literal_text({**PARAM_DEFAULTS, "m": 1.5})))


@pytest.mark.parametrize(
    "params",
    [{"mass": 1.0}, {"M": 1.0}, {"m": "heavy"}, {"m": True}, {"m": -1.0}],
    ids=["unknown", "case", "not-a-number", "bool", "negative-mass"],
)
def test_bad_parameter_overrides_are_rejected(params: dict[str, Any], tmp_path: Path) -> None:
    with pytest.raises(ValueError):
        ReferenceRobot.from_yaml(param_text(), params=params)
    path = tmp_path / "param.yaml"
    path.write_text(param_text(), encoding="utf-8")
    with pytest.raises(ValueError):
        ReferenceRobot.from_file(path, params)


def test_parameters_without_a_block() -> None:
    plain = "links: [{mass: 1}]"
    assert ReferenceRobot.from_yaml(plain, params={}).parameter_names == ()
    with pytest.raises(ValueError, match="unknown parameter"):
        ReferenceRobot.from_yaml(plain, params={"m": 1.0})
    # An empty block is allowed; a declared but unused parameter is harmless.
    assert ReferenceRobot.from_yaml("parameters: {}\n" + plain).parameter_names == ()
    unused = ReferenceRobot.from_yaml("parameters: {k: 2}\n" + plain, params={"k": 3})
    assert unused.parameter_names == ("k",) and unused.links[0].mass == 1.0


# ---------------------------------------------------------------------------
# random_robot_yaml with motors, friction and parameters
# ---------------------------------------------------------------------------


def substitute_defaults(node: Any, defaults: dict[str, Any]) -> Any:
    """The description with every bare parameter name replaced by its default (test-side)."""
    if isinstance(node, dict):
        return {k: substitute_defaults(v, defaults) for k, v in node.items() if k != "parameters"}
    if isinstance(node, list):
        return [substitute_defaults(v, defaults) for v in node]
    if isinstance(node, str) and node in defaults:
        return defaults[node]
    return node


def used_names(node: Any) -> list[str]:
    if isinstance(node, dict):
        return [n for k, v in node.items() if k != "parameters" for n in used_names(v)]
    if isinstance(node, list):
        return [n for v in node for n in used_names(v)]
    return [node] if isinstance(node, str) else []


def test_random_robot_yaml_flags() -> None:
    seen_pair = seen_single = seen_angle_param = seen_extra_param = False
    for seed in range(12):
        convention = ("standard", "modified")[seed % 2]
        flags = {"motors": seed % 3 != 1, "friction": seed % 3 != 2, "parameters": True}
        text = random_robot_yaml(np.random.default_rng(seed), 4, convention, **flags)
        assert text == random_robot_yaml(np.random.default_rng(seed), 4, convention, **flags)
        data = yaml.safe_load(text)
        declared = data["parameters"]
        assert list(data) == [k for k in ("name", "convention", "gravity") if k in data] + [
            "parameters",
            "links",
        ]
        assert 4 <= len(declared) <= 6
        # The block is used: every declared name appears exactly once as a value.
        names = [n for n in used_names(data) if n in declared]
        assert sorted(names) == sorted(declared)
        seen_angle_param |= any(n.startswith(("alpha", "theta")) for n in declared)
        seen_extra_param |= any(n.startswith(("Im", "kr", "Fv", "Fc")) for n in declared)
        robot = ReferenceRobot.from_yaml(text)
        assert robot.parameter_names == tuple(declared)
        literal = ReferenceRobot.from_yaml(yaml.safe_dump(substitute_defaults(data, declared)))
        same_robot(robot, literal)
        # The rigid part is the robot drawn without the flags; no flag leaks into another.
        plain = random_robot_dict(np.random.default_rng(seed), 4, convention)
        for row, plain_row in zip(substitute_defaults(data, declared)["links"], plain["links"]):
            assert ("motor" in row) == flags["motors"] and ("friction" in row) == flags["friction"]
            assert {k: v for k, v in row.items() if k not in ("motor", "friction")} == plain_row
        for link in robot.links:
            if flags["motors"]:
                assert 1e-5 <= link.motor_inertia <= 1e-3 and 5 <= abs(link.gear_ratio) <= 100
            else:
                assert link.motor_inertia == 0 and link.gear_ratio == 1
            if flags["friction"]:
                assert 0 <= link.viscous <= 2
                assert 0 <= link.coulomb_pos <= 1 and 0 <= link.coulomb_neg <= 1
        for row in data["links"]:
            if "friction" in row:
                coulomb = row["friction"]["coulomb"]
                seen_pair |= isinstance(coulomb, list)
                seen_single |= not isinstance(coulomb, list)
        # Overriding the mass parameter changes exactly that link's mass.
        (mass_name,) = [n for n in declared if n.startswith("m")]
        heavier = ReferenceRobot.from_yaml(text, params={mass_name: 10.0})
        index = int(mass_name[1:]) - 1
        assert heavier.links[index].mass == 10.0
        assert [lk.mass for i, lk in enumerate(heavier.links) if i != index] == [
            lk.mass for i, lk in enumerate(robot.links) if i != index
        ]
        with pytest.raises(ValueError):
            ReferenceRobot.from_yaml(text, params={"not_declared": 1.0})
    assert seen_pair and seen_single and seen_angle_param and seen_extra_param
    # Both gear-ratio signs occur.
    ratios = [
        lk.gear_ratio
        for seed in range(5)
        for lk in ReferenceRobot.from_yaml(
            random_robot_yaml(np.random.default_rng(seed), 6, motors=True)
        ).links
    ]
    assert min(ratios) < -5 and max(ratios) > 5
    # All flags off (explicitly) is the default output, which has no new keys.
    for seed in range(3):
        default = random_robot_yaml(np.random.default_rng(seed), 3, "modified")
        explicit = random_robot_yaml(
            np.random.default_rng(seed),
            3,
            "modified",
            motors=False,
            friction=False,
            parameters=False,
        )
        assert explicit == default
        assert not {"motor", "friction", "parameters"} & set(used_names(yaml.safe_load(default)))
        assert "parameters" not in yaml.safe_load(default)


# ---------------------------------------------------------------------------
# Trees and joint frames (the YAML frame form and URDF)
# ---------------------------------------------------------------------------

ROBOTS_DIR = Path(__file__).resolve().parent.parent / "robots"


def ry(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rpy_matrix(rpy: Any) -> np.ndarray:
    """URDF's R(rpy) = Rz(yaw) Ry(pitch) Rx(roll) (test-side)."""
    return rz(rpy[2]) @ ry(rpy[1]) @ rx(rpy[0])


def rpy_of(rot: np.ndarray) -> list[float]:
    """Angles with rpy_matrix(rpy_of(R)) = R (test-side; |pitch| < pi/2 assumed)."""
    return [
        math.atan2(rot[2, 1], rot[2, 2]),
        math.asin(max(-1.0, min(1.0, -rot[2, 0]))),
        math.atan2(rot[1, 0], rot[0, 0]),
    ]


def axis_rotation(axis: Any, angle: float) -> np.ndarray:
    """Rotation by ``angle`` about the unit ``axis`` (Rodrigues, test-side)."""
    u = np.asarray(axis, dtype=float)
    k = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def inertia_matrix(spec: dict[str, Any]) -> np.ndarray:
    g = {k: parse_number(spec.get(k, 0)) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
    return np.array(
        [
            [g["ixx"], g["ixy"], g["ixz"]],
            [g["ixy"], g["iyy"], g["iyz"]],
            [g["ixz"], g["iyz"], g["izz"]],
        ]
    )


def inertia_dict(matrix: np.ndarray) -> dict[str, float]:
    return {
        "ixx": float(matrix[0, 0]), "iyy": float(matrix[1, 1]), "izz": float(matrix[2, 2]),
        "ixy": float(matrix[0, 1]), "ixz": float(matrix[0, 2]), "iyz": float(matrix[1, 2]),
    }  # fmt: skip


def dh_to_frames(path: Path) -> dict[str, Any]:
    """The DH robot file at ``path`` rewritten by hand in the frame form (test-side).

    Modified rows (Craig): A_i = Rx(alpha) Tx(a) Rz(theta) Tz(d) Rz(q) (Rz(q) and Tz(d) commute),
    so the joint origin is xyz = Rx(alpha) [a, 0, d], R = Rx(alpha) Rz(theta) about axis z, and
    the link frame is the DH frame (com and inertia unchanged).
    Standard rows: A_i = Rz(theta_i) Rz(q_i) [Tz(d_i) Tx(a_i) Rx(alpha_i)]: the body frame J_i
    sits on joint i, placed by the previous row's Tz(d) Tx(a) Rx(alpha) followed by Rz(theta_i);
    the DH frame i is J_i [Tz(d_i) Tx(a_i) Rx(alpha_i)] (named frame ``dh<i>``) and the com and
    inertia move into J_i: r' = [a_i, 0, d_i] + Rx(alpha_i) r, I' = Rx(alpha_i) I Rx(alpha_i)^T.
    """
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    standard = data.get("convention", "standard") == "standard"
    rows = data["links"]
    dh = [[parse_number(row.get(k, 0)) for k in ("a", "alpha", "d", "theta")] for row in rows]
    links, frames = [], {}
    for i, (row, (a, alpha, d, theta)) in enumerate(zip(rows, dh)):
        entry = {k: v for k, v in row.items() if k not in ("a", "alpha", "d", "theta")}
        com = np.array([parse_number(x) for x in row.get("com", [0, 0, 0])])
        inertia = inertia_matrix(row.get("inertia", {}))
        if standard:
            a_prev, alpha_prev, d_prev, _ = dh[i - 1] if i else (0.0, 0.0, 0.0, 0.0)
            xyz = [a_prev, 0.0, d_prev]
            rpy = rpy_of(rx(alpha_prev) @ rz(theta))
            entry["com"] = [float(x) for x in np.array([a, 0.0, d]) + rx(alpha) @ com]
            entry["inertia"] = inertia_dict(rx(alpha) @ inertia @ rx(alpha).T)
            frames[f"dh{i + 1}"] = {
                "parent": f"link{i + 1}",
                "xyz": [a, 0.0, d],
                "rpy": [alpha, 0, 0],
            }
        else:
            xyz = [a, -d * math.sin(alpha), d * math.cos(alpha)]
            rpy = rpy_of(rx(alpha) @ rz(theta))
        entry["origin"] = {"xyz": [float(x) for x in xyz], "rpy": [float(x) for x in rpy]}
        entry["axis"] = [0, 0, 1]
        links.append(entry)
    out = {k: v for k, v in data.items() if k not in ("links", "convention")}
    out["convention"] = "frames"
    if frames:
        out["frames"] = frames
    out["links"] = links
    return out


def compare_dynamics(
    actual: ReferenceRobot,
    expected: ReferenceRobot,
    rng: np.random.Generator,
    states: int = 3,
) -> float:
    """Largest scaled error of B, G, C, c, tau, friction, T, U over random states.

    B, G, T, U are exact to rounding (~1e-15); C, c and tau carry the reference's
    finite-difference rounding (~1e-12 between two equal robots built differently).
    """
    worst = 0.0
    n = expected.dof
    for _ in range(states):
        q, qd, qdd = rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n)
        B = expected.mass_matrix(q)
        nb, nqd = np.linalg.norm(B), np.linalg.norm(qd)
        g_scale = max(float(np.linalg.norm(expected.gravity(q))), 1e-300)
        tau = expected.inverse_dynamics(q, qd, qdd)
        errors = [
            err(actual.mass_matrix(q), B, nb),
            err(actual.gravity(q), expected.gravity(q), g_scale),
            err(actual.coriolis_matrix(q, qd), expected.coriolis_matrix(q, qd), nb * nqd),
            err(actual.coriolis_vector(q, qd), expected.coriolis_vector(q, qd), nb * nqd**2),
            err(actual.inverse_dynamics(q, qd, qdd), tau, np.linalg.norm(tau)),
            err(
                actual.friction(qd),
                expected.friction(qd),
                1.0 + np.linalg.norm(expected.friction(qd)),
            ),
            abs(actual.kinetic_energy(q, qd) - expected.kinetic_energy(q, qd)) / (nb * nqd**2),
            abs(actual.potential_energy(q) - expected.potential_energy(q)) / (1.0 + g_scale),
        ]
        worst = max(worst, *errors)
    return worst


@pytest.mark.parametrize("robot", ["puma560", "panda", "stanford", "scara"])
def test_frame_form_equals_the_dh_robot(robot: str) -> None:
    """A DH robot translated by hand into origin/rpy/axis gives the same dynamics: B and G to
    1e-13, C, c and tau to the finite differences' rounding."""
    path = ROBOTS_DIR / f"{robot}.yaml"
    dh = ReferenceRobot.from_file(path)
    data = dh_to_frames(path)
    frames = ReferenceRobot.from_yaml(yaml.safe_dump(data))
    assert frames.convention == "frames" and frames.dof == dh.dof
    assert frames.joint_names == dh.joint_names and frames.body_names == dh.body_names
    rng = np.random.default_rng(len(robot))
    assert compare_dynamics(frames, dh, rng) <= 1e-11  # measured <= 1.2e-12 over 20 states
    for _ in range(3):
        q = rng.uniform(-np.pi, np.pi, dh.dof)
        B, G = dh.mass_matrix(q), dh.gravity(q)
        assert err(frames.mass_matrix(q), B, np.linalg.norm(B)) <= 1e-13
        assert err(frames.gravity(q), G, np.linalg.norm(G) + 1e-300) <= 1e-13
    # The link frames are the same frames (named dh<i> where the body frame is on the joint).
    q = rng.uniform(-np.pi, np.pi, dh.dof)
    for i in range(dh.dof):
        name = f"dh{i + 1}" if "frames" in data else f"link{i + 1}"
        assert err(frames.frame_pose(name, q), dh.frame_pose(f"link{i + 1}", q), 1.0) <= 1e-14
        jac = dh.frame_jacobian(f"link{i + 1}", q)
        assert err(frames.frame_jacobian(name, q), jac, np.linalg.norm(jac)) <= 1e-13
    # Negative control: 1e-6 rad more roll at one joint is visible in B and G.
    data["links"][2]["origin"]["rpy"][0] += 1e-6
    wrong = ReferenceRobot.from_yaml(yaml.safe_dump(data))
    assert compare_dynamics(wrong, dh, rng, states=1) > 1e-9


def prefixed(data: dict[str, Any], prefix: str, mount: dict[str, Any]) -> list[dict[str, Any]]:
    """The links of a frame-form robot renamed ``prefix + name``; its first joint at ``mount``."""
    links = []
    for k, row in enumerate(data["links"]):
        entry = dict(row)
        entry["name"] = prefix + row.get("name", f"link{k + 1}")
        entry["joint_name"] = prefix + row.get("joint_name", f"joint{k + 1}")
        parent = row.get(
            "parent", "base" if k == 0 else data["links"][k - 1].get("name", f"link{k}")
        )
        entry["parent"] = "base" if parent == "base" else prefix + parent
        links.append(entry)
    first = links[0]["origin"]
    rot = rpy_matrix(mount["rpy"]) @ rpy_matrix(first["rpy"])
    shift = np.array(mount["xyz"]) + rpy_matrix(mount["rpy"]) @ np.array(first["xyz"])
    links[0] = dict(links[0], origin={"xyz": [float(x) for x in shift], "rpy": rpy_of(rot)})
    return links


def test_two_arms_on_one_base_are_block_diagonal() -> None:
    arm = dh_to_frames(ROBOTS_DIR / "puma560.yaml")
    arm.pop("frames")
    mounts = {
        "left_": {"xyz": [0.0, 0.6, 0.0], "rpy": [0.0, 0.0, 0.0]},
        "right_": {"xyz": [0.1, -0.6, 0.2], "rpy": [0.4, -0.3, 1.1]},
    }
    singles = {
        p: ReferenceRobot.from_yaml(yaml.safe_dump(dict(arm, links=prefixed(arm, p, m))))
        for p, m in mounts.items()
    }
    both = ReferenceRobot.from_yaml(
        yaml.safe_dump(dict(arm, links=[*prefixed(arm, "left_", mounts["left_"]),
                                        *prefixed(arm, "right_", mounts["right_"])]))
    )  # fmt: skip
    n = 6
    assert both.dof == 2 * n
    assert both.joint_names == singles["left_"].joint_names + singles["right_"].joint_names
    rng = np.random.default_rng(8)
    for _ in range(3):
        q, qd, qdd = (
            rng.uniform(-np.pi, np.pi, 2 * n),
            rng.uniform(-2, 2, 2 * n),
            rng.uniform(-3, 3, 2 * n),
        )
        B, G, C = both.mass_matrix(q), both.gravity(q), both.coriolis_matrix(q, qd)
        tau = both.inverse_dynamics(q, qd, qdd)
        nb = np.linalg.norm(B)
        assert err(B[:n, n:], 0.0, nb) <= 1e-14 and err(C[:n, n:], 0.0, nb) <= 1e-9
        for k, single in enumerate(singles.values()):
            s = slice(k * n, (k + 1) * n)
            assert err(B[s, s], single.mass_matrix(q[s]), nb) <= 1e-13
            assert err(G[s], single.gravity(q[s]), np.linalg.norm(G)) <= 1e-13
            assert (
                err(C[s, s], single.coriolis_matrix(q[s], qd[s]), nb * np.linalg.norm(qd)) <= 1e-9
            )
            t_single = single.inverse_dynamics(q[s], qd[s], qdd[s])
            assert err(tau[s], t_single, np.linalg.norm(tau)) <= 1e-9
        # Negative control: the right arm's mount turns gravity, so its G is not the left arm's.
        assert err(G[n:], singles["left_"].gravity(q[n:]), np.linalg.norm(G)) > 1e-3


def dfs_order(links: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The entries depth-first from the base, children in list order (test-side)."""
    out: list[dict[str, Any]] = []

    def visit(parent: str) -> None:
        for entry in links:
            if entry["parent"] == parent:
                out.append(entry)
                visit(entry["name"])

    visit("base")
    return out


def fold_fixed_links(data: dict[str, Any]) -> dict[str, Any]:
    """Every fixed link's mass folded into its parent by hand (numpy), its children moved up.

    Parent p (m_p, c_p, I_p) and fixed child f placed at (R, t): c_f' = R c_f + t,
    I_f' = R I_f R^T, m = m_p + m_f, c = (m_p c_p + m_f c_f') / m,
    I = I_p + m_p S(c_p - c) + I_f' + m_f S(c_f' - c), S(d) = |d|^2 1 - d d^T.
    A child of f gets the origin T(t) R · T(xyz) R(rpy).  On the base, f's mass drops out.
    """
    named = [{"joint_name": f"joint{k + 1}", **e} for k, e in enumerate(data["links"])]
    links = [dict(e) for e in dfs_order(named)]

    def shift(d: np.ndarray) -> np.ndarray:
        return d @ d * np.eye(3) - np.outer(d, d)

    while any(e["joint"] == "fixed" for e in links):
        f = next(e for e in links if e["joint"] == "fixed")
        rot, t = rpy_matrix(f["origin"]["rpy"]), np.array(f["origin"]["xyz"])
        if f["parent"] != "base":
            p = next(e for e in links if e["name"] == f["parent"])
            m_p, c_p, i_p = p["mass"], np.array(p["com"]), inertia_matrix(p["inertia"])
            m_f, c_f = f["mass"], rot @ np.array(f["com"]) + t
            i_f = rot @ inertia_matrix(f["inertia"]) @ rot.T
            m = m_p + m_f
            c = (m_p * c_p + m_f * c_f) / m
            p["mass"], p["com"] = m, [float(x) for x in c]
            p["inertia"] = inertia_dict(i_p + m_p * shift(c_p - c) + i_f + m_f * shift(c_f - c))
        for child in links:
            if child["parent"] == f["name"]:
                c_rot = rpy_matrix(child["origin"]["rpy"])
                child["parent"] = f["parent"]
                child["origin"] = {
                    "xyz": [float(x) for x in rot @ np.array(child["origin"]["xyz"]) + t],
                    "rpy": rpy_of(rot @ c_rot),
                }
        links.remove(f)
    return dict(data, links=links)


def random_trees_with_fixed_links_on_moving_links(count: int) -> list[int]:
    """Seeds whose random tree (4 DOF, 2 fixed links) hangs both fixed links on revolute ones
    (so that their rotational inertia matters to B)."""
    seeds = []
    for seed in range(100):
        data = random_robot_dict(np.random.default_rng(seed), 4, "frames", fixed=2)
        joint = {e["name"]: e["joint"] for e in data["links"]}
        if all(
            joint.get(e["parent"]) == "revolute" for e in data["links"] if e["joint"] == "fixed"
        ):
            seeds.append(seed)
    return seeds[:count]


@pytest.mark.parametrize("seed", random_trees_with_fixed_links_on_moving_links(3))
def test_fixed_joint_mass_equals_the_mass_folded_into_the_parent(seed: int) -> None:
    data = random_robot_dict(np.random.default_rng(seed), 4, "frames", fixed=2)
    assert sum(e["joint"] == "fixed" for e in data["links"]) == 2
    tree = ReferenceRobot.from_yaml(yaml.safe_dump(data))
    folded_data = fold_fixed_links(data)
    folded = ReferenceRobot.from_yaml(yaml.safe_dump(folded_data))
    assert len(tree.body_names) == 6 and len(folded.body_names) == 4
    assert tree.joint_names == folded.joint_names
    assert compare_dynamics(folded, tree, np.random.default_rng(seed)) <= 1e-9
    # Negative controls: folding without the parallel-axis terms, or dropping the fixed mass.
    naive = [dict(e) for e in folded_data["links"]]
    original = {e["name"]: e for e in data["links"]}
    for entry in naive:  # each parent keeps its own tensor: no fixed tensor, no shifts
        entry["inertia"] = original[entry["name"]]["inertia"]
    q = np.linspace(-1, 1, 4)
    B = tree.mass_matrix(q)
    no_shift = ReferenceRobot.from_yaml(yaml.safe_dump(dict(folded_data, links=naive)))
    assert err(no_shift.mass_matrix(q), B, np.linalg.norm(B)) > 1e-3
    light = dict(
        data, links=[dict(e, mass=0.0) if e["joint"] == "fixed" else e for e in data["links"]]
    )
    assert (
        err(ReferenceRobot.from_yaml(yaml.safe_dump(light)).mass_matrix(q), B, np.linalg.norm(B))
        > 1e-3
    )


def mimic_map(reduced: ReferenceRobot, full: ReferenceRobot, mimic: dict[str, Any], joint: str):
    """(G, o) with q_full = G q_reduced + o for the mimic joint ``joint`` released in ``full``."""
    G = np.zeros((full.dof, reduced.dof))
    o = np.zeros(full.dof)
    for row, name in enumerate(full.joint_names):
        if name == joint:
            G[row, reduced.joint_names.index(mimic["joint"])] = mimic["multiplier"]
            o[row] = mimic["offset"]
        else:
            G[row, reduced.joint_names.index(name)] = 1.0
    return G, o


@pytest.mark.parametrize("seed", [0, 3, 4])
def test_mimic_joint_gives_the_reduced_dynamics(seed: int) -> None:
    """B_r = G^T B G, tau_r = G^T tau(Gq + o, G qd, G qdd), C_r = G^T C G; C_r qd = c_r; skew."""
    data = random_robot_dict(
        np.random.default_rng(seed), 3, "frames", mimic=True, motors=True, friction=True
    )
    (entry,) = [e for e in data["links"] if "mimic" in e]
    k = data["links"].index(entry)
    entry["motor"] = {"inertia": 3e-4, "gear_ratio": -20.0}  # the mimic joint's drive counts too
    entry["friction"] = {"viscous": 0.7, "coulomb": [0.3, 0.2]}
    reduced = ReferenceRobot.from_yaml(yaml.safe_dump(data))
    free = {x: v for x, v in entry.items() if x != "mimic"}
    released = dict(data, links=[*data["links"][:k], free, *data["links"][k + 1 :]])
    full = ReferenceRobot.from_yaml(yaml.safe_dump(released))
    assert reduced.dof == 3 and full.dof == 4
    G, o = mimic_map(reduced, full, entry["mimic"], f"joint{k + 1}")
    rng = np.random.default_rng(seed)
    for _ in range(3):
        q, qd, qdd = rng.uniform(-np.pi, np.pi, 3), rng.uniform(-2, 2, 3), rng.uniform(-3, 3, 3)
        qf, qdf, qddf = G @ q + o, G @ qd, G @ qdd
        B = reduced.mass_matrix(q)
        nb, nqd = np.linalg.norm(B), np.linalg.norm(qd)
        assert err(B, G.T @ full.mass_matrix(qf) @ G, nb) <= 1e-13
        assert (
            err(reduced.gravity(q), G.T @ full.gravity(qf), np.linalg.norm(full.gravity(qf)))
            <= 1e-13
        )
        C = reduced.coriolis_matrix(q, qd)
        assert err(C, G.T @ full.coriolis_matrix(qf, qdf) @ G, nb * nqd) <= 1e-9
        c = reduced.coriolis_vector(q, qd)
        assert err(c, G.T @ full.coriolis_vector(qf, qdf), nb * nqd**2) <= 1e-9
        assert err(c, C @ qd, nb * nqd**2) <= 1e-9
        tau = reduced.inverse_dynamics(q, qd, qdd)
        assert err(tau, G.T @ full.inverse_dynamics(qf, qdf, qddf), np.linalg.norm(tau)) <= 1e-9
        assert err(reduced.friction(qd), G.T @ full.friction(qdf), 1.0) <= 1e-14
        N = fd_along(reduced.mass_matrix, q, qd) - 2 * C
        assert err(N + N.T, 0.0, nb * nqd) <= 1e-9
        assert reduced.kinetic_energy(q, qd) == pytest.approx(
            full.kinetic_energy(qf, qdf), rel=1e-13
        )
        # Negative control: the mimic body's coupling is not the full B's sub-block.
        keep = [full.joint_names.index(name) for name in reduced.joint_names]
        assert err(full.mass_matrix(qf)[np.ix_(keep, keep)], B, nb) > 1e-4


TIP_TREE = """
name: tip_tree
convention: frames
gravity: [0.5, -1.0, -9.7]
links:
  - {name: a1, joint_name: ja1, parent: base, axis: [0, 0, 1], origin: {xyz: [0, 0, 0.3]},
     mass: 3, com: [0.1, 0, 0.05], inertia: {ixx: 0.02, iyy: 0.03, izz: 0.025}}
  - {name: b1, joint_name: jb1, parent: a1, axis: [0.6, 0, 0.8],
     origin: {xyz: [0.2, -0.4, 0.1], rpy: [0.3, 0.2, -0.5]},
     mass: 2, com: [0.0, 0.2, 0.1], inertia: {ixx: 0.01, iyy: 0.02, izz: 0.015, ixy: 0.002}}
  - {name: a2, joint_name: ja2, parent: a1, joint: prismatic, axis: [0, 1, 0],
     origin: {xyz: [0.3, 0, 0.1], rpy: [1.0, 0, 0]},
     mass: 1.5, com: [0, 0.1, 0], inertia: {ixx: 0.01, iyy: 0.01, izz: 0.01}}
  - {name: b2, joint_name: jb2, parent: b1, joint: prismatic, axis: [1, 0, 0],
     origin: {xyz: [0.1, 0.1, 0.1], rpy: [0, 0.4, 0]},
     mimic: {joint: jb1, multiplier: 0.5, offset: 0.05},
     mass: 1.0, com: [0.05, 0, 0], inertia: {ixx: 0.004, iyy: 0.005, izz: 0.006}}
  - {name: a3, joint_name: ja3, parent: a2, axis: [1, 0, 0], origin: {xyz: [0, 0.2, 0.3], rpy: [0, -0.7, 0.2]},
     mass: 1.2, com: [0, 0, 0.1], inertia: {ixx: 0.008, iyy: 0.007, izz: 0.003, iyz: 0.001}}
  - {name: b3, joint_name: jb3, parent: b2, joint: continuous, axis: [0, 1, 0], origin: {xyz: [0.1, 0, 0]},
     mass: 0.5, com: [0, 0, 0.02], inertia: {ixx: 0.002, iyy: 0.002, izz: 0.001}}
"""


def freeze(data: dict[str, Any], values: dict[str, float]) -> dict[str, Any]:
    """Joints named in ``values`` made fixed at that value (test-side): the rotation or
    translation M(axis, v) moved into the origin, T(xyz) R(rpy) M = T(xyz') R(rpy')."""
    links = []
    for entry in data["links"]:
        entry = dict(entry)
        if entry["joint_name"] in values:
            value = values[entry["joint_name"]]
            axis = np.array(entry["axis"], dtype=float) / np.linalg.norm(entry["axis"])
            origin = entry.get("origin", {})
            xyz, rot = (
                np.array(origin.get("xyz", [0, 0, 0]), dtype=float),
                rpy_matrix(origin.get("rpy", [0, 0, 0])),
            )
            if entry.get("joint") == "prismatic":
                xyz = xyz + rot @ axis * value
            else:
                rot = rot @ axis_rotation(axis, value)
            entry["origin"] = {"xyz": [float(x) for x in xyz], "rpy": rpy_of(rot)}
            entry["joint"] = "fixed"
            entry.pop("mimic", None)
        links.append(entry)
    return dict(data, links=links)


def test_tip_and_lock_hold_joints_whose_bodies_still_count() -> None:
    data = yaml.safe_load(TIP_TREE)
    whole = ReferenceRobot.from_yaml(TIP_TREE)
    assert whole.joint_names == ("ja1", "jb1", "jb3", "ja2", "ja3")  # depth-first, file order
    assert whole.body_names == ("a1", "b1", "b2", "b3", "a2", "a3")
    # tip a3, jb1 locked at 0.3: jb2 (its mimic) held at 0.5 * 0.3 + 0.05, jb3 at 0.
    text = TIP_TREE + "tip: a3\nlock: {jb1: 0.3}\n"
    chain = ReferenceRobot.from_yaml(text)
    assert chain.joint_names == ("ja1", "ja2", "ja3")
    fixed = ReferenceRobot.from_yaml(
        yaml.safe_dump(freeze(data, {"jb1": 0.3, "jb2": 0.2, "jb3": 0.0}))
    )
    rng = np.random.default_rng(4)
    assert compare_dynamics(chain, fixed, rng) <= 1e-11
    # The same through the keyword arguments, and a lock on the path makes that joint held too.
    assert (
        compare_dynamics(
            ReferenceRobot.from_yaml(TIP_TREE, tip="a3", lock={"jb1": 0.3}), chain, rng
        )
        <= 1e-15
    )
    held = ReferenceRobot.from_yaml(TIP_TREE, tip="a3", lock={"ja2": -0.25})
    assert held.joint_names == ("ja1", "ja3")
    fixed2 = ReferenceRobot.from_yaml(
        yaml.safe_dump(freeze(data, {"ja2": -0.25, "jb1": 0, "jb2": 0.05, "jb3": 0}))
    )
    assert compare_dynamics(held, fixed2, rng) <= 1e-11
    # Links listed tip first: the path's joints are still numbered base first; without a tip
    # siblings follow the file order (a1's children are now a2 before b1).
    backwards = dict(data, links=data["links"][::-1])
    text_back = yaml.safe_dump(backwards) + "tip: a3\nlock: {jb1: 0.3}\n"
    assert compare_dynamics(ReferenceRobot.from_yaml(text_back), chain, rng) <= 1e-11
    assert ReferenceRobot.from_yaml(yaml.safe_dump(backwards)).joint_names == (
        "ja1", "ja2", "ja3", "jb1", "jb3",
    )  # fmt: skip
    # Negative controls: the held bodies' mass matters; the lock value matters.
    light = dict(
        data, links=[dict(e, mass=0) if e["name"].startswith("b") else e for e in data["links"]]
    )
    massless = ReferenceRobot.from_yaml(yaml.safe_dump(light) + "tip: a3\nlock: {jb1: 0.3}\n")
    q = np.array([0.2, 0.1, -0.4])
    assert err(massless.gravity(q), chain.gravity(q), np.linalg.norm(chain.gravity(q))) > 1e-3
    other = ReferenceRobot.from_yaml(TIP_TREE, tip="a3", lock={"jb1": 0.31})
    assert err(other.gravity(q), chain.gravity(q), np.linalg.norm(chain.gravity(q))) > 1e-5


TWIN_URDF = """<?xml version="1.0"?>
<!-- xacro leftovers in a comment are harmless: ${pi} -->
<robot name="twin" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <link name="world">
    <inertial><mass value="100"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  </link>
  <link name="l1">
    <visual><geometry><box size="1 1 1"/></geometry></visual>
    <inertial>
      <origin xyz="0.05 -0.02 0.1" rpy="0.3 -0.2 0.9"/>
      <mass value="2.5"/>
      <inertia ixx="0.03" ixy="0.001" ixz="-0.002" iyy="0.025" iyz="0.003" izz="0.02"/>
    </inertial>
  </link>
  <link name="l2">
    <inertial>
      <origin xyz="0 0.1 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.012" iyz="0" izz="0.008"/>
    </inertial>
  </link>
  <link name="flange">
    <inertial>
      <origin xyz="0.02 0 0.01" rpy="1.5708 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.0015"/>
    </inertial>
  </link>
  <link name="l3">
    <inertial>
      <origin xyz="0 0 0.08"/>
      <mass value="0.9"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="finger">
    <inertial>
      <mass value="0.1"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="5e-5"/>
    </inertial>
  </link>
  <link name="camera"/>
  <joint name="j1" type="continuous">
    <parent link="world"/><child link="l1"/>
    <origin xyz="0 0 0.3" rpy="0 0 0.2"/>
    <axis xyz="0 0 -2"/>
    <limit effort="10" velocity="2"/>
  </joint>
  <joint name="j2" type="prismatic">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.1 0 0.2" rpy="-0.4 0.1 0"/>
    <axis xyz="1 1 0"/>
    <limit lower="-0.2" upper="0.3" effort="50" velocity="0.5"/>
    <dynamics damping="3"/>
  </joint>
  <joint name="j_flange" type="fixed">
    <parent link="l2"/><child link="flange"/>
    <origin xyz="0 0.05 0.1" rpy="0.2 0 0.3"/>
    <mimic joint="j1"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="flange"/><child link="l3"/>
    <origin xyz="0 0 0.05" rpy="0 1.5708 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2" upper="2" effort="5" velocity="3"/>
  </joint>
  <joint name="j_finger" type="revolute">
    <parent link="l3"/><child link="finger"/>
    <origin xyz="0.03 0 0.1"/>
    <mimic joint="j3" multiplier="-0.5" offset="0.1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="j_camera" type="fixed">
    <parent link="l1"/><child link="camera"/>
  </joint>
</robot>
"""


def twin_yaml() -> dict[str, Any]:
    """TWIN_URDF written by hand in the frame form: axes normalised (URDF's default axis is
    x), inertial frames rotated into link axes (I = R I' R^T, test-side), continuous as
    revolute, the root's mass dropped."""

    def inertial(
        xyz: list[float], rpy: list[float], mass: float, diag: list[float], off: list[float]
    ) -> dict[str, Any]:
        local = np.array(
            [[diag[0], off[0], off[1]], [off[0], diag[1], off[2]], [off[1], off[2], diag[2]]]
        )
        rot = rpy_matrix(rpy)
        return {"mass": mass, "com": xyz, "inertia": inertia_dict(rot @ local @ rot.T)}

    s = 1 / math.sqrt(2)
    return {
        "name": "twin",
        "convention": "frames",
        "links": [
            {"name": "l1", "joint_name": "j1", "parent": "base", "joint": "continuous",
             "origin": {"xyz": [0, 0, 0.3], "rpy": [0, 0, 0.2]}, "axis": [0, 0, -1],
             **inertial([0.05, -0.02, 0.1], [0.3, -0.2, 0.9], 2.5, [0.03, 0.025, 0.02], [0.001, -0.002, 0.003])},
            {"name": "l2", "joint_name": "j2", "parent": "l1", "joint": "prismatic",
             "origin": {"xyz": [0.1, 0, 0.2], "rpy": [-0.4, 0.1, 0]}, "axis": [s, s, 0],
             **inertial([0, 0.1, 0], [0, 0, 0], 1.5, [0.01, 0.012, 0.008], [0, 0, 0])},
            {"name": "flange", "joint_name": "j_flange", "parent": "l2", "joint": "fixed",
             "origin": {"xyz": [0, 0.05, 0.1], "rpy": [0.2, 0, 0.3]},
             **inertial([0.02, 0, 0.01], [1.5708, 0, 0], 0.4, [0.001, 0.002, 0.0015], [0, 0, 0])},
            {"name": "l3", "joint_name": "j3", "parent": "flange",
             "origin": {"xyz": [0, 0, 0.05], "rpy": [0, 1.5708, 0]}, "axis": [0, -1, 0],
             **inertial([0, 0, 0.08], [0, 0, 0], 0.9, [0.004, 0.004, 0.001], [0, 0, 0])},
            {"name": "finger", "joint_name": "j_finger", "parent": "l3",
             "origin": {"xyz": [0.03, 0, 0.1]}, "axis": [1, 0, 0],
             "mimic": {"joint": "j3", "multiplier": -0.5, "offset": 0.1},
             **inertial([0, 0, 0], [0, 0, 0], 0.1, [1e-4, 1e-4, 5e-5], [0, 0, 0])},
            {"name": "camera", "joint_name": "j_camera", "parent": "l1", "joint": "fixed"},
        ],
    }  # fmt: skip


def reversed_joints(urdf: str) -> str:
    """The same URDF with its <joint> elements in the opposite order (tip first)."""
    head, *joints = urdf.split("  <joint ")
    last, tail = joints[-1].split("</robot>")
    joints[-1] = last
    return head + "".join("  <joint " + j for j in reversed(joints)) + "</robot>" + tail


def test_urdf_and_its_frame_form_twin_agree(tmp_path: Path) -> None:
    path = tmp_path / "twin.urdf"
    path.write_text(TWIN_URDF, encoding="utf-8")
    urdf = ReferenceRobot.from_file(path)
    twin = ReferenceRobot.from_yaml(yaml.safe_dump(twin_yaml()))
    assert urdf.name == "twin" and urdf.base == "world" and twin.base == "base"
    assert urdf.joint_names == twin.joint_names == ("j1", "j2", "j3")
    assert urdf.body_names == twin.body_names
    rng = np.random.default_rng(12)
    assert compare_dynamics(urdf, twin, rng) <= 1e-11
    q = rng.uniform(-1, 1, 3)
    for name in twin.body_names:
        assert err(urdf.frame_pose(name, q), twin.frame_pose(name, q), 1.0) <= 1e-15
    np.testing.assert_array_equal(urdf.frame_pose("world", q), np.eye(4))
    # Joints listed tip first: the same robot, to the last bit.
    tip_first = ReferenceRobot.from_urdf(reversed_joints(TWIN_URDF))
    assert "j_camera" in reversed_joints(TWIN_URDF).split("<joint")[1]
    assert tip_first.joint_names == urdf.joint_names
    q, qd = rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 3)
    np.testing.assert_array_equal(tip_first.mass_matrix(q), urdf.mass_matrix(q))
    np.testing.assert_array_equal(tip_first.coriolis_vector(q, qd), urdf.coriolis_vector(q, qd))
    # The base may have another name ('base: world'), freeing 'base' for a link.
    renamed = twin_yaml()
    renamed["base"] = "world"
    renamed["links"][0]["parent"] = "world"
    renamed["links"][5]["name"] = "base"
    as_urdf = ReferenceRobot.from_yaml(yaml.safe_dump(renamed))
    assert as_urdf.base == "world" and "base" in as_urdf.body_names
    assert compare_dynamics(as_urdf, twin, rng) <= 1e-15
    # Axis normalisation: [0, 0, -2] is [0, 0, -1]; a zero axis is an error.
    data = twin_yaml()
    data["links"][0]["axis"] = [0, 0, -2]
    assert compare_dynamics(ReferenceRobot.from_yaml(yaml.safe_dump(data)), twin, rng) <= 1e-15
    data["links"][0]["axis"] = [0, 0, 0]
    with pytest.raises(ValueError, match="nonzero"):
        ReferenceRobot.from_yaml(yaml.safe_dump(data))
    # Negative controls: the inertial rpy must rotate the tensor; the axis sign matters.
    unrotated = twin_yaml()
    unrotated["links"][0]["inertia"] = {
        "ixx": 0.03,
        "iyy": 0.025,
        "izz": 0.02,
        "ixy": 0.001,
        "ixz": -0.002,
        "iyz": 0.003,
    }
    assert (
        compare_dynamics(ReferenceRobot.from_yaml(yaml.safe_dump(unrotated)), urdf, rng, states=1)
        > 1e-6
    )
    flipped = twin_yaml()
    flipped["links"][2]["origin"]["rpy"] = [0.2, 0, 0.35]
    assert (
        compare_dynamics(ReferenceRobot.from_yaml(yaml.safe_dump(flipped)), urdf, rng, states=1)
        > 1e-6
    )


def urdf_with(joint_xml: str, links: str = "a b") -> str:
    body = "".join(
        f'<link name="{n}"><inertial><mass value="1"/></inertial></link>' for n in links.split()
    )
    return f'<robot name="bad">{body}{joint_xml}</robot>'


J_AB = '<joint name="j" type="revolute"><parent link="a"/><child link="b"/></joint>'


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY x "y">]><robot name="r"/>', "DOCTYPE"),
        ("<robot name='r'><link name='a'></robot>", "XML syntax"),
        ("<model/>", "root element"),
        (urdf_with(J_AB.replace("revolute", "floating")), "not supported"),
        (urdf_with(J_AB.replace("revolute", "revolut")), "did you mean 'revolute'"),
        (urdf_with(J_AB.replace('<child link="b"/>', "")), "child"),
        (urdf_with(J_AB.replace('link="b"', 'link="c"')), "unknown link"),
        (urdf_with(J_AB + J_AB.replace('"b"', '"c"'), "a b c"), "duplicate joint"),
        (urdf_with(J_AB + J_AB.replace('name="j"', 'name="k"').replace('"a"', '"c"'), "a b c"), "two parents"),
        (urdf_with(J_AB.replace("</joint>", '<axis xyz="0 0 0"/></joint>')), "nonzero"),
        (urdf_with(J_AB.replace("</joint>", '<axis xyz="0 1"/></joint>')), "3 finite numbers"),
        (urdf_with(J_AB.replace("</joint>", '<origin xyz="0 nan 0"/></joint>')), "finite"),
        (urdf_with(J_AB, "a b c"), "exactly one root"),
        (urdf_with(J_AB.replace("</joint>", '<mimic joint="q"/></joint>')), "unknown joint 'q'"),
        ('<robot name="r"><link name="a"><inertial><mass value="-1"/></inertial></link></robot>', "negative mass"),
        (urdf_with(J_AB + J_AB.replace('name="j"', 'name="k"').replace('"a"', '"x"').replace('"b"', '"a"')
                   .replace('"x"', '"b"'), "a b"), "exactly one root"),
        (urdf_with(J_AB + J_AB.replace('name="j"', 'name="k"').replace('"a"', '"c"').replace('"b"', '"d"')
                   + J_AB.replace('name="j"', 'name="m"').replace('"a"', '"d"').replace('"b"', '"c"'), "a b c d"),
         "do not hang"),
        (urdf_with(J_AB), None),  # the control: the same file without the fault loads
    ],
)  # fmt: skip
def test_bad_urdfs_are_refused(text: str, message: str | None) -> None:
    if message is None:
        assert ReferenceRobot.from_urdf(text).dof == 1
        return
    with pytest.raises(ValueError, match=message):
        ReferenceRobot.from_urdf(text)


FRAME_ROW = "{name: l1, axis: [0, 0, 1], mass: 1, inertia: {ixx: 0.1, iyy: 0.1, izz: 0.1}}"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (f"links: [{FRAME_ROW}, {{a: 0.3, mass: 1}}]", "DH keys"),
        (f"convention: modified\nlinks: [{FRAME_ROW}]", "frame form"),
        ("links: [{parent: nowhere, mass: 1}]", "unknown link 'nowhere'"),
        (f"links: [{FRAME_ROW}, {FRAME_ROW}]", "duplicate link"),
        ("links: [{joint: fixed, mass: 1}]", "no degree of freedom"),
        ("links: [{joint: fixed, mass: 1, motor: {inertia: 1}}]", "no motor"),
        ("links: [{joint: screw, axis: [1, 0, 0]}]", "joint must be one of"),
        ("links: [{axis: [0, 0, 0], mass: 1}]", "nonzero"),
        ("links: [{axis: [0, 0, 1], origin: {xyz: [0, 0]}}]", "3 numbers"),
        ("links: [{axis: [0, 0, 1], origin: {xyz: [0, 0, 0], zyx: 1}}]", "unknown keys"),
        ("links: [{axis: [0, 0, 1], mass: 1}]\ntip: link2", "did you mean 'link1'"),
        ("links: [{axis: [0, 0, 1], mass: 1}]\nlock: {jiont1: 0}", "did you mean 'joint1'"),
        ("links: [{axis: [0, 0, 1], mass: 1}, {joint: fixed}]\nlock: {joint2: 0}", "is fixed"),
        ("links: [{axis: [0, 0, 1], mass: 1}, {mimic: {joint: joint3}}]", "unknown joint 'joint3'"),
        (
            "links: [{axis: [0, 0, 1], mass: 1}, {mimic: {joint: joint3}}, {mimic: {joint: joint2}}]",
            "cycle",
        ),
        (
            "links: [{name: l1, parent: l2}, {name: l2, parent: l1}, {name: l3, parent: base}]",
            "do not hang",
        ),
        ("links: [{name: base, axis: [0, 0, 1]}]", "duplicate link"),
        (f"frames: {{tool: {{parent: l9}}}}\nlinks: [{FRAME_ROW}]", "unknown link 'l9'"),
        (f"frames: {{l1: {{parent: l1}}}}\nlinks: [{FRAME_ROW}]", "already"),
        ("links: [{a: 1, mass: 1}]\ntip: link1", "frame form"),
        ("links: [{axis: [0, 0, 1], mass: 1}]\ntip: base", "fixed base"),
        ("base: world\nlinks: [{parent: base, axis: [0, 0, 1], mass: 1}]", "unknown link 'base'"),
        ("base: world\nlinks: [{a: 1, mass: 1}]", "need links in the frame form"),
        (f"links: [{FRAME_ROW}]", None),  # the control
    ],
)
def test_bad_frame_form_files_are_refused(text: str, message: str | None) -> None:
    if message is None:
        assert ReferenceRobot.from_yaml(text).dof == 1
        return
    with pytest.raises(ValueError, match=message):
        ReferenceRobot.from_yaml(text)


def pose_velocity(robot: ReferenceRobot, name: str, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """[v; w] by a fourth-order finite difference of frame_pose along qd (test-side)."""
    pose = robot.frame_pose(name, q)
    tdot = fd_along(lambda x: robot.frame_pose(name, x), q, qd)
    skew = tdot[:3, :3] @ pose[:3, :3].T
    return np.concatenate([tdot[:3, 3], [skew[2, 1], skew[0, 2], skew[1, 0]]])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_frame_jacobians_from_the_definition(seed: int) -> None:
    data = random_robot_dict(np.random.default_rng(seed), 5, "frames", mimic=True)
    data["frames"] = {
        "tool": {
            "parent": data["links"][-1]["name"],
            "xyz": [0.1, -0.05, 0.2],
            "rpy": [0.3, 0.1, -0.2],
        }
    }
    robot = ReferenceRobot.from_yaml(yaml.safe_dump(data))
    rng = np.random.default_rng(seed)
    for name in ("tool", *robot.body_names):
        q, qd = rng.uniform(-np.pi, np.pi, 5), rng.uniform(-2, 2, 5)
        jac = robot.frame_jacobian(name, q)
        scale = (np.linalg.norm(jac) + 1.0) * np.linalg.norm(qd)
        assert jac.shape == (6, 5)
        assert err(jac @ qd, pose_velocity(robot, name, q, qd), scale) <= 1e-9
        jdot = robot.frame_jdot_qd(name, q, qd)
        assert (
            err(
                jdot,
                fd_along(lambda x, f=name, v=qd: robot.frame_jacobian(f, x) @ v, q, qd),
                scale * np.linalg.norm(qd),
            )
            <= 1e-9
        )
        rot = robot.frame_pose(name, q)[:3, :3]
        local = robot.frame_jacobian_local(name, q)
        assert (
            err(local, np.vstack([rot.T @ jac[:3], rot.T @ jac[3:]]), 1 + np.linalg.norm(jac))
            <= 1e-15
        )
        assert (
            err(robot.frame_jdot_qd(name, q, -2 * qd), 4 * jdot, 4 * scale * np.linalg.norm(qd))
            <= 1e-9
        )
    # A named frame is its parent's pose times the constant placement.
    q = rng.uniform(-1, 1, 5)
    place = np.eye(4)
    place[:3, :3], place[:3, 3] = rpy_matrix([0.3, 0.1, -0.2]), [0.1, -0.05, 0.2]
    parent = data["links"][-1]["name"]
    assert err(robot.frame_pose("tool", q), robot.frame_pose(parent, q) @ place, 1.0) <= 1e-15
    # Negative control: the tool frame moves differently from its parent's origin.
    assert err(robot.frame_jacobian("tool", q), robot.frame_jacobian(parent, q), 1.0) > 1e-3
    with pytest.raises(ValueError, match="unknown frame"):
        robot.frame_pose("tol", q)


def test_planar_2r_frame_kinematics_closed_form() -> None:
    """Planar 2R (DH): J and Jdot qd of the tip against the textbook closed form."""
    a1, a2 = 0.7, 0.45
    robot = ReferenceRobot.from_yaml(f"links: [{{a: {a1}, mass: 1}}, {{a: {a2}, mass: 1}}]")
    rng = np.random.default_rng(21)
    for _ in range(5):
        q, qd = rng.uniform(-np.pi, np.pi, 2), rng.uniform(-2, 2, 2)
        c1, s1, c12, s12 = math.cos(q[0]), math.sin(q[0]), math.cos(q.sum()), math.sin(q.sum())
        w1, w12 = qd[0], qd.sum()
        jac = np.array(
            [
                [-a1 * s1 - a2 * s12, -a2 * s12],
                [a1 * c1 + a2 * c12, a2 * c12],
                [0, 0], [0, 0], [0, 0], [1, 1],
            ]
        )  # fmt: skip
        accel = [
            -a1 * c1 * w1**2 - a2 * c12 * w12**2,
            -a1 * s1 * w1**2 - a2 * s12 * w12**2,
            0,
            0,
            0,
            0,
        ]
        assert err(robot.frame_jacobian("link2", q), jac, 1.0) <= 1e-15
        assert (
            err(robot.frame_jdot_qd("link2", q, qd), accel, (a1 + a2) * w12**2 + a1 * w1**2)
            <= 1e-11
        )
        np.testing.assert_array_equal(robot.frame_jdot_qd("link2", q, 0 * qd), np.zeros(6))
        # Negative control: the centripetal terms are not negligible.
        assert err(robot.frame_jdot_qd("link2", q, qd), 0 * jac[:, 0], 1.0) > 1e-3


def test_random_trees_are_valid_and_physical() -> None:
    seen = {"fixed": False, "prismatic": False, "mimic": False, "branch": False, "tilted": False}
    skew_tested = 0
    for seed in range(12):
        flags = {
            "mimic": seed % 2 == 0,
            "motors": seed % 3 == 0,
            "friction": seed % 3 == 1,
            "parameters": seed % 4 == 0,
        }
        text = random_robot_yaml(np.random.default_rng(seed), 4, "frames", **flags)
        assert text == random_robot_yaml(np.random.default_rng(seed), 4, "frames", **flags)
        data = yaml.safe_load(text)
        robot = ReferenceRobot.from_yaml(text)
        assert robot.dof == 4 and robot.convention == "frames"
        links = data["links"]
        seen["fixed"] |= any(e["joint"] == "fixed" and e["mass"] != 0 for e in links)
        seen["prismatic"] |= any(e["joint"] == "prismatic" for e in links)
        seen["mimic"] |= any("mimic" in e for e in links)
        parents = [e["parent"] for e in links]
        seen["branch"] |= len(set(parents)) < len(parents)
        seen["tilted"] |= any(sum(x != 0 for x in e.get("axis", [0, 0, 1])) > 1 for e in links)
        assert ("mimic" in text) == flags["mimic"] and ("parameters" in data) == flags["parameters"]
        rng = np.random.default_rng(seed)
        q, qd = rng.uniform(-np.pi, np.pi, 4), rng.uniform(-2, 2, 4)
        B = robot.mass_matrix(q)
        nb = np.linalg.norm(B)
        assert np.linalg.eigvalsh(B).min() > 1e-6 * nb
        C = robot.coriolis_matrix(q, qd)
        N = fd_along(robot.mass_matrix, q, qd) - 2 * C
        assert err(N + N.T, 0.0, nb * np.linalg.norm(qd)) <= 1e-9
        assert err(robot.coriolis_vector(q, qd), C @ qd, nb * np.linalg.norm(qd) ** 2) <= 1e-9
        b_dot = fd_along(robot.mass_matrix, q, qd)
        if np.linalg.norm(b_dot) > 1e-3 * nb * np.linalg.norm(qd):  # negative control
            skew_tested += 1
            wrong = b_dot - C
            assert err(wrong + wrong.T, 0.0, nb * np.linalg.norm(qd)) > 1e-6
    assert skew_tested >= 8
    assert all(seen.values()), seen
    # The DH outputs do not depend on the new options.
    assert random_robot_yaml(np.random.default_rng(3), 3) == yaml.safe_dump(
        random_robot_dict(np.random.default_rng(3), 3), sort_keys=False, default_flow_style=None
    )
    with pytest.raises(ValueError):
        random_robot_dict(np.random.default_rng(0), 3, "standard", mimic=True)


# ---------------------------------------------------------------------------
# Against Pinocchio on public URDFs (optional: pip install pin example-robot-data)
# ---------------------------------------------------------------------------


def pinocchio_bench(robots: bool = True):
    """(bench/reference_vs_pinocchio.py, example-robot-data's robots/ folder or None),
    or a skip naming the packages it needs."""
    from conftest import load_module, missing, require_module

    require_module("pinocchio", "pin")

    bench = load_module(
        Path(__file__).resolve().parent.parent / "bench" / "reference_vs_pinocchio.py"
    )
    try:
        return bench, bench.robots_dir() if robots else None
    except SystemExit:
        missing("public URDFs not installed: pip install example-robot-data")


@pytest.mark.parametrize(
    ("urdf", "tip", "frame"),
    [
        ("panda_description/urdf/panda.urdf", None, "panda_hand"),  # mimic finger, prismatic
        ("panda_description/urdf/panda.urdf", "panda_hand", None),  # fingers held
        ("ur_description/urdf/ur5_robot.urdf", None, "tool0"),
        ("double_pendulum_description/urdf/double_pendulum_continuous.urdf", None, None),  # nq = 2
        ("baxter_description/urdf/baxter.urdf", "left_gripper", None),  # one arm's path of a tree
    ],
)
def test_reference_agrees_with_pinocchio(urdf: str, tip: str | None, frame: str | None) -> None:
    bench, robots = pinocchio_bench()
    errors = bench.compare(robots / urdf, tip, states=2, seed=len(urdf), frame=frame)
    assert errors["B"] <= 1e-13 and errors["G"] <= 1e-13, errors
    assert errors["c"] <= 1e-10 and errors["C"] <= 1e-10 and errors["tau"] <= 1e-10, errors
    assert max(errors["pose"], errors["J"], errors["J_local"]) <= 1e-13, errors
    assert errors["Jdot_qd"] <= 1e-10, errors


def test_the_generator_moved_to_dyngen_testing_keeps_its_old_names() -> None:
    import dyngen.reference
    import dyngen.testing
    from dyngen.reference import random_robot_yaml as old_yaml

    assert old_yaml is dyngen.testing.random_robot_yaml
    assert dyngen.reference.random_tree_dict is dyngen.testing.random_tree_dict
    assert dyngen.reference.random_robot_dict is random_robot_dict
    with pytest.raises(AttributeError):
        dyngen.reference.random_robot_json  # noqa: B018  (a name that never existed)


@pytest.mark.parametrize("seed", range(6))
def test_random_trees_agree_with_pinocchio(seed: int) -> None:
    """Random trees (random parents, rpy, unit axes, prismatic joints, fixed joints carrying
    mass, a mimic joint for even seeds) written as URDF and read by both."""
    bench, _ = pinocchio_bench(robots=False)
    data = random_robot_dict(np.random.default_rng(seed), 5, "frames", mimic=seed % 2 == 0)
    errors = bench.compare_text(bench.tree_urdf(data), states=2, seed=seed)
    assert errors["B"] <= 1e-13 and errors["G"] <= 1e-13, errors
    assert max(errors["c"], errors["C"], errors["tau"], errors["Jdot_qd"]) <= 1e-10, errors
    assert max(errors["pose"], errors["J"], errors["J_local"]) <= 1e-13, errors


def test_a_mimic_of_a_fixed_joint_is_held_at_its_offset() -> None:
    """A mimic whose master is fixed (value 0) is held at q = offset, like a fixed joint there."""
    follower = yaml.safe_load(TIP_TREE)
    follower["links"][0] = dict(follower["links"][0], joint="fixed")
    follower["links"][2] = dict(
        follower["links"][2], mimic={"joint": "ja1", "multiplier": 2, "offset": 0.15}
    )
    robot = ReferenceRobot.from_yaml(yaml.safe_dump(follower))
    assert robot.joint_names == ("jb1", "jb3", "ja3")
    fixed = ReferenceRobot.from_yaml(yaml.safe_dump(freeze(follower, {"ja2": 0.15})))
    assert compare_dynamics(robot, fixed, np.random.default_rng(2)) <= 1e-11
    other = ReferenceRobot.from_yaml(yaml.safe_dump(freeze(follower, {"ja2": 0.0})))  # control
    q = np.array([0.3, -0.2, 0.5])
    assert err(other.frame_pose("a3", q), robot.frame_pose("a3", q), 1.0) > 0.1
