"""The NumPy backend: the module's file name and its template context.

The module broadcasts over leading axes and also runs on JAX arrays and CasADi symbols
(see templates/numpy/dynamics.py.j2); its statements are printed by :mod:`.printers`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from ..functions import (
    BASE,
    DIMENSIONS,
    DOF,
    MATRIX,
    STANDARD,
    Function,
)
from .printers import NumpyPrinter, UfuncPrinter

if TYPE_CHECKING:
    from . import CodeUnit, Target

#: (template, file name) of the NumPy target
TEMPLATES = (("numpy/dynamics.py.j2", "{prefix}_dynamics.py"),)


def module_name(prefix: str) -> str:
    """The module's file name."""
    return TEMPLATES[0][1].format(prefix=prefix)


def _sizes(dof: int, standard: int, base: int) -> dict[str, tuple[int, str]]:
    """Per output kind (:data:`functions.DIMENSIONS`): its element count and the NumPy shape
    of one state's value, as source (N written as the module's DOF)."""
    counts = {DOF: dof, STANDARD: standard, BASE: base}
    sizes = {}
    for kind, dimensions in DIMENSIONS.items():
        shape = [counts[d] if isinstance(d, str) else d for d in dimensions]
        text = ["DOF" if d == DOF else str(n) for d, n in zip(dimensions, shape, strict=True)]
        sizes[kind] = (math.prod(shape), f"({', '.join(text)}{',' if len(text) == 1 else ''})")
    return sizes


def stacked(spec: Function) -> bool:
    """Several N x N outputs (the derivative pairs): the module stacks them along the first
    axis, (2 N, N), and returns the halves."""
    return len(spec.outputs) > 1 and all(o.kind == MATRIX for o in spec.outputs)


def output_shape(spec: Function, dof: int, standard: int, base: int) -> str:
    """The NumPy shape of one state's output, as Python source: its own shape for one output,
    (2 N, N) for a stacked pair, and for other outputs (the control terms) their elements one
    after the other, (total,), which :func:`output_parts` splits."""
    if spec.scalar:
        return "()"
    if stacked(spec):
        return f"({len(spec.outputs) * dof}, DOF)"
    sizes = _sizes(dof, standard, base)
    if len(spec.outputs) > 1:
        return f"({sum(sizes[o.kind][0] for o in spec.outputs)},)"
    return sizes[spec.outputs[0].kind][1]


def output_parts(spec: Function, dof: int, standard: int, base: int) -> str | None:
    """For a function of several outputs that are not a stacked pair, Python source of
    ((start, stop, shape), ...): where each output's elements lie in the flat result (row-major)
    and its shape for one state; None for other functions."""
    if len(spec.outputs) < 2 or stacked(spec):
        return None
    sizes = _sizes(dof, standard, base)
    parts, start = [], 0
    for o in spec.outputs:
        size, shape = sizes[o.kind]
        parts.append(f"({start}, {start + size}, {shape})")
        start += size
    return f"({', '.join(parts)})"


def context(unit: CodeUnit) -> dict[str, Any]:
    """The NumPy template's variables: the shared ones and the NumPy-only ones."""
    from . import shared_context

    printer = NumpyPrinter()
    sizes = (unit.robot.dof, len(unit.standard), unit.base.count if unit.base else 0)
    return {
        **shared_context(unit, printer),
        "output_shape": lambda spec: output_shape(spec, *sizes),
        "output_parts": lambda spec: output_parts(spec, *sizes),
        "stacked": stacked,
        "kernel": UfuncPrinter().kernel,
    }


def render(target: Target, unit: CodeUnit) -> dict[str, str]:
    """File name → content of the module."""
    from . import environment
    from .library import (
        DEFAULT_SUFFIX,
        ID_PLACEHOLDER,
        SUFFIXES,
        library_id,
        library_stem,
        skips_zeros,
        sources,
    )

    env = environment()
    variables = context(unit)
    variables["library_stem"] = library_stem(unit.prefix)  # the module adds its platform's suffix
    variables["library_suffixes"] = (SUFFIXES, DEFAULT_SUFFIX)
    variables["library_id"] = ID_PLACEHOLDER
    variables["skips_zeros"] = skips_zeros  # the library's C leaves those zeros unwritten
    env.filters["literal"] = variables["literal"]
    files = {}
    for template, name in TEMPLATES:
        text = env.get_template(template).render(variables)
        identifier = library_id(text, sources(unit))  # the library's C as it would be built
        files[name.format(prefix=unit.prefix)] = text.replace(ID_PLACEHOLDER, identifier)
    return files
