"""Recursive route: Newton–Euler (τ, G, C q̇), composite rigid bodies (B) and the recursive
Christoffel algorithm (C), in joint frames.

Each body is described about its joint-frame origin by m, the first moment h = m c and I_O
(Khalil–Dombre's form, linear in these parameters). ``R`` and ``p`` below are the rotation
and origin of body i in its parent's frame; z = (0, 0, 1) is the joint axis.
"""

from __future__ import annotations

from collections.abc import Generator, Sequence

from ..expr import Expr, ExprGraph, Operand, derivative, operation_count
from ..kinematics import Body, Symbols, Transform, joint_chain, joint_motion
from ..linalg import (
    Z_AXIS,
    ZERO3,
    Mat3,
    Vec3,
    cross,
    dot,
    matvec,
    mscale,
    scale,
    tmatvec,
    vadd,
    vsub,
)
from ..model import JointType, Robot
from ..rigid_body import ZERO_INERTIA, SpatialInertia, rotated_about_z
from . import Dynamics, Method
from .common import Reduction, forward_dynamics, friction_torques, kinetic_energy
from .grouping import grouped_bodies, leaves_on_axis


def regressor(robot: Robot, sym: Symbols):
    from .regressor import regressor as build

    return build(robot, sym)


def derive(robot: Robot, sym: Symbols) -> Dynamics:
    """Every function by the recursive algorithms over the tree of bodies, mapped to the
    coordinates (:func:`~dyngen.derive.common.to_coordinates`) where mimic joints follow others."""
    graph = sym.graph
    gravity_vector = sym.vector(robot.gravity)
    # leaf frames slid along their axes (a last link's DH d costs nothing), then grouped
    ungrouped = leaves_on_axis(joint_chain(robot, sym))
    bodies = grouped_bodies(ungrouped, gravity_vector)
    q, qd, qdd = sym.link_q, sym.link_qd, sym.link_qdd
    motions = [joint_motion(graph, b, qi) for b, qi in zip(bodies, q, strict=True)]
    zeros = (0.0,) * len(bodies)
    reduce = Reduction(sym)
    # τ, C q̇ and C q̇ + G in lockstep, so that each keeps its own graph order (rnea_cases)
    rigid_tau, coriolis, bias = (
        reduce.vector(t)
        for t in rnea_cases(
            graph,
            bodies,
            motions,
            qd,
            [(qdd, gravity_vector), (zeros, ZERO3), (zeros, gravity_vector)],
        )
    )
    gravity, _ = gravity_and_potential(graph, bodies, motions, gravity_vector)
    gravity = reduce.vector(gravity)
    _, potential = gravity_and_potential(graph, ungrouped, motions, gravity_vector)
    b = reduce.matrix(crba(graph, bodies, motions, q))
    # built last: the scheduler's graph order then tests the signs of q̇ (branches) where
    # they are used, not before everything else (PUMA forward dynamics: 943 -> 863 instructions).
    # τ and C q̇ + G + τ_f take the nested form, which the forward dynamics and its
    # derivatives schedule worse (PUMA, instructions per call: τ 625 -> 612, bias 534 -> 532;
    # the nested form everywhere would cost forward dynamics 25 more, ∂q̈ 23 more)
    friction = friction_torques(robot, sym)
    nested = friction_torques(robot, sym, nested=True)
    tau = tuple(t + f for t, f in zip(rigid_tau, nested, strict=True))
    rhs = tuple(t - h - f for t, h, f in zip(sym.tau, bias, friction, strict=True))
    return Dynamics(
        robot=robot,
        symbols=sym,
        mass_matrix=b,
        coriolis_matrix=_fewer_operations(
            reduce.matrix(christoffel_matrix(graph, bodies, motions, qd, q)),
            coriolis_matrix(coriolis, sym.qd),
        ),
        coriolis_vector=coriolis,
        gravity=gravity,
        friction=friction,
        inverse_dynamics=tau,
        bias_torques=tuple(h + f for h, f in zip(bias, nested, strict=True)),
        forward_dynamics=forward_dynamics(graph, b, rhs),
        kinetic_energy=kinetic_energy(graph, b, sym.qd),
        potential_energy=potential,
        method=Method.RECURSIVE,
        regressor=regressor(robot, sym),
    )


def _fewer_operations(*candidates: tuple[tuple[Expr, ...], ...]) -> tuple[tuple[Expr, ...], ...]:
    """The candidate matrix needing the fewest distinct operations (the first of equals)."""
    return min(candidates, key=lambda m: sum(operation_count(x for row in m for x in row).values()))


def _spin_matrix(omega: Vec3, omega_dot: Vec3) -> Mat3:
    """U = S(ω̇) + S(ω)² = S(ω̇) + ω ωᵀ − |ω|² 1, so that U x = ω̇ × x + ω × (ω × x).

    Khalil–Kleinfinger: formed once per body, it serves both the acceleration of the next
    frame's origin and the force of the first moment, with the squares shared.
    """
    (wx, wy, wz), (ax, ay, az) = omega, omega_dot
    xx, yy, zz = wx * wx, wy * wy, wz * wz
    xy, xz, yz = wx * wy, wx * wz, wy * wz
    return (
        (-(yy + zz), xy - az, xz + ay),
        (xy + az, -(xx + zz), yz - ax),
        (xz - ay, yz + ax, -(xx + yy)),
    )


Spatial = tuple[Vec3, Vec3]  # (angular, linear) part of a motion, or (moment, force) of a force


def _transport(force: Spatial, motion: Transform) -> Spatial:
    """A force from a joint frame to its parent: f' = R f, n' = R n + p × f'."""
    rot, pos = motion
    f = matvec(rot, force[1])
    return vadd(matvec(rot, force[0]), cross(pos, f)), f


def _to_parent(
    graph: ExprGraph, body: Body, motion: Transform, q: Expr, inertia: SpatialInertia
) -> SpatialInertia:
    """A (composite) inertia about F_i's origin, seen from the parent frame F_{i−1}.

    Revolute: E Rz(q), the joint's turn by the double-angle formulas, then the constant
    placement; prismatic: the whole joint motion.
    """
    if body.joint is JointType.REVOLUTE:
        turned = rotated_about_z(inertia, graph.cos(q), graph.sin(q))
        return turned.moved(*body.placement)
    return inertia.moved(*motion)


def rnea(
    graph: ExprGraph,
    bodies: Sequence[Body],
    motions: Sequence[Transform],
    qd: Sequence[Operand],
    qdd: Sequence[Operand],
    gravity: Vec3,
) -> tuple[Expr, ...]:
    """Recursive Newton–Euler: τ(q, q̇, q̈) with base acceleration −g (Luh–Walker–Paul).

    Over the tree, p = λ(i) the parent (the fixed base: ω = ω̇ = 0, a = −g):
    Outward:  ω_i = Rᵀω_p + z q̇_i,  ω̇_i = Rᵀω̇_p + (Rᵀω_p) × z q̇_i + z q̈_i   (revolute)
              a_i = Rᵀ(a_p + ω̇_p × p + ω_p × (ω_p × p)) [+ 2 ω_i × z q̇_i + z q̈_i, prismatic]
              F_i = m a_i + ω̇_i × h + ω_i × (ω_i × h),  N_i = I_O ω̇_i + ω_i × I_O ω_i + h × a_i
    Inward:   f_i = F_i + Σ_c R_c f_c,  n_i = N_i + Σ_c (R_c n_c + p_c × R_c f_c) over children c
              τ_i = n_i · z (revolute) or f_i · z (prismatic), plus k_r² I_m q̈_i for a motor
    """
    return rnea_cases(graph, bodies, motions, qd, [(qdd, gravity)])[0]


def rnea_cases(
    graph: ExprGraph,
    bodies: Sequence[Body],
    motions: Sequence[Transform],
    qd: Sequence[Operand],
    cases: Sequence[tuple[Sequence[Operand], Vec3]],
) -> list[tuple[Expr, ...]]:
    """:func:`rnea` for several (q̈, g) at the same (q, q̇), in lockstep: the passes advance
    one step each in turn (:func:`_rnea_steps`), so that a node two passes share (ω_i,
    ω_i × I ω_i, …) is built at the same step of both.

    Why: the expression graph numbers nodes in the order they are built, and that order is
    the first candidate order of the C scheduler, the one that suits the Newton–Euler pass
    (all of the outward pass, then the inward one). Run one after the other, a later pass
    finds the nodes it shares with an earlier one built long before its own, and its
    graph order has every body's velocities before any of its accelerations: the Panda's
    C q̇ + G, built after τ and C q̇, ran 809 instructions per call against τ's 746, for
    fewer operations (gcc stored and reloaded 80 more temporaries).
    """
    runs = [_rnea_steps(graph, bodies, motions, qd, qdd, g) for qdd, g in cases]
    results: list[tuple[Expr, ...] | None] = [None] * len(runs)
    while any(r is None for r in results):
        for k, run in enumerate(runs):
            if results[k] is None:
                try:
                    next(run)
                except StopIteration as done:
                    results[k] = done.value
    return [r for r in results if r is not None]


def _rnea_steps(
    graph: ExprGraph,
    bodies: Sequence[Body],
    motions: Sequence[Transform],
    qd: Sequence[Operand],
    qdd: Sequence[Operand],
    gravity: Vec3,
) -> Generator[None, None, tuple[Expr, ...]]:
    """:func:`rnea`, pausing after each step of the passes; returns τ."""
    base_accel: Vec3 = tuple(-g for g in gravity)  # type: ignore[assignment]
    base_spin = _spin_matrix(ZERO3, ZERO3)
    kinematics: list[tuple[Vec3, Vec3, Vec3, Mat3]] = []  # (ω_i, ω̇_i, a_i, U_i) per body
    forces: list[tuple[Vec3, Vec3]] = []
    for body, (rot, pos), qdi, qddi in zip(bodies, motions, qd, qdd, strict=True):
        if body.parent < 0:
            omega, omega_dot, accel, spin = ZERO3, ZERO3, base_accel, base_spin
        else:
            omega, omega_dot, accel, spin = kinematics[body.parent]
        spun = matvec(spin, pos)
        yield
        accel = tmatvec(rot, vadd(accel, spun))
        yield
        omega_in = tmatvec(rot, omega)
        yield
        omega_dot = tmatvec(rot, omega_dot)
        yield
        if body.joint is JointType.REVOLUTE:
            omega = vadd(omega_in, scale(qdi, Z_AXIS))
            yield
            omega_dot = vadd(
                omega_dot, vadd(cross(omega_in, scale(qdi, Z_AXIS)), scale(qddi, Z_AXIS))
            )
        else:
            omega = omega_in
            accel = vadd(
                accel, vadd(scale(2.0, cross(omega, scale(qdi, Z_AXIS))), scale(qddi, Z_AXIS))
            )
        yield
        m, h, inertia = body.inertia.mass, body.inertia.first_moment, body.inertia.inertia
        spin = _spin_matrix(omega, omega_dot)
        kinematics.append((omega, omega_dot, accel, spin))
        yield
        force = vadd(scale(m, accel), matvec(spin, h))
        yield
        i_omega_dot = matvec(inertia, omega_dot)
        yield
        gyroscopic = cross(omega, matvec(inertia, omega))
        yield
        moment = vadd(vadd(i_omega_dot, gyroscopic), cross(h, accel))
        forces.append((force, moment))
        yield
    tau: list[Operand] = [0.0] * len(bodies)
    from_children: list[Spatial] = [(ZERO3, ZERO3)] * len(bodies)  # Σ ᵢX_c* (n_c, f_c)
    for i in reversed(range(len(bodies))):
        force, moment = forces[i]
        n_child, f_child = from_children[i]
        f = vadd(force, f_child)
        n = vadd(moment, n_child)
        tau[i] = n[2] if bodies[i].joint is JointType.REVOLUTE else f[2]
        tau[i] = graph.add(tau[i], graph.mul(bodies[i].rotor, qdd[i]))
        yield
        parent = bodies[i].parent
        if parent >= 0:
            n_up, f_up = _transport((n, f), motions[i])
            n_acc, f_acc = from_children[parent]
            from_children[parent] = (vadd(n_acc, n_up), vadd(f_acc, f_up))
        yield
    return tuple(graph.lift(t) for t in tau)


def gravity_and_potential(
    graph: ExprGraph, bodies: Sequence[Body], motions: Sequence[Transform], gravity: Vec3
) -> tuple[tuple[Expr, ...], Expr]:
    """G(q) and U(q) from composite first moments, tip to base (reverse-mode ∂U/∂q).

    With M_i and h_i the mass and first moment of the subtree of body i about F_i's origin (in F_i)
    and g_i = R_iᵀ g_{i−1} gravity in F_i:  G_i = −g_iᵀ (z × h_i) = g_x h_y − g_y h_x
    (revolute) or −M_i g_z (prismatic);  U = −gᵀ (R_1 h_1 + M_1 p_1) in the base frame.
    """
    n = len(bodies)
    g_frame: list[Vec3] = []
    for body, (rot, _) in zip(bodies, motions, strict=True):
        g_frame.append(tmatvec(rot, gravity if body.parent < 0 else g_frame[body.parent]))
    out: list[Operand] = [0.0] * n
    from_children: list[tuple[Operand, Vec3]] = [(0.0, ZERO3)] * n  # Σ (M_c, h_c in frame i)
    base_h: Vec3 = ZERO3
    for i in reversed(range(n)):
        body = bodies[i]
        mass, h = from_children[i]
        mass = mass + body.inertia.mass
        h = vadd(h, body.inertia.first_moment)
        gx, gy, gz = g_frame[i]
        if body.joint is JointType.REVOLUTE:
            out[i] = gx * h[1] - gy * h[0]
        else:
            out[i] = -(mass * gz)
        rot, pos = motions[i]
        h = vadd(matvec(rot, h), scale(mass, pos))  # about the parent's origin, in its frame
        if body.parent < 0:
            base_h = vadd(base_h, h)
        else:
            m_acc, h_acc = from_children[body.parent]
            from_children[body.parent] = (m_acc + mass, vadd(h_acc, h))
    potential = -dot(gravity, base_h)
    return tuple(graph.lift(x) for x in out), graph.lift(potential)


def crba(
    graph: ExprGraph, bodies: Sequence[Body], motions: Sequence[Transform], sym_q: Sequence[Expr]
) -> tuple[tuple[Expr, ...], ...]:
    """Composite-rigid-body algorithm: B_ij = S_jᵀ ⱼXᵢ* I^c_i S_i for j an ancestor of i (or i),
    + k_r² I_m on B_ii; B_ij = 0 when neither is an ancestor of the other.

    I^c_i, the inertia of body i and its whole subtree about F_i's origin, is built tip to
    base by :meth:`~dyngen.rigid_body.SpatialInertia.moved`.
    """
    n = len(bodies)
    b: list[list[Operand]] = [[0.0] * n for _ in range(n)]
    from_children = [ZERO_INERTIA] * n  # Σ of the children's composites, in frame i
    for i in reversed(range(n)):
        body = bodies[i]
        composite = from_children[i] + body.inertia
        h, inertia, mass = composite.first_moment, composite.inertia, composite.mass
        # spatial force (moment, force) at F_i's origin produced by a unit motion of joint i
        if body.joint is JointType.REVOLUTE:
            moment, force = matvec(inertia, Z_AXIS), cross(Z_AXIS, h)
        else:
            moment, force = cross(h, Z_AXIS), scale(mass, Z_AXIS)
        j = i
        while True:  # up the tree: B_ij for every ancestor j of i (zero for any other j)
            b[i][j] = b[j][i] = moment[2] if bodies[j].joint is JointType.REVOLUTE else force[2]
            if bodies[j].parent < 0:
                break
            moment, force = _transport((moment, force), motions[j])
            j = bodies[j].parent
        b[i][i] = graph.add(b[i][i], body.rotor)
        if body.parent >= 0:
            from_children[body.parent] = from_children[body.parent] + _to_parent(
                graph, body, motions[i], sym_q[i], composite
            )
    return tuple(tuple(graph.lift(x) for x in row) for row in b)


def coriolis_matrix(coriolis: Sequence[Expr], qd: Sequence[Expr]) -> tuple[tuple[Expr, ...], ...]:
    """Christoffel C from the Coriolis vector c = C q̇: C_ij = ½ ∂c_i/∂q̇_j.

    c_i = Σ_jk Γ_ijk q̇_j q̇_k with Γ_ijk symmetric in j, k, hence ∂c_i/∂q̇_j = 2 Σ_k Γ_ijk q̇_k.
    """
    columns = [derivative(coriolis, {qd[j]: 0.5}) for j in range(len(qd))]
    return tuple(tuple(columns[j][i] for j in range(len(qd))) for i in range(len(coriolis)))


def _apply(inertia: SpatialInertia, motion: Spatial) -> Spatial:
    """I (a, b) = (I_O a + h × b, m b + a × h): the force (moment at O, force) of a motion."""
    a, b = motion
    moment = vadd(matvec(inertia.inertia, a), cross(inertia.first_moment, b))
    force = vadd(scale(inertia.mass, b), cross(a, inertia.first_moment))
    return moment, force


def _inertia_rate(inertia: SpatialInertia, omega: Vec3, u: Vec3) -> SpatialInertia:
    """İ = v ×* I − I v× for the body twist v = (ω, u): the world-frame rate of the spatial
    inertia, in body axes. Mass rate 0, ḣ = m u + ω × h,
    İ_O = ω× I_O − I_O ω× + 2 (h·u) 1 − u hᵀ − h uᵀ.
    """
    m, h, i_o = inertia.mass, inertia.first_moment, inertia.inertia
    h_rate = vadd(scale(m, u), cross(omega, h))
    w_i = [cross(omega, (i_o[0][c], i_o[1][c], i_o[2][c])) for c in range(3)]  # columns of ω× I
    hu = dot(h, u)
    rows: list[list[Operand]] = [[0.0] * 3 for _ in range(3)]
    for r in range(3):
        for c in range(r, 3):
            shift = 2.0 * (hu - u[r] * h[r]) if r == c else -(u[r] * h[c] + u[c] * h[r])
            # (ω× I)_rc + (ω× I)_cr = (ω× I − I ω×)_rc
            rows[r][c] = rows[c][r] = w_i[c][r] + w_i[r][c] + shift
    return SpatialInertia(0.0, h_rate, tuple(tuple(row) for row in rows))  # type: ignore[arg-type]


def _halved(inertia: SpatialInertia) -> SpatialInertia:
    return SpatialInertia(
        0.5 * inertia.mass, scale(0.5, inertia.first_moment), mscale(0.5, inertia.inertia)
    )


def _axis_cross_force(joint: JointType, force: Spatial) -> Spatial:
    """S ×* f for the joint's unit twist S: (z × n, z × f) revolute, (z × f, 0) prismatic."""
    n, f = force
    if joint is JointType.REVOLUTE:
        return cross(Z_AXIS, n), cross(Z_AXIS, f)
    return cross(Z_AXIS, f), ZERO3


def christoffel_matrix(
    graph: ExprGraph,
    bodies: Sequence[Body],
    motions: Sequence[Transform],
    qd: Sequence[Operand],
    sym_q: Sequence[Expr],
) -> tuple[tuple[Expr, ...], ...]:
    """C(q, q̇) from the Christoffel symbols in O(n²) (Echeandia & Wensing 2021), joint frames.

    C = Σ_k J_kᵀ (I_k J̇_k + B_k J_k) with B_k = ½ (İ_k + ℓ_k ×̄), ℓ_k = I_k v_k. Composites over
    the subtree of j (I^C_j, İ^C_j, ℓ^C_j) give, with S_j the joint's unit twist and
    Ṡ_j = v_j × S_j:  F_j = I^C_j Ṡ_j + ½ (İ^C_j S_j + S_j ×* ℓ^C_j),
    G_j = I^C_j S_j,  H_j = ½ (İ^C_j S_j − S_j ×* ℓ^C_j), and for i ⪯ j
    C_ij = S_iᵀ F_j,  C_ji = Ṡ_iᵀ G_j + S_iᵀ H_j (i ≠ j), each force carried to frame i.
    """
    n = len(bodies)
    twists: list[tuple[Vec3, Vec3]] = []
    for body, (rot, pos), qdi in zip(bodies, motions, qd, strict=True):
        omega, u = (ZERO3, ZERO3) if body.parent < 0 else twists[body.parent]
        u = tmatvec(rot, vadd(u, cross(omega, pos)))
        omega = tmatvec(rot, omega)
        if body.joint is JointType.REVOLUTE:
            omega = vadd(omega, scale(qdi, Z_AXIS))
        else:
            u = vadd(u, scale(qdi, Z_AXIS))
        twists.append((omega, u))

    def axis(j: int) -> Spatial:
        return (Z_AXIS, ZERO3) if bodies[j].joint is JointType.REVOLUTE else (ZERO3, Z_AXIS)

    def axis_rate(j: int) -> Spatial:  # Ṡ_j = v_j × S_j
        w, v = twists[j]
        if bodies[j].joint is JointType.REVOLUTE:
            return cross(w, Z_AXIS), cross(v, Z_AXIS)
        return ZERO3, cross(w, Z_AXIS)

    def along_axis(j: int, force: Spatial) -> Operand:  # S_jᵀ f
        return force[0][2] if bodies[j].joint is JointType.REVOLUTE else force[1][2]

    def ancestors(j: int) -> list[tuple[int, int]]:
        """(i, child of i on the path) for every proper ancestor i of j, nearest first."""
        out = []
        while bodies[j].parent >= 0:
            out.append((bodies[j].parent, j))
            j = bodies[j].parent
        return out

    c: list[list[Operand]] = [[0.0] * n for _ in range(n)]

    def chains(j: int, f_j: Spatial, g_j: Spatial, h_j: Spatial) -> None:
        """C_jj, and C_ij and C_ji for every ancestor i of j: link j's seeds carried to frame i."""
        c[j][j] = along_axis(j, f_j)
        path = ancestors(j)
        for i, child in path:
            f_j = _transport(f_j, motions[child])
            c[i][j] = along_axis(i, f_j)
        for i, child in path:
            g_j = _transport(g_j, motions[child])
            ds = axis_rate(i)
            c[j][i] = dot(g_j[0], ds[0]) + dot(g_j[1], ds[1])
        for i, child in path:
            h_j = _transport(h_j, motions[child])
            c[j][i] = c[j][i] + along_axis(i, h_j)

    # Σ over the children of their composites I^C, ½İ^C and ½ℓ^C, in frame j
    composites = [ZERO_INERTIA] * n
    rates = [ZERO_INERTIA] * n
    momenta: list[Vec3] = [ZERO3] * n  # angular part; the linear part is ½ ḣ^C, rate's own
    for j in reversed(range(n)):
        body = bodies[j]
        w, v = twists[j]
        composite = composites[j] + body.inertia
        half = _halved(body.inertia)  # ½ İ and ½ ℓ: the ½ folds into the body's numbers
        rate = rates[j] + _inertia_rate(half, w, v)
        own = _apply(half, (w, v))
        momentum = (vadd(momenta[j], own[0]), rate.first_moment)  # ½ ḣ^C = ½ P^C
        s = axis(j)
        rate_s = _apply(rate, s)
        cross_l = _axis_cross_force(body.joint, momentum)
        i_sdot = _apply(composite, axis_rate(j))
        f_j = (
            vadd(i_sdot[0], vadd(rate_s[0], cross_l[0])),
            vadd(i_sdot[1], vadd(rate_s[1], cross_l[1])),
        )
        h_j = (vsub(rate_s[0], cross_l[0]), vsub(rate_s[1], cross_l[1]))
        # carried down at once, so that a link's 18 seed values never wait for the others
        # (measured: bench/results/design.md)
        chains(j, f_j, _apply(composite, s), h_j)
        p = body.parent
        if p >= 0:
            momenta[p] = vadd(momenta[p], _transport(momentum, motions[j])[0])
            composites[p] = composites[p] + _to_parent(graph, body, motions[j], sym_q[j], composite)
            rates[p] = rates[p] + _to_parent(graph, body, motions[j], sym_q[j], rate)
    return tuple(tuple(graph.lift(x) for x in row) for row in c)
