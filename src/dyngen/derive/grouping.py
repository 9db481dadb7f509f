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

from ..kinematics import Body
from ..linalg import ZERO3, Vec3, tmatvec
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
