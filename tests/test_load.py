"""The loader reads numbers exactly and validates what it reads."""

import math

import numpy as np
import pytest

from dyngen.errors import InputError
from dyngen.kinematics import rot_x
from dyngen.linalg import principal_moments
from dyngen.load import parse_robot
from dyngen.quantity import QuantityError, cos_sin, parse_quantity

ONE_LINK = """name: arm
links:
  - joint: revolute
    alpha: {alpha}
    mass: {mass}
    com: [0, 0, 0.1]
    inertia: {{ixx: 0.1, iyy: 0.1, izz: 0.1}}
"""


@pytest.mark.parametrize(
    "text, value",
    [
        ("1e-3", 1e-3),
        ("2.5E+2", 250.0),
        (".5", 0.5),
        ("3", 3.0),
        ("-pi/2", -math.pi / 2),
        ("3*pi/4", 0.75 * math.pi),
        ("(1 + 2) * -0.5", -1.5),
        ("pi*pi", math.pi**2),
    ],
)
def test_numbers(text, value):
    assert parse_quantity(text).value == pytest.approx(value, rel=1e-15)


@pytest.mark.parametrize("text", ["__import__('os')", "1/0", "pi/", "", "nan", ".inf", "2 pi", "e"])
def test_bad_numbers_are_refused(text):
    with pytest.raises(QuantityError):
        parse_quantity(text)


def test_pi_multiples_are_exact():
    assert parse_quantity("-pi/2").quarter_turns == -1
    assert parse_quantity("pi").quarter_turns == 2
    assert parse_quantity("pi/3").quarter_turns is None
    assert parse_quantity("0.5").pi_multiple is None


@pytest.mark.parametrize("alpha", ["pi/2", "1.5707963267948966"])
def test_quarter_turns_fold_to_exact_rotations(alpha):
    robot = parse_robot(ONE_LINK.format(alpha=alpha, mass=1)).robot
    rot, _ = rot_x(*cos_sin(robot.links[0].alpha))
    assert rot == ((1.0, 0.0, 0.0), (0.0, 0.0, -1.0), (0.0, 1.0, 0.0))  # no 6e-17 residue


def test_near_quarter_turn_warns():
    result = parse_robot(ONE_LINK.format(alpha="1.5708", mass=1))
    assert len(result.warnings) == 1
    w = result.warnings[0]
    assert (w.line, w.key) == (4, "links[0].alpha") and "pi/2" in w.message


def test_scientific_mass_is_a_number():
    assert parse_robot(ONE_LINK.format(alpha=0, mass="1e-3")).robot.links[0].mass == 1e-3


def test_errors_carry_line_and_key():
    with pytest.raises(InputError) as exc:
        parse_robot(ONE_LINK.format(alpha=0, mass="heavy"), "arm.yaml")
    (d,) = exc.value.diagnostics
    assert (d.file, d.line, d.column, d.key) == ("arm.yaml", 5, 11, "links[0].mass")
    assert str(d).startswith("arm.yaml:5:11: links[0].mass: cannot read 'heavy'")


def test_principal_moments_match_known_rotation():
    c, s = math.cos(0.3), math.sin(0.3)
    d = (1.0, 2.0, 4.0)
    # R diag(d) Rᵀ for a rotation about z
    m = (
        (c * c * d[0] + s * s * d[1], c * s * (d[0] - d[1]), 0.0),
        (c * s * (d[0] - d[1]), s * s * d[0] + c * c * d[1], 0.0),
        (0.0, 0.0, d[2]),
    )
    assert principal_moments(m) == pytest.approx(d, rel=1e-12)


def test_tiny_numbers_parameters_in_3x3_inertia_and_key_paths():
    text = """name: arm
parameters: {ixx: 0.1}
links:
  - joint: revolute
    mass: 1e-31
    inertia: [[ixx, 0, 0], [0, 0.1, 0], [0, 0, 0.1]]
    friction: {coulomb: [0.1, -0.2]}
"""
    with pytest.raises(InputError) as exc:
        parse_robot(text)
    (d,) = exc.value.diagnostics
    assert d.key == "links[0].friction.coulomb[1]" and "negative" in d.message
    robot = parse_robot(text.replace("-0.2", "0.2")).robot
    assert robot.links[0].mass == 1e-31 and robot.links[0].inertia[0][0].name == "ixx"


def _one_link_inertia(inertia: str) -> str:
    return f"""name: arm
links:
  - joint: revolute
    mass: 1.0
    inertia: {inertia}
"""


def test_coinciding_principal_moments_are_not_refused_for_round_off():
    # exact eigenvalues: −(1e-15)²/0.35 ≈ −3e-30, 0, 0.35: positive semi-definite to round-off
    # (refused before as "negative principal moment -1.4e-09"; no body has it: a triangle warning)
    loaded = parse_robot(_one_link_inertia("{ixx: 0, iyy: 0.35, izz: 0, ixy: 1.0e-15}"), "a.yaml")
    assert len(loaded.warnings) == 1 and "triangle inequality" in loaded.warnings[0].message
    # a thin rod along x with a stray product: (≈0, 0.35, 0.35) meets the triangle inequality
    loaded = parse_robot(
        _one_link_inertia("{ixx: 0, iyy: 0.35, izz: 0.35, iyz: 1.0e-15}"), "a.yaml"
    )
    assert loaded.warnings == []
    # a real violation is still reported
    with pytest.raises(InputError) as exc:
        parse_robot(_one_link_inertia("{ixx: 0, iyy: 0.35, izz: 0, ixy: 0.01}"), "a.yaml")
    assert "negative principal moment" in str(exc.value)
    loaded = parse_robot(_one_link_inertia("{ixx: 0.1, iyy: 0.1, izz: 0.35}"), "a.yaml")
    assert len(loaded.warnings) == 1 and "triangle" in loaded.warnings[0].message


def test_principal_moments_of_nearly_coinciding_moments():
    """eigvalsh against the characteristic polynomial's roots of a rotated diag(d)."""
    rng = np.random.default_rng(3)
    for d in [(0.0, 0.35, 0.35), (1e-12, 1.0, 1.0 + 1e-12), (2.0, 2.0, 2.0)]:
        axes, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        m = axes @ np.diag(d) @ axes.T
        assert principal_moments(m) == pytest.approx(sorted(d), abs=4e-15 * max(d))
