"""Stage 5, emit: programs → source files, through one Jinja2 template set per target.

Templates live in the top-level ``templates/`` folder (installed as ``dyngen.templates``);
the printers in :mod:`.printers` turn expressions into each language's syntax. Output is a
pure function of the model and the dyngen version: no dates, no host names, stable order.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from enum import Enum
from importlib import resources

import jinja2

from .. import __version__
from ..derive.base import BaseParameters
from ..derive.regressor import parameter_names
from ..errors import Diagnostic
from ..functions import (
    BASE_REGRESSOR,
    INPUTS,
    JACOBIAN,
    MATRIX,
    POSE,
    REGRESSOR,
    SCALAR,
    SPATIAL,
    Function,
    GeneratedFunction,
)
from ..model import Parameter, Robot
from .printers import CPrinter, NumpyPrinter, UfuncPrinter


class Target(str, Enum):
    C = "c"
    NUMPY = "numpy"
    LATEX = "latex"  # closed-form equations, small robots only (dyngen.closed_form)
    MARKDOWN = "markdown"


CODE_TARGETS = (Target.C, Target.NUMPY)  # written when no target is named


@dataclass(frozen=True)
class CodeUnit:
    """Everything a template set needs: the robot, the symbol prefix and the functions."""

    robot: Robot
    prefix: str
    functions: tuple[GeneratedFunction, ...]
    method: str
    precision: str = "double"  # C only: "double" or "float"
    standard: tuple[float, ...] = ()  # the robot file's standard parameters π
    base: BaseParameters | None = None  # its base parameters, when they exist
    warnings: tuple[Diagnostic, ...] = ()  # what only the derived model reveals
    trig: str = "inline"  # C only: "inline" (libm for huge angles), "libm" or "nolibm"
    omitted: tuple[tuple[str, str], ...] = ()  # (function, why it is left out), for every target
    not_requested: tuple[str, ...] = ()  # functions left out by --functions


_TEMPLATES = {
    Target.C: (
        ("c/dynamics.h.j2", "{prefix}_dynamics.h"),
        ("c/dynamics.c.j2", "{prefix}_dynamics.c"),
    ),
    Target.NUMPY: (("numpy/dynamics.py.j2", "{prefix}_dynamics.py"),),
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


def joint_macros(robot: Robot) -> list[tuple[str, str]]:
    """(joint name, its C macro suffix) per degree of freedom: upper case, other characters
    than letters and digits as '_', a clash between two joints broken by the index."""
    out: list[tuple[str, str]] = []
    seen: set[str] = set()
    for k, name in enumerate(robot.joint_names):
        macro = "".join(c.upper() if c.isascii() and c.isalnum() else "_" for c in name)
        if not macro or macro[0].isdigit():
            macro = f"_{macro}"
        if macro in seen:
            macro = f"{macro}_{k}"
        seen.add(macro)
        out.append((name, macro))
    return out


def output_shape(spec: Function, dof: int, standard: int, base: int) -> str:
    """The NumPy shape of one state's output, as Python source (a pair stacks as (2 N, N))."""
    if spec.kind == SCALAR:
        return "()"
    if spec.second_output is not None:
        return f"({2 * dof}, DOF)"
    return {
        MATRIX: f"(DOF, {dof})",
        REGRESSOR: f"(DOF, {standard})",
        BASE_REGRESSOR: f"(DOF, {base})",
        POSE: "(4, 4)",
        JACOBIAN: "(6, DOF)",
        SPATIAL: "(6,)",
    }.get(spec.kind, "(DOF,)")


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


def _environment() -> jinja2.Environment:
    root = resources.files("dyngen.templates")
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(root)),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        trim_blocks=True,
        lstrip_blocks=True,
        autoescape=False,
    )
    return env


def render(target: Target, unit: CodeUnit) -> dict[str, str]:
    """File name → content for one target."""
    target = Target(target)
    if target in (Target.LATEX, Target.MARKDOWN):
        return _render_equations(target, unit)
    env = _environment()
    printer = (
        CPrinter(unit.precision, f"{unit.prefix.upper()}_FMA")
        if target is Target.C
        else NumpyPrinter()
    )
    context = {
        "robot": unit.robot,
        "prefix": unit.prefix,
        "PREFIX": unit.prefix.upper(),
        "functions": unit.functions,
        "inputs": INPUTS,
        "version": __version__,
        "method": unit.method,
        "printer": printer,
        "real": unit.precision,
        "parameters": unit.robot.parameters,
        "c_signature": lambda f: c_signature(unit.prefix, unit.precision, f),
        "joint_macros": joint_macros(unit.robot),
        "output_shape": lambda spec: output_shape(
            spec, unit.robot.dof, len(unit.standard), unit.base.count if unit.base else 0
        ),
        "literal": printer.literal,
        "trig": unit.trig,
        "kernel": UfuncPrinter().kernel,
        "omitted": dict(unit.omitted),
        "not_requested": unit.not_requested,
        "linking_note": lambda calls: linking_note(unit, calls),
        "two_over_pi": [
            _two_over_pi_words(39 if unit.precision == "double" else 9, s) for s in range(4)
        ],
        "angle_array": _angle_array,
        "standard": unit.standard,
        "standard_names": parameter_names(unit.robot),
        "base": unit.base,
        "base_lines": unit.base.describe(parameter_names(unit.robot)) if unit.base else [],
        "dof": unit.robot.dof,
        "files": _file_map(unit.prefix),
        "source_name": unit.robot.source.replace("\\", "/").rsplit("/", 1)[-1],
        "convention_formula": _CONVENTIONS[unit.robot.convention.value],
        "gravity_text": ", ".join(
            g.name if isinstance(g, Parameter) else repr(float(g)) for g in unit.robot.gravity
        ),
    }
    env.filters["literal"] = printer.literal
    rendered = {}
    # the C source first: the header's linking note lists the libm functions it calls
    for template, name in sorted(_TEMPLATES[target], key=lambda t: t[0].endswith(".h.j2")):
        text = env.get_template(template).render(context)
        rendered[name.format(prefix=unit.prefix)] = text
        if template == "c/dynamics.c.j2":
            context["libm_calls"] = libm_calls(text)
    return {
        name.format(prefix=unit.prefix): rendered[name.format(prefix=unit.prefix)]
        for _, name in _TEMPLATES[target]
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


_CONVENTIONS = {
    "standard": "standard DH (Sciavicco-Siciliano, Spong): A_i = Rz(theta_i + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)",
    "modified": "modified DH (Craig): A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i + q_i) Tz(d_i)",
    "frames": "URDF joint frames: link frame i = parent link frame * T(xyz_i) Rz(yaw_i) Ry(pitch_i) "
    "Rx(roll_i) * M(axis_i, q_i), M a rotation about (revolute) or translation along (prismatic) "
    "the unit axis",
}


def _render_equations(target: Target, unit: CodeUnit) -> dict[str, str]:
    """The closed-form B, C, G, T, U as a LaTeX or Markdown document (up to 3 joints)."""
    from ..closed_form import closed_form, render_latex, render_markdown
    from ..errors import InputError

    robot = unit.robot
    try:
        equations = closed_form(robot)
    except ImportError as exc:  # sympy is an optional extra
        raise InputError([Diagnostic(robot.source, 1, 1, "", str(exc))]) from exc
    except ValueError as exc:
        line, column = robot.links[-1].location
        raise InputError([Diagnostic(robot.source, line, column, "links", str(exc))]) from exc
    if target is Target.LATEX:
        return {f"{unit.prefix}_dynamics.tex": render_latex(robot, equations)}
    return {f"{unit.prefix}_dynamics.md": render_markdown(robot, equations)}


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


def _file_map(prefix: str) -> dict[str, str]:
    return {
        "header": f"{prefix}_dynamics.h",
        "source": f"{prefix}_dynamics.c",
        "module": f"{prefix}_dynamics.py",
    }
