"""How programs are written down for a C compiler: one operation per statement, the order
with the fewest spills, and products a GNU-mode compiler cannot duplicate."""

from dyngen.emit.printers import CPrinter
from dyngen.expr import ExprGraph
from dyngen.optimise import Input, Op, _spill_count, schedule


def c_lines(outputs, symbols):
    program = schedule({"out": outputs}, {"x": symbols})
    printer = CPrinter(fma="F")
    return program, [
        (f"t{s.temp}" if hasattr(s, "temp") else f"out[{s.index}]") + " = " + printer.term(s.term)
        for s in program.statements
    ]


def test_statements_hold_one_operation_or_one_fused_product():
    g = ExprGraph()
    a, b, c, d = (g.symbol(n) for n in "abcd")
    deep = (a + b) * (c - d) + g.sin(a) * (b + c)
    program, lines = c_lines([deep, (a + b) * d], [a, b, c, d])
    assert len(program.assigns) < len(program.statements)  # the trees were split
    for s in program.statements:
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
    products = [s for s in program.statements if isinstance(s.term, Op) and s.term.op == "mul"]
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
