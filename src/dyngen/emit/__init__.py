"""Stage 5, emit: programs → source files, one backend module per target.

The target-neutral part lives here: :class:`CodeUnit` (what every target renders), the
:class:`Target` names, the context every template set shares and :func:`render`, which
dispatches to the target's backend: :mod:`.c` (C99: its context, file names, statement
order, precision and trigonometry options), :mod:`.numpy` (the NumPy module) and
:mod:`.equations` (closed-form LaTeX and Markdown). A new target is one backend module and
one template folder. Templates live in the top-level ``templates/`` folder (installed as
``dyngen.templates``, every ``**/*.j2``); the printers in :mod:`.printers` turn expressions
into each language's syntax. Output is a pure function of the model and the dyngen version:
no dates, no host names, stable order.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from enum import Enum
from importlib import resources
from typing import TYPE_CHECKING, Any

import jinja2

from .. import __version__
from ..derive.base import BaseParameters
from ..derive.regressor import parameter_names
from ..errors import Diagnostic
from ..functions import INPUTS, GeneratedFunction
from ..model import Parameter, Robot
from .c import Precision, Trigonometry
from .printers import Printer

if TYPE_CHECKING:
    from ..closed_form import ClosedForm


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
    precision: Precision = Precision.DOUBLE  # C only
    standard: tuple[float, ...] = ()  # the robot file's standard parameters π
    base: BaseParameters | None = None  # its base parameters, when they exist
    warnings: tuple[Diagnostic, ...] = ()  # what only the derived model reveals
    trig: Trigonometry = Trigonometry.INLINE  # C only
    omitted: tuple[tuple[str, str], ...] = ()  # (function, why it is left out), for every target
    not_requested: tuple[str, ...] = ()  # functions left out by --functions
    equations: ClosedForm | None = None  # the simplified closed form, for latex and markdown
    # what a backend derives from the whole unit once per run (the library's C sources, which
    # the module's id and the --compile build both need)
    memo: dict[str, object] = field(default_factory=dict, init=False, compare=False, repr=False)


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


def environment() -> jinja2.Environment:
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


def shared_context(unit: CodeUnit, printer: Printer) -> dict[str, Any]:
    """The template variables every code target's templates read (each backend adds its own)."""
    return {
        "robot": unit.robot,
        "prefix": unit.prefix,
        "PREFIX": unit.prefix.upper(),
        "functions": unit.functions,
        "inputs": INPUTS,
        "version": __version__,
        "method": unit.method,
        "printer": printer,
        "parameters": unit.robot.parameters,
        "joint_macros": joint_macros(unit.robot),
        "literal": printer.literal,
        "omitted": dict(unit.omitted),
        "not_requested": unit.not_requested,
        "standard": unit.standard,
        "standard_names": parameter_names(unit.robot),
        "base": unit.base,
        "base_lines": unit.base.describe(parameter_names(unit.robot)) if unit.base else [],
        "dof": unit.robot.dof,
        "source_name": unit.robot.source.replace("\\", "/").rsplit("/", 1)[-1],
        "convention_formula": _CONVENTIONS[unit.robot.convention.value],
        "gravity_text": ", ".join(
            g.name if isinstance(g, Parameter) else repr(float(g)) for g in unit.robot.gravity
        ),
    }


#: the backend module of each target: it has ``render(target, unit) -> {file name: text}``
BACKENDS = {
    Target.C: "c",
    Target.NUMPY: "numpy",
    Target.LATEX: "equations",
    Target.MARKDOWN: "equations",
}


def render(target: Target, unit: CodeUnit) -> dict[str, str]:
    """File name → content for one target, by that target's backend."""
    target = Target(target)
    backend = importlib.import_module(f"{__name__}.{BACKENDS[target]}")
    files: dict[str, str] = backend.render(target, unit)
    return files


_CONVENTIONS = {
    "standard": "standard DH (Sciavicco-Siciliano, Spong): A_i = Rz(theta_i + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)",
    "modified": "modified DH (Craig): A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i + q_i) Tz(d_i)",
    "frames": "URDF joint frames: link frame i = parent link frame * T(xyz_i) Rz(yaw_i) Ry(pitch_i) "
    "Rx(roll_i) * M(axis_i, q_i), M a rotation about (revolute) or translation along (prismatic) "
    "the unit axis",
}
