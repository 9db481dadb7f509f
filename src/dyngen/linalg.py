"""3-vectors and 3×3 matrices as tuples whose entries are floats or graph expressions.

Constant entries stay Python floats until they meet an expression, so zero and unit entries
of DH rotations fold away before any node is built (a rotation by ±π/2 is a permutation).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from .expr import Operand

if TYPE_CHECKING:
    import numpy as np

Vec3 = tuple[Operand, Operand, Operand]
Mat3 = tuple[Vec3, Vec3, Vec3]

IDENTITY: Mat3 = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
ZERO3: Vec3 = (0.0, 0.0, 0.0)
Z_AXIS: Vec3 = (0.0, 0.0, 1.0)


def _mul(a: Operand, b: Operand) -> Operand:
    if (isinstance(a, float | int) and a == 0) or (isinstance(b, float | int) and b == 0):
        return 0.0
    return a * b


def _add(a: Operand, b: Operand) -> Operand:
    if isinstance(a, float | int) and a == 0:
        return b
    if isinstance(b, float | int) and b == 0:
        return a
    return a + b


def _sub(a: Operand, b: Operand) -> Operand:
    if isinstance(b, float | int) and b == 0:
        return a
    if a is b:  # the same expression: an exact zero that folds away before any node is built
        return 0.0
    return a - b


def dot(u: Sequence[Operand], v: Sequence[Operand]) -> Operand:
    total: Operand = 0.0
    for a, b in zip(u, v, strict=True):
        total = _add(total, _mul(a, b))
    return total


def vadd(u: Vec3, v: Vec3) -> Vec3:
    return (_add(u[0], v[0]), _add(u[1], v[1]), _add(u[2], v[2]))


def vsub(u: Vec3, v: Vec3) -> Vec3:
    return (_sub(u[0], v[0]), _sub(u[1], v[1]), _sub(u[2], v[2]))


def scale(s: Operand, v: Vec3) -> Vec3:
    return (_mul(s, v[0]), _mul(s, v[1]), _mul(s, v[2]))


def cross(u: Vec3, v: Vec3) -> Vec3:
    """u × v."""
    return (
        _sub(_mul(u[1], v[2]), _mul(u[2], v[1])),
        _sub(_mul(u[2], v[0]), _mul(u[0], v[2])),
        _sub(_mul(u[0], v[1]), _mul(u[1], v[0])),
    )


def matvec(m: Mat3, v: Vec3) -> Vec3:
    """M v."""
    return (dot(m[0], v), dot(m[1], v), dot(m[2], v))


def transpose(m: Mat3) -> Mat3:
    return ((m[0][0], m[1][0], m[2][0]), (m[0][1], m[1][1], m[2][1]), (m[0][2], m[1][2], m[2][2]))


def tmatvec(m: Mat3, v: Vec3) -> Vec3:
    """Mᵀ v."""
    return matvec(transpose(m), v)


def matmul(a: Mat3, b: Mat3) -> Mat3:
    bt = transpose(b)
    return tuple(tuple(dot(row, col) for col in bt) for row in a)  # type: ignore[return-value]


def madd(a: Mat3, b: Mat3) -> Mat3:
    return tuple(vadd(ra, rb) for ra, rb in zip(a, b, strict=True))  # type: ignore[return-value]


def msub(a: Mat3, b: Mat3) -> Mat3:
    return tuple(vsub(ra, rb) for ra, rb in zip(a, b, strict=True))  # type: ignore[return-value]


def mscale(s: Operand, a: Mat3) -> Mat3:
    return tuple(scale(s, row) for row in a)  # type: ignore[return-value]


def skew(v: Vec3) -> Mat3:
    """S(v), with S(v) u = v × u."""
    return ((0.0, -v[2], v[1]), (v[2], 0.0, -v[0]), (-v[1], v[0], 0.0))


def congruence(r: Mat3, inertia: Mat3) -> Mat3:
    """R I Rᵀ: an inertia tensor re-expressed in the frame R maps into (symmetric result)."""
    ri = matmul(r, inertia)
    rows: list[list[Operand]] = [[0.0] * 3 for _ in range(3)]
    for i in range(3):
        for j in range(i, 3):
            rows[i][j] = rows[j][i] = dot(ri[i], r[j])
    return tuple(tuple(row) for row in rows)  # type: ignore[return-value]


# --------------------------------------------------------------------------------------------
# numeric checks of inertia tensors (floats, not graph expressions)

PRINCIPAL_TOLERANCE = 1e-9  # relative to the largest |principal moment|: what round-off may leave


def principal_moments(m: Sequence[Sequence[float]] | np.ndarray) -> tuple[float, float, float]:
    """Eigenvalues of a symmetric 3×3 matrix, ascending (``numpy.linalg.eigvalsh``).

    LAPACK's symmetric eigensolver is backward stable: each eigenvalue is exact to about
    1e-16 of the largest in magnitude, also when two coincide (the closed form of Smith
    1961 lost ~1e-9 there: diag(0, 0.35, 0) with a 1e-15 product came out −1.4e-9).
    One routine for the loader's checks and identification's, so both agree.
    """
    import numpy as np

    values = np.linalg.eigvalsh(np.asarray(m, dtype=float))
    return (float(values[0]), float(values[1]), float(values[2]))


def inertia_defects(m: Sequence[Sequence[float]] | np.ndarray) -> tuple[float | None, bool]:
    """What keeps an inertia tensor I about the centre of mass from being a body's.

    Returns (the negative principal moment λ₁ < −tol, or None; whether the triangle
    inequality λ₃ ≤ λ₁ + λ₂ + tol fails), tol = :data:`PRINCIPAL_TOLERANCE` · max |λ|.
    """
    a, b, c = principal_moments(m)
    tol = PRINCIPAL_TOLERANCE * (max(abs(a), abs(b), abs(c)) or 1.0)
    negative = a if a < -tol else None
    return negative, negative is None and c > a + b + tol
