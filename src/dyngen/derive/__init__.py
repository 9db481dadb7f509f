"""Stage 3, derive: the equations of motion B(q) q̈ + C(q, q̇) q̇ + G(q) + τ_f(q̇) = τ.

Two routes give the same quantities and are checked against each other in the tests:

* :mod:`.lagrange` — the textbook route: B from the links' geometric Jacobians, C from the
  Christoffel symbols of B, G = ∂U/∂q;
* :mod:`.recursive` — Newton–Euler for τ, G and C q̇, composite rigid bodies for B, and the
  Christoffel C either by Echeandia & Wensing's O(n²) algorithm or as ½ ∂(C q̇)/∂q̇,
  whichever needs fewer operations; it works on grouped inertial parameters
  (:mod:`.grouping`), which give the same dynamics with fewer non-zero numbers.

Motors add k_r² I_m to B_ii; friction τ_f, the energies and the forward dynamics are
assembled from these by :mod:`.common`, the same way for both routes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from ..expr import Expr, ExprGraph
from ..kinematics import Symbols
from ..model import Robot

Matrix = tuple[tuple[Expr, ...], ...]
Vector = tuple[Expr, ...]


class Method(str, Enum):
    RECURSIVE = "recursive"
    LAGRANGE = "lagrange"


@dataclass(frozen=True)
class Dynamics:
    """The derived model: every quantity an expression in ``symbols``."""

    robot: Robot
    symbols: Symbols
    mass_matrix: Matrix  # B(q), symmetric positive definite, motors included
    coriolis_matrix: Matrix  # C(q, q̇) from the Christoffel symbols: Ḃ − 2C skew-symmetric
    coriolis_vector: Vector  # C(q, q̇) q̇
    gravity: Vector  # G(q) = ∂U/∂q
    friction: Vector  # τ_f(q̇)
    inverse_dynamics: Vector  # τ = B q̈ + C q̇ + G + τ_f
    bias_torques: Vector  # h = τ at q̈ = 0: C q̇ + G + τ_f
    forward_dynamics: Vector | None  # q̈ = B⁻¹ (τ − C q̇ − G − τ_f); None when B is singular
    kinetic_energy: Expr  # T = ½ q̇ᵀ B q̇
    potential_energy: Expr  # U = −Σ m_i gᵀ p_ci
    method: Method
    regressor: Matrix | None = None  # Y(q, q̇, q̈) with τ = Y π (recursive route only)
    # quantities derived from these on demand (frames, derivatives), computed once
    memo: dict[str, object] = field(default_factory=dict, compare=False, repr=False)

    @property
    def graph(self) -> ExprGraph:
        return self.symbols.graph


def derive(robot: Robot, method: Method | str = Method.RECURSIVE) -> Dynamics:
    """Derive the model of ``robot`` by the chosen route."""
    from . import lagrange, recursive

    method = Method(method)
    symbols = Symbols.create(ExprGraph(), robot)
    module = recursive if method is Method.RECURSIVE else lagrange
    return module.derive(robot, symbols)
