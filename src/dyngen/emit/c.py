"""The C99 backend: file names, the template context, the C-only options and helpers.

``--precision`` (double or float) and ``--trig`` (inline, libm, nolibm) only concern this
target; so do the C prototypes, the header's linking note (which libm functions the source
calls), the table of 2/π bits of the libm-free sincos, and the order the statements are
written in (:func:`statements`: one operation per statement, scheduled for register
pressure, with the GNU C fused multiply-add work-around), which the NumPy target's batch
kernels reuse.
"""

from __future__ import annotations

import heapq
import math
import re
from collections.abc import Sequence
from enum import Enum
from typing import TYPE_CHECKING, Any, cast

from ..expr import ADD, MUL, SUB
from ..functions import BASE, DIMENSIONS, DOF, STANDARD, GeneratedFunction
from ..optimise import Assign, Input, Literal, Op, Program, Store, Temp, Term, Trig
from .printers import CPrinter

if TYPE_CHECKING:
    from . import CodeUnit, Target


class Precision(str, Enum):
    """``--precision``: the C code's floating-point type (float: f-suffixed literals and
    float calls, so nothing is silently promoted to double)."""

    DOUBLE = "double"
    FLOAT = "float"


class Trigonometry(str, Enum):
    """``--trig``: how the C code computes sines and cosines."""

    INLINE = "inline"  # one sincos of all angles; libm only for huge angles, NaN, infinities
    LIBM = "libm"  # sin and cos calls
    NOLIBM = "nolibm"  # inline, and an integer reduction instead of libm for huge angles


#: (template, file name) of the C target, in the order the files are listed
TEMPLATES = (
    ("c/dynamics.h.j2", "{prefix}_dynamics.h"),
    ("c/dynamics.c.j2", "{prefix}_dynamics.c"),
)


def file_names(prefix: str) -> dict[str, str]:
    """The header's and the source's names, as the templates refer to them."""
    return {
        "header": f"{prefix}_dynamics.h",
        "source": f"{prefix}_dynamics.c",
    }


def _angle_array(angles) -> str | None:
    """``q`` or ``&q[2]`` when the angles are consecutive elements of one input array."""
    if not all(isinstance(a, Input) for a in angles):
        return None
    first = angles[0]
    if any(a.array != first.array or a.index != first.index + k for k, a in enumerate(angles)):
        return None
    return first.array if first.index == 0 else f"&{first.array}[{first.index}]"


def output_size(prefix: str, kind: str) -> str:
    """The length of an output array of ``kind`` (:data:`functions.DIMENSIONS`), as a C
    expression of the header's macros: its numbers multiplied out, then the counts."""
    p = prefix.upper()
    macros = {
        DOF: f"{p}_DOF",
        STANDARD: f"{p}_NUM_STANDARD_PARAMETERS",
        BASE: f"{p}_NUM_BASE_PARAMETERS",
    }
    dimensions = DIMENSIONS[kind]
    number = math.prod(d for d in dimensions if isinstance(d, int))
    counts = [macros[d] for d in dimensions if isinstance(d, str)]
    return " * ".join([str(number)] * (number != 1 or not counts) + counts)


def c_signature(prefix: str, real: str, f: GeneratedFunction) -> str:
    """The C prototype of a generated function (without the trailing semicolon)."""
    p = prefix.upper()
    args = [f"const {real} {a}[{p}_{'NUM_PARAMS' if a == 'params' else 'DOF'}]" for a in f.inputs]
    name = f"{prefix}_{f.spec.name}"
    if f.spec.scalar:
        return f"{real} {name}({', '.join(args)})"
    outputs = [f"{real} {o.name}[{output_size(prefix, o.kind)}]" for o in f.spec.outputs]
    return f"void {name}({', '.join([*args, *outputs])})"


def context(unit: CodeUnit, zero_stores: bool = True) -> dict[str, Any]:
    """The C templates' variables: the shared ones and the C-only ones.

    ``zero_stores=False`` (the NumPy module's library only): the functions leave their
    structural zeros (:attr:`Store.zero`) unwritten, and whoever calls them zeroes the output
    arrays first, once per array; the Panda's regressor then stores 283 elements instead of
    686. The C target writes every element: its caller's arrays are its own."""
    from . import shared_context

    real = Precision(unit.precision).value  # the templates read plain strings
    printer = CPrinter(real, f"{unit.prefix.upper()}_FMA")
    return {
        **shared_context(unit, printer),
        "real": real,
        "c_signature": lambda f: c_signature(unit.prefix, real, f),
        "trig": Trigonometry(unit.trig).value,
        "linking_note": lambda calls: linking_note(unit, calls),
        "two_over_pi": [
            _two_over_pi_words(39 if unit.precision == "double" else 9, s) for s in range(4)
        ],
        "angle_array": _angle_array,
        "files": file_names(unit.prefix),
        "statements": lambda program, name: [
            s
            for s in statements(program, FUSE_SHARED_PRODUCTS.get(name))
            if zero_stores or not (isinstance(s, Store) and s.zero)
        ],
        "zero_stores": zero_stores,
    }


def render(target: Target, unit: CodeUnit, zero_stores: bool = True) -> dict[str, str]:
    """File name → content of the header and the source (``zero_stores``: see
    :func:`context`)."""
    from . import environment

    env = environment()
    variables = context(unit, zero_stores)
    env.filters["literal"] = variables["literal"]
    rendered = {}
    # the C source first: the header's linking note lists the libm functions it calls
    for template, name in sorted(TEMPLATES, key=lambda t: t[0].endswith(".h.j2")):
        text = env.get_template(template).render(variables)
        rendered[name.format(prefix=unit.prefix)] = text
        if template == "c/dynamics.c.j2":
            variables["libm_calls"] = libm_calls(text)
    return {
        name.format(prefix=unit.prefix): rendered[name.format(prefix=unit.prefix)]
        for _, name in TEMPLATES
    }


# <math.h> functions (C99 7.12) that generated code might call, double and float forms
_LIBM = (
    "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh", "exp", "log",
    "log10", "pow", "sqrt", "cbrt", "hypot", "fabs", "floor", "ceil", "fmod", "round", "trunc",
    "rint", "nearbyint", "lrint", "copysign", "fmin", "fmax",
)  # fmt: skip
_LIBM_CALL = re.compile(r"\b(" + "|".join(f"{f}f?" for f in _LIBM) + r")\s*\(")


def linking_note(unit: CodeUnit, calls: list[str]) -> list[str]:
    """What the C header says about linking: -lm exactly when the source calls libm."""
    p, fma = unit.prefix.upper(), "fma" if unit.precision == "double" else "fmaf"
    fast = "FP_FAST_FMA" + ("F" if unit.precision == "float" else "")
    if not calls:
        return [
            "Linking: no library is needed under gcc and clang. Another compiler that defines",
            f"  {fast} calls C99's {fma}() for {p}_FMA: link with -lm there (or define {p}_NO_FMA).",
            f"  For example: cc -std=c99 -O2 -c {unit.prefix}_dynamics.c && "
            f"cc app.o {unit.prefix}_dynamics.o",
        ]
    lines = [f"Linking: link with -lm (libm): the code calls {', '.join(calls)} from <math.h>"]
    if unit.trig == "inline" and {"sin", "sinf"} & set(calls):
        limit = "1e5" if unit.precision == "double" else "1e4"
        lines[-1] += ","
        lines.append(
            f"  sin and cos only for angles {unit.prefix}_sincos does not reduce itself"
            f" (beyond {limit} rad, NaN, infinite)."
        )
    else:
        lines[-1] += "."
    return [
        *lines,
        f"  Under gcc and clang {p}_FMA is __builtin_{fma}; another compiler that defines",
        f"  {fast} calls C99's {fma}(), also in libm.",
        f"  For example: cc -std=c99 -O2 -c {unit.prefix}_dynamics.c && "
        f"cc app.o {unit.prefix}_dynamics.o -lm",
    ]


def libm_calls(source: str) -> list[str]:
    """The <math.h> functions a C source calls, outside comments and preprocessor lines
    (``fma``, which only the FMA macro's non-GNU branch calls, is the header's own note)."""
    code = re.sub(r"/\*.*?\*/", " ", source, flags=re.S)
    code = "\n".join(line for line in code.splitlines() if not line.lstrip().startswith("#"))
    return sorted({m.group(1) for m in _LIBM_CALL.finditer(code)})


def _two_over_pi_words(count: int, shift: int = 0) -> list[str]:
    """``count`` 32-bit words of the bit string "64 zero bits, then the bits of 2/pi after the
    binary point", from its bit 8 ``shift`` on, as C literals, for the libm-free sincos
    (--trig nolibm; four copies, shift 0..3, let it read a window starting at any byte): word i
    is floor(2^(32 (i + 1) + 8 shift - 64) 2/pi) mod 2^32, with pi from Machin's formula,
    pi = 16 atan(1/5) - 4 atan(1/239), in integers (40 guard bits)."""

    def arctan_inv(x: int, one: int) -> int:  # atan(1/x) * one, by its alternating series
        total = term = one // x
        n, sign = 1, -1
        while term:
            term //= x * x
            n += 2
            total += sign * (term // n)
            sign = -sign
        return total

    bits = 32 * count + 8 * shift - 64  # bits of 2/pi in the last word's end
    one = 1 << (bits + 40)
    pi = 4 * (4 * arctan_inv(5, one) - arctan_inv(239, one))  # pi * one
    value = (1 << (bits + 1)) * one // pi  # floor(2/pi * 2^bits)
    words = [(value >> (32 * (count - 1 - i))) & 0xFFFFFFFF for i in range(count)]
    return [f"0x{w:08x}u" for w in words]


# -- statement order ----------------------------------------------------------------------
def statements(program: Program, fuse: str | None = None) -> tuple[Assign | Store, ...]:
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
       stores (:func:`_postorder_rank`); for a function of two or more N × N outputs
       (the derivatives), an eighth schedules the stores in groups, those of the last
       row and column first (:func:`_recursion_blocks`). The order kept is the one that
       makes a machine with 16 floating-point registers store the fewest temporaries
       (:func:`_spill_count`); ties go to the first.
    4. C only, for the functions of :data:`FUSE_SHARED_PRODUCTS` (``fuse``): a product
       read by exactly two plain sums is computed inside each of them, two fused
       operations instead of a product and two sums (:func:`_fuse_shared_products`).
    5. A product that only feeds p + q and p - q (or q - p) stays one product also in
       GNU C mode, where the FMA macro is the fused builtin: its later use is written
       p·1 ± q, a fused operation that rounds exactly as p ± q does
       (:func:`_keep_sum_and_difference_products`).

    Deterministic: a pure function of the program. The NumPy target prints
    :attr:`Program.assigns` instead, whose statements are trees: fewer, longer lines cost
    Python less (its batched kernels, :class:`.printers.UfuncPrinter`, reuse this order for
    their buffers). What the order saves: bench/results/design.md.
    """
    memo = program.memo
    key = "c statements" if fuse is None else f"c statements, products fused {fuse}"
    if key not in memo:  # computed once per program (C and the NumPy kernels)
        memo[key] = _order_statements(program, fuse)
    return cast(tuple[Assign | Store, ...], memo[key])


#: Function name → when :func:`statements` fuses shared products into their sums (C only):
#: "before" the scheduling (any operands) or "after" it (only where the product's temporary
#: operands are read again at or after its last reader anyway: no lifetime grows). Measured
#: (callgrind instructions per call, bench/instructions.py), before -> after:
#: ∂τ/∂(q, q̇) "before" Panda 3707 -> 3652, PUMA 1997 -> 1911 ("after": 3698, 1927);
#: ∂q̈/∂(q, q̇) "after" Panda 5871 -> 5855, PUMA 3312 -> 3278 ("before": 5912, 3291);
#: B "before" Panda 630 -> 610, PUMA 301 -> 296 ("after": 610, 300). Not listed as neither
#: helps both robots: C (before: Panda 2140, PUMA 1046; after: 2072, 1023; unfused 2059,
#: 1040), C q̇ (before 731, 462; after 753, 453; unfused 748, 460), τ (before 747, 622;
#: after 749, 612; unfused 746, 612), h (716, 532 either way, as unfused).
FUSE_SHARED_PRODUCTS = {
    "mass_matrix": "before",
    "inverse_dynamics_derivatives": "before",
    "forward_dynamics_derivatives": "after",
}


def _order_statements(program: Program, fuse: str | None = None) -> tuple[Assign | Store, ...]:
    """:func:`statements`, computed."""
    assigns, stores = _split_for_registers(program.assigns, program.stores)
    if fuse == "before":
        assigns, stores = _renumber(_fuse_shared_products([*assigns, *stores], live=False))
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
            _postorder_rank(statements, reads, from_last_store, last_operand_first, largest_first)
        )
    orders = [_pressure_order(statements, reads, rank) for rank in ranks]
    blocks = _recursion_blocks(statements)
    if blocks is not None and len(statements) <= MANY_STATEMENTS:
        orders.append(_pressure_order(statements, reads, ranks[1], blocks))
    best = min(orders, key=lambda order: _spill_count(order, reads))
    ordered = [statements[k] for k in best]
    if fuse == "after":
        ordered = _fuse_shared_products(ordered, live=True)
    return _keep_sum_and_difference_products(ordered)


def _fuse_shared_products(statements: Sequence[Assign | Store], live: bool) -> list[Assign | Store]:
    """The statements with each product p = a·b of two operands (no inlined operation)
    that exactly two plain sums read, p ± q and r ± p (nothing else reads it, neither sum
    fuses another product), computed inside both: fused a·b ± q and r ± a·b, and p's
    statement dropped.

    A product and two sums become two fused multiply-adds (the C printer's FMA macro; gcc
    does not merge the two products back: a fused call has no separate product to share).
    Each fused call rounds a·b ± q once instead of twice, as every other fused a·b ± c.
    With ``live`` (an order already scheduled), only where a and b, if temporaries, are
    read at or after p's second reader anyway, so that no value lives longer. Temporaries
    keep their numbers (p's number becomes unused).
    """
    products: dict[int, Op] = {}
    for s in statements:
        if isinstance(s, Assign):
            t = s.term
            if isinstance(t, Op) and t.op == MUL and not any(isinstance(x, Op) for x in t.args):
                products[s.temp] = t
    readers: dict[int, list[int]] = {}  # product → the plain sums that read it
    shared: set[int] = set()  # products read by anything else
    last_read: dict[int, int] = {}
    for k, s in enumerate(statements):
        t = s.term
        plain = (
            isinstance(t, Op)
            and t.op in (ADD, SUB)
            and not any(isinstance(x, Op) for x in t.args)
            and t.args[0] != t.args[1]
        )
        for x in _operands(t, []):
            if isinstance(x, int):
                last_read[x] = k
                if x in products:
                    if plain:
                        readers.setdefault(x, []).append(k)
                    else:
                        shared.add(x)
    hosts: dict[int, int] = {}  # sum statement → the product computed in it
    for p in sorted(readers):
        sums = readers[p]
        if p in shared or len(sums) != 2 or any(k in hosts for k in sums):
            continue  # a sum t1 + t2 of two such products fuses the first only
        if live and any(
            isinstance(x, Temp) and last_read[x.index] < sums[-1] for x in products[p].args
        ):
            continue
        for k in sums:
            hosts[k] = p
    dropped = set(hosts.values())
    out: list[Assign | Store] = []
    for k, s in enumerate(statements):
        if isinstance(s, Assign) and s.temp in dropped:
            continue
        if k in hosts:
            p = hosts[k]
            assert isinstance(s.term, Op)
            term = Op(s.term.op, tuple(products[p] if a == Temp(p) else a for a in s.term.args))
            s = Assign(s.temp, term) if isinstance(s, Assign) else Store(s.array, s.index, term)
        out.append(s)
    return out


def _renumber(statements: Sequence[Assign | Store]) -> tuple[list[Assign], list[Store]]:
    """Assignments (numbered 0, 1, … in order, as the scheduler expects: temporary k is
    statement k) and stores, with every reference renamed accordingly."""
    renamed: dict[int, int] = {}

    def rename(term: Term) -> Term:
        if isinstance(term, Temp):
            return Temp(renamed[term.index])
        if isinstance(term, Op):
            return Op(term.op, tuple(rename(a) for a in term.args))
        return term

    assigns: list[Assign] = []
    stores: list[Store] = []
    for s in statements:
        if isinstance(s, Assign):
            term = rename(s.term)
            renamed[s.temp] = len(assigns)
            assigns.append(Assign(len(assigns), term))
        else:
            stores.append(Store(s.array, s.index, rename(s.term)))
    return assigns, stores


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

    The yardstick by which :func:`statements` chooses among candidate orders. It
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


def _recursion_blocks(statements: Sequence[Assign | Store]) -> list[list[int]] | None:
    """For a function whose outputs are two or more N × N matrices (N > 1), its stores
    grouped by max(row, column), the largest first; otherwise None.

    In a recursion over the tree that fills such matrices from the tips to the base (∂τ/∂q
    and ∂τ/∂q̇: body k's step yields column k above the diagonal and row k left of it), the
    group of k holds what body k's step yields, so scheduling the groups one after the other
    (:func:`_pressure_order` with ``blocks``) follows the backward pass body by body, and
    the values of one step die before the next one's are made. Measured (instructions per
    call, one candidate more): ∂τ/∂(q, q̇) Panda 4003 -> 3953, PUMA 2073 -> 2031; for the
    Christoffel matrix (one output) the Panda's went 2059 -> 2155, hence two outputs or more.
    """
    counts: dict[str, int] = {}
    for s in statements:
        if isinstance(s, Store):
            counts[s.array] = counts.get(s.array, 0) + 1
    sizes = {math.isqrt(c) for c in counts.values()}
    if len(counts) < 2 or len(sizes) != 1 or any(math.isqrt(c) ** 2 != c for c in counts.values()):
        return None
    n = sizes.pop()
    if n < 2:
        return None
    groups: dict[int, list[int]] = {}
    for k, s in enumerate(statements):
        if isinstance(s, Store):
            row, column = divmod(s.index, n)
            groups.setdefault(max(row, column), []).append(k)
    return [groups[g] for g in sorted(groups, reverse=True)]


def _pressure_order(
    statements: Sequence[Assign | Store],
    operands: Sequence[list[Operand]],
    rank: Sequence[int],
    blocks: Sequence[Sequence[int]] | None = None,
) -> list[int]:
    """Statement indices in greedy register-pressure order (see :func:`statements`),
    ties broken by ``rank``; a heap with lazily refreshed priorities, O(N log N).

    With ``blocks`` (groups of stores covering all of them), the groups are scheduled one
    after the other: each time, greedily, the statements its stores need that are not yet
    placed (what they need is known: every statement is needed by some store).
    """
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

    wanted = [True] * len(statements)  # in the current block's cone
    out: list[int] = []
    for block in [range(len(statements))] if blocks is None else blocks:
        if blocks is not None:
            wanted = [False] * len(statements)
            stack = [k for k in block if not placed[k]]
            while stack:
                k = stack.pop()
                if not wanted[k]:
                    wanted[k] = True
                    stack.extend(t for t in reads[k] if not placed[t] and not wanted[t])
        heap = [
            priority(k) for k in range(len(statements))
            if wanted[k] and not placed[k] and missing[k] == 0
        ]  # fmt: skip
        heapq.heapify(heap)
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
                    if missing[last] == 0 and wanted[last]:
                        heapq.heappush(heap, priority(last))
            if k < n_assign:
                for user in readers.get(k, ()):
                    missing[user] -= 1
                    if missing[user] == 0 and wanted[user]:
                        heapq.heappush(heap, priority(user))
    assert len(out) == len(statements), "the statements do not form a DAG"
    return out
