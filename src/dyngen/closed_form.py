"""Closed-form equations of motion of small robots, simplified (printed by :mod:`dyngen.emit.equations`).

The C and NumPy targets never expand anything: they print dyngen's expression DAG. For a
robot of a few joints the printed *tree* is small enough to be worth reading, and that is
what this module produces: B, C, G, T and U as the lecture writes them by hand, with
trigonometric identities applied (cos q₁ cos q₂ − sin q₁ sin q₂ = cos(q₁ + q₂), …) and the
robot file's runtime parameters kept as symbols, to check a model against a textbook.

Pipeline: the Lagrangian model of :func:`dyngen.derive.derive` → SymPy, node by node in
the DAG's topological order (shared nodes converted once) → per element (matrices are never
simplified as a whole; only B_ij with j ≥ i is computed, B being symmetric): expand; apply
the trigonometric identities completely by linearising the products of sines and cosines
of the joint angles into Σ a_k cos(k·q) + b_k sin(k·q) (the canonical form of a
trigonometric polynomial: sin² + cos² = 1 and the angle-sum formulas, nothing left to
chance); group the terms by their joint-dependent factor and factor each group's
coefficient (m₂ (a₂ − 0.4), not 0.2 m₂ (5 a₂ − 2)). C is simplified per Christoffel
coefficient of q̇_k, T per velocity monomial q̇_i q̇_j.

Unlike ``sympy.trigsimp``, which searches (tens of seconds for a 3-DOF arm:
bench/results/design.md), the linearisation is a single pass, linear in the number of terms, and always finishes: its
result is exact and independent of the machine, so no time limit is needed (the size
limit is the number of joints). Squares come out as double angles: s₂² is written
½ − ½ cos 2q₂, and c₂ s₂₃ as ½ (sin(2q₂ + q₃) + s₃).

Numbers: a constant of the DAG that is within a few ulps of a short fraction p/r
(r ≤ 10⁶: 0.5, 9.81 = 981/100, 0.41666666666666667 = 5/12, 0.32000000000000006 = 8/25)
becomes that exact rational, so that cancellations are exact and ``simplify(a − b) == 0``
works; any other constant (sin 0.3, say) stays a SymPy ``Float``. A floating coefficient
that, after the terms are combined, is that close to such a fraction, or within 64 ulps
of one with r ≤ 1000 (cos² 0.3 + sin² 0.3 = 0.9999999999999999), is snapped to it; terms
whose floating coefficient is below 1e-12 (of the element's largest coefficient, and at
least absolutely) are dropped as round-off. In the documents, fractions with a short
terminating decimal expansion are printed as decimals (9.81, not 981/100); the others
stay fractions (398/75), so the printed equations are exact too.

SymPy is a core dependency, imported only here (never by the derivation).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING, Any

from .model import Parameter, Robot

if TYPE_CHECKING:
    from .derive import Dynamics

MAX_DOF = 3  #: default size limit of :func:`closed_form`
MAX_DENOMINATOR, RATIONAL_ULPS = 10**6, 8  #: DAG constants this close to p/r become exact
SNAP_DENOMINATOR, SNAP_ULPS = 1000, 64  #: and combined floating coefficients also this close
MAX_FACTOR_TERMS = 60  #: coefficients with more terms are not factored (only collected)
RESIDUE = 1e-12  #: floating coefficients below this (relative, and absolute) are round-off

_MISSING_SYMPY = (
    "closed-form output needs sympy, one of dyngen's dependencies, which is not installed "
    "here: pip install 'sympy>=1.12,<1.15' (or reinstall dyngen with pip install .)"
)

SymPyExpr = Any  # sympy.Expr; SymPy is imported lazily


@dataclass(frozen=True)
class ClosedForm:
    """The simplified model as SymPy expressions (plain data; :mod:`dyngen.emit.equations` prints it).

    Joints are numbered from 1 as in textbooks: ``q[0]`` is the SymPy symbol q₁ (dyngen's
    ``q0``), ``qd[0]`` is q̇₁. ``parameters`` maps each runtime parameter of the robot file
    to its symbol, in declaration order. ``mass_matrix[i][j]`` and ``[j][i]`` are the same
    object. ``kinetic_terms`` is T split as Σ coefficient · monomial over the velocity
    monomials q̇_i q̇_j (i ≤ j), in that order; ``friction`` is None without friction.
    """

    robot_name: str
    dof: int
    q: tuple[SymPyExpr, ...]
    qd: tuple[SymPyExpr, ...]
    parameters: tuple[tuple[str, SymPyExpr], ...]
    mass_matrix: tuple[tuple[SymPyExpr, ...], ...]
    coriolis_matrix: tuple[tuple[SymPyExpr, ...], ...]
    gravity: tuple[SymPyExpr, ...]
    friction: tuple[SymPyExpr, ...] | None
    kinetic_energy: SymPyExpr
    kinetic_terms: tuple[tuple[SymPyExpr, SymPyExpr], ...]
    potential_energy: SymPyExpr

    def symbol(self, name: str) -> SymPyExpr:
        """The symbol of the runtime parameter ``name``."""
        return dict(self.parameters)[name]

    def substitutions(
        self, q: Sequence[float], qd: Sequence[float] | None = None, params: dict | None = None
    ) -> dict:
        """A ``subs`` mapping binding q (and q̇, parameters by name; defaults otherwise)."""
        values = {s: float(v) for s, v in zip(self.q, q, strict=True)}
        if qd is not None:
            values.update({s: float(v) for s, v in zip(self.qd, qd, strict=True)})
        for name, s in self.parameters:
            if params and name in params:
                values[s] = float(params[name])
        return values


# -- building -----------------------------------------------------------------------------
def _sympy():
    try:
        import sympy
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(_MISSING_SYMPY) from exc
    return sympy


def closed_form(robot: Robot, model: Dynamics | None = None, max_dof: int = MAX_DOF) -> ClosedForm:
    """The simplified closed-form model of ``robot``; ValueError above ``max_dof`` joints.

    ``model`` is the robot's Lagrangian derivation, when the caller has one already (the
    pipeline does); without it, it is derived here.
    """
    if robot.dof > max_dof:
        raise ValueError(
            f"closed-form equations are generated for robots of up to {max_dof} joints "
            f"(this one has {robot.dof}); use --target c or numpy"
        )
    sp = _sympy()
    from .derive import Method, derive

    if model is None:
        model = derive(robot, Method.LAGRANGE)
    elif model.method is not Method.LAGRANGE:
        raise ValueError(
            f"the closed form is simplified from the Lagrangian model, not a {model.method.value} one"
        )
    n = robot.dof
    q = tuple(sp.Symbol(f"q_{{{i + 1}}}", real=True) for i in range(n))
    qd = tuple(sp.Symbol(rf"\dot{{q}}_{{{i + 1}}}", real=True) for i in range(n))
    params = tuple((p.name, sp.Symbol(p.name, real=True)) for p in robot.parameters)

    upper = [(i, j) for i in range(n) for j in range(i, n)]
    outputs = [model.mass_matrix[i][j] for i, j in upper]
    outputs += [e for row in model.coriolis_matrix for e in row]
    outputs += list(model.gravity) + list(model.friction)
    outputs += [model.kinetic_energy, model.potential_energy]
    names: dict[str, Any] = {}
    for i, s in enumerate(model.symbols.q):
        names[s.value] = q[i]
    for i, s in enumerate(model.symbols.qd):
        names[s.value] = qd[i]
    for (_, symbol), s in zip(params, model.symbols.params, strict=True):
        names[s.value] = symbol
    converted = iter(_to_sympy(sp, outputs, names))

    by_name = dict(params)
    masses = [by_name[lk.mass.name] for lk in robot.links if isinstance(lk.mass, Parameter)]
    preferred = list(dict.fromkeys([*masses, *(s for _, s in params), *qd]))
    simplify = _Simplifier(sp, q, qd, preferred)
    b_upper = {ij: simplify.element(next(converted)) for ij in upper}
    mass = tuple(tuple(b_upper[min(i, j), max(i, j)] for j in range(n)) for i in range(n))
    coriolis = tuple(tuple(simplify.linear(next(converted)) for _ in range(n)) for _ in range(n))
    gravity = tuple(simplify.element(next(converted)) for _ in range(n))
    friction = tuple(simplify.element(next(converted)) for _ in range(n))
    kinetic_terms = simplify.monomials(next(converted))
    potential = simplify.element(next(converted))
    kinetic = sp.Add(*(c * m for m, c in kinetic_terms))
    return ClosedForm(
        robot_name=robot.name,
        dof=n,
        q=q,
        qd=qd,
        parameters=params,
        mass_matrix=mass,
        coriolis_matrix=coriolis,
        gravity=gravity,
        friction=friction if robot.has_friction else None,
        kinetic_energy=kinetic,
        kinetic_terms=kinetic_terms,
        potential_energy=potential,
    )


def _number(sp, x: float, denominator: int = MAX_DENOMINATOR, ulps: int = RATIONAL_ULPS):
    """An exact Integer/Rational when x is (to a few ulps) a short fraction, else a Float."""
    if x == 0.0:
        return sp.Integer(0)
    f = Fraction(x).limit_denominator(denominator)
    if abs(float(f) - x) <= ulps * math.ulp(x):
        return sp.Rational(f.numerator, f.denominator)
    return sp.Float(x)


def _to_sympy(sp, outputs, names: dict) -> list:
    """Each DAG output as a SymPy expression, converting every shared node once."""
    from .expr import ADD, CONST, COS, DIV, MUL, NEG, SIGN, SIN, SUB, SYM, ancestors

    unary = {NEG: lambda a: -a, SIN: sp.sin, COS: sp.cos, SIGN: sp.sign}
    binary = {
        ADD: lambda a, b: a + b,
        SUB: lambda a, b: a - b,
        MUL: lambda a, b: sp.expand(a * b),  # expanded once per shared node
        DIV: lambda a, b: a / b,
    }
    done: dict[int, Any] = {}
    for node in ancestors(outputs):
        if node.op == CONST:
            value = _number(sp, node.value)
        elif node.op == SYM:
            value = names[node.value]
        elif node.op in unary:
            value = unary[node.op](done[node.args[0].index])
        else:
            a, b = node.args
            value = binary[node.op](done[a.index], done[b.index])
        done[node.index] = value
    return [done[o.index] for o in outputs]


class _Simplifier:
    """Per-element simplification with a cache keyed by the expanded element."""

    def __init__(self, sp, q: Sequence, qd: Sequence, preferred: Sequence = ()):
        self.sp = sp
        self.q = tuple(q)
        self.qd = tuple(qd)
        self.preferred = tuple(preferred)  # symbols to collect first: masses, parameters, q̇
        self.cache: dict = {}
        self.powers: dict = {}

    def _expand(self, e):
        """expand(e), with floats that are round-off of short fractions snapped to them."""
        sp = self.sp
        e = sp.expand(e)
        if not e.has(sp.Float):
            return e
        e = e.xreplace({f: _number(sp, float(f)) for f in e.atoms(sp.Float)})
        return self._chop(sp.expand(e))

    def _snap(self, e):
        """Combined floating coefficients: snapped to close short fractions, residues dropped."""
        sp = self.sp
        if not e.has(sp.Float):
            return e
        snapped = {}
        for f in e.atoms(sp.Float):
            x = _number(sp, float(f))  # as close as a constant of the file, or
            snapped[f] = _number(sp, float(f), SNAP_DENOMINATOR, SNAP_ULPS) if x.is_Float else x
        return self._chop(sp.expand(e.xreplace(snapped)))

    def _chop(self, e):
        """e without the terms whose floating coefficient is round-off (RESIDUE)."""
        sp = self.sp
        if not e.has(sp.Float):
            return e
        terms = sp.Add.make_args(e)
        coefficients = [t.as_coeff_Mul()[0] for t in terms]
        scale = max((abs(float(c)) for c in coefficients), default=0.0)
        limit = RESIDUE * max(1.0, scale)
        kept = [
            t
            for t, c in zip(terms, coefficients, strict=True)
            if not (isinstance(c, sp.Float) and abs(c) < limit)
        ]
        return sp.Add(*kept)

    def element(self, e):
        """One element of B, G, τ_f or U (a function of q and the parameters)."""
        return self._simplify(self._expand(e))

    def _simplify(self, e):
        if e not in self.cache:
            self.cache[e] = self._group(self._fourier(e))
        return self.cache[e]

    def _fourier(self, e):
        """e = Σ_k a_k cos(k·q) + b_k sin(k·q), exactly: the products of sines and cosines
        of the revolute joints' q linearised (cos a cos b = ½ cos(a − b) + ½ cos(a + b), …).

        This is the canonical form of a trigonometric polynomial: sin² + cos² = 1 and the
        angle-sum identities are applied completely, equal expressions come out identical,
        and the cost is linear in the number of terms (no search, unlike ``trigsimp``).
        Frequencies k are integer vectors with their first nonzero entry positive.
        """
        sp = self.sp
        index = {q: i for i, q in enumerate(self.q)}
        zero = (0,) * len(self.q)
        table: dict = {}
        for t in sp.Add.make_args(e):
            coefficient = []
            poly = {("c", zero): Fraction(1)}
            for f in sp.Mul.make_args(t):
                base, exponent = f.as_base_exp()
                kind = (
                    "c" if isinstance(base, sp.cos) else "s" if isinstance(base, sp.sin) else None
                )
                if kind and base.args[0] in index and exponent.is_Integer and exponent > 0:
                    poly = _trig_product(
                        poly, self._power(kind, index[base.args[0]], int(exponent))
                    )
                else:
                    coefficient.append(f)
            c = sp.Mul(*coefficient)
            for key, r in poly.items():
                table.setdefault(key, []).append(sp.Rational(r.numerator, r.denominator) * c)
        out = []
        for kind, k in sorted(table, key=lambda key: (sum(map(abs, key[1])), key[1], key[0])):
            coefficient = self._snap(sp.expand(sp.Add(*table[kind, k])))
            if coefficient == 0:
                continue
            if not any(k):
                out.append(coefficient)
                continue
            angle = sp.Add(*(m * q for m, q in zip(k, self.q, strict=True)))
            out.append(coefficient * (sp.cos(angle) if kind == "c" else sp.sin(angle)))
        return sp.expand(sp.Add(*out))

    def _power(self, kind: str, i: int, exponent: int) -> dict:
        key = (kind, i, exponent)
        if key not in self.powers:
            unit = [0] * len(self.q)
            unit[i] = 1
            base = {(kind, tuple(unit)): Fraction(1)}
            result = base
            for _ in range(exponent - 1):
                result = _trig_product(result, base)
            self.powers[key] = result
        return self.powers[key]

    def linear(self, e):
        """An element linear in q̇ (C_ij = Σ_k Γ_ijk q̇_k): Γ_ijk simplified one by one."""
        sp = self.sp
        parts = self._split(self._expand(e), self.qd)
        return self._group(sp.Add(*(self._simplify(c) * m for m, c in parts)))

    def monomials(self, e) -> tuple:
        """(monomial, simplified coefficient) pairs of a polynomial in q̇, in a stable order."""
        parts = self._split(self._expand(e), self.qd)
        return tuple((m, self._simplify(c)) for m, c in parts)

    def _split(self, e, velocities: Sequence) -> list:
        """e = Σ c_m m over monomials m of the velocities, ordered by their exponents."""
        sp = self.sp
        groups: dict = {}
        for t in sp.Add.make_args(e):
            if t == 0:
                continue
            coefficient, monomial = t.as_independent(*velocities, as_Add=False)
            groups.setdefault(monomial, []).append(coefficient)
        gens = list(velocities)

        def key(m):
            powers = sp.Poly(m, *gens).monoms()[0] if m != 1 else (0,) * len(gens)
            return (-sum(powers), tuple(-p for p in powers))

        ordered = sorted(groups, key=key)
        parts = [(m, sp.expand(sp.Add(*groups[m]))) for m in ordered]
        return [(m, c) for m, c in parts if c != 0]

    def _group(self, e):
        """Σ (tidied coefficient) · (joint-dependent factor), grouping terms by that factor."""
        sp = self.sp
        groups: dict = {}
        order = []
        for t in sp.Add.make_args(sp.expand(e)):
            coefficient, factor = t.as_independent(*self.q, as_Add=False)
            if factor not in groups:
                groups[factor] = []
                order.append(factor)
            groups[factor].append(coefficient)
        return sp.Add(*(self._tidy(sp.Add(*groups[f])) * f for f in order))

    def _tidy(self, c):
        """The shortest of c, factor(c) and c collected in the symbols it is linear in."""
        sp = self.sp
        if c.is_Number or not c.free_symbols:
            return c
        # factor() would turn floats into fractions: only common factors are pulled out of them
        factor = sp.factor_terms if c.has(sp.Float) else self._factor
        free = c.free_symbols
        linear = [
            s
            for s in (*self.preferred, *sorted(free - set(self.preferred), key=str))
            if s in free and c.is_polynomial(s) and sp.degree(c, s) == 1
        ]
        candidates = [sp.collect(c, linear, func=factor)] if linear else []
        candidates += [factor(c), c]
        return min(candidates, key=sp.count_ops)  # the first of the shortest

    def _factor(self, c):
        """factor(c) with each polynomial factor made monic: m (a − 0.4), not 0.2 m (5a − 2)."""
        sp = self.sp
        if len(sp.Add.make_args(c)) > MAX_FACTOR_TERMS:
            return sp.factor_terms(c)
        factored = sp.factor(c)
        coefficient, factors = factored.as_coeff_mul()
        monic = []
        for f in factors:
            base, exponent = f.as_base_exp()
            if base.is_Add and exponent.is_Integer and exponent > 0:
                lead = base.as_ordered_terms()[0].as_coeff_Mul()[0]
                if lead.is_Rational and lead != 0:
                    coefficient *= lead**exponent
                    base = sp.expand(base / lead)
            monic.append(base**exponent)
        from sympy.core.mul import _keep_coeff  # as factor() does: 2 (x + 1), not 2 x + 2

        return _keep_coeff(coefficient, sp.Mul(*monic))


def _trig_product(a: dict, b: dict) -> dict:
    """The product of two linear combinations of cos(k·q) and sin(k·q), keyed (kind, k)."""
    out: dict = {}
    for (kind_a, ka), ra in a.items():
        for (kind_b, kb), rb in b.items():
            plus = tuple(x + y for x, y in zip(ka, kb, strict=True))
            minus = tuple(x - y for x, y in zip(ka, kb, strict=True))
            half = ra * rb / 2
            if kind_a == "c" and kind_b == "c":  # ½ cos(a − b) + ½ cos(a + b)
                terms = (("c", minus, half), ("c", plus, half))
            elif kind_a == "s" and kind_b == "s":  # ½ cos(a − b) − ½ cos(a + b)
                terms = (("c", minus, half), ("c", plus, -half))
            elif kind_a == "s":  # sin a cos b = ½ sin(a + b) + ½ sin(a − b)
                terms = (("s", plus, half), ("s", minus, half))
            else:  # cos a sin b = ½ sin(a + b) − ½ sin(a − b)
                terms = (("s", plus, half), ("s", minus, -half))
            for kind, k, r in terms:
                first = next((x for x in k if x), 0)
                if first < 0:  # cos(−x) = cos x, sin(−x) = −sin x
                    k = tuple(-x for x in k)
                    r = r if kind == "c" else -r
                if first == 0 and kind == "s":  # sin 0 = 0
                    continue
                out[kind, k] = out.get((kind, k), 0) + r
    return {key: r for key, r in out.items() if r != 0}
