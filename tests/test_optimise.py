"""How programs are written down for a C compiler: one operation per statement, the order
with the fewest spills, and products a GNU-mode compiler cannot duplicate."""

import math
import random
from fractions import Fraction

import pytest
from conftest import ROOT

from dyngen.emit.c import _spill_count
from dyngen.emit.c import statements as c_statements
from dyngen.emit.printers import CPrinter
from dyngen.expr import ExprGraph
from dyngen.load import load_robot
from dyngen.optimise import Assign, Input, Literal, Op, Store, Temp, Trig, schedule
from dyngen.pipeline import GenerateConfig, code_unit


def c_lines(outputs, symbols):
    program = schedule({"out": outputs}, {"x": symbols})
    printer = CPrinter(fma="F")
    return program, [
        (f"t{s.temp}" if hasattr(s, "temp") else f"out[{s.index}]") + " = " + printer.term(s.term)
        for s in c_statements(program)
    ]


def test_statements_hold_one_operation_or_one_fused_product():
    g = ExprGraph()
    a, b, c, d = (g.symbol(n) for n in "abcd")
    deep = (a + b) * (c - d) + g.sin(a) * (b + c)
    program, lines = c_lines([deep, (a + b) * d], [a, b, c, d])
    assert len(program.assigns) < len(c_statements(program))  # the trees were split
    for s in c_statements(program):
        t = s.term
        if isinstance(t, Op):
            for x in t.args:  # only a product inside a sum stays inlined
                assert not isinstance(x, Op) or (x.op == "mul" and t.op in ("add", "sub"))
    assert any(line.startswith("out[0] = F(") for line in lines), lines


def test_a_product_read_by_a_sum_and_a_difference_stays_one_product():
    """p + q and p - q: the later is written as the fused p*1 - q, so that no compiler can
    turn the pair into two fused operations on a, b and q."""
    g = ExprGraph()
    a, b, q = g.symbol("a"), g.symbol("b"), g.symbol("q")
    p = a * b
    program, lines = c_lines([(p + q) * a, (p - q) * b], [a, b, q])
    products = [s for s in c_statements(program) if isinstance(s.term, Op) and s.term.op == "mul"]
    shared = [s for s in products if s.term.args == (Input("x", 0), Input("x", 1))]
    assert len(shared) == 1
    t = f"t{shared[0].temp}"
    uses = [line for line in lines if t in line.split(" = ", 1)[1]]
    assert len(uses) == 2
    assert sum(f"F({t}, 1.0, " in u or f"F(-{t}, 1.0, " in u for u in uses) == 1, uses


def test_spill_count_is_belady_on_a_small_machine():
    # t0, t1, t2 from inputs, then one statement reads all three
    order = [0, 1, 2, 3]
    reads = [[Input("x", 0)], [Input("x", 1)], [Input("x", 2)], [0, 1, 2]]
    assert _spill_count(order, reads, registers=3) == 0
    assert _spill_count(order, reads, registers=2) == 1
    # a temporary read again much later is the one that leaves
    order = [0, 1, 2, 3, 4]
    reads = [[Input("x", 0)], [Input("x", 1)], [0, 1], [1, 2], [0, 3]]
    assert _spill_count(order, reads, registers=2) == 1


def fma(a, b, c):
    return float(Fraction(a) * Fraction(b) + Fraction(c))  # one rounding


def evaluate_as_printed(statements, angles, inputs):
    """Run statements the way the C printer writes them: a product directly under a sum or
    difference fused (left operand first), every other operation rounded on its own; a
    temporary read before its statement is an error."""
    temps, out = {}, {}

    def value(t):
        if isinstance(t, Literal):
            return t.value
        if isinstance(t, Input):
            return inputs[t.array][t.index]
        if isinstance(t, Trig):
            a = value(angles[t.slot])
            return math.sin(a) if t.kind == "s" else math.cos(a)
        if isinstance(t, Temp):
            return temps[t.index]  # KeyError: read before written
        x = t.args
        if t.op in ("add", "sub"):
            sign = 1.0 if t.op == "add" else -1.0
            if isinstance(x[0], Op) and x[0].op == "mul":
                return fma(value(x[0].args[0]), value(x[0].args[1]), sign * value(x[1]))
            if isinstance(x[1], Op) and x[1].op == "mul":
                return fma(sign * value(x[1].args[0]), value(x[1].args[1]), value(x[0]))
            return value(x[0]) + sign * value(x[1])
        if t.op == "mul":
            return value(x[0]) * value(x[1])
        if t.op == "neg":
            return -value(x[0])
        if t.op == "div":
            return value(x[0]) / value(x[1])
        if t.op == "sign":
            return float((value(x[0]) > 0) - (value(x[0]) < 0))
        raise AssertionError(t.op)

    for s in statements:
        if isinstance(s, Store):
            out[(s.array, s.index)] = value(s.term)
        else:
            assert s.temp not in temps
            temps[s.temp] = value(s.term)
    return out


@pytest.mark.parametrize(
    "robot", ["puma560", *(pytest.param(r, marks=pytest.mark.slow) for r in ("panda", "stanford"))]
)
def test_statements_compute_what_the_program_computes_bit_for_bit(robot):
    """Splitting, reordering and the p*1 rewrite change where values live, never a value."""
    unit = code_unit(load_robot(ROOT / "robots" / f"{robot}.yaml").robot, GenerateConfig())
    rng = random.Random(5)
    for f in unit.functions:
        p = f.program
        inputs = {a: [rng.uniform(-2, 2) for _ in range(64)] for a in ("q", "qd", "qdd", "tau")}
        trees = evaluate_as_printed([*p.assigns, *p.stores], p.angles, inputs)
        split = evaluate_as_printed(c_statements(p), p.angles, inputs)
        assert split.keys() == trees.keys()
        for k, v in trees.items():
            assert split[k] == v or (math.isnan(v) and math.isnan(split[k])), (f.spec.name, k)


def test_block_order_schedules_the_groups_one_after_the_other():
    """Two 3 × 3 outputs built from a chain: grouped by max(row, column), the last first, and
    the block order is a schedule (every temporary before its readers, each statement once)
    in which no store of a group comes before one of an earlier group."""
    from dyngen.emit.c import (
        _operands,
        _postorder_rank,
        _pressure_order,
        _recursion_blocks,
        _split_for_registers,
    )

    g = ExprGraph()
    x = [g.symbol(f"x{k}") for k in range(3)]
    chain = [x[0] * x[1]]
    for k in range(1, 3):
        chain.append(chain[-1] * x[k] + x[k - 1])
    a = [chain[max(r, c)] * x[min(r, c)] for r in range(3) for c in range(3)]
    b = [chain[max(r, c)] + x[r] * x[c] for r in range(3) for c in range(3)]
    program = schedule({"a": a, "b": b}, {"x": x})
    assigns, stores = _split_for_registers(program.assigns, program.stores)
    statements = [*assigns, *stores]
    blocks = _recursion_blocks(statements)
    assert blocks is not None and len(blocks) == 3
    groups = [{max(divmod(statements[k].index, 3)) for k in block} for block in blocks]
    assert groups == [{2}, {1}, {0}]
    assert _recursion_blocks([*assigns, *stores[:9]]) is None  # one output: no groups
    reads = [_operands(s.term, []) for s in statements]
    order = _pressure_order(
        statements, reads, _postorder_rank(statements, reads, *[False] * 3), blocks
    )
    assert sorted(order) == list(range(len(statements)))
    position = {k: p for p, k in enumerate(order)}
    for k, operands in enumerate(reads):
        assert all(position[t] < position[k] for t in operands if isinstance(t, int))
    store_groups = [max(divmod(statements[k].index, 3)) for k in order if k >= len(assigns)]
    assert store_groups == sorted(store_groups, reverse=True)


def test_shared_products_are_computed_inside_both_sums():
    """A product read by exactly two plain sums is fused into both (C only, per function:
    FUSE_SHARED_PRODUCTS) and its statement dropped; one read by anything else, or by
    three sums, stays; ``after`` the schedule a product whose operand would live longer
    stays too. The fused statements compute what the unfused ones do (exact: the small
    integers below round nowhere)."""
    from dyngen.emit.c import FUSE_SHARED_PRODUCTS, _fuse_shared_products, _renumber

    assert set(FUSE_SHARED_PRODUCTS.values()) <= {"before", "after"}
    g = ExprGraph()
    a, b, c, d, e = (g.symbol(n) for n in "abcde")
    shared = (a + b) * c  # read by two sums: fused
    tripled = a * d  # read by three sums: kept
    multiplied = b * e  # also read by a product: kept
    outputs = [
        shared + d,
        e - shared,
        tripled + b,
        tripled - c,
        tripled + e,
        multiplied + a,
        multiplied * c,
    ]
    program = schedule({"out": outputs}, {"x": [a, b, c, d, e]})
    plain = c_statements(program)
    fused = c_statements(program, "before")
    assert c_statements(program, "after") is c_statements(program, "after")  # memoised
    assert c_statements(program) is plain  # the NumPy kernels' order is unchanged

    def values(statements, x):
        temps: dict[int, float] = {}

        def value(t):
            if isinstance(t, Input):
                return x[t.index]
            if isinstance(t, Temp):
                return temps[t.index]
            if isinstance(t, Literal):
                return t.value
            args = [value(u) for u in t.args]
            return {"add": lambda p, q: p + q, "sub": lambda p, q: p - q}.get(
                t.op, lambda p, q: p * q
            )(*args)

        out = {}
        for s in statements:
            if isinstance(s, Store):
                out[s.index] = value(s.term)
            else:
                temps[s.temp] = value(s.term)
        return out

    x = [3.0, -5.0, 7.0, 11.0, -13.0]
    assert values(fused, x) == values(plain, x) == values(c_statements(program, "after"), x)
    products = [s for s in fused if not isinstance(s, Store) and s.term.op == "mul"]
    assert (
        len(products)
        == len([s for s in plain if not isinstance(s, Store) and s.term.op == "mul"]) - 1
    )
    fused_sums = [
        s for s in fused
        if isinstance(s, Store) and any(isinstance(u, Op) and u.op == "mul" for u in s.term.args)
    ]  # fmt: skip
    assert sorted(s.index for s in fused_sums) == [0, 1]
    # after scheduling: a product whose temporary operand dies before its second reader stays
    t0 = Op("add", (Input("x", 0), Input("x", 1)))
    ordered = [
        Assign(0, t0),
        Assign(1, Op("mul", (Temp(0), Input("x", 2)))),
        Store("out", 0, Op("add", (Temp(1), Input("x", 3)))),
        Store("out", 1, Op("sub", (Input("x", 4), Temp(1)))),
    ]
    assert _fuse_shared_products(ordered, live=True) == ordered  # t0 would live longer
    live = [*ordered[:3], Store("out", 1, Op("sub", (Temp(0), Temp(1))))]
    assert len(_fuse_shared_products(live, live=True)) == 3  # t0 is read there anyway
    assigns, stores = _renumber(_fuse_shared_products(ordered, live=False))
    assert [s.temp for s in assigns] == [0] and len(stores) == 2
