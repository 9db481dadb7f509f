"""Real URDFs through the whole pipeline: generated C and NumPy against the reference.

The files (tests/data/urdf, see its README) are vendors' and projects' own descriptions:
trees with mimic fingers (the Panda with its hand, Baxter), fixed joints carrying mass,
continuous joints (Kinova), axes along −y and x (Panda fingers, Z1), a file whose elements are
listed tip first (UR5). The reference (dyngen.reference) reads each URDF with its own reader
and keeps fixed-joint children as separate bodies, so merging, DOF numbering, mimic and held
joints are checked as much as the dynamics. Tolerances as in test_dynamics.py.
"""

from __future__ import annotations

import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest
from conftest import ROOT, assert_close, compile_shared, load_module, random_state, run_generate
from test_dynamics import TOLERANCE

from dyngen.check import CDynamics
from dyngen.derive.frames import default_frame
from dyngen.frontend import load_robot_file
from dyngen.reference import ReferenceRobot

DATA = ROOT / "tests" / "data" / "urdf"

CASES = [
    ("panda", ()),  # the whole tree: arm, hand, finger and its mimic
    ("panda", ("--tip", "panda_hand")),  # the hand merged into link 7, the fingers held
    ("ur5", ()),
    ("ur5_tip_first", ()),
    ("kinova", ()),
    ("z1", ()),
    pytest.param("baxter", ("--tip", "left_gripper"), marks=pytest.mark.slow),
    pytest.param("baxter", (), marks=pytest.mark.slow),
]


def _tip(args: tuple[str, ...]) -> str | None:
    return args[args.index("--tip") + 1] if "--tip" in args else None


def generated(name: str, args: tuple[str, ...], tmp_path):
    path = DATA / f"{name}.urdf"
    robot = load_robot_file(path, tip=_tip(args), fallback_name=name).robot
    run_generate(path, tmp_path, "--prefix", "robot", *args)
    lib = CDynamics(compile_shared(tmp_path / "robot_dynamics.c"), "robot", robot.dof)
    return robot, lib, load_module(tmp_path / "robot_dynamics.py")


def compare(dynamics, reference: ReferenceRobot, seed: int, what: str) -> None:
    rng = np.random.default_rng(seed)
    for _ in range(3):
        q, qd, qdd = random_state(rng, reference.dof)
        tau = reference.inverse_dynamics(q, qd, qdd)
        checks = {
            "mass_matrix": (dynamics.mass_matrix(q), reference.mass_matrix(q)),
            "gravity": (dynamics.gravity(q), reference.gravity(q)),
            "coriolis_vector": (dynamics.coriolis_vector(q, qd), reference.coriolis_vector(q, qd)),
            "coriolis_matrix": (dynamics.coriolis_matrix(q, qd), reference.coriolis_matrix(q, qd)),
            "inverse_dynamics": (dynamics.inverse_dynamics(q, qd, qdd), tau),
            "bias_torques": (
                dynamics.bias_torques(q, qd),
                reference.inverse_dynamics(q, qd, 0 * qdd),
            ),
        }
        for key, (actual, expected) in checks.items():
            assert_close(actual, expected, TOLERANCE[key], f"{what} {key}")
        assert_close(dynamics.forward_dynamics(q, qd, tau), qdd, 1e-6, f"{what} forward")


@pytest.mark.parametrize("name, args", CASES)
def test_urdf_robot_matches_the_reference(name, args, tmp_path):
    robot, lib, module = generated(name, args, tmp_path)
    reference = ReferenceRobot.from_file(DATA / f"{name}.urdf", tip=_tip(args))
    assert reference.dof == robot.dof
    compare(lib, reference, 1, f"{name}{args} C")
    compare(module, reference, 2, f"{name}{args} NumPy")
    # the tip frame's pose and Jacobian, named after its URDF link
    tip = default_frame(robot)
    q = np.random.default_rng(3).uniform(-1, 1, robot.dof)
    (pose,) = lib.call(f"pose_{tip}", [q], [(4, 4)])
    assert_close(pose, reference.frame_pose(tip, q), 1e-12, "pose")
    (jac,) = lib.call(f"jacobian_{tip}", [q], [(6, robot.dof)])
    assert_close(jac, reference.frame_jacobian(tip, q), 1e-10, "jacobian")


def test_tip_first_listing_changes_nothing(tmp_path):
    a = generated("ur5", (), tmp_path / "a")[2]
    b = generated("ur5_tip_first", (), tmp_path / "b")[2]
    q, qd, qdd = random_state(np.random.default_rng(4), 6)
    assert_close(a.inverse_dynamics(q, qd, qdd), b.inverse_dynamics(q, qd, qdd), 1e-13, "tau")


def test_panda_urdf_without_its_hand_equals_the_dh_panda(tmp_path):
    """The public Panda URDF (Gaz et al.'s parameters, like robots/panda.yaml) with the hand
    and fingers removed, and its DH twin: the same B, C, G, τ to 1e-12."""
    tree = ElementTree.parse(DATA / "panda.urdf")
    root = tree.getroot()
    hand = {"panda_hand", "panda_leftfinger", "panda_rightfinger", "panda_hand_tcp"}
    for element in list(root):
        if element.tag == "link" and element.get("name") in hand:
            root.remove(element)
        if (
            element.tag == "joint"
            and {
                element.find("parent").get("link"),
                element.find("child").get("link"),
            }
            & hand
        ):
            root.remove(element)
    path = tmp_path / "panda_arm.urdf"
    tree.write(path)
    run_generate(path, tmp_path / "urdf", "-t", "numpy", "--prefix", "urdf")
    run_generate(ROOT / "robots" / "panda.yaml", tmp_path / "dh", "-t", "numpy")
    urdf = load_module(tmp_path / "urdf" / "urdf_dynamics.py")
    dh = load_module(tmp_path / "dh" / "panda_dynamics.py")
    rng = np.random.default_rng(5)
    for _ in range(4):
        q, qd, qdd = random_state(rng, 7)
        assert_close(urdf.mass_matrix(q), dh.mass_matrix(q), 1e-12, "B")
        assert_close(urdf.coriolis_matrix(q, qd), dh.coriolis_matrix(q, qd), 1e-12, "C")
        assert_close(urdf.gravity(q), dh.gravity(q), 1e-12, "G")
        # robots/panda.yaml adds Gaz et al.'s friction; the URDF has none
        assert_close(
            urdf.inverse_dynamics(q, qd, qdd),
            dh.inverse_dynamics(q, qd, qdd) - dh.friction(qd),
            1e-12,
            "tau",
        )


def test_regressor_and_base_regressor_on_a_tree(tmp_path):
    """Y π = τ and Yb β = τ for the Panda tree with its mimic finger (10 parameters for each
    of its 9 links, 4 for each of its 8 coordinates): the module's π and β reproduce the
    reference's τ."""
    name = "panda"
    path = DATA / f"{name}.urdf"
    robot, _, module = generated(name, (), tmp_path)
    reference = ReferenceRobot.from_file(path)
    assert len(module.PARAMETERS) == 10 * len(robot.links) + 4 * robot.dof
    rng = np.random.default_rng(6)
    for _ in range(3):
        q, qd, qdd = random_state(rng, robot.dof)
        tau = reference.inverse_dynamics(q, qd, qdd)
        assert_close(module.regressor(q, qd, qdd) @ module.PARAMETERS, tau, 1e-7, "Y pi")
        assert_close(
            module.base_regressor(q, qd, qdd) @ module.BASE_PARAMETERS, tau, 1e-7, "Yb beta"
        )


def test_joint_names_and_index_macros(tmp_path):
    """The header's <NAME>_JOINT_<JOINT> macros and the module's JOINT_NAMES give each URDF
    joint's index in the joint-space arrays, in the model's numbering."""
    robot, _, module = generated("panda", (), tmp_path)
    assert robot.joint_names == module.JOINT_NAMES
    header = (tmp_path / "robot_dynamics.h").read_text()
    for k, name in enumerate(robot.joint_names):
        assert f"#define ROBOT_JOINT_{name.upper()} {k}  /* {name} */" in header
    assert robot.joint_names[-1] == "panda_finger_joint1"  # its mimic is no coordinate
