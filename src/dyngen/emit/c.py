"""The C99 backend: file names, the template context, the C-only options and helpers.

``--precision`` (double or float) and ``--trig`` (inline, libm, nolibm) only concern this
target; so do the C prototypes, the header's linking note (which libm functions the source
calls) and the table of 2/π bits of the libm-free sincos.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Any

from ..functions import (
    BASE_REGRESSOR,
    JACOBIAN,
    MATRIX,
    POSE,
    REGRESSOR,
    SCALAR,
    SPATIAL,
    GeneratedFunction,
)
from .printers import CPrinter

if TYPE_CHECKING:
    from . import CodeUnit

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
    from ..optimise import Input

    if not all(isinstance(a, Input) for a in angles):
        return None
    first = angles[0]
    if any(a.array != first.array or a.index != first.index + k for k, a in enumerate(angles)):
        return None
    return first.array if first.index == 0 else f"&{first.array}[{first.index}]"


def output_size(prefix: str, kind: str) -> str:
    """The length of an output array of ``kind``, as a C expression of the header's macros."""
    p = prefix.upper()
    return {
        MATRIX: f"{p}_DOF * {p}_DOF",
        REGRESSOR: f"{p}_DOF * {p}_NUM_STANDARD_PARAMETERS",
        BASE_REGRESSOR: f"{p}_DOF * {p}_NUM_BASE_PARAMETERS",
        POSE: "16",
        JACOBIAN: f"6 * {p}_DOF",
        SPATIAL: "6",
    }.get(kind, f"{p}_DOF")


def c_signature(prefix: str, real: str, f: GeneratedFunction) -> str:
    """The C prototype of a generated function (without the trailing semicolon)."""
    p = prefix.upper()
    args = [f"const {real} {a}[{p}_{'NUM_PARAMS' if a == 'params' else 'DOF'}]" for a in f.inputs]
    name = f"{prefix}_{f.spec.name}"
    if f.spec.kind == SCALAR:
        return f"{real} {name}({', '.join(args)})"
    size = output_size(prefix, f.spec.kind)
    outputs = [f"{real} {output}[{size}]" for output in f.spec.outputs]
    return f"void {name}({', '.join([*args, *outputs])})"


def context(unit: CodeUnit) -> dict[str, Any]:
    """The C templates' variables: the shared ones and the C-only ones."""
    from . import shared_context

    printer = CPrinter(unit.precision, f"{unit.prefix.upper()}_FMA")
    return {
        **shared_context(unit, printer),
        "real": unit.precision,
        "c_signature": lambda f: c_signature(unit.prefix, unit.precision, f),
        "trig": unit.trig,
        "linking_note": lambda calls: linking_note(unit, calls),
        "two_over_pi": _two_over_pi_words(39 if unit.precision == "double" else 9),
        "angle_array": _angle_array,
        "files": file_names(unit.prefix),
    }


def render(unit: CodeUnit) -> dict[str, str]:
    """File name → content of the header and the source."""
    from . import environment

    env = environment()
    variables = context(unit)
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


def _two_over_pi_words(count: int) -> list[str]:
    """The first ``count`` 32-bit words of 64 zero bits followed by the bits of 2/pi, as C
    literals, for the libm-free sincos (--trig nolibm): floor(2^(32 (count - 2)) 2/pi) with pi
    from Machin's formula, pi = 16 atan(1/5) - 4 atan(1/239), in integers (40 guard bits)."""

    def arctan_inv(x: int, one: int) -> int:  # atan(1/x) * one, by its alternating series
        total = term = one // x
        n, sign = 1, -1
        while term:
            term //= x * x
            n += 2
            total += sign * (term // n)
            sign = -sign
        return total

    bits = 32 * (count - 2)
    one = 1 << (bits + 40)
    pi = 4 * (4 * arctan_inv(5, one) - arctan_inv(239, one))  # pi * one
    value = (1 << (bits + 1)) * one // pi  # floor(2/pi * 2^bits)
    words = [0, 0] + [(value >> (32 * (count - 3 - k))) & 0xFFFFFFFF for k in range(count - 2)]
    return [f"0x{w:08x}u" for w in words]
