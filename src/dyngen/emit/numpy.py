"""The NumPy backend: the module's file name and its template context.

The module broadcasts over leading axes and also runs on JAX arrays and CasADi symbols
(see templates/numpy/dynamics.py.j2); its statements are printed by :mod:`.printers`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ..functions import BASE_REGRESSOR, JACOBIAN, MATRIX, POSE, REGRESSOR, SCALAR, SPATIAL, Function
from .printers import NumpyPrinter, UfuncPrinter

if TYPE_CHECKING:
    from . import CodeUnit, Target

#: (template, file name) of the NumPy target
TEMPLATES = (("numpy/dynamics.py.j2", "{prefix}_dynamics.py"),)


def module_name(prefix: str) -> str:
    """The module's file name."""
    return TEMPLATES[0][1].format(prefix=prefix)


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


def context(unit: CodeUnit) -> dict[str, Any]:
    """The NumPy template's variables: the shared ones and the NumPy-only ones."""
    from . import shared_context

    printer = NumpyPrinter()
    return {
        **shared_context(unit, printer),
        "output_shape": lambda spec: output_shape(
            spec, unit.robot.dof, len(unit.standard), unit.base.count if unit.base else 0
        ),
        "kernel": UfuncPrinter().kernel,
    }


def render(target: Target, unit: CodeUnit) -> dict[str, str]:
    """File name → content of the module."""
    from . import environment
    from .library import DEFAULT_SUFFIX, ID_PLACEHOLDER, SUFFIXES, library_stem, module_id

    env = environment()
    variables = context(unit)
    variables["library_stem"] = library_stem(unit.prefix)  # the module adds its platform's suffix
    variables["library_suffixes"] = (SUFFIXES, DEFAULT_SUFFIX)
    variables["library_id"] = ID_PLACEHOLDER
    env.filters["literal"] = variables["literal"]
    files = {}
    for template, name in TEMPLATES:
        text = env.get_template(template).render(variables)
        files[name.format(prefix=unit.prefix)] = text.replace(ID_PLACEHOLDER, module_id(text))
    return files
