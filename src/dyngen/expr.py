"""Expression graph: the algebra the derivation is written in.

Every expression is a node in a hash-consed DAG, so an expression built twice is the same
node (common subexpressions are shared by construction, never re-expanded), and every
constructor folds constants and the identities x+0, x*1, x*0, -(-x) as it builds (and
b - a, once a - b exists, is built as -(a - b)). Sizes
therefore grow with the number of *distinct* operations, not with the size of the printed
tree, which is what keeps the derivation polynomial in the number of joints.

Nodes are created strictly after their arguments, so a node's ``index`` is a topological
order; every pass below walks nodes in index order instead of recursing.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence

#: Operators. Leaves are ``const`` (a float) and ``sym`` (a named input).
CONST, SYM, ADD, SUB, MUL, DIV = "const", "sym", "add", "sub", "mul", "div"
NEG, SIN, COS, SIGN = "neg", "sin", "cos", "sign"
UNARY = frozenset({NEG, SIN, COS, SIGN})
BINARY = frozenset({ADD, SUB, MUL, DIV})


class Expr:
    """One node of an :class:`ExprGraph`; arithmetic operators build new nodes in its graph."""

    __slots__ = ("args", "graph", "index", "op", "value")

    def __init__(self, graph: ExprGraph, op: str, args: tuple[Expr, ...], value, index: int):
        self.graph = graph
        self.op = op
        self.args = args
        self.value = value  # float for CONST, name for SYM, None otherwise
        self.index = index

    def __add__(self, other: Operand) -> Expr:
        return self.graph.add(self, other)

    def __radd__(self, other: Operand) -> Expr:
        return self.graph.add(other, self)

    def __sub__(self, other: Operand) -> Expr:
        return self.graph.sub(self, other)

    def __rsub__(self, other: Operand) -> Expr:
        return self.graph.sub(other, self)

    def __mul__(self, other: Operand) -> Expr:
        return self.graph.mul(self, other)

    def __rmul__(self, other: Operand) -> Expr:
        return self.graph.mul(other, self)

    def __truediv__(self, other: Operand) -> Expr:
        return self.graph.div(self, other)

    def __rtruediv__(self, other: Operand) -> Expr:
        return self.graph.div(other, self)

    def __neg__(self) -> Expr:
        return self.graph.neg(self)

    def is_const(self, value: float | None = None) -> bool:
        return self.op == CONST and (value is None or self.value == value)

    def __repr__(self) -> str:
        if self.op == CONST:
            return repr(self.value)
        if self.op == SYM:
            return self.value
        return f"{self.op}({', '.join(repr(a) for a in self.args)})"


Operand = Expr | float | int


class ExprGraph:
    """Factory and owner of hash-consed :class:`Expr` nodes (one per derivation)."""

    def __init__(self) -> None:
        self.nodes: list[Expr] = []
        self._table: dict[tuple, Expr] = {}
        self.zero = self.const(0.0)
        self.one = self.const(1.0)

    # -- leaves -----------------------------------------------------------------------
    def _node(self, op: str, args: tuple[Expr, ...] = (), value=None) -> Expr:
        key = (op, tuple(a.index for a in args), value)
        node = self._table.get(key)
        if node is None:
            node = Expr(self, op, args, value, len(self.nodes))
            self.nodes.append(node)
            self._table[key] = node
        return node

    def const(self, value: float) -> Expr:
        value = float(value) + 0.0  # normalises -0.0 to 0.0
        if not math.isfinite(value):
            raise ValueError(f"non-finite constant {value!r} in an expression")
        return self._node(CONST, (), value)

    def symbol(self, name: str) -> Expr:
        return self._node(SYM, (), name)

    def lift(self, x: Operand) -> Expr:
        if isinstance(x, Expr):
            if x.graph is not self:
                raise ValueError("expression belongs to another graph")
            return x
        return self.const(x)

    # -- arithmetic with folding ---------------------------------------------------------
    def add(self, a: Operand, b: Operand) -> Expr:
        a, b = self.lift(a), self.lift(b)
        if a.op == CONST and b.op == CONST:
            return self.const(a.value + b.value)
        if a.is_const(0.0):
            return b
        if b.is_const(0.0):
            return a
        if a.op == NEG and b.op == NEG:
            return self.neg(self.add(a.args[0], b.args[0]))
        if b.op == NEG:
            return self.sub(a, b.args[0])
        if a.op == NEG:
            return self.sub(b, a.args[0])
        if b.op == CONST:
            a, b = b, a
        if a.op == CONST:
            if a.value < 0.0:
                return self.sub(b, self.const(-a.value))
            if b.op == ADD and b.args[0].op == CONST:  # c1 + (c2 + x)
                return self.add(a.value + b.args[0].value, b.args[1])
        if a is b:
            return self.mul(2.0, a)
        if a.op != CONST and b.index < a.index:
            a, b = b, a
        return self._node(ADD, (a, b))

    def sub(self, a: Operand, b: Operand) -> Expr:
        a, b = self.lift(a), self.lift(b)
        if a.op == CONST and b.op == CONST:
            return self.const(a.value - b.value)
        if b.is_const(0.0):
            return a
        if a.is_const(0.0):
            return self.neg(b)
        if a is b:
            return self.zero
        if b.op == NEG:
            return self.add(a, b.args[0])
        if a.op == NEG:
            return self.neg(self.add(a.args[0], b))
        if b.op == CONST and b.value < 0.0:
            return self.add(a, self.const(-b.value))
        if a.op == CONST and a.value < 0.0:
            return self.neg(self.add(self.const(-a.value), b))
        mirrored = self._table.get((SUB, (b.index, a.index), None))
        if mirrored is not None:  # b - a exists: a - b is its negation, not a second node
            return self.neg(mirrored)
        return self._node(SUB, (a, b))

    def mul(self, a: Operand, b: Operand) -> Expr:
        a, b = self.lift(a), self.lift(b)
        if a.op == CONST and b.op == CONST:
            return self.const(a.value * b.value)
        if b.op == CONST:
            a, b = b, a
        if a.op == CONST:
            if a.value == 0.0:
                return self.zero
            if a.value == 1.0:
                return b
            if a.value == -1.0:
                return self.neg(b)
            if a.value < 0.0:
                return self.neg(self.mul(-a.value, b))
            if b.op == MUL and b.args[0].op == CONST:  # c1 * (c2 * x)
                return self.mul(a.value * b.args[0].value, b.args[1])
        if a.op == NEG:
            return self.neg(self.mul(a.args[0], b))
        if b.op == NEG:
            return self.neg(self.mul(a, b.args[0]))
        if a.op != CONST and b.index < a.index:
            a, b = b, a
        return self._node(MUL, (a, b))

    def div(self, a: Operand, b: Operand) -> Expr:
        a, b = self.lift(a), self.lift(b)
        if b.op == CONST:
            if b.value == 0.0:
                raise ZeroDivisionError("division by a constant zero in an expression")
            if a.op == CONST:
                return self.const(a.value / b.value)
            if b.value == 1.0:
                return a
            if b.value == -1.0:
                return self.neg(a)
        if a.is_const(0.0):
            return self.zero
        if a.op == NEG:
            return self.neg(self.div(a.args[0], b))
        if b.op == NEG:
            return self.neg(self.div(a, b.args[0]))
        if a is b:
            return self.one
        return self._node(DIV, (a, b))

    def sign(self, a: Operand) -> Expr:
        """sign(a) ∈ {−1, 0, 1} (0 for ±0 and NaN-free zero)."""
        a = self.lift(a)
        if a.op == CONST:
            return self.const((a.value > 0.0) - (a.value < 0.0))
        if a.op == NEG:
            return self.neg(self.sign(a.args[0]))
        return self._node(SIGN, (a,))

    def neg(self, a: Operand) -> Expr:
        a = self.lift(a)
        if a.op == CONST:
            return self.const(-a.value)
        if a.op == NEG:
            return a.args[0]
        return self._node(NEG, (a,))

    def sin(self, a: Operand) -> Expr:
        a = self.lift(a)
        if a.op == CONST:
            return self.const(math.sin(a.value))
        if a.op == NEG:
            return self.neg(self.sin(a.args[0]))
        return self._node(SIN, (a,))

    def cos(self, a: Operand) -> Expr:
        a = self.lift(a)
        if a.op == CONST:
            return self.const(math.cos(a.value))
        if a.op == NEG:
            return self.cos(a.args[0])
        return self._node(COS, (a,))

    def sum(self, terms: Iterable[Operand]) -> Expr:
        """Σ terms, as a left fold (deterministic order)."""
        total: Expr = self.zero
        for t in terms:
            total = self.add(total, t)
        return total

    def rebuild(self, node: Expr, args: Sequence[Expr]) -> Expr:
        """The node ``node.op(*args)``, folded: the building block of graph rewrites."""
        return _BUILDERS[node.op](self, *args)


_BUILDERS: dict[str, Callable[..., Expr]] = {
    ADD: ExprGraph.add,
    SUB: ExprGraph.sub,
    MUL: ExprGraph.mul,
    DIV: ExprGraph.div,
    SIGN: ExprGraph.sign,
    NEG: ExprGraph.neg,
    SIN: ExprGraph.sin,
    COS: ExprGraph.cos,
}


# -- passes -------------------------------------------------------------------------------
def ancestors(outputs: Iterable[Expr]) -> list[Expr]:
    """Every node the outputs depend on, themselves included, in topological (index) order."""
    seen: dict[int, Expr] = {}
    stack = list(outputs)
    while stack:
        node = stack.pop()
        if node.index in seen:
            continue
        seen[node.index] = node
        stack.extend(node.args)
    return [seen[i] for i in sorted(seen)]


def derivative(
    outputs: Sequence[Expr],
    tangent: Mapping[Expr, Operand],
    order: Sequence[Expr] | None = None,
) -> list[Expr]:
    """Forward-mode directional derivative Σ_s ∂outputs/∂s · tangent[s] over the symbols s.

    The tangent of a symbol absent from ``tangent`` is zero. Chain rule per operator:
    d(a±b) = da±db, d(ab) = da·b + a·db, d(a/b) = (da − (a/b)·db)/b, d(sin a) = cos a·da,
    d(cos a) = −sin a·da, d(sign a) = 0 (almost everywhere).

    Only nodes that depend on a seeded symbol are visited (the others' derivative is an
    exact zero, which would build nothing); ``order`` (``ancestors(outputs)``) may be passed
    by a caller that differentiates the same outputs many times.
    """
    if not outputs:
        return []
    g = outputs[0].graph
    zero = g.zero
    d: dict[int, Expr] = {}  # the non-zero tangents only
    for node in ancestors(outputs) if order is None else order:
        op = node.op
        if op == CONST:
            continue
        if op == SYM:
            if node in tangent:
                t = g.lift(tangent[node])
                if not t.is_const(0.0):
                    d[node.index] = t
            continue
        args = node.args
        if not any(a.index in d for a in args):
            continue
        if op == NEG:
            dn = g.neg(d[args[0].index])
        elif op == ADD:
            dn = g.add(d.get(args[0].index, zero), d.get(args[1].index, zero))
        elif op == SUB:
            dn = g.sub(d.get(args[0].index, zero), d.get(args[1].index, zero))
        elif op == MUL:
            a, b = args
            dn = g.add(g.mul(d.get(a.index, zero), b), g.mul(a, d.get(b.index, zero)))
        elif op == DIV:  # d(a/b) = (da − (a/b) db) / b
            a, b = args
            dn = g.div(g.sub(d.get(a.index, zero), g.mul(node, d.get(b.index, zero))), b)
        elif op == SIGN:  # piecewise constant
            continue
        elif op == SIN:
            dn = g.mul(g.cos(args[0]), d[args[0].index])
        elif op == COS:
            dn = g.neg(g.mul(g.sin(args[0]), d[args[0].index]))
        else:  # pragma: no cover - every operator is listed above
            raise AssertionError(op)
        if not dn.is_const(0.0):
            d[node.index] = dn
    return [d.get(o.index, zero) for o in outputs]


def substitute(outputs: Sequence[Expr], mapping: Mapping[Expr, Operand]) -> list[Expr]:
    """The outputs with each symbol in ``mapping`` replaced by its value, rebuilt with folding."""
    if not outputs:
        return []
    g = outputs[0].graph
    new: dict[int, Expr] = {}
    build: dict[str, Callable[..., Expr]] = {
        NEG: lambda a: g.neg(a),
        ADD: g.add,
        SUB: g.sub,
        MUL: g.mul,
        DIV: g.div,
        SIGN: g.sign,
        SIN: g.sin,
        COS: g.cos,
    }
    for node in ancestors(outputs):
        if node.op == SYM and node in mapping:
            new[node.index] = g.lift(mapping[node])
        elif node.op in (CONST, SYM):
            new[node.index] = node
        else:
            new[node.index] = build[node.op](*(new[a.index] for a in node.args))
    return [new[o.index] for o in outputs]


_EVAL: dict[str, Callable[..., float]] = {
    ADD: lambda a, b: a + b,
    SUB: lambda a, b: a - b,
    MUL: lambda a, b: a * b,
    DIV: lambda a, b: a / b,
    SIGN: lambda a: float((a > 0.0) - (a < 0.0)),
    NEG: lambda a: -a,
    SIN: math.sin,
    COS: math.cos,
}


def evaluate(outputs: Sequence[Expr], values: Mapping[str, float]) -> list[float]:
    """Numeric value of each output with the symbols bound by name (for tests and checks)."""
    v: dict[int, float] = {}
    for node in ancestors(outputs):
        if node.op == CONST:
            v[node.index] = node.value
        elif node.op == SYM:
            v[node.index] = float(values[node.value])
        else:
            v[node.index] = _EVAL[node.op](*(v[a.index] for a in node.args))
    return [v[o.index] for o in outputs]


def operation_count(outputs: Iterable[Expr]) -> dict[str, int]:
    """Distinct operations per operator needed for the outputs (shared nodes counted once)."""
    counts: dict[str, int] = {}
    for node in ancestors(outputs):
        if node.op not in (CONST, SYM):
            counts[node.op] = counts.get(node.op, 0) + 1
    return counts


def evaluate_batch(outputs: Sequence[Expr], values: Mapping[str, object]) -> list:
    """Like :func:`evaluate`, with every symbol bound to a NumPy array (one entry per sample)."""
    import numpy as np

    functions: dict[str, Callable] = {
        ADD: np.add,
        SUB: np.subtract,
        MUL: np.multiply,
        DIV: np.divide,
        NEG: np.negative,
        SIN: np.sin,
        COS: np.cos,
        SIGN: np.sign,
    }
    v: dict[int, object] = {}
    for node in ancestors(outputs):
        if node.op == CONST:
            v[node.index] = node.value
        elif node.op == SYM:
            v[node.index] = np.asarray(values[node.value], dtype=float)
        else:
            v[node.index] = functions[node.op](*(v[a.index] for a in node.args))
    return [v[o.index] for o in outputs]
