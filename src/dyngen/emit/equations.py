"""The closed-form targets: B, C, G, T and U as LaTeX or Markdown (robots of up to 3 joints)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..errors import Diagnostic

if TYPE_CHECKING:
    from . import CodeUnit, Target


def render(target: Target, unit: CodeUnit) -> dict[str, str]:
    """The closed-form B, C, G, T, U as a LaTeX or Markdown document (up to 3 joints)."""
    from ..closed_form import closed_form, render_latex, render_markdown
    from ..errors import InputError
    from . import Target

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
