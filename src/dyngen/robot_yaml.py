"""The robot YAML schema: which keys a robot file has, in its two forms, read into a model.

A robot file is a mapping: ``name``, ``convention``, ``gravity``, ``parameters`` (runtime
parameters with their defaults, usable wherever a number is), ``links`` and, in the
joint-frame form, ``tip``, ``lock``, ``base``; ``frames`` in both. Its links are either
**DH rows** (``joint``, ``a``, ``alpha``, ``d``, ``theta`` in the file's DH convention) or
**joint frames** (``joint``, ``origin: {xyz, rpy}``, ``axis``, ``parent``, ``mimic``;
URDF's joints, assembled into a tree by :mod:`dyngen.assemble`), each with its inertial
data (``mass``, ``com``, ``inertia``), ``motor``, ``friction``, names and ``limits``.

:class:`RobotReader` reads a composed document (:mod:`dyngen.yaml_source`) against this
schema; each body is checked as written (:func:`dyngen.validation.inertia_problems`), and
the model as a whole by :func:`dyngen.validation.validate`, called by :mod:`dyngen.load`.
"""

from __future__ import annotations

import difflib
import keyword
import re
from collections.abc import Mapping
from dataclasses import replace
from fractions import Fraction

import yaml

from .assemble import (
    FrameRecord,
    Inertial,
    JointRecord,
    LinkRecord,
    MimicRecord,
    Options,
    assemble,
    rpy_matrix,
)
from .errors import Collector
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
from .quantity import Quantity, is_non_finite_word, near_quarter_turn, parse_quantity, snap_angle
from .validation import Location, inertia_problems, mass_problem
from .yaml_source import STR_TAG, TooLarge, YamlReader, describe, where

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
_C_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_NAME = re.compile(r"\s*[A-Za-z_][A-Za-z0-9_]*\s*\Z")
_ENTRY = re.compile(r"links\[\d+\]")
Origin = tuple[tuple[float, float, float], tuple[Quantity, Quantity, Quantity]]
_ZERO_ANGLE = Quantity(0.0, Fraction(0))
ZERO_ORIGIN: Origin = ((0.0, 0.0, 0.0), (_ZERO_ANGLE, _ZERO_ANGLE, _ZERO_ANGLE))
ZERO_INERTIA: Matrix3 = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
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


def is_c_identifier(text: str) -> bool:
    """Usable as the prefix of C symbols and file names: letters, digits, '_', no keyword."""
    return bool(_C_IDENTIFIER.match(text)) and text not in _C_KEYWORDS


class RobotReader(YamlReader):
    """Reads a robot document's node tree (module docstring) into a :class:`Robot`.

    ``tip`` and ``lock`` are the command line's (they take precedence over the file's).
    After :meth:`robot`, :meth:`model_locations` maps the model's key paths to the file's.
    """

    def __init__(
        self, diag: Collector, tip: str | None = None, lock: Mapping[str, float] | None = None
    ):
        super().__init__(diag, "a robot file", MAX_NODES)
        self.cli_tip = tip
        self.cli_lock = dict(lock or {})
        self.parameters: dict[str, Parameter] = {}
        self.parameter_nodes: dict[str, yaml.Node] = {}
        self.used_parameters: set[str] = set()
        self.entry_of_link: dict[str, str] = {}  # joint-frame form: a link's name → "links[j]"
        self.joint_records: list[JointRecord] = []  # joint-frame form: the joints as written

    def scalar(self, node: yaml.Node, path: str, what: str) -> Scalar | None:
        """A number, or the name of a declared parameter."""
        if (
            isinstance(node, yaml.ScalarNode)
            and node.tag == STR_TAG
            and _NAME.match(str(node.value))
            and node.value.strip() != "pi"
            and not is_non_finite_word(node.value)
        ):
            if not self.visit(node, path):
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
        """[x, y, z] of numbers or runtime parameters (a centre of mass, gravity)."""
        values: list[Scalar] | None = self.numbers(node, path, 3, what, self.scalar, " [x, y, z]")
        return None if values is None else (values[0], values[1], values[2])

    # -- robot ---------------------------------------------------------------------------
    def robot(self, root: yaml.Node | None, file: str) -> Robot | None:
        if root is None:
            self.diag.error(1, 1, "", "the file is empty (expected a robot description mapping)")
            return None
        try:
            return self._robot(root, file)
        except TooLarge:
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
        gravity: Vector3 | None = DEFAULT_GRAVITY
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
        self._warn_unused_parameters(robot)
        return robot

    def _warn_unused_parameters(self, robot: Robot) -> None:
        for parameter in robot.parameters:
            if parameter.name not in self.used_parameters:
                self.warning(
                    self.parameter_nodes[parameter.name],
                    f"parameters.{parameter.name}",
                    "parameter is declared but never used",
                )

    def _parameters(self, node: yaml.Node) -> None:
        if not self.visit(node, "parameters"):
            return
        if not isinstance(node, yaml.MappingNode):
            self.error(
                node,
                "parameters",
                f"expected a mapping of parameter names to default values, got {describe(node)}",
            )
            return
        upper: dict[str, str] = {}
        for key_node, value_node in node.value:
            name = str(key_node.value)
            path = f"parameters.{name}"
            if not self.visit(key_node, path):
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
                line, _ = where(self.parameter_nodes[name])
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
        if not self.visit(node, "links"):
            return None
        if not isinstance(node, yaml.SequenceNode):
            self.error(
                node, "links", f"expected a list of links (one per joint), got {describe(node)}"
            )
            return None
        if not node.value:
            self.error(node, "links", "the robot has no links (expected at least one joint)")
            return None
        if len(node.value) > MAX_LINKS:
            self.error(node, "links", f"{len(node.value)} links; at most {MAX_LINKS} are supported")
            return None
        read = [self._link(item, f"links[{i}]") for i, item in enumerate(node.value)]
        links = [link for link in read if link is not None]
        return links if len(links) == len(read) else None

    def _link(self, node: yaml.Node, path: str) -> Link | None:
        entries = self.mapping(
            node, path, LINK_KEYS, ("joint", "mass"), "one link: joint, DH row and inertial data"
        )
        if entries is None:
            return None
        joint = None
        if "joint" in entries:
            joint = self._enum(entries["joint"], f"{path}.joint", JointType, "joint type")
        a = self._optional_number(entries, "a", path, "a length in m")
        d = self._optional_number(entries, "d", path, "a length in m")
        alpha = self._angle(entries, "alpha", path)
        theta = self._angle(entries, "theta", path)
        mass = self._mass(entries["mass"], f"{path}.mass") if "mass" in entries else None
        com: Vector3 | None = (0.0, 0.0, 0.0)
        if "com" in entries:
            com = self.vector3(
                entries["com"], f"{path}.com", "the centre of mass in link frame (m)"
            )
        inertia: Matrix3 | None = ZERO_INERTIA
        if "inertia" in entries:
            inertia = self._inertia(entries["inertia"], f"{path}.inertia")
        drive_ok, motor, friction = self._drive(entries, path)
        if "mimic" in entries:
            self.error(
                entries["mimic"],
                f"{path}.mimic",
                "mimic joints need the joint-frame form (origin/axis/parent), not a DH row",
            )
            return None
        name = self.text(entries["name"], f"{path}.name", "a name") if "name" in entries else ""
        joint_name = (
            self.text(entries["joint_name"], f"{path}.joint_name", "a name")
            if "joint_name" in entries
            else ""
        )
        limits_ok, limits = self._optional_limits(entries, path)
        if (
            joint is None
            or mass is None
            or com is None
            or inertia is None
            or not drive_ok
            or not limits_ok
            or name is None
            or joint_name is None
            or a is None
            or d is None
            or alpha is None
            or theta is None
        ):
            return None
        return Link(
            name=name,
            joint_name=joint_name,
            limits=limits,
            joint=joint,
            a=a,
            alpha=alpha,
            d=d,
            theta=theta,
            mass=mass,
            com=com,
            inertia=inertia,
            motor=motor,
            friction=friction,
            location=where(node),
        )

    def _drive(
        self, entries: Mapping[str, yaml.Node], path: str
    ) -> tuple[bool, Motor | None, Friction | None]:
        """(all read, motor, friction) of a link; None where not given."""
        motor = self._motor(entries["motor"], f"{path}.motor") if "motor" in entries else None
        friction = (
            self._friction(entries["friction"], f"{path}.friction")
            if "friction" in entries
            else None
        )
        ok = (motor is not None or "motor" not in entries) and (
            friction is not None or "friction" not in entries
        )
        return ok, motor, friction

    def _optional_limits(
        self, entries: Mapping[str, yaml.Node], path: str
    ) -> tuple[bool, Limits | None]:
        """(read, limits): (True, None) where the link gives none."""
        if "limits" not in entries:
            return True, None
        limits = self._limits(entries["limits"], f"{path}.limits")
        return limits is not None, limits

    def _mass(self, node: yaml.Node, path: str) -> Scalar | None:
        mass = self.scalar(node, path, "a mass in kg")
        problem = None if mass is None else mass_problem(mass)
        if problem:
            self.error(node, path, problem)
            return None
        return mass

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
                if not self.visit(c, f"{path}.coulomb"):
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
            if not self.visit(node, path):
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
            read = [
                [
                    self.scalar(v, f"{path}[{i}][{j}]", "an inertia element in kg m^2")
                    for j, v in enumerate(r.value)
                ]
                for i, r in enumerate(rows)
            ]
            m_list = [[v for v in row if v is not None] for row in read]
            if any(len(row) < 3 for row in m_list):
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
            )
        else:
            if self.visit(node, path):
                self.error(
                    node,
                    path,
                    f"expected the inertia as a mapping or a 3x3 list, got {describe(node)}",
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
        kinds: list[str | None] = []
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

    def _origin(self, node: yaml.Node, path: str) -> Origin | None:
        """(xyz in m, rpy as written) of a joint's ``origin: {xyz, rpy}``."""
        entries = self.mapping(
            node, path, ("xyz", "rpy"), (), "the joint origin: {xyz: [x, y, z], rpy: [r, p, y]}"
        )
        if entries is None:
            return None
        xyz, rpy = self._xyz_rpy(entries, path)
        if xyz is None or rpy is None:
            return None
        return (xyz[0].value, xyz[1].value, xyz[2].value), (rpy[0], rpy[1], rpy[2])

    def _xyz_rpy(
        self, entries: dict[str, yaml.Node], path: str
    ) -> tuple[list[Quantity] | None, list[Quantity] | None]:
        """A placement's ``xyz`` (m) and ``rpy`` (rad) entries, each [0, 0, 0] when absent
        (None where an entry is wrong: reported)."""
        zero = Quantity(0.0, Fraction(0))
        xyz = (
            self.numbers(entries["xyz"], f"{path}.xyz", 3, "x, y, z in m", self.number)
            if "xyz" in entries
            else [zero] * 3
        )
        rpy = (
            self.numbers(entries["rpy"], f"{path}.rpy", 3, "roll, pitch, yaw in rad", self.number)
            if "rpy" in entries
            else [zero] * 3
        )
        return xyz, rpy

    def _limits(self, node: yaml.Node, path: str) -> Limits | None:
        entries = self.mapping(
            node, path, ("q", "qd", "qdd"), (), "limits: {q: [lower, upper], qd: v, qdd: a}"
        )
        if entries is None:
            return None
        lower = upper = velocity = acceleration = None
        if "q" in entries:
            pair = self.numbers(
                entries["q"], f"{path}.q", 2, "[lower, upper] in rad or m", self.number
            )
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

        links = {robot.link_name(i): i for i in range(len(robot.links))} | {"base": -1}
        frames: list[Frame] = []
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
                Frame(record.name, links[record.parent], record.xyz, rpy_matrix(record.rpy))
            )
        return tuple(frames) if ok else None

    def _frame_records(self, entries: dict[str, yaml.Node]) -> tuple[list[FrameRecord], bool]:
        """The ``frames:`` block: named frames {parent, xyz, rpy} rigidly attached to a link."""

        frames: list[FrameRecord] = []
        if "frames" not in entries:
            return frames, True
        ok = True
        node = entries["frames"]
        if not (self.visit(node, "frames") and isinstance(node, yaml.MappingNode)):
            self.error(
                node,
                "frames",
                f"expected a mapping of frame names to {{parent, xyz, rpy}}, got {describe(node)}",
            )
            return frames, False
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
            parent = self.text(fe["parent"], f"{path}.parent", "a link name")
            xyz, rpy = self._xyz_rpy(fe, path)
            if parent is None or xyz is None or rpy is None:
                ok = False
                continue
            frames.append(
                FrameRecord(
                    fname,
                    parent,
                    (*where(key_node), path),
                    (xyz[0].value, xyz[1].value, xyz[2].value),
                    (rpy[0], rpy[1], rpy[2]),
                )
            )
        return frames, ok

    def _frame_robot(
        self,
        entries: dict[str, yaml.Node],
        name: str | None,
        gravity: Vector3 | None,
        file: str,
    ) -> Robot | None:

        links_node = entries.get("links")
        if links_node is None or not self.visit(links_node, "links"):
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
            base = self.text(entries["base"], "base", "the name of the base link") or "base"
        link_records = [LinkRecord(base, None, (*where(links_node), "links"))]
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
            text = self.text(entries["tip"], "tip", "a link name")
            if tip is None and text is not None:
                tip, tip_where = text, (*where(entries["tip"]), "tip")
        lock: dict[str, float] = {}
        lock_where = {}
        if "lock" in entries:
            node = entries["lock"]
            if self.visit(node, "lock") and isinstance(node, yaml.MappingNode):
                for key_node, value_node in node.value:
                    joint = str(key_node.value)
                    q = self.number(value_node, f"lock.{joint}", "a joint value in rad or m")
                    if q is not None:
                        lock[joint] = q.value
                        lock_where[joint] = (*where(key_node), f"lock.{joint}")
            else:
                self.error(
                    node,
                    "lock",
                    f"expected a mapping of joint names to values, got {describe(node)}",
                )
        for joint, value in self.cli_lock.items():
            lock[joint] = value
            lock_where[joint] = (1, 1, "--lock")
        frames, frames_ok = self._frame_records(entries)
        ok = ok and frames_ok
        if len(joint_records) < len(links_node.value):
            return None  # an entry without joint type or names: structure checks would mislead
        options = Options(tip, lock, tip_where, lock_where)
        self.joint_records = joint_records
        robot = assemble(  # with a bad name or gravity too, for its structure checks
            name or "",
            link_records,
            joint_records,
            self.diag,
            gravity=gravity or DEFAULT_GRAVITY,
            parameters=tuple(self.parameters.values()),
            source=file,
            options=options,
            frames=frames,
        )
        if robot is None or not ok or name is None or gravity is None:
            return None
        self._warn_unused_parameters(robot)
        return robot

    def _frame_link(
        self, node: yaml.Node, path: str, i: int, previous: str
    ) -> tuple[LinkRecord, JointRecord, bool] | None:
        """(LinkRecord, JointRecord, every value read) of one entry of the joint-frame form;
        None when its joint type or names are missing."""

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
        entry = (*where(node), path)
        fields: dict[str, tuple[int, int, str]] = {}
        kind = None
        if "joint" in entries:
            kind = self.text(entries["joint"], f"{path}.joint", "a joint type")
            fields["type"] = (*where(entries["joint"]), f"{path}.joint")
        names: dict[str, str | None] = {}
        for key, default in (
            ("name", f"link{i + 1}"),
            ("joint_name", f"joint{i + 1}"),
            ("parent", previous),
        ):
            names[key] = (
                self.text(entries[key], f"{path}.{key}", "a name") if key in entries else default
            )
            if key in entries:
                fields[{"parent": "parent", "name": "child", "joint_name": "name"}[key]] = (
                    *where(entries[key]),
                    f"{path}.{key}",
                )
        origin = (
            self._origin(entries["origin"], f"{path}.origin")
            if "origin" in entries
            else ZERO_ORIGIN
        )
        for key in ("xyz", "rpy"):
            for k in range(3):
                component = f"{path}.origin.{key}[{k}]"
                if component in self.locations:
                    fields[f"origin.{key}[{k}]"] = (*self.locations[component], component)
        axis: tuple[float, float, float] | None = (0.0, 0.0, 1.0)
        if "axis" in entries:
            values = self.numbers(
                entries["axis"], f"{path}.axis", 3, "the joint axis [x, y, z]", self.number
            )
            axis = None if values is None else (values[0].value, values[1].value, values[2].value)
            fields["axis"] = (*where(entries["axis"]), f"{path}.axis")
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
            target = self.text(me["joint"], f"{path}.mimic.joint", "a joint name")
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
                    target, mult.value, off.value, (*where(me["joint"]), f"{path}.mimic.joint")
                )
        limits_ok, limits = self._optional_limits(entries, path)
        mass = self._mass(entries["mass"], f"{path}.mass") if "mass" in entries else 0.0
        com = (
            self.vector3(entries["com"], f"{path}.com", "the centre of mass in link frame (m)")
            if "com" in entries
            else (0.0, 0.0, 0.0)
        )
        inertia = (
            self._inertia(entries["inertia"], f"{path}.inertia")
            if "inertia" in entries
            else ZERO_INERTIA
        )
        drive_ok, motor, friction = self._drive(entries, path)
        link_name, joint_name, parent = names["name"], names["joint_name"], names["parent"]
        if kind is None or link_name is None or joint_name is None or parent is None:
            return None
        complete = (
            limits_ok
            and drive_ok
            and all(v is not None for v in (origin, axis, mass, com, inertia))
        )
        # with bad numbers (already reported) the entry still takes part in the structure checks
        link = LinkRecord(
            link_name,
            Inertial(
                0.0 if mass is None else mass, com or (0.0, 0.0, 0.0), inertia or ZERO_INERTIA
            ),
            (*entry[:2], path),
        )
        self.entry_of_link.setdefault(link_name, path)
        origin = origin or ZERO_ORIGIN
        joint = JointRecord(
            name=joint_name,
            type=kind,
            parent=parent,
            child=link_name,
            where=entry,
            xyz=origin[0],
            rpy=origin[1],
            axis=axis or (0.0, 0.0, 1.0),
            mimic=mimic,
            limits=limits,
            motor=motor,
            friction=friction,
            fields=fields,
        )
        return link, joint, complete

    def model_locations(self, robot: Robot) -> dict[str, tuple[int, int] | Location]:
        """The model's key paths (``links[i].origin.xyz[2]``) → where the file gives them.

        In a DH table link i is ``links[i]``; in the joint-frame form links merged across
        fixed or held joints drop out, so link i is the entry that named it (shown with the
        file's key path)."""
        if robot.convention is not Convention.FRAMES:
            return dict(self.locations)
        by_entry: dict[str, list[tuple[str, tuple[int, int]]]] = {}
        for path, loc in self.locations.items():
            m = _ENTRY.match(path)
            if m:
                by_entry.setdefault(m.group(0), []).append((path[m.end() :], loc))
        out: dict[str, tuple[int, int] | Location] = {}
        for i, link in enumerate(robot.links):
            entry = self.entry_of_link.get(link.name)
            for rest, (line, column) in by_entry.get(entry or "", []):
                out[f"links[{i}]{rest}"] = Location(line, column, f"{entry}{rest}")
        return out
