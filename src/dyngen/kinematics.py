"""Stage 2, kinematics: the robot's links → a tree of joint frames and symbolic link frames.

Every way of placing a joint is brought to one form. Each transform A_i from the parent's
link frame to link frame i splits as A_i = P_i · J(q_i) · Q_i with J a rotation about
(revolute) or translation along (prismatic) the local z axis and P_i, Q_i constant:

    standard  A_i = Rz(q_i) · [Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i)]      P_i = 1
    modified  A_i = [Rx(α_{i−1}) Tx(a_{i−1}) Rz(θ_i) Tz(d_i)] · Rz(q_i)    Q_i = 1
    frames    A_i = [R(rpy) | xyz] · M(axis, q_i) = ([R(rpy) | xyz] R_a) · Rz(q_i) · R_aᵀ

(prismatic: Tz(q_i) in place of Rz(q_i); rotations about z and translations along z commute;
R_a is a constant rotation taking z to the joint's axis, so M(axis, q) = R_a J(q) R_aᵀ).
The *joint frame* F_i = F_λ(i) · Q_λ(i) P_i · J(q_i), λ(i) the parent, has joint i's axis
as its z axis and carries link i rigidly, so every dynamics algorithm sees one uniform tree;
link frame i (the frame the robot file's ``com`` and ``inertia`` are given in) is F_i · Q_i.

A mimic joint's q_i is multiplier · q_k + offset of its master's coordinate k: the bodies see
the joint's own angle, and the derivation maps the result back to the coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass

from .expr import Expr, ExprGraph, Operand
from .linalg import IDENTITY, ZERO3, Mat3, Vec3, matmul, matvec, transpose, vadd
from .model import (
    Angle,
    Convention,
    JointType,
    Link,
    Matrix3,
    Parameter,
    Robot,
    Scalar,
    Vector3,
)
from .quantity import cos_sin
from .rigid_body import SpatialInertia

Transform = tuple[Mat3, Vec3]  # (R, p): x_parent = R x_child + p
IDENTITY_TRANSFORM: Transform = (IDENTITY, ZERO3)


@dataclass(frozen=True)
class Symbols:
    """The inputs of the generated functions, as graph symbols.

    Joint positions, velocities, accelerations and torques (names q0, qd0, qdd0, tau0, …)
    and the runtime parameters of the robot file (param0, …), in declaration order.
    """

    graph: ExprGraph
    q: tuple[Expr, ...]
    qd: tuple[Expr, ...]
    qdd: tuple[Expr, ...]
    tau: tuple[Expr, ...]
    params: tuple[Expr, ...]
    coordinates: tuple[tuple[int, float, float], ...] = ()  # Robot.coordinates

    @classmethod
    def create(cls, graph: ExprGraph, robot: Robot) -> Symbols:
        def vector(name: str, n: int) -> tuple[Expr, ...]:
            return tuple(graph.symbol(f"{name}{i}") for i in range(n))

        n = robot.dof
        return cls(
            graph,
            vector("q", n),
            vector("qd", n),
            vector("qdd", n),
            vector("tau", n),
            vector("param", len(robot.parameters)),
            robot.coordinates,
        )

    def _per_link(self, values: tuple[Expr, ...], offset: bool) -> tuple[Expr, ...]:
        g = self.graph
        out = []
        for k, multiplier, shift in self.coordinates:
            x = values[k] if multiplier == 1.0 else g.mul(multiplier, values[k])
            out.append(g.add(x, shift) if offset and shift != 0.0 else x)
        return tuple(out)

    @property
    def link_q(self) -> tuple[Expr, ...]:
        """Each link's joint position: its coordinate's, or a mimic's multiplier · q + offset."""
        return self._per_link(self.q, offset=True)

    @property
    def link_qd(self) -> tuple[Expr, ...]:
        return self._per_link(self.qd, offset=False)

    @property
    def link_qdd(self) -> tuple[Expr, ...]:
        return self._per_link(self.qdd, offset=False)

    def value(self, x: Scalar) -> Operand:
        """A robot-file number as an operand: constants stay floats, parameters are symbols."""
        return self.params[x.index] if isinstance(x, Parameter) else float(x)

    def vector(self, v: Vector3) -> Vec3:
        return self.value(v[0]), self.value(v[1]), self.value(v[2])

    def matrix(self, m: Matrix3) -> Mat3:
        return self.vector(m[0]), self.vector(m[1]), self.vector(m[2])

    def cos_sin(self, angle: Angle) -> tuple[Operand, Operand]:
        """(cos, sin), exact for constant multiples of π/2."""
        if isinstance(angle, Parameter):
            p = self.params[angle.index]
            return self.graph.cos(p), self.graph.sin(p)
        return cos_sin(angle)


def compose(a: Transform, b: Transform) -> Transform:
    """a · b for homogeneous transforms stored as (R, p)."""
    (ra, pa), (rb, pb) = a, b
    return matmul(ra, rb), vadd(matvec(ra, pb), pa)


def rot_x(c: Operand, s: Operand) -> Transform:
    return ((1.0, 0.0, 0.0), (0.0, c, -s), (0.0, s, c)), ZERO3


def rot_z(c: Operand, s: Operand) -> Transform:
    return ((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0)), ZERO3


def trans(x: Operand, y: Operand, z: Operand) -> Transform:
    return IDENTITY, (x, y, z)


def axis_rotation(axis: tuple[float, float, float]) -> Mat3:
    """R_a: a rotation with R_a z = axis (unit), exact for the six coordinate axes.

    ±z: 1 or Rx(π); ±x and ±y: the quarter turns about y and x; otherwise the rotation
    about z × axis by the angle between them (Rodrigues), so that the choice is canonical.
    """
    exact: dict[tuple[float, float, float], Mat3] = {
        (0.0, 0.0, 1.0): IDENTITY,
        (0.0, 0.0, -1.0): ((1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, -1.0)),
        (1.0, 0.0, 0.0): ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (-1.0, 0.0, 0.0)),
        (-1.0, 0.0, 0.0): ((0.0, 0.0, -1.0), (0.0, 1.0, 0.0), (1.0, 0.0, 0.0)),
        (0.0, 1.0, 0.0): ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, -1.0, 0.0)),
        (0.0, -1.0, 0.0): ((1.0, 0.0, 0.0), (0.0, 0.0, -1.0), (0.0, 1.0, 0.0)),
    }
    key = tuple(float(x) + 0.0 for x in axis)
    if key in exact:
        return exact[key]
    x, y, z = axis
    # rotation about k = (−y, x, 0)/|k| by θ with cos θ = z: R = 1 + S(v) + S(v)² / (1 + z)
    v = (-y, x, 0.0)
    f = 1.0 / (1.0 + z)
    s_v = ((0.0, -v[2], v[1]), (v[2], 0.0, -v[0]), (-v[1], v[0], 0.0))
    s_v2 = tuple(
        tuple(sum(s_v[r][k] * s_v[k][c] for k in range(3)) for c in range(3)) for r in range(3)
    )

    def row(r: int) -> tuple[float, float, float]:
        e0, e1, e2 = ((1.0 if r == c else 0.0) + s_v[r][c] + f * s_v2[r][c] for c in range(3))
        return e0, e1, e2

    return row(0), row(1), row(2)


def frame_split(link: Link) -> tuple[Transform, Transform]:
    """(P_i, Q_i) of a joint frame: P_i = [R(rpy) | xyz] R_a, Q_i = R_aᵀ (module docstring)."""
    assert link.frame is not None
    r_a = axis_rotation(link.frame.axis)
    origin: Transform = (link.frame.rotation, link.frame.translation)
    if r_a is IDENTITY:
        return origin, IDENTITY_TRANSFORM
    return compose(origin, (r_a, ZERO3)), (transpose(r_a), ZERO3)


def dh_split(link: Link, convention: Convention, sym: Symbols) -> tuple[Transform, Transform]:
    """(P_i, Q_i) of the split A_i = P_i · J(q_i) · Q_i described in the module docstring."""
    if link.frame is not None:
        return frame_split(link)
    rz = rot_z(*sym.cos_sin(link.theta))
    rx = rot_x(*sym.cos_sin(link.alpha))
    tz = trans(0.0, 0.0, sym.value(link.d))
    tx = trans(sym.value(link.a), 0.0, 0.0)
    if convention is Convention.STANDARD:
        return IDENTITY_TRANSFORM, compose(compose(rz, tz), compose(tx, rx))
    return compose(compose(rx, tx), compose(rz, tz)), IDENTITY_TRANSFORM


@dataclass(frozen=True)
class Body:
    """Link i seen from its joint frame F_i.

    ``placement`` is the constant transform F_λ(i) → F_i before the joint motion
    (Q_λ(i) P_i); ``to_link_frame`` is Q_i; ``inertia`` is the link's rigid-body inertia
    about the origin of F_i; ``rotor`` the reflected rotor inertia k_r² I_m (0 without a
    motor); ``parent`` is λ(i), −1 for the fixed base.
    """

    joint: JointType
    placement: Transform
    to_link_frame: Transform
    inertia: SpatialInertia
    rotor: Operand
    parent: int = -1


def link_inertia(link: Link, sym: Symbols) -> SpatialInertia:
    """The link's inertia about the origin of link frame i, from the robot file's data."""
    return SpatialInertia.from_com(
        sym.value(link.mass), sym.vector(link.com), sym.matrix(link.inertia)
    )


def joint_chain(
    robot: Robot, sym: Symbols, inertias: list[SpatialInertia] | None = None
) -> list[Body]:
    """The robot as a chain of :class:`Body` in joint frames.

    ``inertias`` (about the origin of each link frame i) replaces the robot file's inertial
    data when given, e.g. by symbols of the standard parameters for the regressor.
    """
    bodies: list[Body] = []
    for i, (link, parent) in enumerate(zip(robot.links, robot.parents, strict=True)):
        p, q = dh_split(link, robot.convention, sym)
        inertia = inertias[i] if inertias is not None else link_inertia(link, sym)
        rotor: Operand = 0.0
        if link.motor is not None:
            ratio = sym.value(link.motor.gear_ratio)
            rotor = ratio * ratio * sym.value(link.motor.inertia)
        parent_q = IDENTITY_TRANSFORM if parent < 0 else bodies[parent].to_link_frame
        bodies.append(Body(link.joint, compose(parent_q, p), q, inertia.moved(*q), rotor, parent))
    return bodies


def joint_motion(graph: ExprGraph, body: Body, q: Expr) -> Transform:
    """Parent joint frame → this joint frame: placement · J(q)."""
    rot, pos = body.placement
    if body.joint is JointType.REVOLUTE:
        c, s = graph.cos(q), graph.sin(q)
        return matmul(rot, rot_z(c, s)[0]), pos
    return rot, vadd(pos, matvec(rot, (0.0, 0.0, q)))


def joint_frames(graph: ExprGraph, bodies: list[Body], q: tuple[Expr, ...]) -> list[Transform]:
    """Base → F_i for every joint frame, as symbolic transforms (``q`` per link)."""
    frames: list[Transform] = []
    for body, qi in zip(bodies, q, strict=True):
        motion = joint_motion(graph, body, qi)
        frames.append(motion if body.parent < 0 else compose(frames[body.parent], motion))
    return frames


def link_frames(robot: Robot, sym: Symbols) -> list[Transform]:
    """Base → link frame i = T_0i = A_root ⋯ A_i along the tree, as symbolic transforms."""
    bodies = joint_chain(robot, sym)
    frames = joint_frames(sym.graph, bodies, sym.link_q)
    return [compose(f, b.to_link_frame) for f, b in zip(frames, bodies, strict=True)]
