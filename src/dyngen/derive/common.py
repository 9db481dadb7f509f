"""Pieces both derivation routes assemble the same way: friction, energies, forward dynamics,
and the map from the links' joints to the coordinates."""

from __future__ import annotations

from collections.abc import Sequence

from ..expr import Expr, ExprGraph
from ..kinematics import Symbols
from ..model import Robot


def friction_torques(robot: Robot, sym: Symbols, nested: bool = False) -> tuple[Expr, ...]:
    """τ_f,i = F_v q̇ + F_c⁺ [q̇ > 0] − F_c⁻ [q̇ < 0], written with s = sign(q̇) as

    τ_f,i = F_v q̇ + ½(F_c⁺ + F_c⁻) s + ½(F_c⁺ − F_c⁻) s²   (zero at q̇ = 0),

    or, ``nested``, as F_v q̇ + s (½(F_c⁺ + F_c⁻) + ½(F_c⁺ − F_c⁻) s): one operation fewer
    per joint with asymmetric Coulomb friction, and nodes of its own, so that each form keeps
    its own place in the graph's build order (the C scheduler's first candidate order).
    """
    g = sym.graph
    out = []
    links = [robot.links[i] for i in robot.coordinate_links]
    for link, qd in zip(links, sym.qd, strict=True):
        if link.friction is None:
            out.append(g.zero)
            continue
        f = link.friction
        fv, fp, fn = (
            sym.value(f.viscous),
            sym.value(f.coulomb_positive),
            sym.value(f.coulomb_negative),
        )
        s = g.sign(qd)
        mean, half_difference = 0.5 * (fp + fn), 0.5 * (fp - fn)
        if nested:
            out.append(g.mul(fv, qd) + g.mul(s, g.add(mean, g.mul(half_difference, s))))
        else:
            out.append(g.mul(fv, qd) + g.mul(mean, s) + g.mul(half_difference, g.mul(s, s)))
    return tuple(out)


class Reduction:
    """From the links' joints to the coordinates: q_link = G q + o, G constant (mimic joints).

    Link i's joint follows coordinate k_i with multiplier g_i, so the reduced generalised
    forces are τ_k = Σ_{i: k_i = k} g_i τ_i (= Gᵀ τ), the reduced mass matrix Gᵀ B G and
    likewise C (Christoffel symbols transform as a tensor under a constant linear map, so
    Ḃ_r − 2C_r = Gᵀ(Ḃ − 2C)G stays skew). Without mimic joints G is the identity and the
    values pass through untouched.
    """

    def __init__(self, sym: Symbols):
        self.graph = sym.graph
        self.map = sym.coordinates
        self.dof = len(sym.q)
        self.identity = (
            all(k == i and g == 1.0 for i, (k, g, _) in enumerate(self.map))
            and len(self.map) == self.dof
        )

    def vector(self, v: Sequence[Expr]) -> tuple[Expr, ...]:
        if self.identity:
            return tuple(v)
        terms: list[list[Expr]] = [[] for _ in range(self.dof)]
        for (k, g, _), x in zip(self.map, v, strict=True):
            terms[k].append(self.graph.mul(g, x))
        return tuple(self.graph.sum(t) for t in terms)

    def matrix(self, m: Sequence[Sequence[Expr]]) -> tuple[tuple[Expr, ...], ...]:
        if self.identity:
            return tuple(tuple(row) for row in m)
        rows = [self.vector(row) for row in m]  # M G by rows … then Gᵀ (M G) by columns
        columns = [self.vector([row[c] for row in rows]) for c in range(self.dof)]
        return tuple(tuple(columns[c][r] for c in range(self.dof)) for r in range(self.dof))


def kinetic_energy(graph: ExprGraph, b: Sequence[Sequence[Expr]], qd: Sequence[Expr]) -> Expr:
    """T = ½ q̇ᵀ B q̇ = Σ_i ½ B_ii q̇_i² + Σ_{i<j} B_ij q̇_i q̇_j (B symmetric)."""
    n = len(qd)
    terms = []
    for i in range(n):
        row = graph.mul(0.5, graph.mul(b[i][i], qd[i]))
        for j in range(i + 1, n):
            row = graph.add(row, graph.mul(b[i][j], qd[j]))
        terms.append(graph.mul(row, qd[i]))
    return graph.sum(terms)


class SingularMassMatrix(ArithmeticError):
    """B(q) has a structurally zero pivot: joint ``joint`` (0-based) moves nothing with inertia."""

    def __init__(self, joint: int):
        super().__init__(f"B(q) is singular: joint {joint + 1} has no inertia")
        self.joint = joint


def forward_dynamics(
    graph: ExprGraph, b: Sequence[Sequence[Expr]], rhs: Sequence[Expr]
) -> tuple[Expr, ...] | None:
    """q̈ = B⁻¹ rhs, or None when B is structurally singular (no forward dynamics exist)."""
    try:
        return solve_spd(graph, b, rhs)
    except SingularMassMatrix:
        return None


def solve_spd(
    graph: ExprGraph, b: Sequence[Sequence[Expr]], rhs: Sequence[Expr]
) -> tuple[Expr, ...]:
    """x = B⁻¹ rhs by the square-root-free factorisation B = Lᵀ D L (see :func:`factorise`)."""
    return solve_factorised(graph, factorise(graph, b), rhs)


Factors = tuple[list[list[Expr]], list[Expr]]  # (L below the diagonal, 1/D)


def factorise(graph: ExprGraph, b: Sequence[Sequence[Expr]]) -> Factors:
    """B = Lᵀ D L (L unit lower triangular), unrolled; returns L and the pivots' reciprocals.

    Featherstone's LTDL: eliminating from the last coordinate to the first, with H = B,
    D_k = H_kk,  L_ki = H_ki / D_k,  H_ij −= L_ki H_kj  (j ≤ i < k).
    Coordinates are numbered parents first, so in a tree H_ki is a structural zero unless i
    is an ancestor of k: the products fold away and no fill-in appears outside each joint's
    ancestors (branch-induced sparsity), and a two-arm tree costs two arms. One division per
    joint; a structurally zero pivot means B is singular (:class:`SingularMassMatrix`).
    """
    n = len(b)
    h = [[b[i][j] for j in range(i + 1)] for i in range(n)]  # lower triangle, H_ij for j ≤ i
    low: list[list[Expr]] = [[graph.zero] * n for _ in range(n)]
    inv_diag: list[Expr] = [graph.zero] * n
    for k in reversed(range(n)):
        d = graph.lift(h[k][k])
        if d.is_const(0.0):
            raise SingularMassMatrix(k)
        inv_diag[k] = graph.div(1.0, d)
        for i in reversed(range(k)):
            hki = graph.lift(h[k][i])
            if hki.is_const(0.0):
                continue
            a = graph.mul(hki, inv_diag[k])
            for j in range(i + 1):
                h[i][j] = graph.sub(h[i][j], graph.mul(a, h[k][j]))
            low[k][i] = a
    return low, inv_diag


def solve_factorised(graph: ExprGraph, factors: Factors, rhs: Sequence[Expr]) -> tuple[Expr, ...]:
    """x with Lᵀ D L x = rhs: Lᵀ y = rhs from the last row up, z = D⁻¹ y, L x = z from the
    first row down (structural zeros of L and of rhs fold away)."""
    low, inv_diag = factors
    n = len(rhs)
    y: list[Expr] = [graph.zero] * n
    for i in reversed(range(n)):
        y[i] = graph.sub(rhs[i], graph.sum(graph.mul(low[k][i], y[k]) for k in range(i + 1, n)))
    z = [graph.mul(y[i], inv_diag[i]) for i in range(n)]
    x: list[Expr] = []
    for i in range(n):
        x.append(graph.sub(z[i], graph.sum(graph.mul(low[i][j], x[j]) for j in range(i))))
    return tuple(x)
