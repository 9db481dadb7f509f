"""Stage 1, load: a robot YAML file → a validated :class:`~dyngen.model.Robot`.

The file is *composed* with PyYAML's safe loader (a node tree with line and column marks)
and never *constructed*, so no tag in the file can run code, duplicate keys are seen instead
of silently overwritten, and every scalar is read by :mod:`dyngen.quantity` (``1e-3`` is a
number, ``pi/2`` exact). Every problem is collected with its location; the caller gets
either a model and its warnings or an :class:`InputError` listing all of them.
"""

from __future__ import annotations

import difflib
import keyword
import re
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import yaml

from .errors import Collector, Diagnostic, InputError
from .linalg import inertia_defects, principal_moments
from .model import (
    Angle,
    Convention,
    Friction,
    JointType,
    Link,
    Matrix3,
    Motor,
    Parameter,
    Robot,
    Scalar,
    Vector3,
    default_value,
)
from .quantity import (
    Quantity,
    QuantityError,
    is_non_finite_word,
    near_quarter_turn,
    parse_quantity,
    snap_angle,
)

MAX_FILE_BYTES = 1 << 20
MAX_NODES = 100_000  # node visits, aliases counted each time: refuses alias "bombs"
MAX_LINKS = 100
DEFAULT_GRAVITY: Vector3 = (0.0, 0.0, -9.81)

ROBOT_KEYS = ("name", "convention", "gravity", "parameters", "links")
LINK_KEYS = ("joint", "a", "alpha", "d", "theta", "mass", "com", "inertia", "motor", "friction")
MOTOR_KEYS = ("inertia", "gear_ratio")
FRICTION_KEYS = ("viscous", "coulomb")
INERTIA_KEYS = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
_STANDARD_TAGS = {
    "tag:yaml.org,2002:" + t for t in ("str", "int", "float", "bool", "null", "map", "seq")
}
_C_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_NAME = re.compile(r"\s*[A-Za-z_][A-Za-z0-9_]*\s*\Z")
_C_KEYWORDS = frozenset(
    [
        "auto",
        "break",
        "case",
        "char",
        "const",
        "continue",
        "default",
        "do",
        "double",
        "else",
        "enum",
        "extern",
        "float",
        "for",
        "goto",
        "if",
        "inline",
        "int",
        "long",
        "register",
        "restrict",
        "return",
        "short",
        "signed",
        "sizeof",
        "static",
        "struct",
        "switch",
        "typedef",
        "union",
        "unsigned",
        "void",
        "volatile",
        "while",
        "_Bool",
        "_Complex",
        "_Imaginary",
    ]
)


@dataclass(frozen=True)
class LoadResult:
    robot: Robot
    warnings: list[Diagnostic]


def is_c_identifier(text: str) -> bool:
    """Usable as the prefix of C symbols and file names: letters, digits, '_', no keyword."""
    return bool(_C_IDENTIFIER.match(text)) and text not in _C_KEYWORDS


def load_robot(path: str | Path, display_name: str | None = None) -> LoadResult:
    """Read and validate a robot file; raise :class:`InputError` listing every problem."""
    from .files import read_input

    name = display_name or str(path)
    return parse_robot(read_input(Path(path), name, "the file"), name)


def parse_robot(data: bytes | str, file: str = "<robot>") -> LoadResult:
    """Validate a robot description given as text (see :func:`load_robot`)."""
    diag = Collector(file)
    if isinstance(data, str):
        data = data.encode()
    if len(data) > MAX_FILE_BYTES:
        diag.error(
            1, 1, "", f"file is {len(data)} bytes; robot files are limited to {MAX_FILE_BYTES}"
        )
        raise InputError(diag.items)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        column = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        diag.error(
            line,
            column,
            "",
            f"not UTF-8 text (byte 0x{data[exc.start]:02x}: {exc.reason}); save the file as UTF-8",
        )
        raise InputError(diag.items) from exc
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line, col = (mark.line + 1, mark.column + 1) if mark else (1, 1)
        problem = exc.problem or exc.context or "invalid YAML"
        diag.error(line, col, "", f"YAML syntax error: {problem}")
        raise InputError(diag.items) from exc
    except yaml.reader.ReaderError as exc:
        line = text.count("\n", 0, exc.position) + 1
        column = exc.position - (text.rfind("\n", 0, exc.position) + 1) + 1
        diag.error(
            line,
            column,
            "",
            f"character #x{exc.character:04x} is not allowed in YAML ({exc.reason})",
        )
        raise InputError(diag.items) from exc
    except yaml.YAMLError as exc:
        diag.error(1, 1, "", f"YAML error: {' '.join(str(exc).split())}")
        raise InputError(diag.items) from exc
    except RecursionError as exc:
        diag.error(1, 1, "", "the document is nested too deeply")
        raise InputError(diag.items) from exc
    reader = _Reader(diag)
    robot = reader.robot(root, file)
    if diag.errors or robot is None:
        raise InputError(sorted(diag.errors) + sorted(diag.warnings))
    return LoadResult(robot, sorted(diag.warnings))


def _where(node: yaml.Node) -> tuple[int, int]:
    return node.start_mark.line + 1, node.start_mark.column + 1


def _suggest(key: str, allowed: tuple[str, ...]) -> str:
    close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
    if close:
        return f"; did you mean '{close[0]}'?"
    return f" (expected one of: {', '.join(allowed)})"


class _TooLarge(Exception):
    pass


class _Reader:
    """Walks the composed node tree, reporting problems into a :class:`Collector`."""

    def __init__(self, diag: Collector):
        self.diag = diag
        self.visits = 0
        self.parameters: dict[str, Parameter] = {}
        self.parameter_nodes: dict[str, yaml.Node] = {}
        self.used_parameters: set[str] = set()

    # -- generic -------------------------------------------------------------------------
    def _visit(self, node: yaml.Node, path: str) -> bool:
        self.visits += 1
        if self.visits > MAX_NODES:
            raise _TooLarge
        if node.tag not in _STANDARD_TAGS:
            self.error(node, path, f"YAML tag {node.tag!r} is not allowed in a robot file")
            return False
        return True

    def error(self, node: yaml.Node, path: str, message: str) -> None:
        self.diag.error(*_where(node), path, message)

    def warning(self, node: yaml.Node, path: str, message: str) -> None:
        self.diag.warning(*_where(node), path, message)

    def mapping(
        self,
        node: yaml.Node,
        path: str,
        allowed: tuple[str, ...],
        required: tuple[str, ...],
        what: str,
    ) -> dict[str, yaml.Node] | None:
        """Keys → value nodes of a mapping; reports non-mappings, duplicates, unknown and missing keys."""
        if not self._visit(node, path):
            return None
        if not isinstance(node, yaml.MappingNode):
            self.error(node, path, f"expected a mapping ({what}), got {_describe(node)}")
            return None
        entries: dict[str, yaml.Node] = {}
        first_seen: dict[str, yaml.Node] = {}
        for key_node, value_node in node.value:
            key_path = f"{path}.{key_node.value}" if path else str(key_node.value)
            if (
                not isinstance(key_node, yaml.ScalarNode)
                or key_node.tag == "tag:yaml.org,2002:merge"
            ):
                self.error(
                    key_node, path, "keys must be plain names (merge keys '<<' are not supported)"
                )
                continue
            if not self._visit(key_node, key_path):  # a tag on a key
                continue
            key = key_node.value
            if key in first_seen:
                line, _ = _where(first_seen[key])
                self.error(key_node, key_path, f"duplicate key (first given on line {line})")
                continue
            first_seen[key] = key_node
            if key not in allowed:
                self.error(key_node, key_path, f"unknown key '{key}'{_suggest(key, allowed)}")
                continue
            entries[key] = value_node
        for key in required:
            if key not in entries and key not in first_seen:
                self.error(node, f"{path}.{key}" if path else key, f"missing required key '{key}'")
        return entries

    def scalar_text(self, node: yaml.Node, path: str, what: str) -> str | None:
        if not self._visit(node, path):
            return None
        if not isinstance(node, yaml.ScalarNode):
            self.error(node, path, f"expected {what}, got {_describe(node)}")
            return None
        if node.tag == "tag:yaml.org,2002:null":
            self.error(node, path, f"missing value (expected {what})")
            return None
        if node.tag == "tag:yaml.org,2002:bool":
            self.error(node, path, f"expected {what}, got the boolean {node.value!r}")
            return None
        return str(node.value)

    def number(self, node: yaml.Node, path: str, what: str = "a number") -> Quantity | None:
        text = self.scalar_text(node, path, what)
        if text is None:
            return None
        try:
            return parse_quantity(text)
        except QuantityError as exc:
            self.error(
                node,
                path,
                f"cannot read {text!r} as a number: {exc} (expected {what}, e.g. 0.25, 1e-3 or -pi/2)",
            )
            return None

    def scalar(self, node: yaml.Node, path: str, what: str) -> Scalar | None:
        """A number, or the name of a declared parameter."""
        if (
            isinstance(node, yaml.ScalarNode)
            and node.tag == "tag:yaml.org,2002:str"
            and _NAME.match(str(node.value))
            and node.value.strip() != "pi"
            and not is_non_finite_word(node.value)
        ):
            if not self._visit(node, path):
                return None
            name = node.value.strip()
            if name not in self.parameters:
                if not self.parameters:
                    message = (
                        f"cannot read {name!r} as a number (expected {what}, e.g. 0.25, 1e-3 or -pi/2; "
                        "a name must be declared under 'parameters:')"
                    )
                else:
                    close = difflib.get_close_matches(name, tuple(self.parameters), n=1, cutoff=0.6)
                    hint = f"; did you mean '{close[0]}'?" if close else ""
                    message = (
                        f"unknown parameter {name!r}{hint} (expected {what}, or a name declared "
                        "under 'parameters:')"
                    )
                self.error(node, path, message)
                return None
            self.used_parameters.add(name)
            return self.parameters[name]
        q = self.number(node, path, what)
        return None if q is None else q.value

    def vector3(self, node: yaml.Node, path: str, what: str) -> Vector3 | None:
        if not self._visit(node, path):
            return None
        if not isinstance(node, yaml.SequenceNode) or len(node.value) != 3:
            got = (
                f"{len(node.value)} elements"
                if isinstance(node, yaml.SequenceNode)
                else _describe(node)
            )
            self.error(node, path, f"expected {what} as a list of 3 numbers [x, y, z], got {got}")
            return None
        values = [
            self.scalar(item, f"{path}[{k}]", "a number") for k, item in enumerate(node.value)
        ]
        if any(v is None for v in values):
            return None
        return tuple(values)  # type: ignore[return-value]

    # -- robot ---------------------------------------------------------------------------
    def robot(self, root: yaml.Node | None, file: str) -> Robot | None:
        if root is None:
            self.diag.error(1, 1, "", "the file is empty (expected a robot description mapping)")
            return None
        try:
            return self._robot(root, file)
        except _TooLarge:
            self.diag.error(
                1,
                1,
                "",
                f"document expands to more than {MAX_NODES} nodes (YAML aliases?); refused",
            )
            return None

    def _robot(self, root: yaml.Node, file: str) -> Robot | None:
        entries = self.mapping(root, "", ROBOT_KEYS, ("name", "links"), "the robot description")
        if entries is None:
            return None
        name = self._name(entries.get("name"))
        convention = Convention.STANDARD
        if "convention" in entries:
            convention = self._enum(entries["convention"], "convention", Convention, "convention")
        if "parameters" in entries:
            self._parameters(entries["parameters"])
        gravity = DEFAULT_GRAVITY
        if "gravity" in entries:
            gravity = self.vector3(entries["gravity"], "gravity", "the gravity vector (m/s^2)")
        links = self._links(entries.get("links"))
        if name is None or convention is None or gravity is None or links is None:
            return None
        robot = Robot(
            name, convention, gravity, tuple(links), tuple(self.parameters.values()), file
        )
        self._check_downstream_mass(robot, entries["links"])
        for parameter in robot.parameters:
            if parameter.name not in self.used_parameters:
                self.warning(
                    self.parameter_nodes[parameter.name],
                    f"parameters.{parameter.name}",
                    "parameter is declared but never used",
                )
        return robot

    def _parameters(self, node: yaml.Node) -> None:
        if not self._visit(node, "parameters"):
            return
        if not isinstance(node, yaml.MappingNode):
            self.error(
                node,
                "parameters",
                f"expected a mapping of parameter names to default values, got {_describe(node)}",
            )
            return
        upper: dict[str, str] = {}
        for key_node, value_node in node.value:
            name = str(key_node.value)
            path = f"parameters.{name}"
            if not self._visit(key_node, path):
                continue
            if (
                not isinstance(key_node, yaml.ScalarNode)
                or not _C_IDENTIFIER.match(name)
                or name == "pi"
                or name in _C_KEYWORDS
            ):
                self.error(
                    key_node,
                    path,
                    f"{name!r} is not usable as a parameter name (expected a C identifier, not pi)",
                )
                continue
            if name in self.parameters or name in self.parameter_nodes:
                line, _ = _where(self.parameter_nodes[name])
                self.error(key_node, path, f"duplicate key (first given on line {line})")
                continue
            if name.upper() in upper:
                self.error(
                    key_node,
                    path,
                    f"parameter names {upper[name.upper()]!r} and {name!r} differ only in case "
                    "(their C macros would collide)",
                )
                continue
            upper[name.upper()] = name
            self.parameter_nodes[name] = key_node
            q = self.number(value_node, path, "the parameter's default value")
            if q is not None:
                self.parameters[name] = Parameter(name, len(self.parameters), q.value)

    def _name(self, node: yaml.Node | None) -> str | None:
        if node is None:
            return None
        text = self.scalar_text(node, "name", "a C identifier")
        if text is None:
            return None
        if not _C_IDENTIFIER.match(text) or text in _C_KEYWORDS or keyword.iskeyword(text):
            self.error(
                node,
                "name",
                f"{text!r} is not usable as a C identifier and file name prefix "
                "(expected letters, digits and '_', not starting with a digit, not a keyword; e.g. puma560)",
            )
            return None
        if len(text) > 40:
            self.error(node, "name", f"name is {len(text)} characters long; at most 40 are allowed")
            return None
        return text

    def _enum(self, node: yaml.Node, path: str, enum, what: str):
        text = self.scalar_text(node, path, what)
        if text is None:
            return None
        choices = [e.value for e in enum]
        if text not in choices:
            self.error(node, path, f"unknown {what} {text!r} (expected {' or '.join(choices)})")
            return None
        return enum(text)

    def _links(self, node: yaml.Node | None) -> list[Link] | None:
        if node is None:
            return None
        if not self._visit(node, "links"):
            return None
        if not isinstance(node, yaml.SequenceNode):
            self.error(
                node, "links", f"expected a list of links (one per joint), got {_describe(node)}"
            )
            return None
        if not node.value:
            self.error(node, "links", "the robot has no links (expected at least one joint)")
            return None
        if len(node.value) > MAX_LINKS:
            self.error(node, "links", f"{len(node.value)} links; at most {MAX_LINKS} are supported")
            return None
        links = [self._link(item, f"links[{i}]") for i, item in enumerate(node.value)]
        if any(link is None for link in links):
            return None
        return links  # type: ignore[return-value]

    def _link(self, node: yaml.Node, path: str) -> Link | None:
        entries = self.mapping(
            node, path, LINK_KEYS, ("joint", "mass"), "one link: joint, DH row and inertial data"
        )
        if entries is None:
            return None
        joint = None
        if "joint" in entries:
            joint = self._enum(entries["joint"], f"{path}.joint", JointType, "joint type")
        lengths = {k: self._optional_number(entries, k, path, "a length in m") for k in ("a", "d")}
        angles = {k: self._angle(entries, k, path) for k in ("alpha", "theta")}
        mass = None
        if "mass" in entries:
            mass = self.scalar(entries["mass"], f"{path}.mass", "a mass in kg")
            if mass is not None and default_value(mass) < 0:
                self.error(
                    entries["mass"],
                    f"{path}.mass",
                    f"mass is {default_value(mass):g} kg; it must be >= 0",
                )
                mass = None
        com: Vector3 | None = (0.0, 0.0, 0.0)
        if "com" in entries:
            com = self.vector3(
                entries["com"], f"{path}.com", "the centre of mass in link frame (m)"
            )
        inertia: Matrix3 | None = ((0.0,) * 3,) * 3  # type: ignore[assignment]
        if "inertia" in entries:
            inertia = self._inertia(entries["inertia"], f"{path}.inertia")
        motor = self._motor(entries["motor"], f"{path}.motor") if "motor" in entries else False
        friction = (
            self._friction(entries["friction"], f"{path}.friction")
            if "friction" in entries
            else False
        )
        values = [joint, mass, com, inertia, motor, friction, *lengths.values(), *angles.values()]
        if any(v is None for v in values):
            return None
        return Link(
            joint=joint,
            a=lengths["a"],
            alpha=angles["alpha"],
            d=lengths["d"],
            theta=angles["theta"],
            mass=mass,
            com=com,
            inertia=inertia,  # type: ignore[arg-type]
            motor=motor or None,
            friction=friction or None,  # type: ignore[arg-type]
            location=_where(node),
        )

    def _nonnegative(
        self, entries, key: str, path: str, what: str, default: float = 0.0
    ) -> Scalar | None:
        if key not in entries:
            return default
        key_path = f"{path}{key}" if key.startswith("[") else f"{path}.{key}"
        value = self.scalar(entries[key], key_path, what)
        if value is not None and default_value(value) < 0:
            self.error(
                entries[key],
                key_path,
                f"{default_value(value):g} is negative; expected {what} >= 0",
            )
            return None
        return value

    def _motor(self, node: yaml.Node, path: str) -> Motor | None:
        entries = self.mapping(
            node, path, MOTOR_KEYS, ("inertia",), "the motor: {inertia: kg m^2, gear_ratio: k_r}"
        )
        if entries is None:
            return None
        inertia = self._nonnegative(entries, "inertia", path, "a rotor inertia in kg m^2")
        ratio: Scalar | None = 1.0
        if "gear_ratio" in entries:
            ratio = self.scalar(entries["gear_ratio"], f"{path}.gear_ratio", "a gear ratio")
        if inertia is None or ratio is None or "inertia" not in entries:
            return None
        return Motor(inertia, ratio)

    def _friction(self, node: yaml.Node, path: str) -> Friction | None:
        entries = self.mapping(
            node, path, FRICTION_KEYS, (), "friction: {viscous: F_v, coulomb: F_c or [F_c+, F_c-]}"
        )
        if entries is None:
            return None
        viscous = self._nonnegative(entries, "viscous", path, "a viscous coefficient")
        positive: Scalar | None = 0.0
        negative: Scalar | None = 0.0
        if "coulomb" in entries:
            c = entries["coulomb"]
            if isinstance(c, yaml.SequenceNode):
                if not self._visit(c, f"{path}.coulomb"):
                    return None
                if len(c.value) != 2:
                    self.error(
                        c,
                        f"{path}.coulomb",
                        f"expected one magnitude or [F_c+, F_c-], got {len(c.value)} values",
                    )
                    return None
                pair = {f"[{k}]": item for k, item in enumerate(c.value)}
                positive = self._nonnegative(
                    pair, "[0]", f"{path}.coulomb", "a Coulomb friction magnitude"
                )
                negative = self._nonnegative(
                    pair, "[1]", f"{path}.coulomb", "a Coulomb friction magnitude"
                )
            else:
                positive = negative = self._nonnegative(
                    entries, "coulomb", path, "a Coulomb friction magnitude"
                )
        if viscous is None or positive is None or negative is None:
            return None
        return Friction(viscous, positive, negative)

    def _optional_number(self, entries, key: str, path: str, what: str) -> Scalar | None:
        if key not in entries:
            return 0.0
        return self.scalar(entries[key], f"{path}.{key}", what)

    def _angle(self, entries, key: str, path: str) -> Angle | None:
        if key not in entries:
            return Quantity(0.0, Fraction(0))
        node = entries[key]
        value = self.scalar(node, f"{path}.{key}", "an angle in rad")
        if value is None or isinstance(value, Parameter):
            return value
        q = snap_angle(parse_quantity(str(node.value)))
        k = near_quarter_turn(q)
        if k is not None:
            exact = {0: "0", 1: "pi/2", -1: "-pi/2", 2: "pi", -2: "-pi"}.get(k, f"{k}*pi/2")
            self.warning(
                node,
                f"{path}.{key}",
                f"{q.value!r} rad is close to but not exactly {exact}; write {exact} "
                "if the axes are meant to be exactly aligned (inexact angles leave tiny residues)",
            )
        return q

    def _inertia(self, node: yaml.Node, path: str) -> Matrix3 | None:
        if isinstance(node, yaml.MappingNode):
            entries = self.mapping(
                node, path, INERTIA_KEYS, ("ixx", "iyy", "izz"), "inertia tensor elements"
            )
            if entries is None:
                return None
            vals: dict[str, Scalar] = {k: 0.0 for k in INERTIA_KEYS}
            ok = True
            for key, value_node in entries.items():
                v = self.scalar(value_node, f"{path}.{key}", "an inertia element in kg m^2")
                ok = ok and v is not None
                if v is not None:
                    vals[key] = v
            if not ok or any(k not in entries for k in ("ixx", "iyy", "izz")):
                return None
            m = (
                (vals["ixx"], vals["ixy"], vals["ixz"]),
                (vals["ixy"], vals["iyy"], vals["iyz"]),
                (vals["ixz"], vals["iyz"], vals["izz"]),
            )
        elif isinstance(node, yaml.SequenceNode):
            if not self._visit(node, path):
                return None
            rows = node.value
            if len(rows) != 3 or not all(
                isinstance(r, yaml.SequenceNode) and len(r.value) == 3 for r in rows
            ):
                self.error(
                    node,
                    path,
                    "expected the inertia as {ixx, iyy, izz, ixy, ixz, iyz} or a 3x3 nested list",
                )
                return None
            m_list = [
                [
                    self.scalar(v, f"{path}[{i}][{j}]", "an inertia element in kg m^2")
                    for j, v in enumerate(r.value)
                ]
                for i, r in enumerate(rows)
            ]
            if any(v is None for row in m_list for v in row):
                return None
            num = [[default_value(v) for v in row] for row in m_list]
            scale = max(abs(v) for row in num for v in row)
            for i, j in ((0, 1), (0, 2), (1, 2)):
                a, b = m_list[i][j], m_list[j][i]
                symbolic = isinstance(a, Parameter) or isinstance(b, Parameter)
                if (symbolic and a != b) or abs(num[i][j] - num[j][i]) > 1e-12 * scale + 1e-15:
                    self.error(
                        node,
                        path,
                        f"the 3x3 inertia is not symmetric: element [{i}][{j}] = {num[i][j]!r} "
                        f"but [{j}][{i}] = {num[j][i]!r}",
                    )
                    return None
            # symmetric by construction from here on: the upper triangle as written
            u = m_list
            m = (
                (u[0][0], u[0][1], u[0][2]),
                (u[0][1], u[1][1], u[1][2]),
                (u[0][2], u[1][2], u[2][2]),
            )  # type: ignore[assignment]
        else:
            if self._visit(node, path):
                self.error(
                    node,
                    path,
                    f"expected the inertia as a mapping or a 3x3 list, got {_describe(node)}",
                )
            return None
        self._check_inertia(node, path, m)
        return m

    def _check_inertia(self, node: yaml.Node, path: str, m: Matrix3) -> None:
        values = tuple(tuple(default_value(v) for v in row) for row in m)
        negative, triangle = inertia_defects(values)
        if negative is not None:
            self.error(
                node,
                path,
                f"the inertia tensor has a negative principal moment {negative:.6g} kg m^2 "
                "(it must be positive semi-definite)",
            )
            return
        if triangle:
            a, b, c = principal_moments(values)
            self.warning(
                node,
                path,
                f"principal moments {a:.6g}, {b:.6g}, {c:.6g} kg m^2 violate the triangle inequality "
                "(no physical body has them; several published parameter sets do)",
            )

    def _check_downstream_mass(self, robot: Robot, links_node: yaml.Node) -> None:
        """A joint whose links, itself and all further out, carry no mass or inertia has no dynamics."""
        for i in range(robot.dof):
            tail = robot.links[i:]
            if all(_massless(link) for link in tail):
                self.warning(
                    links_node.value[i],
                    f"links[{i}]",
                    "this link and every link beyond it have zero mass and inertia: "
                    f"joint {i + 1} has no dynamics (its rows of B are zero)",
                )
                return


def _massless(link: Link) -> bool:
    no_rotor = link.motor is None or default_value(link.motor.inertia) == 0
    return (
        default_value(link.mass) == 0
        and no_rotor
        and not any(default_value(v) for row in link.inertia for v in row)
    )


def _describe(node: yaml.Node) -> str:
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return f"a list of {len(node.value)}"
    if node.tag == "tag:yaml.org,2002:null":
        return "nothing"
    return f"{node.value!r}"
