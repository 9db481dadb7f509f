"""Grouped inertial parameters: the same τ(q, q̇, q̈) from bodies with fewer non-zero entries.

Khalil & Dombre's grouping rules, applied to the numbers before the recursive algorithms see
them. Part of body j's inertia does not notice joint j's own motion: for a revolute joint
the part P_j = (m, (0, 0, h_z), diag(I_yy, I_yy, 0)) is invariant under Rz(q_j), and for a
prismatic joint the rotational part P_j = (0, 0, I_O) is invariant under Tz(q_j). Carrying
P_j on the parent body λ(j) (placed by the constant transform F_λ(j) → F_j at q_j = 0) changes
neither T nor U, so B, C, G and τ are unchanged while I_yy, h_z and m of body j (or its
I_O) become exact zeros that the graph folds away. Bodies are visited tip to base, so
what body j receives is grouped again. A body hanging on the fixed base (body 1 of a chain,
each arm's first body in a tree): its invariant part only adds a constant to U and is
dropped, and of the rest only I_zz (and h_x, h_y unless gravity is along its axis) reaches
τ for a revolute joint, only m for a prismatic one.

With a mimic joint the body's own angle is not a free coordinate, but the rules hold all
the same: P_j is invariant under the joint's motion, whatever drives it.

U changes by a constant, so the potential energy is computed from the ungrouped bodies.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

from ..kinematics import Body, compose, trans
from ..linalg import IDENTITY, ZERO3, Vec3, tmatvec
from ..model import JointType
from ..rigid_body import ZERO_INERTIA, SpatialInertia


def invariant_part(joint: JointType, inertia: SpatialInertia) -> SpatialInertia:
    """P_j: the part of body j's inertia that joint j's own motion leaves unchanged."""
    if joint is JointType.PRISMATIC:
        return SpatialInertia(0.0, ZERO3, inertia.inertia)
    iyy = inertia.inertia[1][1]
    return SpatialInertia(
        inertia.mass,
        (0.0, 0.0, inertia.first_moment[2]),
        ((iyy, 0.0, 0.0), (0.0, iyy, 0.0), (0.0, 0.0, 0.0)),
    )


def _gravity_along_axis(body: Body, gravity: Vec3) -> bool:
    """True when gravity is known to be parallel to the first joint's (fixed) axis."""
    gx, gy, _ = tmatvec(body.placement[0], gravity)
    return all(isinstance(x, float | int) and x == 0 for x in (gx, gy))


def grouped_bodies(bodies: Sequence[Body], gravity: Vec3) -> list[Body]:
    """The tree with every P_j moved onto its parent (see the module docstring)."""
    inertias = [b.inertia for b in bodies]
    for j in reversed(range(len(bodies))):
        parent = bodies[j].parent
        if parent < 0:
            continue
        part = invariant_part(bodies[j].joint, inertias[j])
        inertias[j] = inertias[j] - part  # entries equal by construction become exact zeros
        inertias[parent] = inertias[parent] + part.moved(*bodies[j].placement)
    for j, body in enumerate(bodies):
        if body.parent >= 0:
            continue
        inertia = inertias[j]
        if body.joint is JointType.PRISMATIC:  # ω = 0: T = ½ m q̇², U = −m gᵀ p + const
            inertias[j] = replace(ZERO_INERTIA, mass=inertia.mass)
        else:  # ω = z q̇, v_O = 0: T = ½ I_zz q̇², U = −gᵀ R h + const
            hx, hy, _ = inertia.first_moment
            if _gravity_along_axis(body, gravity):
                hx = hy = 0.0
            inertias[j] = SpatialInertia(
                0.0, (hx, hy, 0.0), ((0.0,) * 3, (0.0,) * 3, (0.0, 0.0, inertia.inertia[2][2]))
            )
    return [replace(b, inertia=i) for b, i in zip(bodies, inertias, strict=True)]


def _nonzeros(v: Vec3) -> int:
    return sum(1 for x in v if not (isinstance(x, float | int) and x == 0))


def leaves_on_axis(bodies: Sequence[Body]) -> list[Body]:
    """The tree with each leaf body's joint frame slid along its joint axis to where the
    axis passes nearest the parent's origin, when that leaves fewer non-zero entries in its
    placement p; the same τ, B, C, G and U.

    A body no other body hangs on (a leaf) places no frame but its own, so its origin O_j
    may be any point of joint j's axis: ω_j and ω̇_j do not depend on it, and for a
    revolute joint τ_j = n_j · z about any point of the axis (the force's moment about the
    axis), for a prismatic one f_j · z. With a = E z the axis in the parent frame
    (placement (E, p)) and s = p · a, the new origin O'_j = O_j − s z_j is at p' = p − s a in
    the parent frame, p' ⊥ a, and the inertia about it is the same body seen from F'_j, in
    which F_j has origin s z: I' = I.moved(1, s z) (h' = h + m s z, I'_O by the parallel
    axis rule). The modified-DH d_j of a last link (the RTB Panda's flange, d_7 = 0.107 m,
    p = (a_6, −d_7, 0)) then costs nothing: p' = (a_6, 0, 0).

    Only constant placements whose p' has exact zeros the original lacks are changed (a
    unit a along a coordinate axis: p' = p − s a cancels that entry exactly); otherwise
    the body is left as it is.
    """
    has_child = {b.parent for b in bodies}
    out = list(bodies)
    for j, body in enumerate(bodies):
        rot, pos = body.placement
        axis = _constant((rot[0][2], rot[1][2], rot[2][2]))
        p = _constant(pos)
        if j in has_child or axis is None or p is None:
            continue
        s = sum(pk * ak for pk, ak in zip(p, axis, strict=True))
        moved: Vec3 = (p[0] - s * axis[0], p[1] - s * axis[1], p[2] - s * axis[2])
        if s == 0 or _nonzeros(moved) >= _nonzeros(pos):
            continue
        shift = (0.0, 0.0, s)
        out[j] = replace(
            body,
            placement=(rot, moved),
            to_link_frame=compose(trans(*shift), body.to_link_frame),
            inertia=body.inertia.moved(IDENTITY, shift),
        )
    return out


def _constant(v: Vec3) -> tuple[float, float, float] | None:
    """v as floats when every entry is a number, else None (a runtime parameter)."""
    x, y, z = v
    if isinstance(x, float | int) and isinstance(y, float | int) and isinstance(z, float | int):
        return float(x), float(y), float(z)
    return None
