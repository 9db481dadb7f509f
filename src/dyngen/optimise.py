"""Stage 4, optimise: expressions → straight-line programs ready to print.

Constants are already folded and common subexpressions already shared by the expression
graph (:mod:`dyngen.expr`), so this stage decides *how the DAG is written down*: dead nodes
are dropped, a node used more than once (or a trigonometric call) gets a temporary, and
nodes used once are inlined into their single user while the statement stays short: the
trees the NumPy target prints. For C, :attr:`Program.statements` splits them into one
operation per statement and orders those to keep few temporaries live at once,
deterministically.
"""

from __future__ import annotations

import heapq
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property

from .expr import ADD, CONST, COS, MUL, SIGN, SIN, SUB, SYM, Expr, ancestors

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


@dataclass(frozen=True)
class Program:
    """One generated function's body: temporaries, then the stores into its output arrays."""

    assigns: tuple[Assign, ...]
    stores: tuple[Store, ...]
    used_inputs: frozenset[str]
    op_counts: Mapping[str, int]
    angles: tuple[Term, ...] = ()  # arguments of the Trig slots, in slot order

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

    @cached_property
    def statements(self) -> tuple[Assign | Store, ...]:
        """The program as a compiler should see it: one operation (or one a·b ± c) per
        statement, in an order that keeps few temporaries live at once.

        1. Every inlined operand that is not a product feeding a sum gets its own
           temporary (:func:`_split_for_registers`): an inlined subexpression is computed
           where its user is, which keeps all of its operands live until then.
        2. Greedy list scheduling for register pressure (:func:`_pressure_order`): of the
           statements whose inputs are all known, the next is the one that changes the
           number of live temporaries the least (a temporary dies at its last reader; an
           assignment creates one). Stores come as soon as they pay off.
        3. Ties in step 2 decide a great deal, and no one tie-break order suits every
           function, so seven are tried: graph order and six depth-first orders from the
           stores (:func:`_postorder_rank`). The order kept is the one that makes a
           machine with 16 floating-point registers store the fewest temporaries
           (:func:`_spill_count`); ties go to the first.
        4. A product that only feeds p + q and p - q (or q - p) stays one product also in
           GNU C mode, where the FMA macro is the fused builtin: its later use is written
           p·1 ± q, a fused operation that rounds exactly as p ± q does
           (:func:`_keep_sum_and_difference_products`).

        Deterministic: a pure function of the program. The NumPy target prints
        :attr:`assigns` instead, whose statements are trees: fewer, longer lines cost
        Python less. What the order saves: bench/results/design.md.
        """
        assigns, stores = _split_for_registers(self.assigns, self.stores)
        statements: list[Assign | Store] = [*assigns, *stores]
        reads = [_operands(s.term, []) for s in statements]
        ranks = [list(range(len(statements)))]
        tie_breaks: tuple[tuple[bool, bool, bool], ...] = (
            (False, False, False),
            (False, True, False),
            (True, False, False),
            (True, True, False),
            (False, False, True),
            (True, False, True),
        )
        if len(statements) > MANY_STATEMENTS:  # big trees' regressors: one candidate more only
            tie_breaks = tie_breaks[:1]
        for from_last_store, last_operand_first, largest_first in tie_breaks:
            ranks.append(
                _postorder_rank(
                    statements, reads, from_last_store, last_operand_first, largest_first
                )
            )
        orders = [_pressure_order(statements, reads, rank) for rank in ranks]
        best = min(orders, key=lambda order: _spill_count(order, reads))
        return _keep_sum_and_difference_products([statements[k] for k in best])


#: Above this many statements a function is ordered with two candidates instead of seven:
#: the scheduling time grows faster than the program, and such functions (the regressors of
#: trees with 15+ joints) are not the ones a controller calls at kHz rates. The bundled
#: robots' largest function (the Panda's regressor) has 1476.
MANY_STATEMENTS = 3000

Operand = int | Input | Trig  # a temporary (by index) or a value that lives in memory


def _operands(term: Term, out: list[Operand]) -> list[Operand]:
    """The temporaries (as indices), inputs, sines and cosines a term reads, each once, in
    reading order (literals are immediate operands and do not count)."""
    if isinstance(term, Temp):
        if term.index not in out:
            out.append(term.index)
    elif isinstance(term, Input | Trig):
        if term not in out:
            out.append(term)
    elif isinstance(term, Op):
        for a in term.args:
            _operands(a, out)
    return out


def _postorder_rank(
    statements: Sequence[Assign | Store],
    reads: Sequence[list[Operand]],
    from_last_store: bool,
    last_operand_first: bool,
    largest_first: bool,
) -> list[int]:
    """Each statement's position in a depth-first post-order walk from the stores: in store
    order or from the last store, visiting a statement's operands in reading order, in
    reverse, or the one with the largest expression tree first (Sethi and Ullman's rule
    for trees: the operand that needs more registers goes first)."""
    size = [1] * len(statements)
    if largest_first:
        for k in range(len(statements)):
            size[k] = min(1 + sum(size[t] for t in reads[k] if isinstance(t, int)), 10**6)
    rank = [0] * len(statements)
    seen = [False] * len(statements)
    n = 0
    roots = [k for k, s in enumerate(statements) if isinstance(s, Store)]
    for root in reversed(roots) if from_last_store else roots:
        stack = [(root, False)]
        while stack:
            k, done = stack.pop()
            if done:
                rank[k] = n
                n += 1
                continue
            if seen[k]:
                continue
            seen[k] = True
            stack.append((k, True))
            temps = [t for t in reads[k] if isinstance(t, int)]
            if largest_first:
                temps.sort(key=size.__getitem__)  # the stack pops the largest first
            elif not last_operand_first:
                temps.reverse()  # the stack pops the first operand first
            stack.extend((t, False) for t in temps if not seen[t])
    return rank


def _spill_count(order: Sequence[int], reads: Sequence[list[Operand]], registers: int = 16) -> int:
    """How many temporaries a machine with ``registers`` floating-point registers must store
    to memory to run the statements in ``order``, with Belady's eviction (the value read
    furthest in the future leaves; inputs, sines and cosines are in memory already).

    The yardstick by which :attr:`Program.statements` chooses among candidate orders. It
    does not predict a compiler's count exactly (gcc spills into integer registers, and
    copies around destructive fused multiply-adds), but across the candidates of the
    PUMA's and the Panda's functions it ranks them better than counting loads as well.
    """
    ids: dict[Operand, int] = {}  # operands numbered by first read: deterministic ties
    read = [[ids.setdefault(v, len(ids)) for v in reads[k]] for k in order]
    never = len(order)
    upcoming = [never] * len(ids)
    read_next: list[list[int]] = [[] for _ in order]  # per read, the operand's next read
    for position in range(len(order) - 1, -1, -1):
        read_next[position] = [upcoming[v] for v in read[position]]
        for v in read[position]:
            upcoming[v] = position
    is_temp = [isinstance(v, int) for v in ids]
    next_use = upcoming[:]  # of each operand, as of now
    in_registers: set[int] = set()
    stored = [False] * len(ids)

    def make_room(keep: Sequence[int]) -> None:
        if len(in_registers) < registers:
            return
        candidates = [v for v in in_registers if v not in keep]
        if candidates:  # else: one operand comes from memory
            victim = max(candidates, key=lambda v: (next_use[v], v))
            in_registers.discard(victim)
            if is_temp[victim] and next_use[victim] < never:
                stored[victim] = True

    for position, k in enumerate(order):
        operands = read[position]
        for v in operands:
            if v not in in_registers:
                make_room(operands)
                in_registers.add(v)
        for v, later in zip(operands, read_next[position], strict=True):
            next_use[v] = later
            if later == never:
                in_registers.discard(v)
        defined = ids.get(k)  # temp k is statement k; absent if nothing reads it
        if defined is not None:
            make_room(())
            in_registers.add(defined)
    return sum(stored)


def _split_for_registers(
    assigns: Sequence[Assign], stores: Sequence[Store]
) -> tuple[list[Assign], list[Store]]:
    """The same computation with every inlined operation in a statement of its own, except
    a product that is an operand of a sum or difference (printed as one fused a·b ± c).

    Temporaries are renumbered in graph order: an operand's new statement comes right
    before its user's, so that ties in the scheduler still follow the graph.
    """
    renamed: dict[int, int] = {}
    out: list[Assign] = []

    def hoist(term: Term, stays: bool) -> Term:
        """The term with its operands split out; itself too unless ``stays``."""
        if isinstance(term, Temp):
            return Temp(renamed[term.index])
        if not isinstance(term, Op):
            return term
        sum_ = term.op in (ADD, SUB)
        args = tuple(hoist(a, sum_ and isinstance(a, Op) and a.op == MUL) for a in term.args)
        op = Op(term.op, args)
        if stays:
            return op
        out.append(Assign(len(out), op))
        return Temp(len(out) - 1)

    for a in assigns:
        term = hoist(a.term, True)
        renamed[a.temp] = len(out)
        out.append(Assign(len(out), term))
    split_stores = [Store(s.array, s.index, hoist(s.term, True)) for s in stores]  # appends
    return out, split_stores


def _keep_sum_and_difference_products(
    ordered: list[Assign | Store],
) -> tuple[Assign | Store, ...]:
    """Write the later of the two uses of each product p read only by p + q and p - q (or
    q - p, the same q) as p·1 ± q, which the C printer fuses into one call.

    In GNU C mode gcc contracts a product across statements when every reader adds or
    subtracts it: the pair becomes two fused operations on p's two factors and q, three
    values still live, and each then costs a register copy (without this rewrite GNU C
    builds run more instructions than -std=c99 ones; with it both run the same number:
    bench/results/design.md). A reader that is a call keeps the product; p·1 + q
    rounds exactly as p + q, and the product dies there, so the fused operation overwrites
    it in place. (The off-diagonal pairs ω_x ω_y ± ω̇_z of Khalil's U = S(ω̇) + S(ω)² in
    the Newton-Euler pass are this pattern.)
    """
    products = {
        s.temp
        for s in ordered
        if isinstance(s, Assign) and isinstance(s.term, Op) and s.term.op == MUL
    }
    uses: dict[int, list[tuple[int, Op]]] = {}  # product → (statement, the sum reading it)
    disqualified: set[int] = set()

    def walk(term: Term, position: int, parent: Op | None) -> None:
        if isinstance(term, Temp) and term.index in products:
            if (
                parent is not None
                and parent.op in (ADD, SUB)
                and not any(isinstance(a, Op) and a.op == MUL for a in parent.args)
            ):  # a plain sum
                uses.setdefault(term.index, []).append((position, parent))
            else:
                disqualified.add(term.index)
        elif isinstance(term, Op):
            for a in term.args:
                walk(a, position, term)

    for position, s in enumerate(ordered):
        walk(s.term, position, None)
    rewrite: dict[int, tuple[int, Op]] = {}  # statement → (product, the sum to rewrite)
    for p, readers in uses.items():
        if p in disqualified or len(readers) != 2:
            continue
        (_, first), (position, second) = readers
        q1, q2 = (next((a for a in s.args if a != Temp(p)), None) for s in (first, second))
        if q1 is not None and q1 == q2 and {first.op, second.op} == {ADD, SUB}:
            rewrite.setdefault(position, (p, second))

    def fix(term: Term, p: int, target: Op) -> Term:
        if term is target:
            return Op(
                term.op,
                tuple(Op(MUL, (a, Literal(1.0))) if a == Temp(p) else a for a in term.args),
            )
        if isinstance(term, Op):
            return Op(term.op, tuple(fix(a, p, target) for a in term.args))
        return term

    out: list[Assign | Store] = []
    for position, s in enumerate(ordered):
        if position in rewrite:
            term = fix(s.term, *rewrite[position])
            s = Assign(s.temp, term) if isinstance(s, Assign) else Store(s.array, s.index, term)
        out.append(s)
    return tuple(out)


def _pressure_order(
    statements: Sequence[Assign | Store], operands: Sequence[list[Operand]], rank: Sequence[int]
) -> list[int]:
    """Statement indices in greedy register-pressure order (see :attr:`Program.statements`),
    ties broken by ``rank``; a heap with lazily refreshed priorities, O(N log N)."""
    n_assign = sum(1 for s in statements if isinstance(s, Assign))
    reads = [sorted(t for t in o if isinstance(t, int)) for o in operands]
    readers: dict[int, list[int]] = {}  # temp → statements reading it
    for k, temps in enumerate(reads):
        for t in temps:
            readers.setdefault(t, []).append(k)
    remaining = {t: len(r) for t, r in readers.items()}  # readers not yet placed
    missing = [len(temps) for temps in reads]  # inputs not yet computed
    placed = [False] * len(statements)

    def priority(k: int) -> tuple[int, int, int]:
        creates = 1 if k < n_assign and remaining.get(k, 0) > 0 else 0  # temp k is assign k
        frees = sum(1 for t in reads[k] if remaining[t] == 1)
        return creates - frees, rank[k], k

    heap = [priority(k) for k in range(len(statements)) if missing[k] == 0]
    heapq.heapify(heap)
    out: list[int] = []
    while heap:
        entry = heapq.heappop(heap)
        k = entry[-1]
        if placed[k] or entry != priority(k):  # stale: a better entry was pushed
            continue
        placed[k] = True
        out.append(k)
        for t in reads[k]:
            remaining[t] -= 1
            if remaining[t] == 1:  # its last reader now frees it: a better priority
                last = next(r for r in readers[t] if not placed[r])
                if missing[last] == 0:
                    heapq.heappush(heap, priority(last))
        if k < n_assign:
            for user in readers.get(k, ()):
                missing[user] -= 1
                if missing[user] == 0:
                    heapq.heappush(heap, priority(user))
    assert len(out) == len(statements), "the statements do not form a DAG"
    return out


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
