"""Expression printers, one per target language, behind one interface (PyDy-style).

Parentheses follow the program's evaluation order exactly (no re-association). The C printer
writes a·b ± c as the generated file's FMA macro, which rounds once where the target has a
fused multiply-add (and where a compiler contracts on its own, so may the plain form); NumPy
and the expression graph round every operation.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

from ..expr import ADD, COS, DIV, MUL, NEG, SIGN, SIN, SUB
from ..optimise import Assign, Input, Literal, Op, Program, Store, Temp, Term, Trig

_PRECEDENCE = {ADD: 1, SUB: 1, MUL: 2, DIV: 2, NEG: 3}
_ATOM = 4
_SYMBOL = {ADD: " + ", SUB: " - ", MUL: "*", DIV: "/"}


class Printer:
    """Prints :class:`~dyngen.optimise.Term` trees; subclasses supply the leaves and calls."""

    def literal(self, value: float) -> str:
        return repr(value)

    def input(self, ref: Input) -> str:
        raise NotImplementedError

    def temp(self, ref: Temp) -> str:
        return f"t{ref.index}"

    def call(self, function: str, argument: str) -> str:
        raise NotImplementedError

    def trig(self, ref: Trig) -> str:
        return f"{ref.kind}{ref.slot}"

    def sign(self, argument: str) -> str:
        raise NotImplementedError

    def fused(self, a: str, b: str, c: str) -> str | None:
        """a·b + c as one fused multiply–add, or None where the target has none."""
        return None

    def term(self, t: Term) -> str:
        return self._print(t)[0]

    def _print(self, t: Term) -> tuple[str, int]:
        if isinstance(t, Literal):
            text = self.literal(t.value)
            return text, (_PRECEDENCE[NEG] if t.value < 0 else _ATOM)
        if isinstance(t, Input):
            return self.input(t), _ATOM
        if isinstance(t, Temp):
            return self.temp(t), _ATOM
        if isinstance(t, Trig):
            return self.trig(t), _ATOM
        assert isinstance(t, Op)
        if t.op in (SIN, COS):
            return self.call(t.op, self.term(t.args[0])), _ATOM
        if t.op == SIGN:
            return self.sign(self._operand(t.args[0], _ATOM)), _ATOM
        if t.op == NEG:
            return "-" + self._operand(t.args[0], _PRECEDENCE[MUL]), _PRECEDENCE[NEG]
        if t.op in (ADD, SUB):
            fused = self._fused(t)
            if fused is not None:
                return fused, _ATOM
        left_min = _PRECEDENCE[t.op]
        right_min = left_min + 1  # keep a - (b - c), a*(b*c) as the graph computes them
        text = (
            self._operand(t.args[0], left_min) + _SYMBOL[t.op] + self._operand(t.args[1], right_min)
        )
        return text, _PRECEDENCE[t.op]

    def _fused(self, t: Op) -> str | None:
        """x·y ± c, c + x·y and c − x·y (an inlined product on either side) as a fused call."""
        left, right = t.args
        if isinstance(left, Op) and left.op == MUL:
            x, y = left.args
            c = self.term(right) if t.op == ADD else "-" + self._operand(right, _ATOM)
            return self.fused(self.term(x), self.term(y), c)
        if isinstance(right, Op) and right.op == MUL:
            x, y = right.args
            xs = self.term(x) if t.op == ADD else "-" + self._operand(x, _ATOM)
            return self.fused(xs, self.term(y), self.term(left))
        return None

    def _operand(self, t: Term, minimum: int) -> str:
        text, precedence = self._print(t)
        return text if precedence >= minimum else f"({text})"


class CPrinter(Printer):
    """C99 in ``double`` or ``float``: inputs as ``q[3]``, <math.h> calls of that precision.

    In float, every literal carries an ``f`` suffix and every call is the ``f`` variant, so
    nothing is silently promoted to double.
    """

    def __init__(self, precision: str = "double", fma: str | None = None):
        if precision not in ("double", "float"):
            raise ValueError(f"unknown precision {precision!r}")
        self.precision = precision
        self.fma = fma  # name of the generated file's fused multiply-add macro, if any

    def literal(self, value: float) -> str:
        if self.precision == "double":
            return repr(value)
        single = struct.unpack("<f", struct.pack("<f", value))[0]
        for digits in range(1, 10):
            text = f"{single:.{digits}g}"
            if struct.unpack("<f", struct.pack("<f", float(text)))[0] == single:
                break
        if "." not in text and "e" not in text:
            text += ".0"
        return text + "f"

    def input(self, ref: Input) -> str:
        return f"{ref.array}[{ref.index}]"

    def trig(self, ref: Trig) -> str:
        return f"{'sn' if ref.kind == 's' else 'cs'}[{ref.slot}]"

    def call(self, function: str, argument: str) -> str:
        return f"{function}{'f' if self.precision == 'float' else ''}({argument})"

    def fused(self, a: str, b: str, c: str) -> str | None:
        return f"{self.fma}({a}, {b}, {c})" if self.fma else None

    def sign(self, argument: str) -> str:
        # nested conditionals, not (x > 0) - (x < 0): MISRA C:2012 10.1/10.5 allow no
        # arithmetic on, or cast of, boolean values (gcc makes both branch-free)
        zero, one = self.literal(0.0), self.literal(1.0)
        return f"(({argument} > {zero}) ? {one} : (({argument} < {zero}) ? -{one} : {zero}))"


class NumpyPrinter(Printer):
    """The NumPy target's generic bodies: Python against an array namespace ``m``, inputs
    unpacked as ``q3``; ``sin(x)``, ``cos(x)``, ``sign(x)`` are the namespace's (``math`` on
    floats, ``jax.numpy``, ``casadi``), bound to locals in each body, and arithmetic is
    Python's operators, which floats, JAX arrays and CasADi SX/MX all overload. Its batch
    kernels come from :class:`UfuncPrinter`."""

    def input(self, ref: Input) -> str:
        return f"{ref.array}{ref.index}"

    def call(self, function: str, argument: str) -> str:
        return f"{function}({argument})"

    def sign(self, argument: str) -> str:
        return f"sign({argument})"


_UFUNC = {ADD: "add", SUB: "sub", MUL: "mul", DIV: "div", NEG: "neg"}


@dataclass(frozen=True)
class Kernel:
    """One function's body as in-place NumPy ufunc calls on a chunk of states.

    Each operation is one ufunc call with an explicit output (``mul(x, y, b3)``): no
    temporary array is allocated while the kernel runs. ``lines`` read the input rows
    (``q0`` … of shape (K,) or (1,)), the sine and cosine rows ``s0``/``c0`` … and write the
    output rows ``o[m]``; scratch rows ``b0`` … are reused as soon as their value is dead
    (linear scan over the statements in their register-pressure order), so ``buffers`` is
    the number of values live at once, which sets how many states fit in cache per chunk.
    ``constants`` are the output elements that do not depend on the inputs: (row, value),
    written once per call, not per chunk.
    """

    lines: tuple[str, ...]
    buffers: int
    constants: tuple[tuple[int, float], ...]
    literals: tuple[float, ...]  # the numbers read as k0, k1, …: 0-d arrays in the module


class UfuncPrinter:
    """Prints a :class:`~dyngen.optimise.Program` as a :class:`Kernel` of in-place ufunc calls.

    It reads :func:`.c.statements` (one operation, or one a·b ± c, per statement, in
    the order that keeps few temporaries live): an a·b ± c becomes a multiply into the
    destination and an add in place. The C-only rewrite p·1 ± q is printed as p ± q (both
    round the same). A temporary stored into exactly one output element (the first, if
    several) is computed in that output row directly, without a copy. A negation is folded
    into its operand where that rounds the same (:func:`_negate_in_producers`).
    """

    def kernel(self, program: Program) -> Kernel:
        from .c import statements as c_statements  # the C backend's order

        statements = _negate_in_producers(c_statements(program))
        # output rows: a program with several output arrays stacks them in store order
        offsets: dict[str, int] = {}
        for store in program.stores:
            if store.array not in offsets:
                offsets[store.array] = sum(1 for t in program.stores if t.array in offsets)

        def row_of(store: Store) -> int:
            return offsets[store.array] + store.index

        last_use: dict[int, int] = {}
        homes: dict[int, int] = {}  # temp → the output row it is computed in
        for position, s in enumerate(statements):
            for t in _temps(s.term, []):
                last_use[t] = position
            stored = _unwrap(s.term)
            if isinstance(s, Store) and isinstance(stored, Temp):
                homes.setdefault(stored.index, row_of(s))
        lines: list[str] = []
        constants: list[tuple[int, float]] = []
        names: dict[int, str] = {}
        free: list[int] = []
        count = [0]
        literals: dict[float, int] = {}

        def allocate() -> str:
            if free:
                return f"b{free.pop()}"
            count[0] += 1
            return f"b{count[0] - 1}"

        def release(name: str) -> None:
            if name.startswith("b"):
                free.append(int(name[1:]))

        def leaf(t: Term) -> str:
            if isinstance(t, Literal):
                return f"k{literals.setdefault(t.value, len(literals))}"
            if isinstance(t, Input):
                return f"{t.array}{t.index}"
            if isinstance(t, Trig):
                return f"{t.kind}{t.slot}"
            assert isinstance(t, Temp)
            return names[t.index]

        def emit(t: Op, dest, dying: list[int]) -> str:
            """Emit the ufunc calls of ``t``; ``dest()`` names where its value goes."""
            t = _absorb_negation(t)
            args, scratch = [], []
            for a in t.args:
                a = _unwrap(a)
                if isinstance(a, Op):
                    name = emit(a, allocate, [])
                    scratch.append(name)
                    args.append(name)
                else:
                    args.append(leaf(a))
            for temp in dying:  # dead after this operation: the output may overwrite it
                release(names[temp])
            for name in scratch:
                release(name)
            out = dest()
            if t.op == SIGN:
                x = args[0]
                lines.append(f"sub(gt({x}, 0.0), lt({x}, 0.0), {out}, dtype=float)")  # as C
            elif t.op in (SIN, COS):
                lines.append(f"{'sin' if t.op == SIN else 'cos'}({args[0]}, {out})")
            else:
                lines.append(f"{_UFUNC[t.op]}({', '.join(args)}, {out})")
            return out

        angles = program.angles
        # sines and cosines come first, as in the C target: their arguments read only inputs
        assert not any(_temps(a, []) for a in angles), "an angle reads a temporary"
        if angles:
            first = angles[0]
            direct = isinstance(first, Input) and all(
                isinstance(a, Input) and a.array == first.array and a.index == first.index + k
                for k, a in enumerate(angles)
            )
            if direct:
                assert isinstance(first, Input)
                end = first.index + len(angles)
                lines.append(f"sincos({first.array}[{first.index}:{end}], sn, cs)")
            else:
                for k, a in enumerate(angles):
                    if isinstance(a, Op):
                        emit(a, lambda k=k: f"ang[{k}]", [])
                    else:
                        lines.append(f"copyto(ang[{k}], {leaf(a)})")
                lines.append("sincos(ang, sn, cs)")
            slots = range(len(angles))
            lines.append(f"{''.join(f's{k}, ' for k in slots)}= sn")
            lines.append(f"{''.join(f'c{k}, ' for k in slots)}= cs")
        for position, s in enumerate(statements):
            dying = [t for t in dict.fromkeys(_temps(s.term, [])) if last_use[t] == position]
            term = _unwrap(s.term)
            if isinstance(s, Assign):
                assert isinstance(term, Op), "an assignment computes an operation"
                if s.temp in homes:
                    row = f"y{homes[s.temp]}"
                    lines.append(f"{row} = o[{homes[s.temp]}]")
                    names[s.temp] = emit(term, lambda row=row: row, dying)
                else:
                    names[s.temp] = emit(term, allocate, dying)
                continue
            target = row_of(s)
            if isinstance(term, Literal):
                constants.append((target, term.value))
            elif isinstance(term, Temp) and homes[term.index] == target:
                pass  # computed in place
            elif isinstance(term, Op):
                emit(term, lambda target=target: f"o[{target}]", dying)
            else:
                lines.append(f"copyto(o[{target}], {leaf(term)})")
            if not isinstance(term, Op):  # (emit released them before its output)
                for temp in dying:
                    release(names[temp])
        return Kernel(tuple(lines), count[0], tuple(constants), tuple(literals))


def _negate_in_producers(statements: tuple[Assign | Store, ...]) -> list[Assign | Store]:
    """``t = a − b; y = −t`` as ``t = b − a; y = t`` where ``t`` has no other reader (likewise
    for a product with a literal factor, see :func:`_absorb_negation`): the negation costs no
    ufunc call, and ``t`` can then be computed in its output row (a C-only concern does not
    arise: the C printer does not read this)."""
    uses: dict[int, int] = {}
    for s in statements:
        for t in _temps(s.term, []):
            uses[t] = uses.get(t, 0) + 1
    negated: set[int] = set()  # temps read only by one store of their negation
    for s in statements:
        term = _unwrap(s.term)
        if isinstance(s, Store) and isinstance(term, Op) and term.op == NEG:
            inner = _unwrap(term.args[0])
            if isinstance(inner, Temp) and uses[inner.index] == 1:
                negated.add(inner.index)
    out: list[Assign | Store] = []
    for s in statements:
        if isinstance(s, Assign) and s.temp in negated:
            term = _unwrap(s.term)
            folded = _absorb_negation(Op(NEG, (term,))) if isinstance(term, Op) else None
            if folded is None or folded.op == NEG:
                negated.discard(s.temp)  # nothing to fold into: keep the negation
            else:
                s = Assign(s.temp, folded)
        elif isinstance(s, Store):
            term = _unwrap(s.term)
            if isinstance(term, Op) and term.op == NEG:
                inner = _unwrap(term.args[0])
                if isinstance(inner, Temp) and inner.index in negated:
                    s = Store(s.array, s.index, inner)
        out.append(s)
    return out


def _absorb_negation(t: Op) -> Op:
    """−(a − b) as b − a and −(k·b), −(b·k) with a literal k as (−k)·b, b·(−k): one ufunc
    call instead of two, and bit for bit the same value (round-to-nearest is symmetric; only
    the sign of an exact zero, −(a − a) = −0 against a − a = +0, can differ)."""
    if t.op != NEG:
        return t
    inner = _unwrap(t.args[0])
    if not isinstance(inner, Op):
        return t
    if inner.op == SUB:
        return Op(SUB, (inner.args[1], inner.args[0]))
    if inner.op == MUL:
        a, b = (_unwrap(x) for x in inner.args)
        if isinstance(a, Literal):
            return Op(MUL, (Literal(-a.value), b))
        if isinstance(b, Literal):
            return Op(MUL, (a, Literal(-b.value)))
    return t


def _unwrap(t: Term) -> Term:
    """p for the C target's p·1 (see emit.c._keep_sum_and_difference_products)."""
    while isinstance(t, Op) and t.op == MUL and t.args[1] == Literal(1.0):
        t = t.args[0]
    return t


def _temps(t: Term, out: list[int]) -> list[int]:
    if isinstance(t, Temp):
        out.append(t.index)
    elif isinstance(t, Op):
        for a in t.args:
            _temps(a, out)
    return out
