"""Derivatives of the dynamics, for trajectory optimisation, MPC and DDP.

Inverse dynamics τ(q, q̇, q̈) is differentiated in q in forward mode on the expression graph,
one tangent per coordinate; in q̇ it is 2 C + ∂τ_f/∂q̇ (below); ∂τ/∂q̈ = B is generated
already. Forward dynamics q̈ = FD(q, q̇, τ)
satisfies τ = ID(q, q̇, FD(q, q̇, τ)), so (Carpentier & Mansard 2018)

    ∂q̈/∂q = −B⁻¹ ∂ID/∂q |_{q̈ = FD},   ∂q̈/∂q̇ = −B⁻¹ ∂ID/∂q̇ |_{q̈ = FD},   ∂q̈/∂τ = B⁻¹,

the partials of ID taken with q̈ held fixed and then evaluated at q̈ = FD(q, q̇, τ), and B⁻¹
applied through the same unrolled Lᵀ D L factorisation as the forward dynamics, never a
symbolic inverse. Friction is included: F_v differentiates as usual; the Coulomb term's
derivative is 0 (sign(q̇) is piecewise constant; at q̇ = 0 it is defined as 0).
"""

from __future__ import annotations

from collections.abc import Sequence

from ..expr import Expr, ExprGraph, ancestors, derivative, substitute
from . import Dynamics
from ..kinematics import joint_chain, joint_motion
from .common import Reduction, SingularMassMatrix, factorise, solve_factorised
from .grouping import grouped_bodies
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
    """(∂τ/∂q, ∂τ/∂q̇) by the recursion of :mod:`.rnea_derivatives`, at q̈ = ``qdd`` (the
    coordinates' accelerations; default the symbols q̈), friction's ∂τ_f/∂q̇ on the diagonal."""
    robot, sym, graph = dynamics.robot, dynamics.symbols, dynamics.graph
    gravity = sym.vector(robot.gravity)
    bodies = grouped_bodies(joint_chain(robot, sym), gravity)
    q = sym.link_q
    motions = [joint_motion(graph, b, qi) for b, qi in zip(bodies, q, strict=True)]
    link_qdd = sym.link_qdd if qdd is None else _per_link(sym, qdd)
    d_dq, d_dqd = rnea_derivatives(graph, bodies, motions, sym.link_qd, link_qdd, gravity, q)
    reduce = Reduction(sym)
    d_friction = _jacobian(dynamics.friction, sym.qd, graph)
    d_dqd = tuple(
        tuple(graph.add(c, f) for c, f in zip(c_row, f_row, strict=True))
        for c_row, f_row in zip(reduce.matrix(d_dqd), d_friction, strict=True)
    )
    return reduce.matrix(d_dq), d_dqd


def _per_link(sym, values: Sequence[Expr]) -> tuple[Expr, ...]:
    g = sym.graph
    return tuple(
        values[k] if m == 1.0 else g.mul(m, values[k]) for k, m, _ in sym.coordinates
    )


def inverse_dynamics_derivatives(dynamics: Dynamics) -> tuple[Matrix, Matrix]:
    return analytic_derivatives(dynamics)


def forward_mode_derivatives(dynamics: Dynamics) -> tuple[Matrix, Matrix]:
    """(∂τ/∂q, ∂τ/∂q̇), each N × N, row i the derivatives of τ_i.

    ∂τ/∂q by forward mode. ∂τ/∂q̇ from the Christoffel matrix: C q̇ = Σ_jk Γ_ijk q̇_j q̇_k
    with Γ_ijk = Γ_ikj, so ∂(C q̇)_i/∂q̇_j = 2 Σ_k Γ_ijk q̇_k = 2 C_ij, and
    ∂τ/∂q̇ = 2 C(q, q̇) + ∂τ_f/∂q̇ — the recursive C costs about half a forward-mode pass
    per coordinate.
    """
    sym = dynamics.symbols
    graph = dynamics.graph
    d_dq = _jacobian(dynamics.inverse_dynamics, sym.q, dynamics.symbols.graph)
    d_friction = _jacobian(dynamics.friction, sym.qd, graph)
    d_dqd = tuple(
        tuple(graph.add(graph.mul(2.0, c), f) for c, f in zip(c_row, f_row, strict=True))
        for c_row, f_row in zip(dynamics.coriolis_matrix, d_friction, strict=True)
    )
    return d_dq, d_dqd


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
    d_dq, d_dqd = inverse_dynamics_derivatives(dynamics)
    at_fd = dict(zip(sym.qdd, dynamics.forward_dynamics, strict=True))
    flat = [x for row in d_dq for x in row] + [x for row in d_dqd for x in row]
    values = substitute(flat, at_fd)
    factors = factorise(graph, dynamics.mass_matrix)
    out = []
    for part in (values[: n * n], values[n * n :]):
        columns = []
        for c in range(n):
            rhs = [graph.neg(part[r * n + c]) for r in range(n)]
            columns.append(solve_factorised(graph, factors, rhs))
        out.append(tuple(tuple(columns[c][r] for c in range(n)) for r in range(n)))
    return out[0], out[1]
