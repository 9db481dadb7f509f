"""Compare the independent reference (dyngen.reference) with Pinocchio on public URDFs.

Run: ``python bench/reference_vs_pinocchio.py`` with ``pin`` (Pinocchio) and
``example-robot-data`` installed (neither is a dependency of dyngen).  For every robot and
random states it prints the worst error of B, G, c = C qd, C and tau, and of the pose,
Jacobians (base axes [v; w], and local) and Jdot qd (Pinocchio's classical acceleration at
qdd = 0) of the tip frame (the last link without a tip), each relative to the largest entry
of Pinocchio's value (at least 1).

Mapping (see NOTES.md's Pinocchio pitfalls): Pinocchio's joints are matched to the
reference's by name, not by order; a continuous joint has nq = 2 (cos q, sin q); mimic
joints are independent Pinocchio joints, set to q = m q_master + o, and every quantity is
reduced by the constant map G (q_pin = G q + o): B_r = G^T B G, tau_r = G^T tau(G qd, G qdd),
C_r = G^T C G; joints the reference holds (``tip``) sit at their held value with zero speed.
The root link's inertia plays no part in either.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from dyngen.reference import ReferenceRobot


def robots_dir() -> Path:
    """example-robot-data's robots/ folder (a cmeel prefix on sys.path's site-packages)."""
    for entry in map(Path, sys.path):
        candidate = entry / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
        if candidate.is_dir():
            return candidate
    raise SystemExit("example-robot-data is not installed (pip install example-robot-data)")


def pinocchio_state(model, ref: ReferenceRobot, q, qd, qdd):
    """(q, v, a, G) of the Pinocchio model for the reference state (q, qd, qdd)."""
    q_pin = np.zeros(model.nq)
    v_pin, a_pin = np.zeros(model.nv), np.zeros(model.nv)
    gmap = np.zeros((model.nv, ref.dof))
    for j in range(1, model.njoints):
        name, joint = model.names[j], model.joints[j]
        k, mult, off = ref.joint_coordinates[name]
        value = mult * q[k] + off if k >= 0 else off
        if joint.nq == 2:  # continuous: (cos q, sin q)
            q_pin[joint.idx_q : joint.idx_q + 2] = np.cos(value), np.sin(value)
        else:
            q_pin[joint.idx_q] = value
        if k >= 0:
            gmap[joint.idx_v, k] = mult
    v_pin, a_pin = gmap @ qd, gmap @ qdd
    return q_pin, v_pin, a_pin, gmap


def compare(
    path: Path, tip: str | None = None, states: int = 5, seed: int = 0, frame: str | None = None
) -> dict[str, float]:
    import pinocchio as pin

    ref = ReferenceRobot.from_file(path, tip=tip)
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    rng = np.random.default_rng(seed)
    worst = dict.fromkeys(("B", "G", "c", "C", "tau", "pose", "J", "J_local", "Jdot_qd"), 0.0)
    frame = frame or tip or ref.body_names[-1]
    frame_id = model.getFrameId(frame)

    def record(key: str, actual: np.ndarray, expected: np.ndarray) -> None:
        scale = max(1.0, float(np.max(np.abs(expected))))
        worst[key] = max(worst[key], float(np.max(np.abs(actual - expected))) / scale)

    for _ in range(states):
        q, qd, qdd = (
            rng.uniform(-1.5, 1.5, ref.dof),
            rng.uniform(-2, 2, ref.dof),
            rng.uniform(-3, 3, ref.dof),
        )
        q_pin, v, a, gmap = pinocchio_state(model, ref, q, qd, qdd)
        mass = pin.crba(model, data, q_pin)
        mass = np.triu(mass) + np.triu(mass, 1).T
        gravity = pin.computeGeneralizedGravity(model, data, q_pin)
        bias = pin.rnea(model, data, q_pin, v, np.zeros(model.nv)) - gravity
        coriolis = pin.computeCoriolisMatrix(model, data, q_pin, v)
        tau = pin.rnea(model, data, q_pin, v, a)
        record("B", ref.mass_matrix(q), gmap.T @ mass @ gmap)
        record("G", ref.gravity(q), gmap.T @ gravity)
        record("c", ref.coriolis_vector(q, qd), gmap.T @ bias)
        record("C", ref.coriolis_matrix(q, qd), gmap.T @ coriolis @ gmap)
        record("tau", ref.inverse_dynamics(q, qd, qdd), gmap.T @ tau)
        # The frame (the tip, or the last link): pose, Jacobians, classical acceleration at qdd = 0.
        pin.forwardKinematics(model, data, q_pin, v, np.zeros(model.nv))
        pin.updateFramePlacements(model, data)
        pin.computeJointJacobians(model, data, q_pin)
        world = pin.getFrameJacobian(model, data, frame_id, pin.LOCAL_WORLD_ALIGNED) @ gmap
        local = pin.getFrameJacobian(model, data, frame_id, pin.LOCAL) @ gmap
        accel = pin.getFrameClassicalAcceleration(model, data, frame_id, pin.LOCAL_WORLD_ALIGNED)
        record("pose", ref.frame_pose(frame, q), data.oMf[frame_id].homogeneous)
        record("J", ref.frame_jacobian(frame, q), world)
        record("J_local", ref.frame_jacobian_local(frame, q), local)
        record(
            "Jdot_qd",
            ref.frame_jdot_qd(frame, q, qd),
            np.concatenate([accel.linear, accel.angular]),
        )
    return worst


def tree_urdf(data: dict) -> str:
    """A frame-form robot dict (e.g. :func:`dyngen.testing.random_tree_dict`, numbers only,
    no parameters, motors or friction) written as URDF text, for Pinocchio to read."""

    def vec(values) -> str:
        return " ".join(repr(float(v)) for v in values)

    base = data.get("base", "base")
    parts = [f'<robot name="{data.get("name", "robot")}">', f'<link name="{base}"/>']
    previous = base
    for k, entry in enumerate(data["links"]):
        name = entry.get("name", f"link{k + 1}")
        inertia = entry.get("inertia", {})
        moments = " ".join(
            f'{key}="{float(inertia.get(key, 0))!r}"'
            for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
        )
        parts.append(
            f'<link name="{name}"><inertial><origin xyz="{vec(entry.get("com", [0, 0, 0]))}"/>'
            f'<mass value="{float(entry.get("mass", 0))!r}"/><inertia {moments}/></inertial></link>'
        )
        origin = entry.get("origin", {})
        mimic = entry.get("mimic")
        parts.append(
            f'<joint name="{entry.get("joint_name", f"joint{k + 1}")}" type="{entry.get("joint", "revolute")}">'
            f'<parent link="{entry.get("parent", previous)}"/><child link="{name}"/>'
            f'<origin xyz="{vec(origin.get("xyz", [0, 0, 0]))}" rpy="{vec(origin.get("rpy", [0, 0, 0]))}"/>'
            f'<axis xyz="{vec(entry.get("axis", [0, 0, 1]))}"/>'
            '<limit lower="-10" upper="10" effort="1" velocity="1"/>'
            + (
                f'<mimic joint="{mimic["joint"]}" multiplier="{float(mimic.get("multiplier", 1))!r}" '
                f'offset="{float(mimic.get("offset", 0))!r}"/>'
                if mimic
                else ""
            )
            + "</joint>"
        )
        previous = name
    return "\n".join([*parts, "</robot>"])


def compare_text(urdf: str, states: int = 3, seed: int = 0) -> dict[str, float]:
    """:func:`compare` for URDF text (written to a temporary file)."""
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "robot.urdf"
        path.write_text(urdf, encoding="utf-8")
        return compare(path, states=states, seed=seed)


CASES = [  # (URDF, tip, frame to compare: default the tip, else the last link)
    ("panda_description/urdf/panda.urdf", None, "panda_hand"),
    ("panda_description/urdf/panda.urdf", "panda_hand", None),
    ("ur_description/urdf/ur5_robot.urdf", None, "tool0"),
    ("z1_description/urdf/z1.urdf", None, None),
    ("so_arm_description/urdf/so101.urdf", None, None),
    ("xarm_description/urdf/xarm7.urdf", None, None),
    ("double_pendulum_description/urdf/double_pendulum_continuous.urdf", None, None),
    ("baxter_description/urdf/baxter.urdf", None, "right_gripper"),
    ("baxter_description/urdf/baxter.urdf", "left_gripper", None),
]


def main() -> None:
    root = robots_dir()
    keys = ("B", "G", "c", "C", "tau", "pose", "J", "J_local", "Jdot_qd")
    print(f"{'robot':<46}{'dof':>4}" + "".join(f"{k:>9}" for k in keys))
    for relative, tip, frame in CASES:
        path = root / relative
        if not path.exists():
            print(f"{relative}: missing")
            continue
        ref = ReferenceRobot.from_file(path, tip=tip)
        errors = compare(path, tip, frame=frame)
        label = relative.split("/")[-1] + (f" --tip {tip}" if tip else f" ({frame or 'last link'})")
        print(f"{label:<46}{ref.dof:>4}" + "".join(f"{errors[k]:>9.1e}" for k in keys))


if __name__ == "__main__":
    main()
