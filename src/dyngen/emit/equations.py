"""The closed-form targets: B, C, G, T and U of a small robot as LaTeX or Markdown.

:func:`dyngen.closed_form.closed_form` simplifies the model (the pipeline computes it from
its own Lagrangian derivation, for robots of up to 3 joints); this backend only prints it:
textbook abbreviations (c₁₂ = cos(q₁ + q₂), s₁ = sin(q₁)), fractions with a short
terminating decimal expansion as decimals (9.81, not 981/100; 398/75 stays a fraction, so
the printed equations are exact), long elements broken into aligned lines, and the robot's
table (DH rows or joint frames) and link data.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from fractions import Fraction
from typing import TYPE_CHECKING

from .. import __version__
from ..closed_form import ClosedForm, _sympy
from ..model import Convention, JointType, Parameter, Robot
from ..quantity import Quantity
from . import Target, environment

if TYPE_CHECKING:
    from . import CodeUnit

DECIMAL_DIGITS = 12  #: fractions that terminate within this many digits are printed as decimals
LINE_WIDTH = 90  #: characters of LaTeX per line before a long element is broken


def render(target: Target, unit: CodeUnit) -> dict[str, str]:
    """File name → the LaTeX or Markdown document of ``unit.equations``."""
    if unit.equations is None:
        raise ValueError(
            f"target {target.value}: the code unit carries no closed form "
            "(pipeline.code_unit computes it when a latex or markdown target is requested)"
        )
    if target is Target.LATEX:
        return {f"{unit.prefix}_dynamics.tex": render_latex(unit.robot, unit.equations)}
    return {f"{unit.prefix}_dynamics.md": render_markdown(unit.robot, unit.equations)}


def render_latex(robot: Robot, closed: ClosedForm) -> str:
    """A standalone LaTeX document (article, amsmath) of the closed-form model."""
    return _render("latex/dynamics.tex.j2", robot, closed, _Latex())


def render_markdown(robot: Robot, closed: ClosedForm) -> str:
    """Markdown with ``$$ … $$`` display math (GitHub, Jupyter) of the closed-form model."""
    return _render("markdown/dynamics.md.j2", robot, closed, _Markdown())


def _decimal(numerator: int, denominator: int) -> str | None:
    """The exact decimal notation of a fraction, when it terminates within a few digits."""
    rest = denominator
    for prime in (2, 5):
        while rest % prime == 0:
            rest //= prime
    if rest != 1:
        return None
    digits, scaled = 0, Fraction(numerator, denominator)
    while scaled.denominator != 1:
        scaled *= 10
        digits += 1
    text = str(abs(scaled.numerator))
    if len(text) > DECIMAL_DIGITS:
        return None
    sign = "-" if scaled.numerator < 0 else ""
    if not digits:
        return sign + text
    text = text.rjust(digits + 1, "0")
    return f"{sign}{text[:-digits]}.{text[-digits:]}"


class _Latex:
    @staticmethod
    def text(s: str) -> str:
        table = {
            "\\": r"\textbackslash{}",
            "&": r"\&",
            "%": r"\%",
            "$": r"\$",
            "#": r"\#",
            "_": r"\_",
            "{": r"\{",
            "}": r"\}",
            "~": r"\textasciitilde{}",
            "^": r"\textasciicircum{}",
        }
        return "".join(table.get(ch, ch) for ch in s)


class _Markdown:
    @staticmethod
    def text(s: str) -> str:
        return "`" + s.replace("`", "'") + "`"


def _render(template: str, robot: Robot, closed: ClosedForm, flavour) -> str:
    sp = _sympy()
    printer = _Printer(sp, robot, closed)
    context = printer.context(flavour)
    return environment().get_template(template).render(**context)


class _Printer:
    """LaTeX of the model's pieces, shared by both templates."""

    def __init__(self, sp, robot: Robot, closed: ClosedForm):
        self.sp = sp
        self.robot = robot
        self.closed = closed
        n = closed.dof
        sep = "," if n > 9 else ""
        everything = list(self._all_expressions())
        # textbook abbreviations c_{12} = cos(q1 + q2), s_1 = sin(q1), for sums of joint angles
        self.abbreviations: dict = {}
        angles = set(closed.q)
        for e in everything:
            for f in sorted(e.atoms(sp.sin, sp.cos), key=sp.default_sort_key):
                terms = sp.Add.make_args(f.args[0])
                if all(t in angles for t in terms) and len(set(terms)) == len(terms):
                    digits = sep.join(
                        str(closed.q.index(t) + 1) for t in sorted(terms, key=closed.q.index)
                    )
                    letter = "c" if isinstance(f, sp.cos) else "s"
                    self.abbreviations[f] = sp.Symbol(f"{letter}_{{{digits}}}")
        reserved = {sp.latex(s) for s in (*closed.q, *closed.qd, *self.abbreviations.values())}
        self.symbol_names: dict = {}
        for name, s in closed.parameters:
            shown = sp.latex(s)
            if shown in reserved:
                shown = r"\mathrm{" + name.replace("_", r"\_") + "}"
            reserved.add(shown)
            self.symbol_names[s] = shown

    def _all_expressions(self) -> Iterable:
        c = self.closed
        yield from (e for row in c.mass_matrix for e in row)
        yield from (e for row in c.coriolis_matrix for e in row)
        yield from c.gravity
        yield from c.friction or ()
        yield c.kinetic_energy
        yield c.potential_energy

    def latex(self, e) -> str:
        sp = self.sp
        e = sp.sympify(e).xreplace(self.abbreviations)
        decimals = {}
        for r in e.atoms(sp.Rational):
            text = _decimal(r.p, r.q)
            if text is not None and r.q != 1:
                decimals[r] = sp.Float(text, 15)
        if decimals:
            e = e.xreplace(decimals)
        return sp.latex(e, symbol_names=self.symbol_names, full_prec=False)

    def number(self, x) -> str:
        if isinstance(x, Parameter):
            return self.latex(self.closed.symbol(x.name))
        if isinstance(x, Quantity):
            if x.pi_multiple is not None:
                p = x.pi_multiple
                return self.sp.latex(self.sp.Rational(p.numerator, p.denominator) * self.sp.pi)
            x = x.value
        x = float(x)
        if x == int(x) and abs(x) < 1e15:
            return str(int(x))
        text = repr(x)
        if "e" in text:
            mantissa, exponent = text.split("e")
            return rf"{mantissa} \cdot 10^{{{int(exponent)}}}"
        return text

    def plus(self, variable: str, offset) -> str:
        """``q_i``, or ``q_i + offset`` / ``q_i - offset`` for a nonzero constant offset."""
        shown = self.number(offset)
        if shown == "0":
            return variable
        if shown.startswith("-"):
            return f"{variable} - {shown[1:]}"
        return f"{variable} + {shown}"

    def pieces(self, e) -> list[str]:
        """The terms of e in print order, signed: ``["a", "- b", "+ c"]``."""
        e = self.sp.sympify(e)
        out = []
        for k, t in enumerate(e.as_ordered_terms() if e.is_Add else [e]):
            if k and t.could_extract_minus_sign():
                out.append("- " + self.latex(-t))
            else:
                out.append(("+ " if k else "") + self.latex(t))
        return out

    def aligned(self, lhs: str, e) -> str:
        """``lhs &= …`` for an aligned environment, broken into lines of LINE_WIDTH."""
        return self._lines(lhs, [self.pieces(e)])

    @staticmethod
    def _fill(pieces: list[str]) -> list[str]:
        lines: list[str] = []
        current = ""
        for piece in pieces:
            if current and len(current) + 1 + len(piece) > LINE_WIDTH:
                lines.append(current)
                current = piece
            else:
                current = f"{current} {piece}" if current else piece
        return [*lines, current]

    def _lines(self, lhs: str, groups: list[list[str]]) -> str:
        """Each group of pieces starts a new line and is broken at LINE_WIDTH."""
        lines = [line for group in groups for line in self._fill(group)]
        return f"{lhs} &= {lines[0]}" + "".join(f" \\\\\n&\\quad {line}" for line in lines[1:])

    def matrix(self, rows: Sequence[Sequence[str]]) -> str:
        body = " \\\\\n".join(" & ".join(row) for row in rows)
        return "\\begin{bmatrix}\n" + body + "\n\\end{bmatrix}"

    def context(self, flavour) -> dict:
        sp, c, robot = self.sp, self.closed, self.robot
        n = c.dof
        idx = (lambda i, j: f"{i + 1},{j + 1}") if n > 9 else (lambda i, j: f"{i + 1}{j + 1}")
        zero = sp.Integer(0)

        # B: names in the matrix (the lower triangle repeats the upper one), elements listed
        b_names = [
            [
                "0" if c.mass_matrix[i][j] == zero else f"b_{{{idx(min(i, j), max(i, j))}}}"
                for j in range(n)
            ]
            for i in range(n)
        ]
        b_elements = [
            self.aligned(b_names[i][j], c.mass_matrix[i][j])
            for i in range(n)
            for j in range(i, n)
            if c.mass_matrix[i][j] != zero
        ]
        c_names = [
            ["0" if c.coriolis_matrix[i][j] == zero else f"C_{{{idx(i, j)}}}" for j in range(n)]
            for i in range(n)
        ]
        c_elements = [
            self.aligned(c_names[i][j], c.coriolis_matrix[i][j])
            for i in range(n)
            for j in range(n)
            if c.coriolis_matrix[i][j] != zero
        ]
        g_names = [["0" if c.gravity[i] == zero else f"G_{{{i + 1}}}"] for i in range(n)]
        g_elements = [
            self.aligned(g_names[i][0], c.gravity[i]) for i in range(n) if c.gravity[i] != zero
        ]
        friction = None
        if c.friction is not None:
            f_names = [
                ["0" if f == zero else rf"\tau_{{f,{i + 1}}}"] for i, f in enumerate(c.friction)
            ]
            friction = {
                "vector": self.matrix(f_names),
                "elements": [
                    self.aligned(f_names[i][0], f) for i, f in enumerate(c.friction) if f != zero
                ],
            }
        kinetic_lines = self._kinetic()

        standard = robot.convention is Convention.STANDARD
        frame_rows = []
        if robot.convention is Convention.FRAMES:
            for i, (link, (k, multiplier, offset)) in enumerate(
                zip(robot.links, robot.coordinates, strict=True)
            ):
                assert link.frame is not None
                variable = self.latex(c.q[k])
                if multiplier != 1.0 or offset != 0.0:
                    variable = f"{self.number(multiplier)} {variable}" + (
                        f" + {self.number(offset)}" if offset else ""
                    )
                parent = robot.parents[i]
                frame_rows.append(
                    {
                        "index": str(i + 1),
                        "parent": str(parent + 1) if parent >= 0 else "0",
                        "joint": "R" if link.joint is JointType.REVOLUTE else "P",
                        "variable": variable,
                        "xyz": r"\left("
                        + ", ".join(self.number(x) for x in link.frame.translation)
                        + r"\right)",
                        "rpy": r"\left("
                        + ", ".join(self.number(x) for x in link.frame.rpy)
                        + r"\right)",
                        "axis": r"\left("
                        + ", ".join(self.number(x) for x in link.frame.axis)
                        + r"\right)",
                    }
                )
        dh_rows = []
        for i, link in enumerate(robot.links if robot.convention.is_dh else ()):
            variable = self.latex(c.q[i])
            revolute = link.joint is JointType.REVOLUTE
            dh_rows.append(
                {
                    "index": str(i + 1),
                    "joint": "R" if revolute else "P",
                    "a": self.number(link.a),
                    "alpha": self.number(link.alpha),
                    "d": self.number(link.d) if revolute else self.plus(variable, link.d),
                    "theta": self.plus(variable, link.theta)
                    if revolute
                    else self.number(link.theta),
                }
            )
        link_rows = []
        for i, link in enumerate(robot.links):
            inertia = []
            names = ("x", "y", "z")
            for r in range(3):
                for k in range(r, 3):
                    value = link.inertia[r][k]
                    if isinstance(value, Parameter) or float(value) != 0.0:
                        inertia.append(f"I_{{{names[r]}{names[k]}}} = {self.number(value)}")
            drive = []
            if link.motor is not None:
                drive.append(f"I_m = {self.number(link.motor.inertia)}")
                drive.append(f"k_r = {self.number(link.motor.gear_ratio)}")
            if link.friction is not None:
                f = link.friction
                drive.append(f"F_v = {self.number(f.viscous)}")
                drive.append(f"F_c^+ = {self.number(f.coulomb_positive)}")
                drive.append(f"F_c^- = {self.number(f.coulomb_negative)}")
            link_rows.append(
                {
                    "index": str(i + 1),
                    "mass": self.number(link.mass),
                    "com": r"\left(" + ", ".join(self.number(x) for x in link.com) + r"\right)",
                    "inertia": inertia or ["0"],  # one inline formula each, so that lines can wrap
                    "drive": drive,
                }
            )
        has_drive = any(row["drive"] for row in link_rows)
        abbreviations = sorted(
            ((self.latex(symbol), self.sp.latex(f)) for f, symbol in self.abbreviations.items()),
            key=lambda pair: (pair[0][0], len(pair[0]), pair[0]),
        )
        parameters = [
            {
                "name": flavour.text(p.name),
                "symbol": self.latex(c.symbol(p.name)),
                "default": self.number(p.default),
            }
            for p in robot.parameters
        ]
        return {
            "text": flavour.text,
            "version": __version__,
            "robot_name": robot.name,
            "source_name": robot.source.replace("\\", "/").rsplit("/", 1)[-1],
            "dof": n,
            "joint_types": "".join(
                "R" if lk.joint is JointType.REVOLUTE else "P" for lk in robot.links
            ),
            "standard": standard,
            "frame_rows": frame_rows,
            "gravity": self.matrix([[self.number(x)] for x in robot.gravity]),
            "dh_rows": dh_rows,
            "link_rows": link_rows,
            "has_drive": has_drive,
            "has_motor": any(lk.motor is not None for lk in robot.links),
            "abbreviations": abbreviations,
            "parameters": parameters,
            "kinetic": kinetic_lines,
            "potential": self.aligned("U", c.potential_energy),
            "mass_matrix": self.matrix(b_names),
            "mass_elements": b_elements,
            "coriolis_matrix": self.matrix(c_names),
            "coriolis_elements": c_elements,
            "gravity_vector": self.matrix(g_names),
            "gravity_elements": g_elements,
            "friction": friction,
        }

    def _kinetic(self) -> str:
        """T = Σ (coefficient) q̇_i q̇_j, one velocity monomial per line (or more when long)."""
        groups: list[list[str]] = []
        for monomial, coefficient in self.closed.kinetic_terms:
            sign = "+ " if groups else ""
            if coefficient.could_extract_minus_sign():
                coefficient, sign = -coefficient, "- "
            inner = self.pieces(coefficient)
            if len(inner) == 1:
                groups.append([sign + self.latex(coefficient * monomial)])
                continue
            velocity = self.latex(monomial)
            if len(self._fill(inner)) == 1:
                groups.append([rf"{sign}\left({' '.join(inner)}\right) {velocity}"])
            else:
                inner[0] = rf"{sign}\Bigl({inner[0]}"
                inner[-1] = rf"{inner[-1]}\Bigr) {velocity}"
                groups.append(inner)
        return self._lines("T", groups or [["0"]])
