"""Numbers in robot files: decimal literals and arithmetic with π, parsed without ``eval``.

Grammar (a small recursive-descent parser, so nothing in a robot file is ever executed)::

    expr   := term (('+' | '-') term)*
    term   := unary (('*' | '/') unary)*
    unary  := ('+' | '-') unary | atom
    atom   := NUMBER | 'pi' | '(' expr ')'

Values are kept exact as r + p·π with rational r and p while the arithmetic allows, so that
``-pi/2`` is known to be exactly a quarter turn and cos(−π/2) folds to 0, not 6e-17.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from fractions import Fraction

MAX_TEXT = 200  # characters of one value
MAX_DEPTH = 50  # nesting of parentheses and signs
MAX_DIGITS = 30  # significant digits of one literal
MAX_EXPONENT = 30
MAX_NEGATIVE_EXPONENT = (
    330  # 1e-300 is a fine (if odd) number; 1e-99999999 would build a huge integer
)
MAX_MAGNITUDE = 1e9  # no length, mass or inertia of a robot comes near; refuses 1e300-style typos

_TOKEN = re.compile(
    r"\s*(?:(?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)|(?P<name>[A-Za-z_]\w*)|(?P<op>[-+*/()]))"
)


class QuantityError(ValueError):
    """A number or expression that cannot be read; the message says what would be right."""


@dataclass(frozen=True)
class Quantity:
    """A parsed number: ``value`` as a float and, when known exactly, ``value = pi_multiple·π``."""

    value: float
    pi_multiple: Fraction | None = None

    @property
    def quarter_turns(self) -> int | None:
        """k when the value is exactly k·π/2, else None."""
        if self.pi_multiple is None:
            return None
        twice = 2 * self.pi_multiple
        return int(twice) if twice.denominator == 1 else None


@dataclass(frozen=True)
class _Linear:
    """r + p·π, exact; ``inexact`` holds a float once the arithmetic leaves that form."""

    r: Fraction
    p: Fraction
    inexact: float | None = None

    def float(self) -> float:
        if self.inexact is not None:
            return self.inexact
        return float(self.r) + float(self.p) * math.pi


def _as_inexact(x: float) -> _Linear:
    return _Linear(Fraction(0), Fraction(0), x)


def _binary(op: str, a: _Linear, b: _Linear) -> _Linear:
    exact = a.inexact is None and b.inexact is None
    if op == "+":
        return _Linear(a.r + b.r, a.p + b.p) if exact else _as_inexact(a.float() + b.float())
    if op == "-":
        return _Linear(a.r - b.r, a.p - b.p) if exact else _as_inexact(a.float() - b.float())
    if op == "*":
        if exact and a.p == 0:
            return _Linear(a.r * b.r, a.r * b.p)
        if exact and b.p == 0:
            return _Linear(a.r * b.r, a.p * b.r)
        return _as_inexact(a.float() * b.float())
    # division
    if b.float() == 0.0:
        raise QuantityError("division by zero")
    if exact and b.p == 0:
        return _Linear(a.r / b.r, a.p / b.r)
    return _as_inexact(a.float() / b.float())


class _Parser:
    def __init__(self, text: str):
        if len(text) > MAX_TEXT:
            raise QuantityError(
                f"the value is {len(text)} characters long; at most {MAX_TEXT} are allowed"
            )
        self.text = text
        self.tokens = self._tokenize(text)
        self.pos = 0
        self.depth = 0

    @staticmethod
    def _tokenize(text: str) -> list[tuple[str, str]]:
        tokens: list[tuple[str, str]] = []
        i = 0
        stripped = text.rstrip()
        while i < len(stripped):
            m = _TOKEN.match(stripped, i)
            if m is None or m.end() == i:
                bad = stripped[i:].lstrip()[:1]
                raise QuantityError(f"unexpected character {bad!r}")
            kind = m.lastgroup
            assert kind is not None
            tokens.append((kind, m.group(kind)))
            i = m.end()
        return tokens

    def peek(self) -> tuple[str, str] | None:
        return self.tokens[self.pos] if self.pos < len(self.tokens) else None

    def take(self) -> tuple[str, str]:
        tok = self.peek()
        if tok is None:
            raise QuantityError("the expression ends too early")
        self.pos += 1
        return tok

    def parse(self) -> _Linear:
        if not self.tokens:
            raise QuantityError("empty value")
        value = self.expr()
        if (tok := self.peek()) is not None:
            raise QuantityError(f"unexpected {tok[1]!r}")
        return value

    def expr(self) -> _Linear:
        value = self.term()
        while (tok := self.peek()) is not None and tok[1] in "+-" and tok[0] == "op":
            self.take()
            value = _binary(tok[1], value, self.term())
        return value

    def term(self) -> _Linear:
        value = self.unary()
        while (tok := self.peek()) is not None and tok[0] == "op" and tok[1] in "*/":
            self.take()
            value = _binary(tok[1], value, self.unary())
        return value

    def unary(self) -> _Linear:
        tok = self.peek()
        if tok is not None and tok[0] == "op" and tok[1] in "+-":
            self.take()
            self._deeper()
            inner = self.unary()
            self.depth -= 1
            return (
                inner if tok[1] == "+" else _binary("*", _Linear(Fraction(-1), Fraction(0)), inner)
            )
        return self.atom()

    def atom(self) -> _Linear:
        kind, text = self.take()
        if kind == "num":
            return _Linear(_literal(text), Fraction(0))
        if kind == "name":
            if text == "pi":
                return _Linear(Fraction(0), Fraction(1))
            raise QuantityError(f"unknown name {text!r} (only numbers and pi are allowed)")
        if text == "(":
            self._deeper()
            value = self.expr()
            self.depth -= 1
            if self.take()[1] != ")":
                raise QuantityError("missing ')'")
            return value
        raise QuantityError(f"unexpected {text!r}")

    def _deeper(self) -> None:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise QuantityError(f"the expression is nested more than {MAX_DEPTH} levels deep")


_NON_FINITE = {".nan", "nan", ".inf", "inf", "+.inf", "-.inf", "-inf", "+inf", "infinity"}


def is_non_finite_word(text: str) -> bool:
    return text.strip().lower() in _NON_FINITE


def _literal(text: str) -> Fraction:
    """A decimal literal, exactly, refusing sizes no robot has (before building huge integers)."""
    mantissa, _, exponent = text.lower().partition("e")
    digits = len(mantissa.replace(".", "").lstrip("0"))
    if digits > MAX_DIGITS or (
        exponent and not -MAX_NEGATIVE_EXPONENT <= int(exponent) <= MAX_EXPONENT
    ):
        raise QuantityError(
            f"{text} is out of range (exponents from -{MAX_NEGATIVE_EXPONENT} to {MAX_EXPONENT}, "
            f"magnitudes up to {MAX_MAGNITUDE:g}, at most {MAX_DIGITS} digits)"
        )
    return Fraction(text)


def parse_quantity(text: str) -> Quantity:
    """Read ``text`` (a YAML scalar's source text) as a finite number or π-expression."""
    if text.strip().lower() in _NON_FINITE:
        raise QuantityError("NaN and infinite values are not allowed")
    linear = _Parser(text).parse()
    try:
        value = linear.float()
    except OverflowError:
        value = math.inf
    if not math.isfinite(value) or abs(value) > MAX_MAGNITUDE:
        raise QuantityError(
            f"the value is out of range (|value| must be at most {MAX_MAGNITUDE:g})"
        )
    if linear.inexact is None and linear.r == 0:
        return Quantity(value, linear.p)
    return Quantity(value)


def snap_angle(q: Quantity, tol: float = 1e-12) -> Quantity:
    """A float angle within ``tol`` of a multiple of π/2 becomes that exact multiple."""
    if q.pi_multiple is not None:
        return q
    k = round(q.value / (math.pi / 2))
    if abs(q.value - k * math.pi / 2) <= tol:
        return Quantity(k * math.pi / 2, Fraction(k, 2))
    return q


def near_quarter_turn(q: Quantity, tol: float = 1e-3) -> int | None:
    """k when an inexact angle lies within ``tol`` of k·π/2 (a likely typo for an exact one)."""
    if q.pi_multiple is not None:
        return None
    k = round(q.value / (math.pi / 2))
    return k if abs(q.value - k * math.pi / 2) <= tol else None


def cos_sin(q: Quantity) -> tuple[float, float]:
    """(cos, sin) of an angle, exact for multiples of π/2."""
    k = q.quarter_turns
    if k is not None:
        return ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))[k % 4]
    return math.cos(q.value), math.sin(q.value)
