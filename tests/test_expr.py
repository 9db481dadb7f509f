"""The expression graph folds, shares and differentiates correctly."""

import math
import random

import pytest

from dyngen.expr import ExprGraph, derivative, evaluate, operation_count


@pytest.fixture
def g():
    return ExprGraph()


def test_identities_fold(g):
    x = g.symbol("x")
    assert x + 0 is x and 0 + x is x and x * 1 is x and (x * 0).is_const(0.0)
    assert -(-x) is x  # noqa: B002 and (x - x).is_const(0.0)
    assert (2 * (3 * x)) is (6 * x)
    assert (g.const(2) * g.const(4)).is_const(8.0)


def test_hash_consing_shares_nodes(g):
    x, y = g.symbol("x"), g.symbol("y")
    assert x * y is y * x  # commutative canonical order
    assert g.sin(x) is g.sin(x)
    assert (x * -2.0) is -(2.0 * x)
    before = len(g.nodes)
    _ = (x * y + g.sin(x)) * (x * y + g.sin(x))
    assert len(g.nodes) - before == 2  # one add, one mul: the rest already existed


def test_a_difference_and_its_mirror_share_one_node(g):
    x, y = g.symbol("x"), g.symbol("y")
    d = x - y
    assert (y - x).op == "neg" and (y - x).args[0] is d
    assert operation_count([d, y - x]) == {"sub": 1, "neg": 1}
    assert (x + (y - x)).op == "sub"  # the negation folds into its reader: x - (x - y)


def test_operation_count_counts_shared_nodes_once(g):
    x, y = g.symbol("x"), g.symbol("y")
    s = x * y + x
    assert operation_count([s * s, s]) == {"mul": 2, "add": 1}


def random_expression(g, rng, symbols, depth):
    if depth == 0 or rng.random() < 0.2:
        return rng.choice(symbols) if rng.random() < 0.7 else g.const(rng.uniform(-2, 2))
    op = rng.choice(["add", "sub", "mul", "neg", "sin", "cos"])
    a = random_expression(g, rng, symbols, depth - 1)
    if op in ("neg", "sin", "cos"):
        return getattr(g, op)(a)
    return getattr(g, op)(a, random_expression(g, rng, symbols, depth - 1))


PY = {
    "add": lambda a, b: a + b,
    "sub": lambda a, b: a - b,
    "mul": lambda a, b: a * b,
    "neg": lambda a: -a,
    "sin": math.sin,
    "cos": math.cos,
}


def naive(node, env):
    """Tree-walking evaluation, independent of evaluate()'s topological pass."""
    if node.op == "const":
        return node.value
    if node.op == "sym":
        return env[node.value]
    return PY[node.op](*(naive(a, env) for a in node.args))


@pytest.mark.parametrize("seed", range(20))
def test_folding_preserves_value_and_derivative(g, seed):
    rng = random.Random(seed)
    symbols = [g.symbol(n) for n in "xyz"]
    e = random_expression(g, rng, symbols, 5)
    env = {n: rng.uniform(-1.5, 1.5) for n in "xyz"}
    assert evaluate([e], env)[0] == pytest.approx(naive(e, env), rel=1e-12, abs=1e-12)
    # directional derivative against a central difference of the same function
    tangent = {s: rng.uniform(-1, 1) for s in symbols}
    d = evaluate(derivative([e], tangent), env)[0]
    h = 1e-6
    plus = {n: env[n] + h * tangent[g.symbol(n)] for n in "xyz"}
    minus = {n: env[n] - h * tangent[g.symbol(n)] for n in "xyz"}
    fd = (naive(e, plus) - naive(e, minus)) / (2 * h)
    assert d == pytest.approx(fd, rel=1e-6, abs=1e-6)
