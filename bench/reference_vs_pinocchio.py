"""Compare the independent reference (dyngen.reference) with Pinocchio on public URDFs.

Run: ``python bench/reference_vs_pinocchio.py`` with ``pin`` (Pinocchio) and
``example-robot-data`` installed (neither is a dependency of dyngen).  For every robot and
random states it prints the worst error of B, G, c = C qd, C and tau, each relative to the
largest entry of Pinocchio's value (at least 1).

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


def compare(path: Path, tip: str | None = None, states: int = 5, seed: int = 0) -> dict[str, float]:
    import pinocchio as pin

    ref = ReferenceRobot.from_file(path, tip=tip)
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    rng = np.random.default_rng(seed)
    worst = dict.fromkeys(("B", "G", "c", "C", "tau"), 0.0)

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
    return worst


CASES = [
    ("panda_description/urdf/panda.urdf", None),
    ("panda_description/urdf/panda.urdf", "panda_hand"),
    ("ur_description/urdf/ur5_robot.urdf", None),
    ("z1_description/urdf/z1.urdf", None),
    ("so_arm_description/urdf/so101.urdf", None),
    ("xarm_description/urdf/xarm7.urdf", None),
    ("double_pendulum_description/urdf/double_pendulum_continuous.urdf", None),
    ("baxter_description/urdf/baxter.urdf", None),
    ("baxter_description/urdf/baxter.urdf", "left_gripper"),
]


def main() -> None:
    root = robots_dir()
    print(f"{'robot':<52}{'dof':>4}" + "".join(f"{k:>10}" for k in ("B", "G", "c", "C", "tau")))
    for relative, tip in CASES:
        path = root / relative
        if not path.exists():
            print(f"{relative}: missing")
            continue
        ref = ReferenceRobot.from_file(path, tip=tip)
        errors = compare(path, tip)
        label = relative.split("/")[-1] + (f" --tip {tip}" if tip else "")
        print(f"{label:<52}{ref.dof:>4}" + "".join(f"{errors[k]:>10.1e}" for k in errors))


if __name__ == "__main__":
    main()
