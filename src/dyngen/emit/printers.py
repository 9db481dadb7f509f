"""Expression printers, one per target language, behind one interface (PyDy-style).

Parentheses follow the program's evaluation order exactly (no re-association). The C printer
writes a·b ± c as the generated file's FMA macro, which rounds once where the target has a
fused multiply-add (and where a compiler contracts on its own, so may the plain form); NumPy
and the expression graph round every operation.
"""

from __future__ import annotations

import struct

from ..expr import ADD, COS, DIV, MUL, NEG, SIGN, SIN, SUB
from ..optimise import Input, Literal, Op, Temp, Term, Trig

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
            text = self._fused(t)
            if text is not None:
                return text, _ATOM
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
    """Python with ``math`` calls on float scalars: inputs unpacked as ``q3``."""

    def input(self, ref: Input) -> str:
        return f"{ref.array}{ref.index}"

    def call(self, function: str, argument: str) -> str:
        return f"math.{function}({argument})"

    def sign(self, argument: str) -> str:
        return f"float(({argument} > 0.0) - ({argument} < 0.0))"
