"""Kinematics of named frames: pose, geometric Jacobians and J̇ q̇, for control.

A frame is a link frame (named after its link) or one of the robot file's ``frames``,
rigidly attached to a link: T_0F = T_0,link · [R_F | p_F]. With o_j and z_j the origin and
axis of joint j in the base frame (its joint frame F_j), p the frame's origin and g_j the
multiplier of the coordinate that drives joint j (1, or a mimic's),

    J_k = Σ_{j on the path to the frame, driven by k} g_j [z_j × (p − o_j); z_j]  (revolute)
                                                      g_j [z_j; 0]                (prismatic)

rows [v; ω]: the frame origin's linear velocity and the frame's angular velocity, in base
axes (Pinocchio's LOCAL_WORLD_ALIGNED). The local Jacobian is the same twist in the frame's
own axes, R_0Fᵀ J (Pinocchio's LOCAL). J̇ q̇ is the derivative of J(q) q̇ along the motion
at q̈ = 0 — the classical acceleration of the frame's origin and the frame's angular
acceleration when q̈ = 0, so that ẍ = J q̈ + J̇ q̇ (operational-space control) — computed
by the outward Newton–Euler recursion of the accelerations with q̈ = 0 in the joint frames'
own axes (:func:`classical_acceleration`: about 0.55× the operations of differentiating
J q̇ forward-mode, which this module did before; Panda 266 instead of 486).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..expr import Expr, Operand
from ..kinematics import (
    Body,
    Symbols,
    Transform,
    compose,
    joint_chain,
    joint_frames,
    joint_motion,
)
from ..linalg import (
    Z_AXIS,
    ZERO3,
    Vec3,
    cross,
    matmul,
    matvec,
    scale,
    tmatvec,
    transpose,
    vadd,
    vsub,
)
from ..model import JointType, Robot


@dataclass(frozen=True)
class FrameKinematics:
    """The generated quantities of one frame, every one an expression in the symbols."""

    name: str
    pose: tuple[tuple[Expr, ...], ...]  # 4 × 4 homogeneous T_0F, row-major
    jacobian: tuple[tuple[Expr, ...], ...]  # 6 × N, rows [v; ω] in base axes
    jacobian_local: tuple[tuple[Expr, ...], ...]  # 6 × N, rows [v; ω] in the frame's axes
    jacobian_dot_qd: tuple[Expr, ...]  # 6: J̇ q̇ in base axes


def frame_names(robot: Robot) -> list[str]:
    """Every frame a function can be generated for: each link's, then the file's ``frames``."""
    return [robot.link_name(i) for i in range(len(robot.links))] + [f.name for f in robot.frames]


def default_frame(robot: Robot) -> str:
    """The frame that gets functions when none is chosen: the tip, the last link.

    With ``--tip LINK`` that is LINK or, when LINK hangs on a fixed joint and was merged
    into the last movable link (the Panda's hand), that link: the merged link is then a
    named frame, which ``--frames`` selects, and a robot file written by ``convert``
    generates the same functions as the URDF it came from.
    """
    return robot.link_name(len(robot.links) - 1)


def frame_kinematics(robot: Robot, sym: Symbols, names: list[str]) -> list[FrameKinematics]:
    """Pose, Jacobians and J̇ q̇ of each named frame (see the module docstring)."""
    graph = sym.graph
    bodies = joint_chain(robot, sym)
    joints = joint_frames(graph, bodies, sym.link_q)
    links = [compose(f, b.to_link_frame) for f, b in zip(joints, bodies, strict=True)]
    index = {robot.link_name(i): i for i in range(len(robot.links))}
    extra = {f.name: f for f in robot.frames}
    out = []
    for name in names:
        if name in index:
            link = index[name]
            pose: Transform = links[link]
            in_joint = bodies[link].to_link_frame
        else:
            frame = extra[name]
            link = frame.link
            attached: Transform = (frame.rotation, frame.translation)
            pose = attached if link < 0 else compose(links[link], attached)
            in_joint = attached if link < 0 else compose(bodies[link].to_link_frame, attached)
        offset = ZERO3 if link < 0 else in_joint[1]
        rot, p = pose
        columns: list[tuple[Expr | float, ...]] = [(0.0,) * 6 for _ in range(robot.dof)]
        j = link
        while j >= 0:
            rot_j = joints[j][0]
            z: Vec3 = (rot_j[0][2], rot_j[1][2], rot_j[2][2])
            if bodies[j].joint is JointType.REVOLUTE:
                v, w = cross(z, vsub(p, joints[j][1])), z
            else:
                v, w = z, ZERO3
            k, multiplier, _ = sym.coordinates[j]
            column = (*v, *w)
            columns[k] = tuple(
                c + (x if multiplier == 1.0 else multiplier * x)
                for c, x in zip(columns[k], column, strict=True)
            )
            j = bodies[j].parent
        jac = tuple(tuple(graph.lift(columns[k][r]) for k in range(robot.dof)) for r in range(6))
        local_columns = local_jacobian_columns(sym, bodies, link, in_joint)
        local = tuple(
            tuple(graph.lift(local_columns[k][r]) for k in range(robot.dof)) for r in range(6)
        )
        jdot_qd = tuple(graph.lift(x) for x in classical_acceleration(sym, bodies, link, offset))
        rows = [tuple(graph.lift(x) for x in (*rot[r], p[r])) for r in range(3)]
        homogeneous = (*rows, tuple(graph.lift(x) for x in (0.0, 0.0, 0.0, 1.0)))
        out.append(FrameKinematics(name, homogeneous, jac, local, jdot_qd))
    return out


def local_jacobian_columns(
    sym: Symbols, bodies: list[Body], link: int, in_joint: Transform
) -> list[tuple[Operand, ...]]:
    """The columns of the Jacobian in the frame's own axes, R_0Fᵀ J, by a pass from the
    frame's link to the base in those axes, without R_0F or the base-axes Jacobian.

    With (R_jF, r) the frame in joint frame j = ``link`` (``in_joint``), ^F R_j = R_jFᵀ and
    d_j = ^F R_j r, the frame origin from o_j in frame axes; to the parent i of j, whose
    frame holds F_j at (R, p) = (E Rz(q_j), p_j):
        ^F R_i = ^F R_j Rᵀ,   d_i = d_j + ^F R_i p_j,
    and joint j's column is [z × d_j; z] (revolute) or [z; 0] (prismatic) with z = ^F R_j's
    third column, times the coordinate's multiplier; since R_0Fᵀ (z_j × (p − o_j)) =
    (R_0Fᵀ z_j) × (R_0Fᵀ (p − o_j)), that is R_0Fᵀ J column for column. ^F R_j Rᵀ costs
    the two columns Rz(q)ᵀ mixes (E of a DH row is a signed permutation, or few numbers),
    where R_0Fᵀ J costs a full 3 × 3 product per column (Panda: 353 operations before).
    """
    columns: list[tuple[Operand, ...]] = [(0.0,) * 6 for _ in range(len(sym.q))]
    if link < 0:
        return columns
    to_frame = transpose(in_joint[0])  # ^F R_j
    d = matvec(to_frame, in_joint[1])
    j = link
    while True:
        z: Vec3 = (to_frame[0][2], to_frame[1][2], to_frame[2][2])
        revolute = bodies[j].joint is JointType.REVOLUTE
        column = (*cross(z, d), *z) if revolute else (*z, *ZERO3)
        k, multiplier, _ = sym.coordinates[j]
        columns[k] = tuple(
            c + (x if multiplier == 1.0 else multiplier * x)
            for c, x in zip(columns[k], column, strict=True)
        )
        if bodies[j].parent < 0:
            return columns
        rot, pos = joint_motion(sym.graph, bodies[j], sym.link_q[j])
        to_frame = matmul(to_frame, transpose(rot))
        d = vadd(d, matvec(to_frame, pos))
        j = bodies[j].parent


def classical_acceleration(
    sym: Symbols, bodies: list[Body], link: int, offset: Vec3
) -> tuple[Operand, ...]:
    """J̇ q̇ of a frame on ``link`` whose origin is ``offset`` in joint frame ``link``
    (constant): [v̇; ω̇] in base axes.

    The outward Newton–Euler pass of the velocities with q̈ = 0 and no gravity, in each
    joint frame's own axes (R, p: joint frame i in its parent's; z the joint axis):

        ω_i = Rᵀ ω_λ + z q̇_i,   ω̇_i = Rᵀ ω̇_λ + (Rᵀ ω_λ) × z q̇_i            (revolute)
        ω_i = Rᵀ ω_λ,           a_i += 2 (Rᵀ ω_λ) × z q̇_i                 (prismatic)
        a_i = Rᵀ (a_λ + ω̇_λ × p + ω_λ × (ω_λ × p))

    (a_i: the classical acceleration of F_i's origin; base: ω = ω̇ = a = 0, no gravity),
    then the frame's origin r = ``offset``: a = a_j + ω̇_j × r + ω_j × (ω_j × r), and
    (a, ω̇_j) into base axes by the joints' rotations one at a time, R_λ(j)(R_j x) …: six
    multiply-adds per vector and joint, fewer than forming R_0j (which the function
    would not otherwise need) and applying it. The local axes keep z = (0, 0, 1) sparse.
    """
    if link < 0:
        return (0.0,) * 6
    path = []
    j = link
    while j >= 0:
        path.append(j)
        j = bodies[j].parent
    qd = sym.link_qd
    state: dict[int, tuple[Vec3, Vec3, Vec3]] = {}
    motions = {i: joint_motion(sym.graph, bodies[i], sym.link_q[i]) for i in path}
    for i in reversed(path):
        body = bodies[i]
        rot, pos = motions[i]
        if body.parent < 0:
            omega_in, omega_dot, accel = ZERO3, ZERO3, ZERO3
        else:
            omega, omega_dot, accel = state[body.parent]
            accel = tmatvec(
                rot, vadd(accel, vadd(cross(omega_dot, pos), cross(omega, cross(omega, pos))))
            )
            omega_in = tmatvec(rot, omega)
            omega_dot = tmatvec(rot, omega_dot)
        turn = cross(omega_in, scale(qd[i], Z_AXIS))
        if body.joint is JointType.REVOLUTE:
            state[i] = (vadd(omega_in, scale(qd[i], Z_AXIS)), vadd(omega_dot, turn), accel)
        else:
            state[i] = (omega_in, omega_dot, vadd(accel, scale(2.0, turn)))
    omega, omega_dot, accel = state[link]
    accel = vadd(accel, vadd(cross(omega_dot, offset), cross(omega, cross(omega, offset))))
    for i in path:
        rot = motions[i][0]
        accel, omega_dot = matvec(rot, accel), matvec(rot, omega_dot)
    return (*accel, *omega_dot)
