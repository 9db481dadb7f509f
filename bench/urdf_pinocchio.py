"""dyngen's generated NumPy module of a URDF robot against Pinocchio loading the same file.

    pip install pin                            # Pinocchio (PyPI package "pin")
    python bench/urdf_pinocchio.py [FILE.urdf[:TIP] ...] [--states 20]

Default: the chains among tests/data/urdf (UR5, Kinova with continuous joints, Z1, the
Panda with --tip panda_hand). Pinocchio merges fixed joints itself and ignores the root's
inertia, as dyngen does; joints off the path to TIP are locked at 0 with
``buildReducedModel``; continuous joints have nq = 2 there ([cos q, sin q]). Compared at
random states: crba (upper triangle symmetrised), rnea, computeGeneralizedGravity and
computeCoriolisMatrix (valid for C only without mimic joints; see issue 13). Prints the
worst error relative to max(1, |reference|) per function.

Note: dyngen snaps angles within 1e-12 of a multiple of pi/2 to the exact multiple and
Pinocchio uses the written digits, so files with rpy="3.14159265359" (Kinova: 2e-13 from pi) agree to
about 1e-12 only.
"""

from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
DEFAULT = [
    "tests/data/urdf/ur5.urdf",
    "tests/data/urdf/kinova.urdf",
    "tests/data/urdf/z1.urdf",
    "tests/data/urdf/panda.urdf:panda_hand",
]


def _module(path: Path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _pin_q(model, q):
    out = []
    for k, joint in enumerate(model.joints[1:]):
        out += [np.cos(q[k]), np.sin(q[k])] if joint.nq == 2 else [q[k]]
    return np.array(out)


def reduced_model(urdf: Path, tip: str | None, keep: list[str]):
    """Pinocchio's model of URDF with every joint not named in KEEP locked at 0
    (``buildReducedModel`` merges what they carry into their parent body: rigid mass, as
    dyngen's ``--tip`` holds them). Without TIP nothing is locked."""
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(urdf))
    if tip:
        lock = [model.getJointId(n) for n in model.names[1:] if n not in set(keep)]
        model = pin.buildReducedModel(model, lock, pin.neutral(model))
    return model


_AXES = {"RX", "RY", "RZ", "PX", "PY", "PZ"}


def cpp_builder(model, frame: str, function: str) -> str:
    """C++ source of ``void FUNCTION(pinocchio::Model &)`` rebuilding MODEL joint by joint (its
    joint placements, joint types and joint-frame inertias, printed with 17 digits), with
    MODEL's frame FRAME added as the frame "tip"; the C++ side then needs no URDF parser.
    Joint types: revolute or prismatic about x, y, z or an unaligned axis."""
    f = "{:.17g}".format

    def vec(v) -> str:
        return ", ".join(f(x) for x in np.asarray(v).ravel())

    lines = [
        f"// {model.name}: {model.nv} joints, rebuilt from Pinocchio's URDF model by bench/urdf_pinocchio.py",
        f"static void {function}(pinocchio::Model &model) {{",
        "  using namespace pinocchio;",
        "  Eigen::Matrix3d R, I;",
        "  Eigen::Vector3d p, c;",
        "  JointIndex id;",
    ]
    for j in range(1, model.njoints):
        joint, place, inertia = model.joints[j], model.jointPlacements[j], model.inertias[j]
        kind = joint.shortname().removeprefix("JointModel")
        if kind in _AXES:
            ctor = f"JointModel{kind}()"
        elif kind in ("RevoluteUnaligned", "PrismaticUnaligned"):
            ctor = f"JointModel{kind}(Eigen::Vector3d({vec(joint.extract().axis)}))"
        else:
            raise SystemExit(
                f"error: joint {model.names[j]} is a {joint.shortname()}, which this benchmark "
                "does not rebuild (revolute and prismatic joints only)"
            )
        lines += [
            f"  // {model.names[j]}",
            f"  R << {vec(place.rotation)};",
            f"  p << {vec(place.translation)};",
            f"  c << {vec(inertia.lever)};",
            f"  I << {vec(inertia.inertia)};",
            f'  id = model.addJoint({model.parents[j]}, {ctor}, SE3(R, p), "{model.names[j]}");',
            f"  model.appendBodyToJoint(id, Inertia({f(inertia.mass)}, c, I), SE3::Identity());",
        ]
    fr = model.frames[model.getFrameId(frame)]
    lines += [
        f"  // dyngen's tip frame: Pinocchio's frame {frame}",
        f"  R << {vec(fr.placement.rotation)};",
        f"  p << {vec(fr.placement.translation)};",
        f'  model.addFrame(Frame("tip", {fr.parentJoint}, SE3(R, p), OP_FRAME), false);',
        f"  model.gravity = Motion(Eigen::Vector3d({vec(model.gravity.linear)}), Eigen::Vector3d::Zero());",
        f"  model.armature << {vec(model.armature)};",
        "}",
        "",
    ]
    return "\n".join(lines)


def compare(urdf: Path, tip: str | None, states: int, seed: int = 1) -> dict[str, float]:
    import pinocchio as pin

    from dyngen.frontend import load_robot_file

    args = ["--tip", tip] if tip else []
    robot = load_robot_file(urdf, tip=tip, fallback_name="robot").robot
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run(
            [
                sys.executable,
                "-m",
                "dyngen",
                "generate",
                str(urdf),
                "-o",
                tmp,
                "-q",
                "-t",
                "numpy",
                "--prefix",
                robot.name,
                *args,
            ],
            check=True,
        )
        generated = _module(next(Path(tmp).glob("*_dynamics.py")))
    model = reduced_model(urdf, tip, list(robot.joint_names))
    data = model.createData()
    assert model.nv == generated.DOF, (model.nv, generated.DOF)
    rng = np.random.default_rng(seed)
    worst: dict[str, float] = {}
    for _ in range(states):
        q = rng.uniform(-np.pi, np.pi, model.nv)
        qd = rng.uniform(-2, 2, model.nv)
        qdd = rng.uniform(-3, 3, model.nv)
        pq = _pin_q(model, q)
        b = pin.crba(model, data, pq)
        b = np.triu(b) + np.triu(b, 1).T
        pairs = [
            ("mass_matrix", generated.mass_matrix(q), b),
            (
                "inverse_dynamics",
                generated.inverse_dynamics(q, qd, qdd),
                pin.rnea(model, data, pq, qd, qdd),
            ),
            ("gravity", generated.gravity(q), pin.computeGeneralizedGravity(model, data, pq)),
            (
                "coriolis_matrix",
                generated.coriolis_matrix(q, qd),
                pin.computeCoriolisMatrix(model, data, pq, qd),
            ),
        ]
        for name, ours, theirs in pairs:
            err = float(
                np.max(np.abs(np.asarray(ours) - theirs)) / max(1.0, np.max(np.abs(theirs)))
            )
            worst[name] = max(worst.get(name, 0.0), err)
    return worst


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("files", nargs="*", default=DEFAULT, help="FILE.urdf or FILE.urdf:TIP")
    parser.add_argument("--states", type=int, default=20)
    options = parser.parse_args()
    for spec in options.files:
        path, _, tip = spec.partition(":")
        worst = compare(
            ROOT / path if not Path(path).is_absolute() else Path(path), tip or None, options.states
        )
        shown = ", ".join(f"{k} {v:.1e}" for k, v in worst.items())
        print(f"{spec}: {shown}")


if __name__ == "__main__":
    main()
