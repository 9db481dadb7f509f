"""Frames, Jacobians and the derivatives of the dynamics, on the expression graph.

Each quantity is held to something computed without it: poses to the reference's product of
DH matrices, Jacobians to the velocity of those poses by central differences along q̇, J̇ q̇
and every derivative to central differences of the values they differentiate (fourth-order
stencil, h = 1e-3: truncation ≈ h⁴, rounding ≈ 1e-16/h, so ≈ 1e-10 relative), B⁻¹ to the
inverse of the reference's B. Tolerances are stated per check.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT, assert_close

from dyngen.derive import Method, derive
from dyngen.derive.derivatives import (
    forward_dynamics_derivatives,
    inverse_dynamics_derivatives,
    mass_matrix_inverse,
)
from dyngen.derive.frames import frame_kinematics
from dyngen.expr import evaluate
from dyngen.load import load_robot
from dyngen.reference import ReferenceRobot

ROBOTS = ["panda", "puma560", "stanford"]
H = 1e-3


def central(f, x: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """d/dt f(x + t d) at t = 0, fourth-order central differences."""
    return (
        f(x - 2 * H * direction)
        - 8 * f(x - H * direction)
        + 8 * f(x + H * direction)
        - f(x + 2 * H * direction)
    ) / (12 * H)


class Graph:
    """Numeric evaluation of derived expressions at a state."""

    def __init__(self, dynamics):
        self.sym = dynamics.symbols

    def __call__(self, exprs, q, qd=None, qdd=None, tau=None) -> np.ndarray:
        values = {}
        for name, v in (("q", q), ("qd", qd), ("qdd", qdd), ("tau", tau)):
            if v is not None:
                values.update({f"{name}{i}": float(x) for i, x in enumerate(v)})
        flat = [e for row in exprs for e in row] if isinstance(exprs[0], tuple) else list(exprs)
        out = np.array(evaluate(flat, values))
        return out.reshape(len(exprs), -1) if isinstance(exprs[0], tuple) else out


@pytest.fixture(scope="module", params=ROBOTS)
def model(request):
    path = ROOT / "robots" / f"{request.param}.yaml"
    robot = load_robot(path).robot
    dynamics = derive(robot, Method.RECURSIVE)
    return robot, dynamics, ReferenceRobot.from_file(path), Graph(dynamics)


def states(n: int, count: int = 3):
    rng = np.random.default_rng(7)
    for _ in range(count):
        yield rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n)


def test_tip_pose_jacobians_and_jdot_qd(model):
    robot, dynamics, reference, at = model
    tip = robot.link_name(len(robot.links) - 1)
    frame = frame_kinematics(robot, dynamics.symbols, [tip])[0]
    for q, qd, _ in states(robot.dof):
        pose = at(frame.pose, q)
        assert_close(pose, reference.link_frames(q)[-1], 1e-13, "pose")
        # J q̇ = [ṗ; ω] with Ṙ Rᵀ = S(ω), by differences of the reference's pose along q̇
        rate = central(lambda x: reference.link_frames(x)[-1], q, qd)
        omega_skew = rate[:3, :3] @ pose[:3, :3].T
        twist = np.r_[rate[:3, 3], omega_skew[2, 1], omega_skew[0, 2], omega_skew[1, 0]]
        jac = at(frame.jacobian, q)
        assert_close(jac @ qd, twist, 1e-9, "J qd")
        local = at(frame.jacobian_local, q)
        rot = pose[:3, :3]
        assert_close(local, np.vstack([rot.T @ jac[:3], rot.T @ jac[3:]]), 1e-13, "local")
        jdot = central(lambda x: at(frame.jacobian, x) @ qd, q, qd)
        assert_close(at(frame.jacobian_dot_qd, q, qd), jdot, 1e-8, "Jdot qd")


def test_inverse_dynamics_derivatives(model):
    robot, dynamics, reference, at = model
    d_dq, d_dqd = inverse_dynamics_derivatives(dynamics)
    tau = dynamics.inverse_dynamics
    for q, qd, qdd in states(robot.dof):
        qd = qd + 0.5 * np.sign(qd)  # keep every q̇ away from the Coulomb step at 0
        got_q, got_qd = at(d_dq, q, qd, qdd), at(d_dqd, q, qd, qdd)
        for k in range(robot.dof):
            e = np.eye(robot.dof)[k]
            assert_close(got_q[:, k], central(lambda x: at(tau, x, qd, qdd), q, e), 1e-8, "dq")
            assert_close(got_qd[:, k], central(lambda x: at(tau, q, x, qdd), qd, e), 1e-8, "dqd")
        # and the reference's own τ (its C q̇ comes from differences: ≈ 1e-9, so 1e-5 here)
        k = robot.dof - 1
        e = np.eye(robot.dof)[k]
        ref = central(lambda x: reference.inverse_dynamics(x, qd, qdd), q, e)
        assert_close(got_q[:, k], ref, 1e-5, "dq against the reference")


def test_forward_dynamics_derivatives_and_inverse_mass_matrix(model):
    robot, dynamics, reference, at = model
    pair = forward_dynamics_derivatives(dynamics)
    assert pair is not None
    d_dq, d_dqd = pair
    b_inverse = mass_matrix_inverse(dynamics)
    assert b_inverse is not None
    qdd = dynamics.forward_dynamics
    for q, qd, tau in states(robot.dof):
        qd = qd + 0.5 * np.sign(qd)
        inverse = at(b_inverse, q)
        assert_close(inverse @ reference.mass_matrix(q), np.eye(robot.dof), 1e-10, "B^-1 B")
        assert_close(inverse, inverse.T, 0.0, "symmetric")
        got_q, got_qd = at(d_dq, q, qd, tau=tau), at(d_dqd, q, qd, tau=tau)
        for k in range(robot.dof):
            e = np.eye(robot.dof)[k]
            fd_q = central(lambda x: at(qdd, x, qd, tau=tau), q, e)
            fd_qd = central(lambda x: at(qdd, q, x, tau=tau), qd, e)
            assert_close(got_q[:, k], fd_q, 1e-7, "dqdd/dq")
            assert_close(got_qd[:, k], fd_qd, 1e-7, "dqdd/dqd")


def test_generated_c_computes_what_the_graph_does(tmp_path):
    """The compiled functions (strict flags) equal the expressions verified above, to 1e-12."""
    from conftest import compile_shared, run_generate

    from dyngen.check import CDynamics

    path = ROOT / "robots" / "panda.yaml"
    run_generate(path, tmp_path, "-t", "c", "--derivatives", "--frames", "link7,link4")
    lib = CDynamics(compile_shared(tmp_path / "panda_dynamics.c"), "panda", 7)
    robot = load_robot(path).robot
    dynamics = derive(robot, Method.RECURSIVE)
    at = Graph(dynamics)
    frames = frame_kinematics(robot, dynamics.symbols, ["link7", "link4"])
    d_tau = inverse_dynamics_derivatives(dynamics)
    d_qdd = forward_dynamics_derivatives(dynamics)
    assert d_qdd is not None
    for q, qd, qdd in states(7):
        n = (7, 7)
        for got, want in zip(lib.call("inverse_dynamics_derivatives", [q, qd, qdd], [n, n]), d_tau):
            assert_close(got, at(want, q, qd, qdd), 1e-12, "dtau")
        for got, want in zip(lib.call("forward_dynamics_derivatives", [q, qd, qdd], [n, n]), d_qdd):
            assert_close(got, at(want, q, qd, tau=qdd), 1e-11, "dqdd")
        (b_inverse,) = lib.call("mass_matrix_inverse", [q], [n])
        assert_close(b_inverse @ lib.mass_matrix(q), np.eye(7), 1e-12, "Binv")
        for frame in frames:
            name = frame.name
            (pose,) = lib.call(f"pose_{name}", [q], [(4, 4)])
            assert_close(pose, at(frame.pose, q), 1e-13, f"pose {name}")
            (jac,) = lib.call(f"jacobian_{name}", [q], [(6, 7)])
            assert_close(jac, at(frame.jacobian, q), 1e-13, f"J {name}")
            (local,) = lib.call(f"jacobian_local_{name}", [q], [(6, 7)])
            assert_close(local, at(frame.jacobian_local, q), 1e-13, f"J local {name}")
            (acc,) = lib.call(f"jacobian_dot_qd_{name}", [q, qd], [(6,)])
            assert_close(acc, at(frame.jacobian_dot_qd, q, qd), 1e-12, f"Jdot qd {name}")


def test_numpy_module_has_the_same_functions_batched(tmp_path):
    """The Python target's frames and derivatives: the C values, one state and batched; the
    two-output functions return a pair."""
    from conftest import compile_shared, load_module, run_generate

    from dyngen.check import CDynamics

    path = ROOT / "robots" / "panda.yaml"
    run_generate(path, tmp_path, "--derivatives")
    lib = CDynamics(compile_shared(tmp_path / "panda_dynamics.c"), "panda", 7)
    module = load_module(tmp_path / "panda_dynamics.py")
    rng = np.random.default_rng(9)
    q, qd, qdd = (rng.uniform(-1, 1, (300, 7)) for _ in range(3))
    n = (7, 7)
    batch_tau = module.inverse_dynamics_derivatives(q, qd, qdd)
    batch_qdd = module.forward_dynamics_derivatives(q, qd, qdd)
    batch_pose, batch_jdot = module.pose_link7(q), module.jacobian_dot_qd_link7(q, qd)
    assert batch_pose.shape == (300, 4, 4) and batch_jdot.shape == (300, 6)
    for k in (0, 1, 299):
        one = module.inverse_dynamics_derivatives(q[k], qd[k], qdd[k])
        assert isinstance(one, tuple) and len(one) == 2
        for got, batch, want in zip(
            one, batch_tau, lib.call("inverse_dynamics_derivatives", [q[k], qd[k], qdd[k]], [n, n])
        ):
            assert_close(got, want, 1e-12, "dtau one")
            assert_close(batch[k], want, 1e-12, "dtau batch")
        for batch, want in zip(
            batch_qdd, lib.call("forward_dynamics_derivatives", [q[k], qd[k], qdd[k]], [n, n])
        ):
            assert_close(batch[k], want, 1e-11, "dqdd batch")
        assert_close(
            module.mass_matrix_inverse(q[k]),
            lib.call("mass_matrix_inverse", [q[k]], [n])[0],
            1e-12,
            "Binv",
        )
        assert_close(batch_pose[k], lib.call("pose_link7", [q[k]], [(4, 4)])[0], 1e-13, "pose")
        assert_close(
            module.jacobian_link7(q[k]), lib.call("jacobian_link7", [q[k]], [(6, 7)])[0], 1e-13, "J"
        )
        assert_close(
            batch_jdot[k],
            lib.call("jacobian_dot_qd_link7", [q[k], qd[k]], [(6,)])[0],
            1e-12,
            "Jdot",
        )


def test_named_frame_on_a_dh_robot(tmp_path):
    """A robot file's ``frames:`` entry on a DH link: pose and Jacobian as the reference has them."""
    from conftest import compile_shared, run_generate

    from dyngen.check import CDynamics

    text = (ROOT / "robots" / "puma560.yaml").read_text() + (
        "\nframes:\n  tool: {parent: link6, xyz: [0.01, -0.02, 0.15], rpy: [0.1, pi/2, -0.3]}\n"
    )
    path = tmp_path / "puma560.yaml"
    path.write_text(text)
    run_generate(path, tmp_path, "-t", "c", "--frames", "tool,link3")
    lib = CDynamics(compile_shared(tmp_path / "puma560_dynamics.c"), "puma560", 6)
    reference = ReferenceRobot.from_file(path)
    for q, qd, _ in states(6):
        for name in ("tool", "link3"):
            (pose,) = lib.call(f"pose_{name}", [q], [(4, 4)])
            assert_close(pose, reference.frame_pose(name, q), 1e-13, f"pose {name}")
            (jac,) = lib.call(f"jacobian_{name}", [q], [(6, 6)])
            assert_close(jac, reference.frame_jacobian(name, q), 1e-12, f"J {name}")
            (local,) = lib.call(f"jacobian_local_{name}", [q], [(6, 6)])
            expected = reference.frame_jacobian_local(name, q)
            assert_close(local, expected, 1e-12, f"J local {name}")
            (acc,) = lib.call(f"jacobian_dot_qd_{name}", [q, qd], [(6,)])
            assert_close(acc, reference.frame_jdot_qd(name, q, qd), 1e-8, f"Jdot qd {name}")


@pytest.mark.parametrize("seed", [3, 4, 5])
def test_local_jacobian_is_the_base_jacobian_in_frame_axes(seed):
    """The local Jacobian's own pass (frame to base in the frame's axes) against R_0Fᵀ J of
    the base-axes Jacobian, which the reference checks by differences, on random trees with
    a mimic joint, prismatic joints, fixed links and arbitrary axes, for every link frame."""
    import yaml

    from dyngen.load import parse_robot
    from dyngen.testing import random_robot_dict

    rng = np.random.default_rng(seed)
    data = random_robot_dict(rng, 5, "frames", mimic=True)
    robot = parse_robot(yaml.safe_dump(data)).robot
    dynamics = derive(robot, Method.RECURSIVE)
    at = Graph(dynamics)
    names = [robot.link_name(i) for i in range(len(robot.links))]
    frames = frame_kinematics(robot, dynamics.symbols, names)
    for q, _, _ in states(robot.dof, 2):
        for frame in frames:
            rot = at(frame.pose, q)[:3, :3]
            jac = at(frame.jacobian, q)
            expected = np.vstack([rot.T @ jac[:3], rot.T @ jac[3:]])
            assert_close(at(frame.jacobian_local, q), expected, 1e-13, f"local {frame.name}")
