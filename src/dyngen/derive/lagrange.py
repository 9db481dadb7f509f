"""Lagrangian route, as the lectures derive it (Sciavicco–Siciliano ch. 7).

Per link i, with joint frames F_j (axis z_j through origin o_j) and p_ci the centre of mass:
J_v,i column j, for j = i or an ancestor of i, is z_j × (p_ci − o_j) (revolute) or z_j
(prismatic); J_ω,i column j is z_j (revolute) or 0 (prismatic); other columns are zero.
Then

    B = Σ_i m_i J_v,iᵀ J_v,i + J_ω,iᵀ R_i I_i R_iᵀ J_ω,i,     U = −Σ_i m_i gᵀ p_ci,
    C_ij = Σ_k Γ_ijk q̇_k,  Γ_ijk = ½ (∂B_ij/∂q_k + ∂B_ik/∂q_j − ∂B_jk/∂q_i),   G = ∂U/∂q.

With mimic joints B is formed over the links' joints and reduced to Gᵀ B G
(:class:`~dyngen.derive.common.Reduction`); U and B are then functions of the coordinates,
so G and the Christoffel symbols come out for the coordinates directly.
"""

from __future__ import annotations

from ..expr import Expr, derivative
from ..kinematics import Body, Symbols, compose, joint_chain, joint_frames
from ..linalg import ZERO3, Vec3, congruence, cross, dot, matvec, vadd, vsub
from ..model import JointType, Robot
from . import Dynamics, Method
from .common import Reduction, forward_dynamics, friction_torques, kinetic_energy


def _path(bodies: list[Body], i: int) -> set[int]:
    """Link i and its ancestors: the joints whose motion moves link i."""
    out = {i}
    while bodies[i].parent >= 0:
        i = bodies[i].parent
        out.add(i)
    return out


def derive(robot: Robot, sym: Symbols) -> Dynamics:
    n = robot.dof
    graph, state = sym.graph, sym
    bodies = joint_chain(robot, sym)
    nl = len(bodies)
    frames = joint_frames(graph, bodies, state.link_q)
    gravity_vector = sym.vector(robot.gravity)
    axes: list[Vec3] = [(r[0][2], r[1][2], r[2][2]) for r, _ in frames]  # z_j in the base frame
    origins = [p for _, p in frames]
    moves = [_path(bodies, i) for i in range(nl)]  # the joints that move link i

    b = [[graph.zero] * nl for _ in range(nl)]
    potential: Expr = graph.zero
    for i, (body, (rot, pos)) in enumerate(zip(bodies, frames, strict=True)):
        link = robot.links[i]
        link_rot, link_pos = compose((rot, pos), body.to_link_frame)  # T_0i = F_i Q_i
        mass = sym.value(link.mass)
        p_c = vadd(link_pos, matvec(link_rot, sym.vector(link.com)))
        jv: list[Vec3] = []
        jw: list[Vec3] = []
        for j in range(nl):
            if j not in moves[i]:
                jv.append(ZERO3)
                jw.append(ZERO3)
            elif bodies[j].joint is JointType.REVOLUTE:
                jv.append(cross(axes[j], vsub(p_c, origins[j])))
                jw.append(axes[j])
            else:
                jv.append(axes[j])
                jw.append(ZERO3)
        inertia_world = congruence(link_rot, sym.matrix(link.inertia))  # R_i I_i R_iᵀ
        for r in range(nl):
            for c in range(r, nl):
                term = mass * dot(jv[r], jv[c]) + dot(jw[r], matvec(inertia_world, jw[c]))
                b[r][c] = graph.add(b[r][c], term)
        potential = graph.sub(potential, graph.lift(mass * dot(gravity_vector, p_c)))
    for r in range(nl):
        for c in range(r):
            b[r][c] = b[c][r]
    b = [list(row) for row in Reduction(sym).matrix(b)]
    for k, i in enumerate(robot.coordinate_links):
        b[k][k] = graph.add(b[k][k], bodies[i].rotor)  # motors: k_r² I_m

    gravity = tuple(derivative([potential], {state.q[k]: 1.0})[0] for k in range(n))
    upper = [b[r][c] for r in range(n) for c in range(r, n)]
    d_upper = [derivative(upper, {state.q[k]: 1.0}) for k in range(n)]

    def db(r: int, c: int, k: int) -> Expr:  # ∂B_rc/∂q_k
        r, c = min(r, c), max(r, c)
        return d_upper[k][r * n - r * (r - 1) // 2 + (c - r)]

    coriolis = tuple(
        tuple(
            graph.sum(
                0.5 * (db(i, j, k) + db(i, k, j) - db(j, k, i)) * state.qd[k] for k in range(n)
            )
            for j in range(n)
        )
        for i in range(n)
    )
    c_vec = tuple(graph.sum(coriolis[i][j] * state.qd[j] for j in range(n)) for i in range(n))
    friction = friction_torques(robot, sym)
    tau = tuple(
        graph.sum(b[i][j] * state.qdd[j] for j in range(n)) + c_vec[i] + gravity[i] + friction[i]
        for i in range(n)
    )
    rhs = tuple(sym.tau[i] - c_vec[i] - gravity[i] - friction[i] for i in range(n))
    return Dynamics(
        robot=robot,
        symbols=sym,
        mass_matrix=tuple(tuple(row) for row in b),
        coriolis_matrix=coriolis,
        coriolis_vector=c_vec,
        gravity=gravity,
        friction=friction,
        inverse_dynamics=tau,
        bias_torques=tuple(c_vec[i] + gravity[i] + friction[i] for i in range(n)),
        forward_dynamics=forward_dynamics(graph, b, rhs),
        kinetic_energy=kinetic_energy(graph, b, sym.qd),
        potential_energy=potential,
        method=Method.LAGRANGE,
    )
