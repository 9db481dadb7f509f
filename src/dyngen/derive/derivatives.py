"""Derivatives of the dynamics, for trajectory optimisation, MPC and DDP.

Inverse dynamics: ∂τ/∂q and ∂τ/∂q̇ by one of two routes, whichever needs fewer operations
for the robot at hand (the same route then serves the forward dynamics):

* analytic (:mod:`.rnea_derivatives`): Carpentier & Mansard's O(n²) recursion, one forward
  and one backward pass over the tree sharing the composite inertias, in the joint frames;
  the links' matrices D reduced to the coordinates as Gᵀ D G (trees and mimic joints);
* forward mode: ∂τ/∂q by forward-mode differentiation of the Newton–Euler graph, one tangent
  per coordinate, and ∂τ/∂q̇ from the Christoffel matrix: C q̇ = Σ_jk Γ_ijk q̇_j q̇_k with
  Γ_ijk = Γ_ikj, so ∂(C q̇)_i/∂q̇_j = 2 Σ_k Γ_ijk q̇_k = 2 C_ij and ∂τ/∂q̇ = 2 C + ∂τ_f/∂q̇.
  It wins where the model folds to very few numbers (the UR5's point masses).

∂τ/∂q̈ = B is generated already. Forward dynamics q̈ = FD(q, q̇, τ) satisfies
τ = ID(q, q̇, FD(q, q̇, τ)), so (Carpentier & Mansard 2018)

    ∂q̈/∂q = −B⁻¹ ∂ID/∂q |_{q̈ = FD},   ∂q̈/∂q̇ = −B⁻¹ ∂ID/∂q̇ |_{q̈ = FD},   ∂q̈/∂τ = B⁻¹,

the partials of ID taken with q̈ held fixed and evaluated at q̈ = FD(q, q̇, τ) (the analytic
recursion is built with FD's expressions as q̈; ∂τ/∂q̇ does not depend on q̈), and B⁻¹
applied through the same unrolled Lᵀ D L factorisation as the forward dynamics, never a
symbolic inverse. Friction is included: F_v differentiates as usual; the Coulomb term's
derivative is 0 (sign(q̇) is piecewise constant; at q̇ = 0 it is defined as 0). Runtime
parameters are symbols like any other and pass through both routes.
"""

from __future__ import annotations

from collections.abc import Sequence

from ..expr import Expr, ExprGraph, ancestors, derivative, operation_count, substitute
from ..kinematics import Symbols, joint_chain, joint_motion
from . import Dynamics
from .common import Reduction, SingularMassMatrix, factorise, solve_factorised
from .grouping import grouped_bodies, leaves_on_axis
from .rnea_derivatives import rnea_derivatives

Matrix = tuple[tuple[Expr, ...], ...]


def _jacobian(outputs: Sequence[Expr], wrt: Sequence[Expr], graph: ExprGraph) -> Matrix:
    """∂outputs/∂wrt as an N × len(wrt) matrix, one forward-mode pass per column."""
    lifted = [graph.lift(x) for x in outputs]
    order = ancestors(lifted)
    columns = [derivative(lifted, {w: 1.0}, order) for w in wrt]
    return tuple(tuple(columns[c][r] for c in range(len(wrt))) for r in range(len(outputs)))


def analytic_derivatives(
    dynamics: Dynamics, qdd: Sequence[Expr] | None = None
) -> tuple[Matrix, Matrix]:
    """(∂τ/∂q, ∂τ/∂q̇) by the recursion of :mod:`.rnea_derivatives` at q̈ = ``qdd`` (the
    coordinates' accelerations, by default the symbols q̈), reduced to the coordinates
    (Gᵀ D G), with ∂τ_f/∂q̇ added on the diagonal."""
    robot, sym, graph = dynamics.robot, dynamics.symbols, dynamics.graph
    gravity = sym.vector(robot.gravity)
    bodies = grouped_bodies(leaves_on_axis(joint_chain(robot, sym)), gravity)  # as recursive's τ
    q = sym.link_q
    motions = [joint_motion(graph, b, qi) for b, qi in zip(bodies, q, strict=True)]
    link_qdd = sym.link_qdd if qdd is None else _per_link(sym, qdd)
    d_dq, d_dqd = rnea_derivatives(graph, bodies, motions, sym.link_qd, link_qdd, gravity, q)
    reduce = Reduction(sym)
    d_friction = _jacobian(dynamics.friction, sym.qd, graph)
    return reduce.matrix(d_dq), _plus(graph, reduce.matrix(d_dqd), d_friction)


def _per_link(sym: Symbols, values: Sequence[Expr]) -> tuple[Expr, ...]:
    """Each link's joint acceleration from the coordinates': multiplier · q̈_k (mimic)."""
    g = sym.graph
    return tuple(values[k] if m == 1.0 else g.mul(m, values[k]) for k, m, _ in sym.coordinates)


def forward_mode_derivatives(
    dynamics: Dynamics, qdd: Sequence[Expr] | None = None
) -> tuple[Matrix, Matrix]:
    """(∂τ/∂q, ∂τ/∂q̇): forward mode on τ's graph, and 2 C + ∂τ_f/∂q̇ (module docstring),
    at q̈ = ``qdd`` (by default the symbols q̈; otherwise substituted into ∂τ/∂q)."""
    sym = dynamics.symbols
    graph = dynamics.graph
    d_dq = _jacobian(dynamics.inverse_dynamics, sym.q, graph)
    if qdd is not None:
        n = len(sym.q)
        flat = substitute([x for row in d_dq for x in row], dict(zip(sym.qdd, qdd, strict=True)))
        d_dq = tuple(tuple(flat[r * n : (r + 1) * n]) for r in range(n))
    d_friction = _jacobian(dynamics.friction, sym.qd, graph)
    twice_c = tuple(tuple(graph.mul(2.0, c) for c in row) for row in dynamics.coriolis_matrix)
    return d_dq, _plus(graph, twice_c, d_friction)


def _plus(graph: ExprGraph, a: Matrix, b: Matrix) -> Matrix:
    return tuple(
        tuple(graph.add(x, y) for x, y in zip(ra, rb, strict=True))
        for ra, rb in zip(a, b, strict=True)
    )


def _operations(pair: tuple[Matrix, Matrix]) -> int:
    return sum(operation_count(x for m in pair for row in m for x in row).values())


_ROUTE = "derivatives: analytic route"  # Dynamics.memo key: the route chosen for this model


def inverse_dynamics_derivatives(dynamics: Dynamics) -> tuple[Matrix, Matrix]:
    """(∂τ/∂q, ∂τ/∂q̇), each N × N, row i the derivatives of τ_i, by the route with fewer
    operations (the analytic one on a tie), remembered for :func:`forward_dynamics_derivatives`."""
    analytic = analytic_derivatives(dynamics)
    forward = forward_mode_derivatives(dynamics)
    use_analytic = _operations(analytic) <= _operations(forward)
    dynamics.memo[_ROUTE] = use_analytic
    return analytic if use_analytic else forward


def mass_matrix_inverse(dynamics: Dynamics) -> Matrix | None:
    """B⁻¹ (the full symmetric matrix) from the factorisation; None when B is singular."""
    graph = dynamics.graph
    n = len(dynamics.symbols.q)
    try:
        factors = factorise(graph, dynamics.mass_matrix)
    except SingularMassMatrix:
        return None
    columns = []
    for k in range(n):
        unit = [graph.lift(1.0 if i == k else 0.0) for i in range(n)]
        columns.append(solve_factorised(graph, factors, unit))
    # symmetric: the upper triangle from the columns, mirrored (one value per pair)
    return tuple(tuple(columns[max(r, c)][min(r, c)] for c in range(n)) for r in range(n))


def forward_dynamics_derivatives(dynamics: Dynamics) -> tuple[Matrix, Matrix] | None:
    """(∂q̈/∂q, ∂q̈/∂q̇), each N × N; None when B is singular."""
    if dynamics.forward_dynamics is None:
        return None
    graph = dynamics.graph
    sym = dynamics.symbols
    n = len(sym.q)
    if _ROUTE not in dynamics.memo:
        inverse_dynamics_derivatives(dynamics)
    route = analytic_derivatives if dynamics.memo[_ROUTE] else forward_mode_derivatives
    d_dq, d_dqd = route(dynamics, dynamics.forward_dynamics)
    values = [x for row in d_dq for x in row] + [x for row in d_dqd for x in row]
    factors = factorise(graph, dynamics.mass_matrix)
    out = []
    for part in (values[: n * n], values[n * n :]):
        columns = []
        for c in range(n):
            rhs = [graph.neg(part[r * n + c]) for r in range(n)]
            columns.append(solve_factorised(graph, factors, rhs))
        out.append(tuple(tuple(columns[c][r] for c in range(n)) for r in range(n)))
    return out[0], out[1]
