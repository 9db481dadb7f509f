"""The tree model: joint frames, branches and mimic joints through the whole derivation.

Robots are built here as models (no front end involved): the bundled Panda's modified-DH
rows written as URDF-style joint frames, two such arms on one base, and an arm with a mimic
finger pair. What each test holds the pipeline to is computed independently of it: the
DH robot's dynamics are checked against the numeric reference in test_dynamics.py, and the
tree's expected blocks, projections Gᵀ B G and skew-symmetry are formed here with NumPy.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from conftest import ROOT, assert_close, load_module

from dyngen.emit import Target
from dyngen.load import load_robot
from dyngen.model import Convention, Friction, JointFrame, JointType, Link, Mimic, Robot
from dyngen.pipeline import GenerateConfig, code_unit, generate_sources
from dyngen.quantity import cos_sin

PANDA = ROOT / "robots" / "panda.yaml"


def _rx(c: float, s: float) -> np.ndarray:
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rz(c: float, s: float) -> np.ndarray:
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def frames_twin(robot: Robot) -> Robot:
    """A modified-DH chain written as joint frames: A_i = [Rx(α) Rz(θ) | (a, −sα d, cα d)] Rz(q)."""
    assert robot.convention is Convention.MODIFIED
    links = []
    for link in robot.links:
        ca, sa = cos_sin(link.alpha)
        ct, st = cos_sin(link.theta)
        a, d = float(link.a), float(link.d)
        rotation = _rx(ca, sa) @ _rz(ct, st)
        frame = JointFrame(
            translation=(a, -sa * d, ca * d),
            rotation=tuple(tuple(float(x) for x in row) for row in rotation),
            axis=(0.0, 0.0, 1.0),
        )
        links.append(replace(link, a=0.0, d=0.0, frame=frame))
    return replace(robot, convention=Convention.FRAMES, links=tuple(links))


def numpy_module(robot: Robot, tmp_path, name: str):
    sources = generate_sources(
        replace(robot, name=name), GenerateConfig(targets=(Target.NUMPY,), prefix=name)
    )
    path = tmp_path / f"{name}_dynamics.py"
    path.write_text(sources[f"{name}_dynamics.py"])
    return load_module(path)


def states(dof: int, count: int = 4, seed: int = 5):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        yield rng.uniform(-np.pi, np.pi, dof), rng.uniform(-2, 2, dof), rng.uniform(-3, 3, dof)


@pytest.fixture(scope="module")
def panda() -> Robot:
    return load_robot(PANDA).robot


def test_joint_frames_give_the_dh_dynamics_and_the_same_operation_counts(panda, tmp_path):
    twin = frames_twin(panda)
    dh, frames = numpy_module(panda, tmp_path, "dh"), numpy_module(twin, tmp_path, "frames")
    for q, qd, qdd in states(7):
        for name, args in (
            ("mass_matrix", (q,)),
            ("gravity", (q,)),
            ("coriolis_matrix", (q, qd)),
            ("inverse_dynamics", (q, qd, qdd)),
            ("forward_dynamics", (q, qd, qdd)),
        ):
            assert_close(getattr(frames, name)(*args), getattr(dh, name)(*args), 1e-12, name)
    counts = {}
    for robot in (panda, twin):
        unit = code_unit(robot, GenerateConfig(targets=(Target.NUMPY,)))
        counts[robot.convention] = {f.spec.name: f.program.operations for f in unit.functions}
    assert counts[Convention.FRAMES] == counts[Convention.MODIFIED]


def two_arms(panda: Robot, offset: float = 0.6) -> Robot:
    """Two Pandas on one base, the second 0.6 m along y and turned by 90° about z."""
    arm = frames_twin(panda).links
    first = arm[0].frame
    assert first is not None
    turned = _rz(0.0, 1.0) @ np.array(first.rotation)
    second_root = replace(
        first,
        translation=(first.translation[0], first.translation[1] + offset, first.translation[2]),
        rotation=tuple(tuple(float(x) for x in row) for row in turned),
    )
    n = len(arm)
    second = [replace(arm[0], frame=second_root, parent=-1)]
    second += [replace(link, parent=n + i) for i, link in enumerate(arm[1:])]
    return replace(frames_twin(panda), links=arm + tuple(second))


def test_two_arms_on_one_base_are_two_independent_arms(panda, tmp_path):
    tree = two_arms(panda)
    assert tree.parents == (-1, 0, 1, 2, 3, 4, 5, -1, 7, 8, 9, 10, 11, 12)
    both, one = numpy_module(tree, tmp_path, "tree"), numpy_module(panda, tmp_path, "arm")
    for (q1, qd1, qdd1), (q2, qd2, qdd2) in zip(states(7, seed=1), states(7, seed=2)):
        q, qd, qdd = np.r_[q1, q2], np.r_[qd1, qd2], np.r_[qdd1, qdd2]
        b = both.mass_matrix(q)
        assert_close(b[:7, :7], one.mass_matrix(q1), 1e-12, "B first arm")
        assert_close(b[7:, 7:], one.mass_matrix(q2), 1e-12, "B second arm")
        assert np.all(b[:7, 7:] == 0.0) and np.all(b[7:, :7] == 0.0)
        expected_tau = np.r_[
            one.inverse_dynamics(q1, qd1, qdd1), one.inverse_dynamics(q2, qd2, qdd2)
        ]
        assert_close(both.inverse_dynamics(q, qd, qdd), expected_tau, 1e-12, "tau")
        c = both.coriolis_matrix(q, qd)
        assert_close(c[7:, 7:], one.coriolis_matrix(q2, qd2), 1e-12, "C second arm")
        assert np.all(c[:7, 7:] == 0.0)
        expected_qdd = np.r_[
            one.forward_dynamics(q1, qd1, qdd1), one.forward_dynamics(q2, qd2, qdd2)
        ]
        assert_close(both.forward_dynamics(q, qd, qdd), expected_qdd, 1e-10, "qdd")
        # the base offset and turn change gravity's direction in the second arm's frames only
        # by a turn about the vertical: G is the same
        assert_close(both.gravity(q)[7:], one.gravity(q2), 1e-12, "G second arm")


def test_forward_dynamics_of_a_tree_costs_its_branches_not_a_long_chain(panda):
    """LTDL on a tree: no fill-in across branches (Featherstone's branch-induced sparsity)."""

    def forward_operations(robot: Robot) -> int:
        unit = code_unit(robot, GenerateConfig(targets=(Target.NUMPY,)))
        return next(
            f.program.operations for f in unit.functions if f.spec.name == "forward_dynamics"
        )

    arm = forward_operations(panda)
    tree = forward_operations(two_arms(panda))
    chain = forward_operations(replace(panda, links=panda.links + panda.links))
    assert tree <= 2 * arm + 10, (tree, arm)
    assert tree < chain, (tree, chain)


def with_fingers(panda: Robot, mimic: bool) -> Robot:
    """The Panda with two prismatic fingers on link 7, the second mimicking the first (−1×)."""
    twin = frames_twin(panda)
    finger = Link(
        joint=JointType.PRISMATIC,
        mass=0.015,
        com=(0.0, 0.01, 0.02),
        inertia=((2e-6, 0.0, 0.0), (0.0, 2e-6, 0.0), (0.0, 0.0, 1e-6)),
        parent=6,
        frame=JointFrame(
            (0.0, 0.0, 0.1654), ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)), (0.0, 1.0, 0.0)
        ),
        name="finger1",
        joint_name="finger_joint1",
    )
    second = replace(
        finger,
        frame=replace(
            finger.frame,
            axis=(0.0, -1.0, 0.0),
            rotation=((-1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, 1.0)),
        ),
        name="finger2",
        joint_name="finger_joint2",
        mimic=Mimic(7, -1.0 if mimic else 1.0, 0.01) if mimic else None,
    )
    return replace(twin, links=(*twin.links, finger, second))


def test_mimic_joint_gives_the_projected_dynamics(panda, tmp_path):
    """B_r = Gᵀ B G, τ_r = Gᵀ τ(G q + o, G q̇, G q̈), C_r = Gᵀ C G for the released twin."""
    reduced, released = with_fingers(panda, True), with_fingers(panda, False)
    assert reduced.dof == 8 and released.dof == 9
    r, f = numpy_module(reduced, tmp_path, "reduced"), numpy_module(released, tmp_path, "released")
    g = np.zeros((9, 8))
    g[:8, :8] = np.eye(8)
    g[8, 7] = -1.0
    offset = np.zeros(9)
    offset[8] = 0.01
    for q, qd, qdd in states(8):
        qf, qdf, qddf = g @ q + offset, g @ qd, g @ qdd
        assert_close(r.mass_matrix(q), g.T @ f.mass_matrix(qf) @ g, 1e-12, "B")
        assert_close(r.gravity(q), g.T @ f.gravity(qf), 1e-12, "G")
        assert_close(r.coriolis_matrix(q, qd), g.T @ f.coriolis_matrix(qf, qdf) @ g, 1e-12, "C")
        assert_close(
            r.inverse_dynamics(q, qd, qdd), g.T @ f.inverse_dynamics(qf, qdf, qddf), 1e-12, "tau"
        )
        tau = r.inverse_dynamics(q, qd, qdd)
        assert_close(r.forward_dynamics(q, qd, tau), qdd, 1e-9, "qdd round trip")
        # Ḃ − 2C skew, Ḃ by a central difference along q̇
        h = 1e-6
        b_dot = (r.mass_matrix(q + h * qd) - r.mass_matrix(q - h * qd)) / (2 * h)
        n = b_dot - 2 * r.coriolis_matrix(q, qd)
        assert_close(n + n.T, np.zeros((8, 8)), 1e-7, "skew")


def test_mimic_regressor_reproduces_the_torques(panda, tmp_path):
    robot = with_fingers(panda, True)
    module = numpy_module(robot, tmp_path, "mimic")
    unit = code_unit(robot, GenerateConfig(targets=(Target.NUMPY,)))
    pi = np.array(unit.standard)
    assert len(pi) == 10 * 9 + 4 * 8
    for q, qd, qdd in states(8):
        assert_close(
            module.regressor(q, qd, qdd) @ pi, module.inverse_dynamics(q, qd, qdd), 1e-10, "Y pi"
        )


PARAMETRIC_RPR = """\
name: rpr
gravity: [0, -9.81, -1.0]
parameters: {m2: 3, d2: 0.2}
links:
  - joint: revolute
    alpha: pi/2
    mass: 2
    com: [0, -0.1, 0]
    inertia: {ixx: 0.01, iyy: 0.02, izz: 0.03}
    friction: {viscous: 0.5, coulomb: [0.2, 0.1]}
  - joint: prismatic
    alpha: -pi/2
    d: d2
    mass: m2
    com: [0.05, 0, -0.1]
    inertia: {ixx: 0.02, iyy: 0.01, izz: 0.015, ixy: 0.001}
    motor: {inertia: 2e-4, gear_ratio: 20}
    friction: {viscous: 0.3, coulomb: [0.1, 0.1]}
  - joint: revolute
    a: 0.3
    mass: 1
    com: [-0.1, 0.02, 0]
    inertia: {ixx: 0.004, iyy: 0.006, izz: 0.005, iyz: 0.0005}
"""


def _with_friction(robot: Robot) -> Robot:
    """Viscous and asymmetric Coulomb friction on the first joint and on the first finger."""
    links = list(robot.links)
    for i in (0, 7):
        links[i] = replace(links[i], friction=Friction(0.4, 0.3, 0.2))
    return replace(robot, links=tuple(links))


@pytest.mark.parametrize("case", ["fingers", "mimic fingers", "parametric RPR"])
def test_both_derivative_routes_match_central_differences(panda, case):
    """∂τ/∂q, ∂τ/∂q̇ by the analytic recursion and by forward mode, and ∂q̈/∂q, ∂q̈/∂q̇ through
    each, against fourth-order central differences of τ's and q̈'s own expressions (the
    Newton–Euler and LTDL graphs the routes do not share code with): a branch (two prismatic
    fingers on link 7), a mimic finger (Gᵀ D G), friction, a motor and runtime parameters
    (the RPR arm: revolute, prismatic, revolute, with gravity off every axis).
    Tolerance 1e-7 relative: differences with h = 1e-3 are good to ≈ 1e-10."""
    from dyngen.derive import derivatives as d
    from dyngen.derive import derive
    from dyngen.expr import evaluate
    from dyngen.load import parse_robot

    if case == "parametric RPR":
        robot = parse_robot(PARAMETRIC_RPR, "rpr.yaml").robot
        values = {"param0": 2.5, "param1": 0.35}
    else:
        robot = _with_friction(with_fingers(panda, case == "mimic fingers"))
        values = {}
    dynamics = derive(robot)
    n = robot.dof
    h = 1e-3

    def at(exprs, **inputs) -> np.ndarray:
        bound = dict(values)
        for name, v in inputs.items():
            bound.update({f"{name}{i}": float(x) for i, x in enumerate(v)})
        flat = [e for row in exprs for e in row] if isinstance(exprs[0], tuple) else exprs
        return np.array(evaluate(list(flat), bound)).reshape(n, -1).squeeze()

    def central(f, x, e):
        return (f(x - 2 * h * e) - 8 * f(x - h * e) + 8 * f(x + h * e) - f(x + 2 * h * e)) / (
            12 * h
        )

    tau, qdd_of = dynamics.inverse_dynamics, dynamics.forward_dynamics
    routes = {"analytic": d.analytic_derivatives, "forward mode": d.forward_mode_derivatives}
    for name, route in routes.items():
        d_dq, d_dqd = route(dynamics)
        dynamics.memo[d._ROUTE] = name == "analytic"
        pair = d.forward_dynamics_derivatives(dynamics)
        assert pair is not None
        for q, qd, qdd in states(n, count=2, seed=3):
            qd = qd + 0.5 * np.sign(qd)  # away from the Coulomb step
            got_q, got_qd = at(d_dq, q=q, qd=qd, qdd=qdd), at(d_dqd, q=q, qd=qd, qdd=qdd)
            fd_q, fd_qd = at(pair[0], q=q, qd=qd, tau=qdd), at(pair[1], q=q, qd=qd, tau=qdd)
            for k in range(n):
                e = np.eye(n)[k]
                want = central(lambda x: at(tau, q=x, qd=qd, qdd=qdd), q, e)
                assert_close(got_q[:, k], want, 1e-7, f"{name} dtau/dq col {k}")
                want = central(lambda x: at(tau, q=q, qd=x, qdd=qdd), qd, e)
                assert_close(got_qd[:, k], want, 1e-7, f"{name} dtau/dqd col {k}")
                want = central(lambda x: at(qdd_of, q=x, qd=qd, tau=qdd), q, e)
                assert_close(fd_q[:, k], want, 1e-7, f"{name} dqdd/dq col {k}")
                want = central(lambda x: at(qdd_of, q=q, qd=x, tau=qdd), qd, e)
                assert_close(fd_qd[:, k], want, 1e-7, f"{name} dqdd/dqd col {k}")
