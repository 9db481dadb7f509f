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
from dataclasses import dataclass, replace
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING

import yaml

from .errors import Collector, Diagnostic, InputError
from .linalg import inertia_defects, principal_moments
from .model import (
    Angle,
    Convention,
    Frame,
    Friction,
    JointType,
    Limits,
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

if TYPE_CHECKING:
    from .assemble import FrameRecord

MAX_FILE_BYTES = 1 << 20
MAX_NODES = 100_000  # node visits, aliases counted each time: refuses alias "bombs"
MAX_LINKS = 100
DEFAULT_GRAVITY: Vector3 = (0.0, 0.0, -9.81)

ROBOT_KEYS = (
    "name",
    "convention",
    "gravity",
    "parameters",
    "links",
    "tip",
    "lock",
    "frames",
    "base",
)
DH_KEYS = ("a", "alpha", "d", "theta")
FRAME_KEYS = ("parent", "origin", "axis", "mimic")
NAME_KEYS = ("name", "joint_name", "limits")
LINK_KEYS = (
    "joint",
    *DH_KEYS,
    "mass",
    "com",
    "inertia",
    "motor",
    "friction",
    *NAME_KEYS,
    *FRAME_KEYS,
)
FRAME_JOINTS = ("revolute", "continuous", "prismatic", "fixed")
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
    return parse_robot(read_input(Path(path), name, "the robot file"), name)


def parse_robot(
    data: bytes | str,
    file: str = "<robot>",
    tip: str | None = None,
    lock: dict[str, float] | None = None,
) -> LoadResult:
    """Validate a robot description given as text (see :func:`load_robot`).

    ``tip`` and ``lock`` (the command line's) override the file's ``tip:`` and ``lock:``.
    """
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
    reader = _Reader(diag, tip, lock or {})
    robot = reader.robot(root, file)
    if diag.errors or robot is None:
        raise InputError(sorted(diag.errors) + sorted(diag.warnings))
    from .sanity import unit_warnings  # likely unit mistakes: degrees, millimetres (issue 19)

    diag.items.extend(unit_warnings(robot, reader.locations))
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

    def __init__(
        self, diag: Collector, tip: str | None = None, lock: dict[str, float] | None = None
    ):
        self.diag = diag
        self.cli_tip = tip
        self.cli_lock = dict(lock or {})
        self.visits = 0
        self.parameters: dict[str, Parameter] = {}
        self.parameter_nodes: dict[str, yaml.Node] = {}
        self.used_parameters: set[str] = set()
        self.locations: dict[str, tuple[int, int]] = {}  # key path → (line, column)

    # -- generic -------------------------------------------------------------------------
    def _visit(self, node: yaml.Node, path: str) -> bool:
        self.visits += 1
        if self.visits > MAX_NODES:
            raise _TooLarge
        self.locations[path] = _where(node)  # the value node, visited after its key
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
        if self._is_frame_form(entries.get("links"), entries.get("convention"), convention):
            return self._frame_robot(entries, name, gravity, file)
        for key in ("tip", "lock", "base"):
            if key in entries:
                self.error(
                    entries[key],
                    key,
                    f"'{key}' applies to robots given by joint frames (origin/axis/parent), not to a DH table",
                )
        if self.cli_tip is not None or self.cli_lock:
            self.diag.error(
                1,
                1,
                "--tip" if self.cli_tip is not None else "--lock",
                "--tip and --lock apply to robots given by joint frames "
                "(URDF or the YAML frame form), not to a DH table",
            )
        links = self._links(entries.get("links"))
        if name is None or convention is None or gravity is None or links is None:
            return None
        records, frames_ok = self._frame_records(entries)
        robot = Robot(
            name, convention, gravity, tuple(links), tuple(self.parameters.values()), file
        )
        frames = self._dh_frames(robot, records)
        if frames is None or not frames_ok:
            return None
        robot = replace(robot, frames=frames)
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
        if "mimic" in entries:
            self.error(
                entries["mimic"],
                f"{path}.mimic",
                "mimic joints need the joint-frame form (origin/axis/parent), not a DH row",
            )
            return None
        names = {
            k: self._text(entries[k], f"{path}.{k}", "a name") if k in entries else ""
            for k in ("name", "joint_name")
        }
        limits = self._limits(entries["limits"], f"{path}.limits") if "limits" in entries else False
        values = [
            joint,
            mass,
            com,
            inertia,
            motor,
            friction,
            limits,
            *names.values(),
            *lengths.values(),
            *angles.values(),
        ]
        if any(v is None for v in values):
            return None
        return Link(
            name=names["name"],  # type: ignore[arg-type]
            joint_name=names["joint_name"],  # type: ignore[arg-type]
            limits=limits or None,  # type: ignore[arg-type]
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
        error, warning = inertia_problems(m)
        if error:
            self.error(node, path, error)
        elif warning:
            self.warning(node, path, warning)

    # -- the joint-frame form (trees, URDF-style joints) ---------------------------------
    def _is_frame_form(self, links: yaml.Node | None, convention_node, convention) -> bool:
        """True when the links are given by joint frames; mixing with DH rows is an error."""
        if not isinstance(links, yaml.SequenceNode):
            return convention is Convention.FRAMES
        kinds = []
        for item in links.value:
            if not isinstance(item, yaml.MappingNode):
                kinds.append(None)
                continue
            keys = {str(k.value): v for k, v in item.value if isinstance(k, yaml.ScalarNode)}
            joint = keys.get("joint")
            frame = any(k in keys for k in ("origin", "axis", "parent")) or (
                isinstance(joint, yaml.ScalarNode) and joint.value in ("fixed", "continuous")
            )
            dh = any(k in keys for k in DH_KEYS)
            kinds.append("frame" if frame else "dh" if dh else None)
        frame_form = convention is Convention.FRAMES or "frame" in kinds
        if (
            frame_form
            and convention_node is not None
            and convention is not None
            and convention.is_dh
        ):
            self.error(
                convention_node,
                "convention",
                f"convention '{convention.value}' is a DH convention, but links are given by joint "
                "frames (origin/axis/parent/joint fixed or continuous); write 'convention: frames' or leave it out",
            )
        if frame_form:
            for i, (item, kind) in enumerate(zip(links.value, kinds, strict=True)):
                if kind != "dh":
                    continue
                if "frame" not in kinds:
                    self.error(
                        item,
                        f"links[{i}]",
                        "a DH row (a, alpha, d, theta) under 'convention: frames'; "
                        "give the joint by origin: {xyz, rpy}, axis and parent instead",
                    )
                    continue
                first = kinds.index("frame")
                self.error(
                    item,
                    f"links[{i}]",
                    f"this entry is a DH row (a, alpha, d, theta) but links[{first}] is given by its joint "
                    "frame (origin/axis/parent); all links of a file use one form: DH rows, or joint frames",
                )
        return frame_form

    def _text(self, node: yaml.Node, path: str, what: str) -> str | None:
        text = self.scalar_text(node, path, what)
        if text is not None and not text.strip():
            self.error(node, path, f"empty {what}")
            return None
        return None if text is None else text.strip()

    def _numbers(self, node: yaml.Node, path: str, count: int, what: str) -> list[Quantity] | None:
        """``count`` plain numbers (no runtime parameters): joint geometry is constant."""
        if not self._visit(node, path):
            return None
        if not isinstance(node, yaml.SequenceNode) or len(node.value) != count:
            got = (
                f"{len(node.value)} elements"
                if isinstance(node, yaml.SequenceNode)
                else _describe(node)
            )
            self.error(node, path, f"expected {what} as a list of {count} numbers, got {got}")
            return None
        values = [
            self.number(item, f"{path}[{k}]", "a number") for k, item in enumerate(node.value)
        ]
        return None if any(v is None for v in values) else values  # type: ignore[return-value]

    def _origin(self, node: yaml.Node, path: str):
        entries = self.mapping(
            node, path, ("xyz", "rpy"), (), "the joint origin: {xyz: [x, y, z], rpy: [r, p, y]}"
        )
        if entries is None:
            return None
        zero = Quantity(0.0, Fraction(0))
        xyz = (
            self._numbers(entries["xyz"], f"{path}.xyz", 3, "x, y, z in m")
            if "xyz" in entries
            else [zero] * 3
        )
        rpy = (
            self._numbers(entries["rpy"], f"{path}.rpy", 3, "roll, pitch, yaw in rad")
            if "rpy" in entries
            else [zero] * 3
        )
        if xyz is None or rpy is None:
            return None
        return tuple(q.value for q in xyz), tuple(rpy)

    def _limits(self, node: yaml.Node, path: str) -> Limits | None:
        entries = self.mapping(
            node, path, ("q", "qd", "qdd"), (), "limits: {q: [lower, upper], qd: v, qdd: a}"
        )
        if entries is None:
            return None
        lower = upper = velocity = acceleration = None
        if "q" in entries:
            pair = self._numbers(entries["q"], f"{path}.q", 2, "[lower, upper] in rad or m")
            if pair is None:
                return None
            lower, upper = pair[0].value, pair[1].value
            if lower > upper:
                self.error(
                    entries["q"],
                    f"{path}.q",
                    f"lower limit {lower!r} is above the upper limit {upper!r}",
                )
                return None
        for key in ("qd", "qdd"):
            if key in entries:
                q = self.number(entries[key], f"{path}.{key}", "a limit")
                if q is None:
                    return None
                if key == "qd":
                    velocity = q.value
                else:
                    acceleration = q.value
        return Limits(lower, upper, velocity, acceleration)

    def _dh_frames(self, robot: Robot, records: list[FrameRecord]) -> tuple[Frame, ...] | None:
        """Named frames of a DH robot, on link frames ``link1``… (or ``base``)."""
        from .assemble import rpy_matrix

        links = {robot.link_name(i): i for i in range(len(robot.links))} | {"base": -1}
        frames = []
        ok = True
        for record in records:
            line, column, path = record.where
            if record.parent not in links:
                close = difflib.get_close_matches(record.parent, tuple(links), n=1, cutoff=0.6)
                hint = f"; did you mean '{close[0]}'?" if close else f" (links: {', '.join(links)})"
                self.diag.error(
                    line, column, f"{path}.parent", f"no link named {record.parent!r}{hint}"
                )
                ok = False
                continue
            if record.name in links or any(f.name == record.name for f in frames):
                self.diag.error(
                    line, column, path, f"a link or frame is already called {record.name!r}"
                )
                ok = False
                continue
            frames.append(
                Frame(record.name, links[record.parent], record.xyz, rpy_matrix(record.rpy))  # type: ignore[arg-type]
            )
        return tuple(frames) if ok else None

    def _frame_records(self, entries: dict[str, yaml.Node]) -> tuple[list[FrameRecord], bool]:
        """The ``frames:`` block: named frames {parent, xyz, rpy} rigidly attached to a link."""
        from .assemble import FrameRecord

        frames: list[FrameRecord] = []
        if "frames" not in entries:
            return frames, True
        ok = True
        node = entries["frames"]
        if not (self._visit(node, "frames") and isinstance(node, yaml.MappingNode)):
            self.error(
                node,
                "frames",
                f"expected a mapping of frame names to {{parent, xyz, rpy}}, got {_describe(node)}",
            )
            return frames, False
        zero = Quantity(0.0, Fraction(0))
        for key_node, value_node in node.value:
            fname = str(key_node.value)
            path = f"frames.{fname}"
            fe = self.mapping(
                value_node,
                path,
                ("parent", "xyz", "rpy"),
                ("parent",),
                "a frame: {parent, xyz, rpy}",
            )
            if fe is None or "parent" not in fe:
                ok = False
                continue
            parent = self._text(fe["parent"], f"{path}.parent", "a link name")
            xyz = (
                self._numbers(fe["xyz"], f"{path}.xyz", 3, "x, y, z in m")
                if "xyz" in fe
                else [zero] * 3
            )
            rpy = (
                self._numbers(fe["rpy"], f"{path}.rpy", 3, "roll, pitch, yaw in rad")
                if "rpy" in fe
                else [zero] * 3
            )
            if parent is None or xyz is None or rpy is None:
                ok = False
                continue
            frames.append(
                FrameRecord(
                    fname,
                    parent,
                    (*_where(key_node), path),
                    tuple(q.value for q in xyz),
                    tuple(rpy),
                )  # type: ignore[arg-type]
            )
        return frames, ok

    def _frame_robot(self, entries: dict[str, yaml.Node], name, gravity, file: str) -> Robot | None:
        from .assemble import LinkRecord, Options, assemble

        links_node = entries.get("links")
        if links_node is None or not self._visit(links_node, "links"):
            return None
        if not isinstance(links_node, yaml.SequenceNode) or not links_node.value:
            self.error(links_node, "links", "expected a non-empty list of links (one per joint)")
            return None
        if len(links_node.value) > MAX_LINKS:
            self.error(
                links_node,
                "links",
                f"{len(links_node.value)} links; at most {MAX_LINKS} are supported",
            )
            return None
        base = "base"
        if "base" in entries:
            base = self._text(entries["base"], "base", "the name of the base link") or "base"
        link_records = [LinkRecord(base, None, (*_where(links_node), "links"))]
        joint_records = []
        previous = base
        ok = True
        for i, item in enumerate(links_node.value):
            pair = self._frame_link(item, f"links[{i}]", i, previous)
            if pair is None:
                ok = False
                previous = f"link{i + 1}"
                continue
            link_records.append(pair[0])
            joint_records.append(pair[1])
            previous = pair[0].name
            ok = ok and pair[2]
        tip = self.cli_tip
        tip_where = (1, 1, "--tip")
        if "tip" in entries:
            text = self._text(entries["tip"], "tip", "a link name")
            if tip is None and text is not None:
                tip, tip_where = text, (*_where(entries["tip"]), "tip")
        lock: dict[str, float] = {}
        lock_where = {}
        if "lock" in entries:
            node = entries["lock"]
            if self._visit(node, "lock") and isinstance(node, yaml.MappingNode):
                for key_node, value_node in node.value:
                    joint = str(key_node.value)
                    q = self.number(value_node, f"lock.{joint}", "a joint value in rad or m")
                    if q is not None:
                        lock[joint] = q.value
                        lock_where[joint] = (*_where(key_node), f"lock.{joint}")
            else:
                self.error(
                    node,
                    "lock",
                    f"expected a mapping of joint names to values, got {_describe(node)}",
                )
        for joint, value in self.cli_lock.items():
            lock[joint] = value
            lock_where[joint] = (1, 1, "--lock")
        frames, frames_ok = self._frame_records(entries)
        ok = ok and frames_ok
        if len(joint_records) < len(links_node.value):
            return None  # an entry without joint type or names: structure checks would mislead
        options = Options(tip, lock, tip_where, lock_where)
        robot = assemble(
            name,
            link_records,
            joint_records,
            self.diag,
            gravity=gravity,
            parameters=tuple(self.parameters.values()),
            source=file,
            options=options,
            frames=frames,
        )
        if robot is None or not ok or name is None or gravity is None:
            return None
        for parameter in robot.parameters:
            if parameter.name not in self.used_parameters:
                self.warning(
                    self.parameter_nodes[parameter.name],
                    f"parameters.{parameter.name}",
                    "parameter is declared but never used",
                )
        return robot

    def _frame_link(self, node: yaml.Node, path: str, i: int, previous: str):
        """(LinkRecord, JointRecord) of one entry of the joint-frame form."""
        from .assemble import Inertial, JointRecord, LinkRecord, MimicRecord

        entries = self.mapping(
            node, path, LINK_KEYS, ("joint",), "one link: joint frame and inertial data"
        )
        if entries is None:
            return None
        dh = [k for k in DH_KEYS if k in entries]
        for key in dh:
            self.error(
                entries[key],
                f"{path}.{key}",
                f"'{key}' is a DH parameter, but this entry gives its joint by its frame "
                "(origin/axis/parent); all links of a file use one form: DH rows, or joint frames",
            )
        if dh:
            return None
        where = (*_where(node), path)
        fields = {}
        kind = None
        if "joint" in entries:
            kind = self._text(entries["joint"], f"{path}.joint", "a joint type")
            fields["type"] = (*_where(entries["joint"]), f"{path}.joint")
        names = {}
        for key, default in (
            ("name", f"link{i + 1}"),
            ("joint_name", f"joint{i + 1}"),
            ("parent", previous),
        ):
            names[key] = (
                self._text(entries[key], f"{path}.{key}", "a name") if key in entries else default
            )
            if key in entries:
                fields[{"parent": "parent", "name": "child", "joint_name": "name"}[key]] = (
                    *_where(entries[key]),
                    f"{path}.{key}",
                )
        origin = (
            self._origin(entries["origin"], f"{path}.origin")
            if "origin" in entries
            else ((0.0,) * 3, (Quantity(0.0, Fraction(0)),) * 3)
        )
        axis = (0.0, 0.0, 1.0)
        if "axis" in entries:
            values = self._numbers(entries["axis"], f"{path}.axis", 3, "the joint axis [x, y, z]")
            axis = None if values is None else tuple(q.value for q in values)  # type: ignore[assignment]
            fields["axis"] = (*_where(entries["axis"]), f"{path}.axis")
        mimic = None
        if "mimic" in entries:
            me = self.mapping(
                entries["mimic"],
                f"{path}.mimic",
                ("joint", "multiplier", "offset"),
                ("joint",),
                "a mimic: {joint, multiplier, offset}",
            )
            if me is None or "joint" not in me:
                return None
            target = self._text(me["joint"], f"{path}.mimic.joint", "a joint name")
            mult = (
                self.number(me["multiplier"], f"{path}.mimic.multiplier")
                if "multiplier" in me
                else Quantity(1.0)
            )
            off = (
                self.number(me["offset"], f"{path}.mimic.offset")
                if "offset" in me
                else Quantity(0.0)
            )
            if target is None or mult is None or off is None:
                return None
            if kind != "fixed":
                mimic = MimicRecord(
                    target, mult.value, off.value, (*_where(me["joint"]), f"{path}.mimic.joint")
                )
        limits = self._limits(entries["limits"], f"{path}.limits") if "limits" in entries else False
        mass = 0.0
        if "mass" in entries:
            mass = self.scalar(entries["mass"], f"{path}.mass", "a mass in kg")
            if mass is not None and default_value(mass) < 0:
                self.error(
                    entries["mass"],
                    f"{path}.mass",
                    f"mass is {default_value(mass):g} kg; it must be >= 0",
                )
                mass = None
        com = (
            self.vector3(entries["com"], f"{path}.com", "the centre of mass in link frame (m)")
            if "com" in entries
            else (0.0, 0.0, 0.0)
        )
        inertia = (
            self._inertia(entries["inertia"], f"{path}.inertia")
            if "inertia" in entries
            else ((0.0,) * 3,) * 3
        )
        motor = self._motor(entries["motor"], f"{path}.motor") if "motor" in entries else False
        friction = (
            self._friction(entries["friction"], f"{path}.friction")
            if "friction" in entries
            else False
        )
        if kind is None or any(v is None for v in names.values()):
            return None
        values = [origin, axis, limits, mass, com, inertia, motor, friction]
        complete = all(v is not None for v in values)
        # with bad numbers (already reported) the entry still takes part in the structure checks
        origin = origin or ((0.0,) * 3, (Quantity(0.0, Fraction(0)),) * 3)
        axis = axis or (0.0, 0.0, 1.0)
        mass = 0.0 if mass is None else mass
        com = com or (0.0, 0.0, 0.0)
        inertia = inertia or ((0.0,) * 3,) * 3
        link = LinkRecord(names["name"], Inertial(mass, com, inertia), (*where[:2], path))  # type: ignore[arg-type]
        joint = JointRecord(
            name=names["joint_name"],  # type: ignore[arg-type]
            type=kind,  # type: ignore[arg-type]
            parent=names["parent"],  # type: ignore[arg-type]
            child=names["name"],  # type: ignore[arg-type]
            where=where,
            xyz=origin[0],  # type: ignore[index]
            rpy=origin[1],  # type: ignore[index]
            axis=axis,  # type: ignore[arg-type]
            mimic=mimic,
            limits=limits or None,  # type: ignore[arg-type]
            motor=motor or None,
            friction=friction or None,  # type: ignore[arg-type]
            fields=fields,
        )
        return link, joint, complete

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


def inertia_problems(m: Matrix3) -> tuple[str | None, str | None]:
    """(error, warning) about an inertia tensor: not positive semi-definite (an error), or
    principal moments violating the triangle inequality (a warning); None where fine.
    The eigenvalues are :func:`dyngen.linalg.principal_moments` (LAPACK), the tolerances
    :func:`dyngen.linalg.inertia_defects`', the same routine identification uses."""
    values = tuple(tuple(default_value(v) for v in row) for row in m)
    negative, triangle = inertia_defects(values)
    if negative is not None:
        return (
            f"the inertia tensor has a negative principal moment {negative:.6g} kg m^2 "
            "(it must be positive semi-definite)"
        ), None
    if triangle:
        a, b, c = principal_moments(values)
        return None, (
            f"principal moments {a:.6g}, {b:.6g}, {c:.6g} kg m^2 violate the triangle inequality "
            "(no physical body has them; several published parameter sets do)"
        )
    return None, None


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
