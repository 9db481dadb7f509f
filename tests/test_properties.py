"""Structural properties of the generated model, and the textbook 2R closed form."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from conftest import ROOT, assert_close, random_state, robot_names, robot_params

from dyngen.derive import derive
from dyngen.expr import evaluate
from dyngen.load import load_robot


@pytest.mark.parametrize("name", robot_names())
def test_structure(bundled, name):
    """B = Bᵀ ≻ 0; Ḃ − 2C skew-symmetric; c = C q̇; τ = B q̈ + C q̇ + G + τ_f; h = C q̇ + G + τ_f;
    T = ½ q̇ᵀ B q̇."""
    c_code, _ = bundled(name)
    rng = np.random.default_rng(7)
    for _ in range(5):
        q, qd, qdd = random_state(rng, c_code.dof)
        b = c_code.mass_matrix(q)
        assert np.array_equal(b, b.T)
        assert np.linalg.eigvalsh(b).min() > 0
        h = 1e-6
        b_dot = (c_code.mass_matrix(q + h * qd) - c_code.mass_matrix(q - h * qd)) / (2 * h)
        n = b_dot - 2 * c_code.coriolis_matrix(q, qd)
        assert_close(n + n.T, np.zeros_like(n), 1e-6 * max(1.0, np.abs(n).max()), f"{name} skew")
        c = c_code.coriolis_matrix(q, qd)
        assert_close(c @ qd, c_code.coriolis_vector(q, qd), 1e-12, f"{name} C qd")
        assert_close(
            b @ qdd + c @ qd + c_code.gravity(q) + c_code.friction(qd),
            c_code.inverse_dynamics(q, qd, qdd),
            1e-12,
            f"{name} tau",
        )
        assert_close(
            c @ qd + c_code.gravity(q) + c_code.friction(qd),
            c_code.bias_torques(q, qd),
            1e-12,
            f"{name} bias",
        )
        assert_close(c_code.kinetic_energy(q, qd), 0.5 * qd @ b @ qd, 1e-12, f"{name} T")


@pytest.mark.parametrize("path", robot_params())
def test_recursive_route_equals_lagrangian_route(path):
    robot = load_robot(path).robot
    recursive, lagrange = derive(robot, "recursive"), derive(robot, "lagrange")
    rng = np.random.default_rng(3)
    q, qd, qdd = random_state(rng, robot.dof)
    env = {
        f"{s}{i}": v[i] for s, v in (("q", q), ("qd", qd), ("qdd", qdd)) for i in range(robot.dof)
    }
    for quantity in (
        "mass_matrix",
        "coriolis_matrix",
        "coriolis_vector",
        "gravity",
        "inverse_dynamics",
        "bias_torques",
    ):
        a, b = getattr(recursive, quantity), getattr(lagrange, quantity)
        flat = (lambda m: [e for row in m for e in row]) if isinstance(a[0], tuple) else list
        assert_close(evaluate(flat(a), env), evaluate(flat(b), env), 1e-11, quantity)


def test_planar_2r_closed_form(bundled):
    """Siciliano et al., Robotics (2009), eq. 7.82, with the link data of robots/planar2r.yaml."""
    data = yaml.safe_load((ROOT / "robots" / "planar2r.yaml").read_text())
    (l1, l2) = data["links"]
    a1, a2 = float(l1["a"]), float(l2["a"])
    m1, m2 = float(l1["mass"]), float(l2["mass"])
    # centre of mass at distance ℓ_i from joint i: com_x = ℓ_i − a_i in the distal frame
    ell1, ell2 = a1 + float(l1["com"][0]), a2 + float(l2["com"][0])
    i1, i2 = float(l1["inertia"]["izz"]), float(l2["inertia"]["izz"])
    g = -float(data["gravity"][1])
    c_code, numpy_module = bundled("planar2r")
    rng = np.random.default_rng(0)
    for _ in range(10):
        q, qd, _qdd = random_state(rng, 2)
        c2, s2 = np.cos(q[1]), np.sin(q[1])
        b11 = i1 + m1 * ell1**2 + i2 + m2 * (a1**2 + ell2**2 + 2 * a1 * ell2 * c2)
        b12 = i2 + m2 * (ell2**2 + a1 * ell2 * c2)
        b22 = i2 + m2 * ell2**2
        h = -m2 * a1 * ell2 * s2
        big_c = np.array([[h * qd[1], h * (qd[0] + qd[1])], [-h * qd[0], 0.0]])
        c12 = np.cos(q[0] + q[1])
        grav = np.array(
            [(m1 * ell1 + m2 * a1) * g * np.cos(q[0]) + m2 * ell2 * g * c12, m2 * ell2 * g * c12]
        )
        for impl in (c_code, numpy_module):
            assert_close(impl.mass_matrix(q), [[b11, b12], [b12, b22]], 1e-13, "B")
            assert_close(impl.coriolis_matrix(q, qd), big_c, 1e-13, "C")
            assert_close(impl.gravity(q), grav, 1e-13, "G")
