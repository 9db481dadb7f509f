"""Rigid-body inertia about a frame origin: (m, h = m c, I_O), linear in the parameters.

This is the form both Newton–Euler and the composite-rigid-body algorithm work in, and the
one the dynamics are linear in (the standard parameters of identification).
"""

from __future__ import annotations

from dataclasses import dataclass

from .expr import Operand
from .linalg import (
    Mat3,
    Vec3,
    congruence,
    dot,
    madd,
    matmul,
    matvec,
    mscale,
    msub,
    scale,
    skew,
    vadd,
    vsub,
)


@dataclass(frozen=True)
class SpatialInertia:
    """Mass m, first moment h = m c and inertia I_O about the frame origin, in frame axes."""

    mass: Operand
    first_moment: Vec3
    inertia: Mat3

    @classmethod
    def from_com(cls, mass: Operand, com: Vec3, inertia_com: Mat3) -> SpatialInertia:
        """Parallel-axis theorem: I_O = I_C + m (‖c‖² 1 − c cᵀ)."""
        cc = dot(com, com)
        inertia = tuple(
            tuple(
                inertia_com[i][j] + mass * ((cc if i == j else 0.0) - com[i] * com[j])
                for j in range(3)
            )
            for i in range(3)
        )
        return cls(mass, scale(mass, com), inertia)  # type: ignore[arg-type]

    def __add__(self, other: SpatialInertia) -> SpatialInertia:
        return SpatialInertia(
            self.mass + other.mass,
            vadd(self.first_moment, other.first_moment),
            madd(self.inertia, other.inertia),
        )

    def __sub__(self, other: SpatialInertia) -> SpatialInertia:
        return SpatialInertia(
            0.0 if self.mass is other.mass else self.mass - other.mass,
            vsub(self.first_moment, other.first_moment),
            msub(self.inertia, other.inertia),
        )

    def moved(self, rotation: Mat3, translation: Vec3) -> SpatialInertia:
        """The same body seen from a frame in which this one has orientation R and origin p.

        h' = R h + m p,   I' = R I Rᵀ − m S(p)² − S(p) S(Rh) − S(Rh) S(p).
        """
        rh = matvec(rotation, self.first_moment)
        s_p, s_rh = skew(translation), skew(rh)
        rotated = congruence(rotation, self.inertia)  # R I Rᵀ, symmetric: upper triangle only
        shift = madd(
            mscale(self.mass, matmul(s_p, s_p)), madd(matmul(s_p, s_rh), matmul(s_rh, s_p))
        )
        return SpatialInertia(
            self.mass, vadd(rh, scale(self.mass, translation)), msub(rotated, shift)
        )


def rotated_about_z(inertia: SpatialInertia, c: Operand, s: Operand) -> SpatialInertia:
    """The body seen from a frame turned by −q about its z axis (R = Rz(q), c = cos q, s = sin q).

    With the double angle (c₂ = c² − s², s₂ = 2sc), a = (I_xx − I_yy)/2, b = (I_xx + I_yy)/2:
    I'_xx = b + a c₂ − I_xy s₂, I'_yy = b − a c₂ + I_xy s₂, I'_xy = a s₂ + I_xy c₂,
    I'_xz = c I_xz − s I_yz, I'_yz = s I_xz + c I_yz, I'_zz = I_zz; h' = Rz h.
    Half the products of the general R I Rᵀ.
    """
    (ixx, ixy, ixz), (_, iyy, iyz), (_, _, izz) = inertia.inertia
    c2 = c * c - s * s
    s2 = 2.0 * (s * c)
    a = 0.5 * (ixx - iyy)
    b = 0.5 * (ixx + iyy)
    xx = b + (a * c2 - ixy * s2)
    yy = b - (a * c2 - ixy * s2)
    xy = a * s2 + ixy * c2
    xz = c * ixz - s * iyz
    yz = s * ixz + c * iyz
    hx, hy, hz = inertia.first_moment
    h = (c * hx - s * hy, s * hx + c * hy, hz)
    return SpatialInertia(inertia.mass, h, ((xx, xy, xz), (xy, yy, yz), (xz, yz, izz)))


ZERO_INERTIA = SpatialInertia(0.0, (0.0, 0.0, 0.0), ((0.0,) * 3,) * 3)
