"""The recursive route's building blocks: grouped inertial parameters leave the dynamics
unchanged and zero what they promise; the O(n²) Christoffel algorithm gives the reference's C."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import yaml
from conftest import ROOT, assert_close, load_module

from dyngen.derive.grouping import grouped_bodies, leaves_on_axis
from dyngen.derive.recursive import (
    christoffel_matrix,
    crba,
    gravity_and_potential,
    rnea,
    rnea_cases,
)
from dyngen.expr import ExprGraph, evaluate
from dyngen.kinematics import Symbols, joint_chain, joint_motion
from dyngen.load import parse_robot
from dyngen.model import JointType
from dyngen.reference import ReferenceRobot, random_robot_dict


def chains(seed: int, dof: int, gravity: bool, joints=None, convention: str | None = None):
    rng = np.random.default_rng(seed)
    data = random_robot_dict(
        rng, dof, convention or ("standard" if seed % 2 else "modified"), joints
    )
    data["gravity"] = [1.5, -2.5, -9.0] if gravity else [0.0, 0.0, -9.81]  # oblique or along z
    robot = parse_robot(yaml.safe_dump(data)).robot
    sym = Symbols.create(ExprGraph(), robot)
    plain = joint_chain(robot, sym)
    return robot, sym, plain, grouped_bodies(plain, sym.vector(robot.gravity))


@pytest.mark.parametrize("gravity", [False, True])
@pytest.mark.parametrize("seed, dof", [(1, 1), (2, 2), (3, 4), (4, 6), (5, 7)])
def test_grouped_chain_has_the_same_dynamics(seed, dof, gravity):
    """τ, B and G from the grouped bodies equal those of the robot file's, to round-off."""
    robot, sym, plain, grouped = chains(seed, dof, gravity)
    g = sym.graph
    gvec = sym.vector(robot.gravity)
    outputs = []
    for bodies in (plain, grouped):
        motions = [joint_motion(g, b, q) for b, q in zip(bodies, sym.q, strict=True)]
        tau = rnea(g, bodies, motions, sym.qd, sym.qdd, gvec)
        mass = [x for row in crba(g, bodies, motions, sym.q) for x in row]
        gravity_torque, _ = gravity_and_potential(g, bodies, motions, gvec)
        outputs.append([*tau, *mass, *gravity_torque])
    rng = np.random.default_rng(seed + 50)
    for _ in range(5):
        values = {s.value: float(rng.uniform(-2, 2)) for s in (*sym.q, *sym.qd, *sym.qdd)}
        a, b = (np.array(evaluate(o, values)) for o in outputs)
        scale = max(1.0, np.abs(a).max())
        assert np.abs(a - b).max() <= 1e-12 * scale


@pytest.mark.parametrize("seed, dof", [(2, 2), (5, 7)])
def test_newton_euler_in_lockstep_builds_each_pass_as_alone(seed, dof):
    """rnea_cases (τ, C q̇ and C q̇ + G interleaved step by step, for the graph order) returns
    for each (q̈, g) the very nodes rnea builds for it alone: the interleaving mixes no
    pass's values into another's (a prismatic joint included)."""
    joints = ["revolute", "prismatic", "revolute", "revolute", "prismatic", "revolute", "revolute"]
    robot, sym, _, bodies = chains(seed, dof, True, joints[:dof])
    g = sym.graph
    gvec = sym.vector(robot.gravity)
    motions = [joint_motion(g, b, q) for b, q in zip(bodies, sym.q, strict=True)]
    zeros = (0.0,) * dof
    cases = [(sym.qdd, gvec), (zeros, (0.0, 0.0, 0.0)), (zeros, gvec)]
    together = rnea_cases(g, bodies, motions, sym.qd, cases)
    alone = [rnea(g, bodies, motions, sym.qd, qdd, gravity) for qdd, gravity in cases]
    assert [[t.index for t in tau] for tau in together] == [[t.index for t in tau] for tau in alone]
    assert len({tau for tau in together}) == 3  # three different passes


@pytest.mark.parametrize("oblique", [False, True], ids=["gravity-along-z", "oblique-gravity"])
@pytest.mark.parametrize("first", ["revolute", "prismatic"])
def test_grouping_zeros_the_invariant_parts(first, oblique):
    """Standard DH: the first joint's axis is the base z axis, so gravity (0, 0, -9.81) is
    along it and the first link's h_x, h_y drop out of G as well."""
    joints = [first, "revolute", "prismatic", "revolute", "revolute", "prismatic"]
    _, _, plain, grouped = chains(4, 6, oblique, joints, "standard")
    for j, (before, after) in enumerate(zip(plain, grouped, strict=True)):
        inertia = after.inertia
        if j == 0:
            if after.joint is JointType.REVOLUTE:
                assert inertia.mass == 0.0 and inertia.first_moment[2] == 0.0
                assert [
                    inertia.inertia[r][c] for r in range(3) for c in range(3) if (r, c) != (2, 2)
                ] == [0.0] * 8
                hxy = inertia.first_moment[:2]
                assert all(h != 0.0 for h in hxy) if oblique else hxy == (0.0, 0.0)
            else:
                # only the mass, its own and what the links beyond it handed down, is left
                assert inertia.mass >= before.inertia.mass > 0.0
                assert inertia.inertia == ((0.0,) * 3,) * 3
                assert inertia.first_moment == (0.0, 0.0, 0.0)
        elif after.joint is JointType.REVOLUTE:
            assert inertia.mass == 0.0 and inertia.first_moment[2] == 0.0
            assert inertia.inertia[1][1] == 0.0
        else:
            assert inertia.inertia == ((0.0,) * 3,) * 3


@pytest.mark.parametrize("joints", ["revolute", "prismatic", None])
@pytest.mark.parametrize("seed", [21, 22])
def test_recursive_christoffel_matches_reference(seed, joints):
    """The O(n²) Christoffel algorithm alone (not only when --method auto picks it) against
    the reference's C from finite differences of its own B (tolerance as test_dynamics)."""
    rng = np.random.default_rng(seed)
    data = random_robot_dict(rng, 5, "modified" if seed % 2 else "standard", joints)
    text = yaml.safe_dump(data)
    robot = parse_robot(text).robot
    sym = Symbols.create(ExprGraph(), robot)
    g = sym.graph
    bodies = grouped_bodies(joint_chain(robot, sym), sym.vector(robot.gravity))
    motions = [joint_motion(g, b, q) for b, q in zip(bodies, sym.q, strict=True)]
    matrix = christoffel_matrix(g, bodies, motions, sym.qd, sym.q)
    flat = [x for row in matrix for x in row]
    reference = ReferenceRobot.from_yaml(text)
    for _ in range(3):
        q, qd = rng.uniform(-2, 2, (2, robot.dof))
        values = {s.value: float(x) for s, x in zip((*sym.q, *sym.qd), (*q, *qd), strict=True)}
        actual = np.array(evaluate(flat, values)).reshape(robot.dof, robot.dof)
        assert_close(actual, reference.coriolis_matrix(q, qd), 1e-7, "Christoffel C")


def _dynamics(sym, bodies, gvec):
    """τ, B, G and U of the bodies, as one flat list of graph outputs."""
    g = sym.graph
    motions = [joint_motion(g, b, q) for b, q in zip(bodies, sym.q, strict=True)]
    tau = rnea(g, bodies, motions, sym.qd, sym.qdd, gvec)
    mass = [x for row in crba(g, bodies, motions, sym.q) for x in row]
    gravity_torque, potential = gravity_and_potential(g, bodies, motions, gvec)
    return [*tau, *mass, *gravity_torque, potential]


@pytest.mark.parametrize("last", ["revolute", "prismatic"])
@pytest.mark.parametrize("seed, dof", [(3, 1), (5, 4), (7, 7)])
def test_leaf_frames_slid_along_their_axes_keep_the_dynamics(seed, dof, last):
    """Modified DH with α = π/2 and d ≠ 0 on the last row: leaves_on_axis moves the last
    joint frame along its axis (p's entry −d becomes an exact 0), leaves every other body as
    it is, and τ, B, G and U (numbers, not the graph) are those of the robot file's bodies."""
    rng = np.random.default_rng(seed)
    data = random_robot_dict(rng, dof, "modified", [*["revolute"] * (dof - 1), last])
    data["links"][-1].update(alpha="pi/2", d=0.3)
    data["gravity"] = [1.5, -2.5, -9.0]
    robot = parse_robot(yaml.safe_dump(data)).robot
    sym = Symbols.create(ExprGraph(), robot)
    plain = joint_chain(robot, sym)
    slid = leaves_on_axis(plain)
    assert slid[:-1] == plain[:-1]
    (_, before), (_, after) = plain[-1].placement, slid[-1].placement
    assert before[1] != 0.0 and after[1] == 0.0 and after[2] == before[2]
    gvec = sym.vector(robot.gravity)
    outputs = [_dynamics(sym, bodies, gvec) for bodies in (plain, slid)]
    for _ in range(5):
        values = {s.value: float(rng.uniform(-2, 2)) for s in (*sym.q, *sym.qd, *sym.qdd)}
        a, b = (np.array(evaluate(o, values)) for o in outputs)
        assert np.abs(a - b).max() <= 1e-12 * max(1.0, np.abs(a).max())


def test_leaf_frame_off_the_coordinate_axes_is_left_alone():
    """An axis not along a parent axis (α = 0.7): p − (p · a) a would gain non-zero entries
    instead of losing one, so the body stays as the robot file gives it."""
    data = random_robot_dict(np.random.default_rng(9), 3, "modified", "revolute")
    data["links"][-1].update(alpha=0.7, d=0.3, a=0.0)
    robot = parse_robot(yaml.safe_dump(data)).robot
    plain = joint_chain(robot, Symbols.create(ExprGraph(), robot))
    assert leaves_on_axis(plain) == plain


def test_rtb_panda_flange_offset_costs_nothing(tmp_path):
    """The RTB Panda is the Gaz Panda with link frame 7 moved d_7 = 0.107 m along joint 7's
    axis (and the COM's z with it): with the leaf slid back, τ, C q̇ + G, C q̇, C and B take as
    many operations as the Gaz Panda's, and the generated τ, C and B equal the reference's."""
    from dyngen.emit import Target
    from dyngen.load import load_robot
    from dyngen.pipeline import GenerateConfig, code_unit, generate_sources

    names = ["inverse_dynamics", "bias_torques", "coriolis_vector", "coriolis_matrix"]
    names.append("mass_matrix")
    counts = {}
    rtb = ROOT / "bench" / "robots" / "panda_rtb.yaml"
    for path in (ROOT / "robots" / "panda.yaml", rtb):
        robot = load_robot(path).robot
        config = GenerateConfig(targets=(Target.NUMPY,), functions=tuple(names))
        unit = code_unit(robot, config)
        counts[robot.name] = {f.spec.name: f.program.operations for f in unit.functions}
    sources = generate_sources(robot, replace(config, prefix="rtb"))
    module_path = tmp_path / "rtb_dynamics.py"
    module_path.write_text(sources["rtb_dynamics.py"])
    module = load_module(module_path)
    reference = ReferenceRobot.from_yaml(rtb.read_text())
    rng = np.random.default_rng(16)
    for _ in range(3):
        q, qd, qdd = rng.uniform(-2, 2, (3, 7))
        assert_close(module.inverse_dynamics(q, qd, qdd), reference.inverse_dynamics(q, qd, qdd),
                     1e-9, "tau")  # fmt: skip
        assert_close(module.mass_matrix(q), reference.mass_matrix(q), 1e-9, "B")
        assert_close(module.coriolis_matrix(q, qd), reference.coriolis_matrix(q, qd), 1e-7, "C")
    assert {n: counts["panda_rtb"][n] for n in names} == {n: counts["panda"][n] for n in names}
