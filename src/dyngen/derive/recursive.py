"""Recursive route: Newton–Euler (τ, G, C q̇) and composite rigid bodies (B), in joint frames.

Each body is described about its joint-frame origin by m, the first moment h = m c and I_O
(Khalil–Dombre's form, linear in these parameters). ``R`` and ``p`` below are the rotation
and origin of body i in its parent's frame; z = (0, 0, 1) is the joint axis.
"""

from __future__ import annotations

from collections.abc import Sequence

from ..expr import Expr, ExprGraph, Operand, derivative
from ..kinematics import Body, Symbols, Transform, joint_chain, joint_motion
from ..linalg import Z_AXIS, ZERO3, Vec3, cross, dot, matvec, scale, tmatvec, vadd
from ..model import JointType, Robot
from ..rigid_body import ZERO_INERTIA, rotated_about_z
from . import Dynamics, Method
from .common import forward_dynamics, friction_torques, kinetic_energy
from .grouping import grouped_bodies


def regressor(robot: Robot, sym: Symbols):
    from .regressor import regressor as build

    return build(robot, sym)


def derive(robot: Robot, sym: Symbols) -> Dynamics:
    graph = sym.graph
    gravity_vector = sym.vector(robot.gravity)
    ungrouped = joint_chain(robot, sym)
    bodies = grouped_bodies(ungrouped, gravity_vector)
    motions = [joint_motion(graph, b, q) for b, q in zip(bodies, sym.q, strict=True)]
    zeros = (0.0,) * robot.dof
    friction = friction_torques(robot, sym)
    rigid_tau = rnea(graph, bodies, motions, sym.qd, sym.qdd, gravity_vector)
    tau = tuple(t + f for t, f in zip(rigid_tau, friction, strict=True))
    gravity, _ = gravity_and_potential(graph, bodies, motions, gravity_vector)
    _, potential = gravity_and_potential(graph, ungrouped, motions, gravity_vector)
    coriolis = rnea(graph, bodies, motions, sym.qd, zeros, ZERO3)
    bias = rnea(graph, bodies, motions, sym.qd, zeros, gravity_vector)  # C q̇ + G in one pass
    b = crba(graph, bodies, motions, sym.q)
    rhs = tuple(t - h - f for t, h, f in zip(sym.tau, bias, friction, strict=True))
    return Dynamics(
        robot=robot,
        symbols=sym,
        mass_matrix=b,
        coriolis_matrix=coriolis_matrix(coriolis, sym.qd),
        coriolis_vector=coriolis,
        gravity=gravity,
        friction=friction,
        inverse_dynamics=tau,
        forward_dynamics=forward_dynamics(graph, b, rhs),
        kinetic_energy=kinetic_energy(graph, b, sym.qd),
        potential_energy=potential,
        method=Method.RECURSIVE,
        regressor=regressor(robot, sym),
    )


def rnea(
    graph: ExprGraph,
    bodies: Sequence[Body],
    motions: Sequence[Transform],
    qd: Sequence[Operand],
    qdd: Sequence[Operand],
    gravity: Vec3,
) -> tuple[Expr, ...]:
    """Recursive Newton–Euler: τ(q, q̇, q̈) with base acceleration −g (Luh–Walker–Paul).

    Outward:  ω_i = Rᵀω_p + z q̇_i,  ω̇_i = Rᵀω̇_p + (Rᵀω_p) × z q̇_i + z q̈_i   (revolute)
              a_i = Rᵀ(a_p + ω̇_p × p + ω_p × (ω_p × p)) [+ 2 ω_i × z q̇_i + z q̈_i, prismatic]
              F_i = m a_i + ω̇_i × h + ω_i × (ω_i × h),  N_i = I_O ω̇_i + ω_i × I_O ω_i + h × a_i
    Inward:   f_i = F_i + R f_{i+1},  n_i = N_i + R n_{i+1} + p × (R f_{i+1})
              τ_i = n_i · z (revolute) or f_i · z (prismatic), plus k_r² I_m q̈_i for a motor
    """
    omega: Vec3 = ZERO3
    omega_dot: Vec3 = ZERO3
    accel: Vec3 = tuple(-g for g in gravity)  # type: ignore[assignment]
    forces: list[tuple[Vec3, Vec3]] = []
    for body, (rot, pos), qdi, qddi in zip(bodies, motions, qd, qdd, strict=True):
        accel = tmatvec(
            rot, vadd(accel, vadd(cross(omega_dot, pos), cross(omega, cross(omega, pos))))
        )
        omega_in = tmatvec(rot, omega)
        omega_dot = tmatvec(rot, omega_dot)
        if body.joint is JointType.REVOLUTE:
            omega = vadd(omega_in, scale(qdi, Z_AXIS))
            omega_dot = vadd(
                omega_dot, vadd(cross(omega_in, scale(qdi, Z_AXIS)), scale(qddi, Z_AXIS))
            )
        else:
            omega = omega_in
            accel = vadd(
                accel, vadd(scale(2.0, cross(omega, scale(qdi, Z_AXIS))), scale(qddi, Z_AXIS))
            )
        m, h, inertia = body.inertia.mass, body.inertia.first_moment, body.inertia.inertia
        force = vadd(scale(m, accel), vadd(cross(omega_dot, h), cross(omega, cross(omega, h))))
        moment = vadd(
            vadd(matvec(inertia, omega_dot), cross(omega, matvec(inertia, omega))), cross(h, accel)
        )
        forces.append((force, moment))
    tau: list[Operand] = [0.0] * len(bodies)
    f_child: Vec3 = ZERO3
    n_child: Vec3 = ZERO3
    for i in reversed(range(len(bodies))):
        force, moment = forces[i]
        f = vadd(force, f_child)
        n = vadd(moment, n_child)
        tau[i] = n[2] if bodies[i].joint is JointType.REVOLUTE else f[2]
        tau[i] = graph.add(tau[i], graph.mul(bodies[i].rotor, qdd[i]))
        rot, pos = motions[i]
        f_child = matvec(rot, f)
        n_child = vadd(matvec(rot, n), cross(pos, f_child))
    return tuple(graph.lift(t) for t in tau)


def gravity_and_potential(
    graph: ExprGraph, bodies: Sequence[Body], motions: Sequence[Transform], gravity: Vec3
) -> tuple[tuple[Expr, ...], Expr]:
    """G(q) and U(q) from composite first moments, tip to base (reverse-mode ∂U/∂q).

    With M_i and h_i the mass and first moment of bodies i…n about F_i's origin (in F_i)
    and g_i = R_iᵀ g_{i−1} gravity in F_i:  G_i = −g_iᵀ (z × h_i) = g_x h_y − g_y h_x
    (revolute) or −M_i g_z (prismatic);  U = −gᵀ (R_1 h_1 + M_1 p_1) in the base frame.
    """
    n = len(bodies)
    g_frame: list[Vec3] = []
    g_prev: Vec3 = gravity
    for rot, _ in motions:
        g_prev = tmatvec(rot, g_prev)
        g_frame.append(g_prev)
    out: list[Operand] = [0.0] * n
    mass: Operand = 0.0
    h: Vec3 = ZERO3
    for i in reversed(range(n)):
        body = bodies[i]
        mass = mass + body.inertia.mass
        h = vadd(h, body.inertia.first_moment)
        gx, gy, gz = g_frame[i]
        if body.joint is JointType.REVOLUTE:
            out[i] = gx * h[1] - gy * h[0]
        else:
            out[i] = -(mass * gz)
        rot, pos = motions[i]
        h = vadd(matvec(rot, h), scale(mass, pos))  # about the parent's origin, in its frame
    potential = -dot(gravity, h)
    return tuple(graph.lift(x) for x in out), graph.lift(potential)


def crba(
    graph: ExprGraph, bodies: Sequence[Body], motions: Sequence[Transform], sym_q: Sequence[Expr]
) -> tuple[tuple[Expr, ...], ...]:
    """Composite-rigid-body algorithm: B_ij = S_jᵀ ᵢXⱼᵀ I^c_i S_i for i ≥ j, + k_r² I_m on B_ii.

    I^c_i, the inertia of body i and everything beyond it about F_i's origin, is built tip to
    base by :meth:`~dyngen.rigid_body.SpatialInertia.moved`.
    """
    n = len(bodies)
    b: list[list[Operand]] = [[0.0] * n for _ in range(n)]
    composite = ZERO_INERTIA
    for i in reversed(range(n)):
        body = bodies[i]
        composite = composite + body.inertia
        h, inertia, mass = composite.first_moment, composite.inertia, composite.mass
        # spatial force (moment, force) at F_i's origin produced by a unit motion of joint i
        if body.joint is JointType.REVOLUTE:
            moment, force = matvec(inertia, Z_AXIS), cross(Z_AXIS, h)
        else:
            moment, force = cross(h, Z_AXIS), scale(mass, Z_AXIS)
        for j in range(i, -1, -1):
            b[i][j] = b[j][i] = moment[2] if bodies[j].joint is JointType.REVOLUTE else force[2]
            if j > 0:
                rot, pos = motions[j]
                force = matvec(rot, force)
                moment = vadd(matvec(rot, moment), cross(pos, force))
        b[i][i] = graph.add(b[i][i], body.rotor)
        if i > 0:
            if (
                body.joint is JointType.REVOLUTE
            ):  # E Rz(q): the joint's turn, then the constant placement
                composite = rotated_about_z(composite, graph.cos(sym_q[i]), graph.sin(sym_q[i]))
                composite = composite.moved(*body.placement)
            else:
                composite = composite.moved(*motions[i])
    return tuple(tuple(graph.lift(x) for x in row) for row in b)


def coriolis_matrix(coriolis: Sequence[Expr], qd: Sequence[Expr]) -> tuple[tuple[Expr, ...], ...]:
    """Christoffel C from the Coriolis vector c = C q̇: C_ij = ½ ∂c_i/∂q̇_j.

    c_i = Σ_jk Γ_ijk q̇_j q̇_k with Γ_ijk symmetric in j, k, hence ∂c_i/∂q̇_j = 2 Σ_k Γ_ijk q̇_k.
    """
    columns = [derivative(coriolis, {qd[j]: 0.5}) for j in range(len(qd))]
    return tuple(tuple(columns[j][i] for j in range(len(qd))) for i in range(len(coriolis)))
