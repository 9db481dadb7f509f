"""Stage 4, optimise: expressions → straight-line programs ready to print.

Constants are already folded and common subexpressions already shared by the expression
graph (:mod:`dyngen.expr`), so this stage decides *how the DAG is written down*: dead nodes
are dropped, a node used more than once (or a trigonometric call) gets a temporary, and
nodes used once are inlined into their single user while the statement stays short: the
trees the NumPy target prints. The C backend splits them into one operation per statement
and orders those to keep few temporaries live at once (:func:`dyngen.emit.c.statements`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from .expr import CONST, COS, SIGN, SIN, SYM, Expr, ancestors

MAX_INLINE_OPS = 8  # a single-use node is inlined while its statement has at most this many ops


@dataclass(frozen=True)
class Input:
    """Element ``index`` of the input array ``array`` (e.g. q[2])."""

    array: str
    index: int


@dataclass(frozen=True)
class Temp:
    index: int


@dataclass(frozen=True)
class Literal:
    value: float


@dataclass(frozen=True)
class Trig:
    """sin (``kind`` "s") or cos ("c") of the program's trigonometric argument ``slot``.

    Every distinct angle is reduced once per call and both its sine and cosine come out of
    the same computation (see the targets' sincos helpers).
    """

    kind: str
    slot: int


@dataclass(frozen=True)
class Op:
    op: str
    args: tuple[Term, ...]


Term = Input | Temp | Literal | Trig | Op


@dataclass(frozen=True)
class Assign:
    temp: int
    term: Term


@dataclass(frozen=True)
class Store:
    """``array[index] = term``; element order is the array's row-major order."""

    array: str
    index: int
    term: Term

    @property
    def zero(self) -> bool:
        """The element is +0.0 whatever the inputs (a structural zero: in a regressor's row,
        the columns of the links nearer the base than that row's joint, which do not load it)."""
        return (
            isinstance(self.term, Literal)
            and self.term.value == 0.0
            and math.copysign(1.0, self.term.value) > 0
        )


@dataclass(frozen=True)
class Program:
    """One generated function's body: temporaries, then the stores into its output arrays."""

    assigns: tuple[Assign, ...]
    stores: tuple[Store, ...]
    used_inputs: frozenset[str]
    op_counts: Mapping[str, int]
    angles: tuple[Term, ...] = ()  # arguments of the Trig slots, in slot order
    # what a target derives from the program (the C statement order), computed once
    memo: dict[str, object] = field(default_factory=dict, compare=False, repr=False)

    @property
    def trig_kinds(self) -> tuple[frozenset[str], ...]:
        """Per trigonometric slot, which of sin ("s") and cos ("c") the program reads."""
        kinds: list[set[str]] = [set() for _ in self.angles]

        def walk(term: Term) -> None:
            if isinstance(term, Trig):
                kinds[term.slot].add(term.kind)
            elif isinstance(term, Op):
                for a in term.args:
                    walk(a)

        statements: tuple[Assign | Store, ...] = (*self.assigns, *self.stores)
        for statement in statements:
            walk(statement.term)
        return tuple(frozenset(k) for k in kinds)

    @property
    def operations(self) -> int:
        return sum(self.op_counts.values())


def schedule(
    outputs: Mapping[str, Sequence[Expr]], inputs: Mapping[str, Sequence[Expr]]
) -> Program:
    """Write the DAG that computes ``outputs`` (array → row-major elements) as a program.

    ``inputs`` names the symbols: array → its element symbols in order.
    """
    leaves: dict[int, Input] = {}
    for array, symbols in inputs.items():
        for k, s in enumerate(symbols):
            leaves[s.index] = Input(array, k)
    roots = [e for elems in outputs.values() for e in elems]
    order = ancestors(roots)
    uses: dict[int, int] = {}
    for node in order:
        for a in node.args:
            # sign(x) prints x twice, so x must be a name, never an inlined expression
            uses[a.index] = uses.get(a.index, 0) + (2 if node.op == SIGN else 1)
    for e in roots:
        uses[e.index] = uses.get(e.index, 0) + 1

    terms: dict[int, Term] = {}
    inline_ops: dict[int, int] = {}
    assigns: list[Assign] = []
    counts: dict[str, int] = {}
    used_inputs: set[str] = set()
    slots: dict[int, int] = {}  # angle node → trig slot
    angles: list[Term] = []
    for node in order:
        if node.op == CONST:
            terms[node.index] = Literal(node.value)
            inline_ops[node.index] = 0
            continue
        if node.op == SYM:
            if node.index not in leaves:
                raise ValueError(f"symbol {node.value} is not an input of this function")
            leaf = leaves[node.index]
            used_inputs.add(leaf.array)
            terms[node.index] = leaf
            inline_ops[node.index] = 0
            continue
        if node.op in (SIN, COS):
            angle = node.args[0]
            if angle.index not in slots:
                slots[angle.index] = len(angles)
                angles.append(terms[angle.index])
                counts["sincos"] = counts.get("sincos", 0) + 1
            terms[node.index] = Trig("s" if node.op == SIN else "c", slots[angle.index])
            inline_ops[node.index] = 0
            continue
        counts[node.op] = counts.get(node.op, 0) + 1
        term = Op(node.op, tuple(terms[a.index] for a in node.args))
        size = 1 + sum(inline_ops[a.index] for a in node.args)
        if uses[node.index] > 1 or node.op == SIGN or size > MAX_INLINE_OPS:
            temp = len(assigns)
            assigns.append(Assign(temp, term))
            terms[node.index] = Temp(temp)
            inline_ops[node.index] = 0
        else:
            terms[node.index] = term
            inline_ops[node.index] = size
    stores = tuple(
        Store(array, k, terms[e.index])
        for array, elems in outputs.items()
        for k, e in enumerate(elems)
    )
    return Program(
        tuple(assigns), stores, frozenset(used_inputs), dict(sorted(counts.items())), tuple(angles)
    )
