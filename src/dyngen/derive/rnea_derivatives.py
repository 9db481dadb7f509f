"""∂τ/∂q and ∂τ/∂q̇ of the rigid-body inverse dynamics by one forward and one backward pass
(Carpentier & Mansard, "Analytical Derivatives of Rigid Body Dynamics Algorithms", RSS 2018),
in the joint frames of :mod:`.recursive`, O(n²).

Spatial algebra, every quantity of body k in its joint frame F_k (z the joint axis), motions
(ω, u) with u the velocity of F_k's origin, forces (n, f) with n the moment about it:
m₁ × m₂ = (ω₁ × ω₂, ω₁ × u₂ + u₁ × ω₂),  m ×* F = (ω × n + u × f, ω × f),
I m = (I_O ω + h × u, M u + ω × h) for the inertia (M, h, I_O). S_k is the joint's unit
twist: (z, 0) revolute, (0, z) prismatic. With ᵏX_λ the motion transform from the parent's
frame (the base: v = 0, a = (0, −g), gravity as a base acceleration):

Forward (base to tips), v̄_k = ᵏX_λ v_λ and ā_k = ᵏX_λ a_λ the parent's motion seen in F_k:
    v_k = v̄_k + S_k q̇_k,   a_k = ā_k + S_k q̈_k + v̄_k × S_k q̇_k   (spatial acceleration)
    V_k = v̄_k × S_k  (= ∂v/∂q_k on the subtree, = Ṡ_k),   A_k = ā_k × S_k + v̄_k × V_k
    f_k = I_k a_k + v_k ×* I_k v_k,   ℓ_k = I_k v_k,   İ_k = v_k ×* I_k − I_k v_k×
Backward (tips to base), composites over the subtree of k carried to F_k by ᵏX*_c:
    Y_k = Σ I,  İ^C_k = Σ İ,  ℓ^C_k = Σ ℓ,  f^C_k = Σ f;   B_k m = İ^C_k m + m ×* ℓ^C_k
    F_k = Y_k S_k,   G_k = B_kᵀ S_k = İ^C_k S_k − S_k ×* ℓ^C_k
    P_k = B_k V_k + Y_k A_k + S_k ×* f^C_k,   Q_k = B_k S_k + 2 Y_k V_k   (∂f^C/∂q_k, ∂f^C/∂q̇_k)
Entries, for i = k or i an ancestor of k, with F_k, G_k, P_k, Q_k carried up to F_i:
    ∂τ_i/∂q_k = S_iᵀ P_k,   ∂τ_i/∂q̇_k = S_iᵀ Q_k,
    ∂τ_k/∂q_i = F_kᵀ A_i + G_kᵀ V_i,   ∂τ_k/∂q̇_i = 2 F_kᵀ V_i + G_kᵀ S_i   (i ≠ k),
and 0 for two joints on different branches. This is Pinocchio's world-frame recursion
written in the joint frames: every term is a pairing of a force with a motion, invariant
under the change of frame, and in F_i the motions S_i, V_i (four non-zeros) and A_i stay
sparse, while the transports use the joint motions that τ's own recursion builds. The rotor
term k_r² I_m q̈ does not depend on q or q̇. Mimic joints: the link-level matrices D are
reduced to the coordinates as Gᵀ D G (q_links = G q + o, τ = Gᵀ τ_links) by the caller.

The frame, measured on the Panda (distinct operations of both matrices; instructions per
call, bench/instructions.py): forces carried up to F_i as here, 3244 operations, 4003
instructions; the "frame of joint k for column k" variant, S_i carried down to F_k and
paired there with P_k and Q_k (one motion chain instead of two force chains, but dense
pairings), 3294 and 4399. The world frame (Pinocchio's) was not built: it makes every S_i,
V_i, A_i dense and needs every body's rotation to the base, so each pairing costs a full
6-vector product. Where the operations go (Panda, 3244 before the chains below, each node
counted where first built): the four force chains of the pairs 846 and their pairings 320
(36%, ≈ 55 per pair, 21 pairs); per body: I v and f 454, P_k 425, the forward pass 308,
İ 234, Q_k 171, the composites carried to the parent (İ^C 166, ℓ^C and f^C 113, Y 112).
The C code is scheduled body by body (:func:`dyngen.emit.c._recursion_blocks`): 3953
instructions instead of 4003.

Fused chains. About 2300 of those instructions were arithmetic, and every sum of two dot
products (vadd of two cross products, I a + v ×* ℓ, R n + p × f, ...) costs an addition
that no multiply-add absorbs. So the vectors of the backward pass (f_k with its children's
sum, ℓ_k, İ_k, P_k, Q_k), the force transports, the composites' shifts onto the parent
(with the turned inertia's off-diagonal entries inlined), the forward pass's u + ω × p and
A_k, and the pairings (F·A_i + G·V_i, G_z + F·(2V_i)) are each built as one chain
((h + a₁b₁) ± a₂b₂) ± ⋯ (:func:`_chain`), printed as fused multiply-adds. Panda 3953 ->
3707 instructions (operations 3244 -> 3189), forward_dynamics_derivatives 6303 -> 5871;
PUMA 2031 -> 1997, 3317 -> 3312. Tried and dropped: the pairing chain alone, on the
previous sums (3961, PUMA 2068: on its own it only moves the spills); a body's own
inertia as the head of its composite's chain (Panda 3723 but PUMA dqdd 3413); the rate
stored as (ḣ, İ_O / 2) so that none of its products is a node of I v (each then fuses:
ops 3279, 3855 instructions: more live products); a graph-held product first in each
chain (3852); other orders of the parts of P_k and of the transport's chain (3716-3735);
the four force chains of a column built one after the other instead of in lockstep (the
same C: the scheduler reorders them).
"""

from __future__ import annotations

from collections.abc import Sequence

from ..expr import Expr, ExprGraph, Operand
from ..kinematics import Body, Transform
from ..linalg import (
    Z_AXIS,
    ZERO3,
    Mat3,
    Vec3,
    congruence,
    cross,
    dot,
    matvec,
    scale,
    tmatvec,
    vadd,
    vsub,
)
from ..linalg import _add as _add_op
from ..linalg import _mul as _mul_op
from ..linalg import _sub as _sub_op
from ..model import JointType
from ..rigid_body import ZERO_INERTIA, SpatialInertia, rotated_about_z
from .recursive import Spatial, _apply

Matrix = tuple[tuple[Expr, ...], ...]


Product = tuple[bool, Operand, Operand]  # (subtract?, a, b): ∓ a·b, a term of a sum


def _chain(heads: Sequence[Operand], products: Sequence[Product]) -> Operand:
    """Σ heads ± Σ a·b as one chain ((h + a₁b₁) + a₂b₂) + ⋯: each product is fused with
    the sum before it (a·b + c), none summed as a separate dot product."""
    total: Operand = 0.0
    for h in heads:
        total = _add_op(total, h)
    for minus, a, b in sorted(products, key=lambda t: t[0]):  # additions first
        term = _mul_op(a, b)
        total = _sub_op(total, term) if minus else _add_op(total, term)
    return total


def _cross_products(u: Vec3, v: Vec3) -> list[list[Product]]:
    """u × v as products per component."""
    return [
        [(False, u[(r + 1) % 3], v[(r + 2) % 3]), (True, u[(r + 2) % 3], v[(r + 1) % 3])]
        for r in range(3)
    ]


def _apply_products(inertia: SpatialInertia, motion: Spatial) -> list[list[Product]]:
    """I (a, b) = (I_O a + h × b, m b + a × h) as products per component."""
    a, b = motion
    h, i_o = inertia.first_moment, inertia.inertia
    h_b, a_h = _cross_products(h, b), _cross_products(a, h)
    moment = [[(False, i_o[r][c], a[c]) for c in range(3)] + h_b[r] for r in range(3)]
    force = [[(False, inertia.mass, b[r])] + a_h[r] for r in range(3)]
    return moment + force


def _force_cross_products(m: Spatial, f: Spatial) -> list[list[Product]]:
    """m ×* f = (ω × n + u × f, ω × f) as products per component."""
    wn, uf, wf = (
        _cross_products(m[0], f[0]),
        _cross_products(m[1], f[1]),
        _cross_products(m[0], f[1]),
    )
    return [wn[r] + uf[r] for r in range(3)] + wf


def _chained(heads: Spatial | None, *parts: list[list[Product]]) -> Spatial:
    """A 6-vector: heads (or 0) plus the products of every part, one chain per component."""
    out = [
        _chain(
            [] if heads is None else [heads[r // 3][r % 3]],
            [t for part in parts for t in part[r]],
        )
        for r in range(6)
    ]
    return (out[0], out[1], out[2]), (out[3], out[4], out[5])


def _transport_chained(
    force: Spatial, motion: Transform, onto: Spatial = (ZERO3, ZERO3)
) -> Spatial:
    """onto + (R n + p × R f, R f), :func:`.recursive._transport` with the moment one chain."""
    rot, pos = motion
    f = matvec(rot, force[1])
    p_f = _cross_products(pos, f)
    n = tuple(
        _chain([onto[0][r]], [(False, rot[r][c], force[0][c]) for c in range(3)] + p_f[r])
        for r in range(3)
    )
    return n, vadd(onto[1], f)  # type: ignore[return-value]


def _pair_products(f: Spatial, m: Spatial) -> list[Product]:
    """fᵀ m = n·ω + f·u as products."""
    return [(False, f[j][r], m[j][r]) for j in range(2) for r in range(3)]


def _inertia_rate_chained(inertia: SpatialInertia, v: Spatial, h_rate: Vec3) -> SpatialInertia:
    """İ = v ×* I − I v× as :func:`.recursive._inertia_rate`, with ḣ = m u + ω × h given (the
    force part of I v) and each entry of İ_O one chain of products: with W = ω× I_O,
    İ_O,rc = W_rc + W_cr − u_r h_c − u_c h_r (r ≠ c), İ_O,rr = 2 (W_rr + Σ_{j≠r} u_j h_j)."""
    omega, u = v
    h, i_o = inertia.first_moment, inertia.inertia

    def w(r: int, c: int) -> list[Product]:  # (ω × I_O column c)_r
        return [
            (False, omega[(r + 1) % 3], i_o[(r + 2) % 3][c]),
            (True, omega[(r + 2) % 3], i_o[(r + 1) % 3][c]),
        ]

    rows: list[list[Operand]] = [[0.0] * 3 for _ in range(3)]
    for r in range(3):
        others = [(False, u[j], h[j]) for j in range(3) if j != r]
        diagonal = w(r, r) + others
        if all(isinstance(y, float | int) for _, _, y in diagonal):  # 2 into the constants
            rows[r][r] = _chain([], [(minus, x, 2.0 * y) for minus, x, y in diagonal])
        else:
            rows[r][r] = _mul_op(2.0, _chain([], diagonal))
        for c in range(r + 1, 3):
            shift = [(True, u[r], h[c]), (True, u[c], h[r])]
            rows[r][c] = rows[c][r] = _chain([], w(r, c) + w(c, r) + shift)
    return SpatialInertia(0.0, h_rate, tuple(tuple(row) for row in rows))  # type: ignore[arg-type]


def _motion_cross_products(a: Spatial, b: Spatial) -> list[list[Product]]:
    """a × b for motions, (ω_a × ω_b, ω_a × u_b + u_a × ω_b), as products per component."""
    ww, wu, uw = (
        _cross_products(a[0], b[0]),
        _cross_products(a[0], b[1]),
        _cross_products(a[1], b[0]),
    )
    return ww + [wu[r] + uw[r] for r in range(3)]


def _moved_chained(
    inertia: SpatialInertia,
    rotation: Mat3,
    pos: Vec3,
    onto: SpatialInertia,
    entries: dict[tuple[int, int], list[Product]] | None = None,
) -> SpatialInertia:
    """onto + the inertia seen from the frame in which its own has orientation R and origin p
    (:meth:`SpatialInertia.moved`), each entry one chain: with r = R h,
    h' = r + m p,  I'_ab = (R I Rᵀ)_ab − m p_a p_b − r_a p_b − p_a r_b  (a ≠ b),
    I'_aa = (R I Rᵀ)_aa + m Σ_{j≠a} p_j² + Σ_{j≠a} 2 p_j r_j  (from S(x) S(y) = y xᵀ − (x·y) 1)."""
    m = inertia.mass
    r = matvec(rotation, inertia.first_moment)
    turned = congruence(rotation, inertia.inertia)
    inlined = _permuted_entries(rotation, entries or {})
    h = tuple(_chain([onto.first_moment[a], r[a]], [(False, m, pos[a])]) for a in range(3))
    rows: list[list[Operand]] = [[0.0] * 3 for _ in range(3)]
    for a in range(3):
        others = [j for j in range(3) if j != a]
        rows[a][a] = _chain(
            [onto.inertia[a][a], *([] if (a, a) in inlined else [turned[a][a]])],
            inlined.get((a, a), [])
            + [(False, m, sum(pos[j] * pos[j] for j in others))]
            + [(False, 2.0 * pos[j], r[j]) for j in others],
        )
        for b in range(a + 1, 3):
            rows[a][b] = rows[b][a] = _chain(
                [onto.inertia[a][b], *([] if (a, b) in inlined else [turned[a][b]])],
                [
                    *inlined.get((a, b), []),
                    (True, m, pos[a] * pos[b]),
                    (True, r[a], pos[b]),
                    (True, pos[a], r[b]),
                ],
            )
    return SpatialInertia(
        _add_op(onto.mass, m),
        h,  # type: ignore[arg-type]
        tuple(tuple(row) for row in rows),  # type: ignore[arg-type]
    )


def _turned_entries(
    inertia: SpatialInertia, c: Operand, s: Operand
) -> dict[tuple[int, int], list[Product]]:
    """The off-diagonal entries of :func:`.rigid_body.rotated_about_z`'s I' as products, to be
    summed in the chains that use them: I'_xy = a s₂ + I_xy c₂, I'_xz = c I_xz − s I_yz,
    I'_yz = s I_xz + c I_yz (the same nodes a, c₂, s₂ as there)."""
    (ixx, ixy, ixz), (_, iyy, iyz), _ = inertia.inertia
    c2 = c * c - s * s
    s2 = 2.0 * (s * c)
    a = 0.5 * (ixx - iyy)
    return {
        (0, 1): [(False, a, s2), (False, ixy, c2)],
        (0, 2): [(False, c, ixz), (True, s, iyz)],
        (1, 2): [(False, s, ixz), (False, c, iyz)],
    }


def _permuted_entries(
    rotation: Mat3, entries: dict[tuple[int, int], list[Product]]
) -> dict[tuple[int, int], list[Product]]:
    """Entries of R I Rᵀ from those of I, for R a signed permutation (R_a,π(a) = σ_a:
    (R I Rᵀ)_ab = σ_a σ_b I_π(a)π(b)); none for any other R (constants only)."""
    perm: list[tuple[int, float]] = []
    for row in rotation:
        nonzero = [(j, x) for j, x in enumerate(row) if not (isinstance(x, float | int) and x == 0)]
        if (
            len(nonzero) != 1
            or not isinstance(nonzero[0][1], float | int)
            or abs(nonzero[0][1]) != 1
        ):
            return {}
        perm.append((nonzero[0][0], float(nonzero[0][1])))
    out: dict[tuple[int, int], list[Product]] = {}
    for a in range(3):
        for b in range(a, 3):
            key = (min(perm[a][0], perm[b][0]), max(perm[a][0], perm[b][0]))
            if key in entries:
                flip = perm[a][1] * perm[b][1] < 0
                out[(a, b)] = [(minus != flip, x, y) for minus, x, y in entries[key]]
    return out


def _to_parent_chained(
    graph: ExprGraph,
    body: Body,
    motion: Transform,
    q: Expr,
    inertia: SpatialInertia,
    onto: SpatialInertia,
) -> SpatialInertia:
    """onto + :func:`.recursive._to_parent` (the turn by Rz(q), then the placement, chained)."""
    if body.joint is JointType.REVOLUTE:
        c, s = graph.cos(q), graph.sin(q)
        turned = rotated_about_z(inertia, c, s)
        return _moved_chained(turned, *body.placement, onto, _turned_entries(inertia, c, s))
    return onto + inertia.moved(*motion)


def _motion_to_child(motion: Spatial, transform: Transform) -> Spatial:
    """ᵏX_λ m: ω' = Rᵀ ω, u' = Rᵀ (u + ω × p) for x_parent = R x_child + p."""
    rot, pos = transform
    omega, u = motion
    moved = _cross_products(omega, pos)
    shifted = tuple(_chain([u[c]], moved[c]) for c in range(3))
    return tmatvec(rot, omega), tmatvec(rot, shifted)  # type: ignore[arg-type]


def _motion_cross(a: Spatial, b: Spatial) -> Spatial:
    """a × b for motions: (ω_a × ω_b, ω_a × u_b + u_a × ω_b)."""
    return cross(a[0], b[0]), vadd(cross(a[0], b[1]), cross(a[1], b[0]))


def _force_cross(m: Spatial, f: Spatial) -> Spatial:
    """m ×* f = (ω × n + u × f, ω × f)."""
    return vadd(cross(m[0], f[0]), cross(m[1], f[1])), cross(m[0], f[1])


def _add(a: Spatial, b: Spatial) -> Spatial:
    return vadd(a[0], b[0]), vadd(a[1], b[1])


def _sub(a: Spatial, b: Spatial) -> Spatial:
    return vsub(a[0], b[0]), vsub(a[1], b[1])


def _scaled(s: Operand, a: Spatial) -> Spatial:
    return scale(s, a[0]), scale(s, a[1])


def _pair(f: Spatial, m: Spatial) -> Operand:
    """fᵀ m = n·ω + f·u."""
    return dot(f[0], m[0]) + dot(f[1], m[1])


def _axis(body: Body) -> Spatial:
    return (Z_AXIS, ZERO3) if body.joint is JointType.REVOLUTE else (ZERO3, Z_AXIS)


def _along_axis(body: Body, force: Spatial) -> Operand:
    """S_kᵀ f: the z component of the moment (revolute) or of the force (prismatic)."""
    return force[0][2] if body.joint is JointType.REVOLUTE else force[1][2]


def rnea_derivatives(
    graph: ExprGraph,
    bodies: Sequence[Body],
    motions: Sequence[Transform],
    qd: Sequence[Operand],
    qdd: Sequence[Operand],
    gravity: Vec3,
    sym_q: Sequence[Expr],
) -> tuple[Matrix, Matrix]:
    """(∂τ/∂q, ∂τ/∂q̇) of the rigid bodies' τ over the links' joints (module docstring)."""
    n = len(bodies)
    base_accel: Vec3 = tuple(-g for g in gravity)  # type: ignore[assignment]
    velocity: list[Spatial] = []
    accel: list[Spatial] = []
    v_cols: list[Spatial] = []  # V_k
    a_cols: list[Spatial] = []  # A_k
    for body, motion, qdk, qddk in zip(bodies, motions, qd, qdd, strict=True):
        if body.parent < 0:
            v_parent: Spatial = (ZERO3, ZERO3)
            a_parent: Spatial = (ZERO3, base_accel)
        else:
            v_parent, a_parent = velocity[body.parent], accel[body.parent]
        vbar = _motion_to_child(v_parent, motion)
        abar = _motion_to_child(a_parent, motion)
        s = _axis(body)
        v_col = _motion_cross(vbar, s)
        a_col = _chained(_motion_cross(abar, s), _motion_cross_products(vbar, v_col))
        velocity.append(_add(vbar, _scaled(qdk, s)))
        accel.append(_add(abar, _add(_scaled(qddk, s), _scaled(qdk, v_col))))
        v_cols.append(v_col)
        a_cols.append(a_col)

    d_dq: list[list[Operand]] = [[0.0] * n for _ in range(n)]
    d_dqd: list[list[Operand]] = [[0.0] * n for _ in range(n)]
    # the subtree's sums in frame k, each starting from body k's own (the children's carried
    # onto it): Y_k, İ^C_k, ℓ^C_k, and the children's part of f^C_k
    own_momenta = [
        _chained(None, _apply_products(b.inertia, v)) for b, v in zip(bodies, velocity, strict=True)
    ]
    composites = [ZERO_INERTIA] * n
    rates = [
        _inertia_rate_chained(b.inertia, v, ell[1])
        for b, v, ell in zip(bodies, velocity, own_momenta, strict=True)
    ]
    momenta = list(own_momenta)
    forces: list[Spatial] = [(ZERO3, ZERO3)] * n
    for k in reversed(range(n)):
        body = bodies[k]
        v = velocity[k]
        own = body.inertia
        own_products = _apply_products(own, accel[k]), _force_cross_products(v, own_momenta[k])
        rate, momentum = rates[k], momenta[k]
        composite = composites[k] + own
        force = _chained(forces[k], *own_products)
        s = _axis(body)

        rate_s = _apply(rate, s)
        s_cross_l = _force_cross(s, momentum)
        f_k = _apply(composite, s)
        g_k = _sub(rate_s, s_cross_l)
        p_k = _chained(
            _force_cross(s, force),
            _apply_products(rate, v_cols[k]),
            _force_cross_products(v_cols[k], momentum),
            _apply_products(composite, a_cols[k]),
        )
        q_k = _chained(_add(rate_s, s_cross_l), _apply_products(composite, _scaled(2.0, v_cols[k])))
        d_dq[k][k] = _along_axis(body, p_k)
        d_dqd[k][k] = _along_axis(body, q_k)
        child, i = k, body.parent
        while i >= 0:  # up the tree: the entries of every ancestor i of k
            up = motions[child]
            f_k, g_k, p_k, q_k = (_transport_chained(x, up) for x in (f_k, g_k, p_k, q_k))
            above = bodies[i]
            d_dq[i][k] = _along_axis(above, p_k)
            d_dqd[i][k] = _along_axis(above, q_k)
            d_dq[k][i] = _chain([], _pair_products(f_k, a_cols[i]) + _pair_products(g_k, v_cols[i]))
            d_dqd[k][i] = _chain(
                [_along_axis(above, g_k)], _pair_products(f_k, _scaled(2.0, v_cols[i]))
            )
            child, i = i, above.parent
        p = body.parent
        if p >= 0:
            up = motions[k]
            composites[p] = _to_parent_chained(graph, body, up, sym_q[k], composite, composites[p])
            rates[p] = _to_parent_chained(graph, body, up, sym_q[k], rate, rates[p])
            momenta[p] = _transport_chained(momentum, up, momenta[p])
            forces[p] = _transport_chained(force, up, forces[p])

    def lifted(m: list[list[Operand]]) -> Matrix:
        return tuple(tuple(graph.lift(x) for x in row) for row in m)

    return lifted(d_dq), lifted(d_dqd)
