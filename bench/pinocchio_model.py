"""Build a Pinocchio model from a dyngen robot YAML, and check it against dyngen.

    pip install pin                       # Pinocchio (PyPI package "pin")
    python bench/pinocchio_model.py [robots/*.yaml] [--states 50]

The YAML is read here on its own (``yaml.safe_load`` plus a tiny ``ast``-based evaluator
for scalars such as ``pi/2`` or ``1e-3``; nothing is ever passed to ``eval``), so that the
comparison does not go through dyngen's loader; the check below also asserts that both
readers see the same numbers.

Frames (README.md of dyngen; link frame i is the frame after A_i, in which ``com`` and
``inertia`` are given). Every Pinocchio joint moves about (or along) its local z:

* standard DH, A_i = Rz(theta_i + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i): joint i sits at link
  frame i-1, so its placement in its parent joint's frame is S_{i-1} =
  Rz(theta_{i-1}) Tz(d_{i-1}) Tx(a_{i-1}) Rx(alpha_{i-1}) (identity for the first joint),
  and the body of link i sits at S_i in joint i's frame (Rz(q) commutes with Rz(theta),
  Tz(q) with Rz(theta) Tz(d), so revolute and prismatic joints use the same placements).
* modified DH, A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i + q_i) Tz(d_i): joint i's
  placement in joint i-1's frame is Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i) and
  joint i's moving frame *is* link frame i, so the body sits at the identity.

A link's ``motor`` becomes ``model.armature[i] = gear_ratio^2 * inertia`` (dyngen adds
k_r^2 I_m to B_ii; Pinocchio's crba adds the armature to M_ii and rnea adds armature * qdd).
Joint ``friction`` (F_v qd + F_c+ for qd > 0, F_v qd - F_c- for qd < 0, 0 at rest) is in
dyngen's tau but not in Pinocchio's rnea, so it is added after rnea (here and in the C++
driver). Robot files with runtime ``parameters:`` are refused (their functions take a params
array).

The body inertia is expressed in the joint frame here (``body_placement.act(Inertia)``)
and appended with ``SE3.Identity()``, so that the numbers handed to the C++ side are the
ones the Python model holds.  ``model.gravity`` is set from the robot's gravity vector.

``python bench/pinocchio_model.py`` generates dyngen's NumPy module of each robot and
compares crba (upper triangle symmetrised), rnea, computeGeneralizedGravity,
computeCoriolisMatrix and rnea with qdd = 0 and zero gravity (C qd) at random states.
"""

from __future__ import annotations

import argparse
import ast
import importlib.util
import math
import operator
import os
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parent.parent
PIN_HINT = (
    "Pinocchio is needed: pip install pin   (PyPI package 'pin', which also brings cmeel-boost)"
)


def use_dyngen_src(src: Path | None) -> None:
    """Use the dyngen package under SRC (a folder holding dyngen/) instead of the installed one,
    here and in the ``python -m dyngen`` subprocesses (e.g. a ``git archive`` of a commit while
    the work tree is being edited)."""
    if src is None:
        return
    src = Path(src).resolve()
    if not (src / "dyngen" / "__init__.py").is_file():
        sys.exit(f"error: {src} holds no dyngen package (expected {src}/dyngen/__init__.py)")
    sys.path.insert(0, str(src))
    os.environ["PYTHONPATH"] = os.pathsep.join(
        [str(src)] + [p for p in [os.environ.get("PYTHONPATH")] if p]
    )


def import_pinocchio():
    """``import pinocchio`` or exit with a message saying what to install."""
    try:
        import pinocchio
    except ImportError as exc:  # pragma: no cover - depends on the machine
        sys.exit(f"error: cannot import pinocchio ({exc}).\n{PIN_HINT}")
    return pinocchio


# --- reading the YAML ---------------------------------------------------------------------

_BINOPS = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
}
_UNARY = {ast.UAdd: operator.pos, ast.USub: operator.neg}


def scalar(value) -> float:
    """A YAML scalar as float: numbers, or strings of numbers, ``pi``, + - * / and ()."""
    if isinstance(value, bool):
        raise ValueError(f"not a number: {value!r}")
    if isinstance(value, (int, float)):
        return float(value)
    if not isinstance(value, str):
        raise ValueError(f"not a number: {value!r}")

    def ev(node):
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant) and type(node.value) in (int, float):
            return float(node.value)
        if isinstance(node, ast.Name) and node.id == "pi":
            return math.pi
        if isinstance(node, ast.BinOp) and type(node.op) in _BINOPS:
            return _BINOPS[type(node.op)](ev(node.left), ev(node.right))
        if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
            return _UNARY[type(node.op)](ev(node.operand))
        raise ValueError(f"unsupported expression {value!r}")

    return ev(ast.parse(value.strip(), mode="eval"))


@dataclass(frozen=True)
class DHLink:
    joint: str  # "revolute" | "prismatic"
    a: float
    alpha: float
    d: float
    theta: float
    mass: float
    com: np.ndarray  # (3,), link frame i
    inertia: np.ndarray  # (3, 3) about the COM, link-frame axes
    armature: float = 0.0  # motor: gear_ratio^2 * rotor inertia, added to B_ii
    friction: tuple[float, float, float] | None = None  # F_v, F_c+, F_c-


@dataclass(frozen=True)
class DHRobot:
    name: str
    convention: str  # "standard" | "modified"
    gravity: np.ndarray
    links: tuple[DHLink, ...]

    @property
    def dof(self) -> int:
        return len(self.links)

    @property
    def has_friction(self) -> bool:
        return any(link.friction is not None for link in self.links)


def _inertia(raw) -> np.ndarray:
    if raw is None:
        return np.zeros((3, 3))
    if isinstance(raw, dict):
        g = {k: scalar(raw.get(k, 0)) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
        return np.array(
            [
                [g["ixx"], g["ixy"], g["ixz"]],
                [g["ixy"], g["iyy"], g["iyz"]],
                [g["ixz"], g["iyz"], g["izz"]],
            ]
        )
    return np.array([[scalar(x) for x in row] for row in raw])


def _armature(raw) -> float:
    if raw is None:
        return 0.0
    return scalar(raw.get("gear_ratio", 1)) ** 2 * scalar(raw["inertia"])


def _friction(raw) -> tuple[float, float, float] | None:
    if raw is None:
        return None
    coulomb = raw.get("coulomb", 0)
    pos, neg = (coulomb, coulomb) if not isinstance(coulomb, list) else coulomb
    return scalar(raw.get("viscous", 0)), scalar(pos), scalar(neg)


def friction_torques(robot: DHRobot, qd: np.ndarray) -> np.ndarray:
    """tau_f = F_v qd + F_c+ (qd > 0), F_v qd - F_c- (qd < 0), 0 at qd = 0 (dyngen's model)."""
    out = np.zeros(robot.dof)
    for j, link in enumerate(robot.links):
        if link.friction is not None:
            fv, fp, fn = link.friction
            out[j] = fv * qd[j] + (fp if qd[j] > 0 else -fn if qd[j] < 0 else 0.0)
    return out


def load_dh(path: str | Path) -> DHRobot:
    data = yaml.safe_load(Path(path).read_text())
    if data.get("parameters"):
        raise SystemExit(
            f"error: {path} declares runtime parameters; their generated functions take a params "
            "array, which this benchmark does not drive (use a robot file without 'parameters:')"
        )
    links = []
    for raw in data["links"]:
        links.append(
            DHLink(
                joint=raw.get("joint", "revolute"),
                a=scalar(raw.get("a", 0)),
                alpha=scalar(raw.get("alpha", 0)),
                d=scalar(raw.get("d", 0)),
                theta=scalar(raw.get("theta", 0)),
                mass=scalar(raw["mass"]),
                com=np.array([scalar(x) for x in raw.get("com", [0, 0, 0])]),
                inertia=_inertia(raw.get("inertia")),
                armature=_armature(raw.get("motor")),
                friction=_friction(raw.get("friction")),
            )
        )
    gravity = np.array([scalar(x) for x in data.get("gravity", [0, 0, -9.81])])
    return DHRobot(data["name"], data.get("convention", "standard"), gravity, tuple(links))


# --- elementary transforms (4x4, numpy) ---------------------------------------------------


def _cs(angle: float) -> tuple[float, float]:
    c, s = math.cos(angle), math.sin(angle)
    # exact quarter turns, as dyngen folds them (cos(pi/2) = 0, not 6e-17)
    c = 0.0 if abs(c) < 1e-15 else c
    s = 0.0 if abs(s) < 1e-15 else s
    return c, s


def rz(angle: float) -> np.ndarray:
    c, s = _cs(angle)
    t = np.eye(4)
    t[:2, :2] = [[c, -s], [s, c]]
    return t


def rx(angle: float) -> np.ndarray:
    c, s = _cs(angle)
    t = np.eye(4)
    t[1:3, 1:3] = [[c, -s], [s, c]]
    return t


def tz(d: float) -> np.ndarray:
    t = np.eye(4)
    t[2, 3] = d
    return t


def tx(a: float) -> np.ndarray:
    t = np.eye(4)
    t[0, 3] = a
    return t


@dataclass(frozen=True)
class JointSpec:
    """What the Pinocchio model holds for one joint, all in joint-i (moving) frame numbers."""

    kind: str  # "RZ" | "PZ"
    rotation: np.ndarray  # placement in the parent joint's frame
    translation: np.ndarray
    mass: float
    lever: np.ndarray  # COM in the joint frame
    inertia: np.ndarray  # about the COM, joint-frame axes


def joint_specs(robot: DHRobot) -> list[JointSpec]:
    """Joint placements and joint-frame inertias for both DH conventions (see module doc)."""
    links = robot.links
    specs = []
    for i, link in enumerate(links):
        if robot.convention == "standard":
            if i == 0:
                placement = np.eye(4)
            else:
                p = links[i - 1]
                placement = rz(p.theta) @ tz(p.d) @ tx(p.a) @ rx(p.alpha)
            body = rz(link.theta) @ tz(link.d) @ tx(link.a) @ rx(link.alpha)
        elif robot.convention == "modified":
            placement = rx(link.alpha) @ tx(link.a) @ rz(link.theta) @ tz(link.d)
            body = np.eye(4)
        else:
            raise ValueError(f"unknown convention {robot.convention!r}")
        r_body, p_body = body[:3, :3], body[:3, 3]
        specs.append(
            JointSpec(
                kind="RZ" if link.joint == "revolute" else "PZ",
                rotation=placement[:3, :3].copy(),
                translation=placement[:3, 3].copy(),
                mass=link.mass,
                lever=r_body @ link.com + p_body,
                inertia=r_body @ link.inertia @ r_body.T,
            )
        )
    return specs


def tip_placement(robot: DHRobot) -> np.ndarray:
    """dyngen's tip frame (link frame n) in the last joint's moving frame, 4x4.

    Modified DH: joint n's moving frame is link frame n (identity). Standard DH: link frame n
    is A_n's end, S_n = Rz(theta_n) Tz(d_n) Tx(a_n) Rx(alpha_n) past joint n (see module doc).
    """
    if robot.convention == "modified":
        return np.eye(4)
    last = robot.links[-1]
    return rz(last.theta) @ tz(last.d) @ tx(last.a) @ rx(last.alpha)


def build_model(robot: DHRobot):
    """A ``pinocchio.Model`` of the chain (one joint and one body per DH row)."""
    pin = import_pinocchio()
    model = pin.Model()
    model.name = robot.name
    parent = 0
    for i, spec in enumerate(joint_specs(robot)):
        joint = pin.JointModelRZ() if spec.kind == "RZ" else pin.JointModelPZ()
        jid = model.addJoint(
            parent, joint, pin.SE3(spec.rotation, spec.translation), f"joint{i + 1}"
        )
        model.appendBodyToJoint(
            jid, pin.Inertia(spec.mass, spec.lever, spec.inertia), pin.SE3.Identity()
        )
        parent = jid
    tip = tip_placement(robot)
    model.addFrame(
        pin.Frame("tip", parent, pin.SE3(tip[:3, :3], tip[:3, 3]), pin.FrameType.OP_FRAME), False
    )
    model.gravity = pin.Motion(np.asarray(robot.gravity, dtype=float), np.zeros(3))
    model.armature = np.array(
        [link.armature for link in robot.links]
    )  # crba adds it to M_ii, rnea to tau
    return model


def model_from_yaml(path: str | Path):
    return build_model(load_dh(path))


def cpp_builder(robot: DHRobot, function: str) -> str:
    """C++ source of ``void FUNCTION(pinocchio::Model &)`` building the same model."""
    lines = [
        f"// {robot.name}: {robot.dof} joints, {robot.convention} DH, generated by bench/pinocchio_model.py",
        f"static void {function}(pinocchio::Model &model) {{",
        "  using namespace pinocchio;",
        "  JointIndex parent = 0;",
        "  Eigen::Matrix3d R, I;",
        "  Eigen::Vector3d p, c;",
    ]
    f = "{:.17g}".format
    for i, s in enumerate(joint_specs(robot)):
        lines += [
            f"  // joint {i + 1}",
            "  R << " + ", ".join(f(x) for x in s.rotation.ravel()) + ";",
            "  p << " + ", ".join(f(x) for x in s.translation) + ";",
            "  c << " + ", ".join(f(x) for x in s.lever) + ";",
            "  I << " + ", ".join(f(x) for x in s.inertia.ravel()) + ";",
            f'  parent = model.addJoint(parent, JointModel{s.kind}(), SE3(R, p), "joint{i + 1}");',
            f"  model.appendBodyToJoint(parent, Inertia({f(s.mass)}, c, I), SE3::Identity());",
        ]
    tip = tip_placement(robot)
    lines += [
        "  // dyngen's tip frame, link frame n (bench/pinocchio_model.py: tip_placement)",
        "  R << " + ", ".join(f(x) for x in tip[:3, :3].ravel()) + ";",
        "  p << " + ", ".join(f(x) for x in tip[:3, 3]) + ";",
        '  model.addFrame(Frame("tip", parent, SE3(R, p), OP_FRAME), false);',
    ]
    g = robot.gravity
    lines += [
        f"  model.gravity = Motion(Eigen::Vector3d({f(g[0])}, {f(g[1])}, {f(g[2])}), Eigen::Vector3d::Zero());",
        "  model.armature << " + ", ".join(f(link.armature) for link in robot.links) + ";",
        "}",
        "",
    ]
    if robot.has_friction:
        coeffs = [c for link in robot.links for c in (link.friction or (0.0, 0.0, 0.0))]
        lines += [
            f"// joint friction of {robot.name}, F_v, F_c+, F_c- per joint (Pinocchio's rnea has none)",
            f"static const double {function}_friction[{len(coeffs)}] = {{"
            + ", ".join(f(c) for c in coeffs)
            + "};",
            "",
        ]
    return "\n".join(lines)


# --- Pinocchio evaluations in Python (the same calls as the C++ harness) -------------------


class PinDynamics:
    """The five dyngen functions computed by Pinocchio, as numpy arrays."""

    def __init__(self, model, robot: DHRobot | None = None):
        self.robot = robot  # for the joint friction that rnea lacks
        self.pin = import_pinocchio()
        self.model = model
        self.data = model.createData()
        self.model0 = self.pin.Model(model)  # the same chain without gravity, for C qd
        self.model0.gravity = self.pin.Motion.Zero()
        self.data0 = self.model0.createData()

    def mass_matrix(self, q):
        m = self.pin.crba(self.model, self.data, q).copy()
        return np.triu(m) + np.triu(m, 1).T  # crba fills the upper triangle only

    def coriolis_matrix(self, q, qd):
        return self.pin.computeCoriolisMatrix(self.model, self.data, q, qd).copy()

    def coriolis_vector(self, q, qd):
        return self.pin.rnea(self.model0, self.data0, q, qd, np.zeros_like(q)).copy()

    def gravity(self, q):
        return self.pin.computeGeneralizedGravity(self.model, self.data, q).copy()

    def inverse_dynamics(self, q, qd, qdd):
        tau = self.pin.rnea(self.model, self.data, q, qd, qdd).copy()
        return tau if self.robot is None else tau + friction_torques(self.robot, qd)


def load_numpy_module(robot_yaml: Path, outdir: Path, name: str, compile_library: bool = False):
    """``dyngen generate ROBOT --target numpy -o OUTDIR [--compile]`` and import the module
    (with ``compile_library``, it loads the library built beside it)."""
    subprocess.run(
        [
            sys.executable,
            "-m",
            "dyngen",
            "generate",
            str(robot_yaml),
            "--target",
            "numpy",
            "-o",
            str(outdir),
            "--quiet",
            *(["--compile"] if compile_library else []),
        ],
        check=True,
        capture_output=True,
    )
    path = outdir / f"{name}_dynamics.py"
    spec = importlib.util.spec_from_file_location(f"{name}_dynamics", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def check_loader_agrees(path: Path, robot: DHRobot) -> None:
    """The numbers read here equal those of dyngen's own loader (when dyngen is importable)."""
    try:
        from dyngen.load import load_robot
    except ImportError:
        return

    def v(x):
        x = getattr(x, "default", x)  # a runtime parameter (not driven here) or a Quantity
        return float(getattr(x, "value", x))

    other = load_robot(path).robot
    assert other.convention.value == robot.convention, (other.convention, robot.convention)
    assert np.allclose([v(x) for x in other.gravity], robot.gravity, rtol=0, atol=1e-15)
    for a, b in zip(other.links, robot.links, strict=True):
        assert a.joint.value == b.joint
        pairs = [(a.a, b.a), (a.alpha, b.alpha), (a.d, b.d), (a.theta, b.theta), (a.mass, b.mass)]
        pairs += list(zip(a.com, b.com, strict=True))
        pairs += list(zip([x for row in a.inertia for x in row], b.inertia.ravel(), strict=True))
        motor = getattr(a, "motor", None)
        pairs.append(
            (0.0 if motor is None else v(motor.gear_ratio) ** 2 * v(motor.inertia), b.armature)
        )
        fr = getattr(a, "friction", None)
        mine = b.friction or (0.0, 0.0, 0.0)
        theirs = (
            (0.0, 0.0, 0.0)
            if fr is None
            else (fr.viscous, fr.coulomb_positive, fr.coulomb_negative)
        )
        pairs += list(zip(theirs, mine, strict=True))
        for x, y in pairs:
            assert abs(v(x) - y) <= 1e-12 * max(1.0, abs(y)), (
                path,
                "dyngen's loader reads",
                v(x),
                "this one",
                y,
            )


FUNCTIONS = ("mass_matrix", "coriolis_matrix", "coriolis_vector", "gravity", "inverse_dynamics")


def random_states(dof: int, count: int, seed: int = 1):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (count, dof))
    qd = rng.uniform(-2, 2, (count, dof))
    qdd = rng.uniform(-5, 5, (count, dof))
    return q, qd, qdd


def compare_python(path: Path, states: int = 50, seed: int = 1) -> dict[str, tuple[float, float]]:
    """Max abs error and max abs value per function, Pinocchio (Python) vs dyngen NumPy."""
    robot = load_dh(path)
    check_loader_agrees(path, robot)
    pin_dyn = PinDynamics(build_model(robot), robot)
    with tempfile.TemporaryDirectory() as tmp:
        dg = load_numpy_module(path, Path(tmp), robot.name)
    q, qd, qdd = random_states(robot.dof, states, seed)
    out = {}
    for fn in FUNCTIONS:
        err = scale = 0.0
        for k in range(states):
            args = {
                "mass_matrix": (q[k],),
                "gravity": (q[k],),
                "coriolis_matrix": (q[k], qd[k]),
                "coriolis_vector": (q[k], qd[k]),
                "inverse_dynamics": (q[k], qd[k], qdd[k]),
            }[fn]
            a = np.asarray(getattr(dg, fn)(*args))
            b = getattr(pin_dyn, fn)(*args)
            err = max(err, float(np.max(np.abs(a - b))))
            scale = max(scale, float(np.max(np.abs(a))))
        out[fn] = (err, scale)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "robots", nargs="*", type=Path, default=sorted((ROOT / "robots").glob("*.yaml"))
    )
    parser.add_argument(
        "--states", type=int, default=50, help="random states per robot (default 50)"
    )
    parser.add_argument(
        "--tol", type=float, default=1e-9, help="max abs error allowed (default 1e-9)"
    )
    parser.add_argument(
        "--dyngen-src", type=Path, help="use the dyngen package in this folder (holding dyngen/)"
    )
    args = parser.parse_args(argv)
    use_dyngen_src(args.dyngen_src)
    pin = import_pinocchio()
    print(
        f"pinocchio {pin.__version__}: max abs error vs dyngen NumPy over {args.states} random states "
        "(|q| <= pi, |qd| <= 2, |qdd| <= 5)"
    )
    print(f"{'robot':<14}" + "".join(f"{fn:>18}" for fn in FUNCTIONS))
    ok = True
    for path in args.robots:
        res = compare_python(path, args.states)
        print(f"{path.stem:<14}" + "".join(f"{res[fn][0]:>18.2e}" for fn in FUNCTIONS))
        ok &= all(err <= args.tol for err, _ in res.values())
    print(f"{'all agree' if ok else 'NOT all'} within {args.tol:g}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
