"""URDF front end: a ``.urdf`` file → link and joint records → :func:`dyngen.assemble.assemble`.

Parsed with the standard library's ``xml.parsers.expat``, which gives the line and column
of every element. Document type declarations and entities are refused outright (the three
handlers defusedxml installs: entity expansion bombs and external entities never reach
the model), and so are xacro leftovers (``xacro:`` elements, ``$(...)``/``${...}`` in
attribute values), which mean the file still needs ``xacro FILE.xacro > FILE.urdf``.
Only elements and attributes are looked at: an ``xmlns:xacro`` declaration or xacro text in
a comment is fine.

Read: ``<link>`` with ``<inertial>`` (``origin``, ``mass``, ``inertia``), ``<joint>`` with
``origin``, ``parent``, ``child``, ``axis``, ``limit``, ``mimic``. Ignored: ``visual``,
``collision``, ``gazebo``, ``transmission`` and ``<dynamics>``: dyngen's τ is rigid-body
dynamics, and friction comes from a robot YAML file (see ``dyngen convert``) or from
identification. The inertial frame is rotated into the link frame:
com = xyz, I_link = R(rpy) I_inertial R(rpy)ᵀ.
"""

from __future__ import annotations

import keyword
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from xml.parsers import expat

from .assemble import (
    FrameRecord,
    Inertial,
    JointRecord,
    LinkRecord,
    MimicRecord,
    Options,
    Where,
    matmul,
    rpy_matrix,
    transpose,
)
from .errors import Collector, InputError
from .load import LoadResult, is_c_identifier
from .model import Limits, Robot
from .quantity import Quantity, QuantityError, parse_quantity
from .validation import Location, inertia_problems, mass_problem, validate

MAX_URDF_BYTES = 16 << 20  # vendors' files with inline visuals run to a few MB
MAX_ELEMENTS = 200_000
MAX_XACRO_REPORTS = 20
XACRO_HINT = "run xacro first: xacro FILE.xacro > FILE.urdf"
_XACRO_VALUE = re.compile(r"\$[({]")


@dataclass
class Element:
    tag: str
    attrs: dict[str, str]
    line: int
    column: int
    path: str  # element path below <robot>, e.g. "joint/origin"
    children: list[Element] = field(default_factory=list)

    def find(self, tag: str) -> list[Element]:
        return [c for c in self.children if c.tag == tag]


class _Refused(Exception):
    pass


def parse_xml(data: bytes, diag: Collector) -> Element | None:
    """The element tree of ``data`` with positions, or None (problems in ``diag``)."""
    parser = expat.ParserCreate()
    stack: list[Element] = []
    root: list[Element] = []
    count = [0]
    xacro_reports = [0]

    def where() -> tuple[int, int]:
        return parser.CurrentLineNumber, parser.CurrentColumnNumber + 1

    def refuse_dtd(*_args) -> None:
        start = data.find(b"<!DOCTYPE")
        if start >= 0:  # expat reports the end of the declaration's head; point at its start
            line, col = (
                data.count(b"\n", 0, start) + 1,
                start - (data.rfind(b"\n", 0, start) + 1) + 1,
            )
        else:
            line, col = where()
        diag.error(
            line,
            col,
            "DOCTYPE",
            "document type declarations are not allowed in a URDF (entities could expand "
            "without bound or read other files); remove the <!DOCTYPE ...>",
        )
        raise _Refused

    def refuse_entity(name, *_args) -> None:
        line, col = where()
        diag.error(
            line,
            col,
            "ENTITY",
            f"entity declaration '{name}' is not allowed in a URDF; write the values out",
        )
        raise _Refused

    def refuse_external(*_args) -> int:
        line, col = where()
        diag.error(line, col, "ENTITY", "external entity references are not allowed in a URDF")
        raise _Refused

    def start(tag: str, attrs: dict[str, str]) -> None:
        count[0] += 1
        if count[0] > MAX_ELEMENTS:
            line, col = where()
            diag.error(line, col, tag, f"more than {MAX_ELEMENTS} elements; refused")
            raise _Refused
        line, col = where()
        parent = stack[-1] if stack else None
        path = (
            tag
            if parent is None or parent is (root[0] if root else None)
            else f"{parent.path}/{tag}"
        )
        element = Element(tag, dict(attrs), line, col, path)
        if tag.startswith("xacro:") and xacro_reports[0] < MAX_XACRO_REPORTS:
            xacro_reports[0] += 1
            diag.error(line, col, tag, f"xacro element <{tag}> in the file: {XACRO_HINT}")
        for name, value in attrs.items():
            if _XACRO_VALUE.search(value) and xacro_reports[0] < MAX_XACRO_REPORTS:
                xacro_reports[0] += 1
                diag.error(line, col, f"{path}/{name}", f"xacro expression {value!r}: {XACRO_HINT}")
        if parent is not None:
            parent.children.append(element)
        else:
            root.append(element)
        stack.append(element)

    def end(_tag: str) -> None:
        stack.pop()

    parser.StartDoctypeDeclHandler = refuse_dtd
    parser.EntityDeclHandler = refuse_entity
    parser.UnparsedEntityDeclHandler = refuse_entity
    parser.ExternalEntityRefHandler = refuse_external
    parser.StartElementHandler = start
    parser.EndElementHandler = end
    try:
        parser.Parse(data, True)
    except _Refused:
        return None
    except expat.ExpatError as exc:
        message = f"XML syntax error: {expat.ErrorString(exc.code)}"
        if exc.code == expat.errors.codes[expat.errors.XML_ERROR_TAG_MISMATCH] and stack:
            open_el = stack[-1]
            message += f" (<{open_el.tag}> opened on line {open_el.line} is not closed)"
        diag.error(exc.lineno, exc.offset + 1, "", message)
        return None
    return root[0] if root else None


class _Reader:
    def __init__(self, diag: Collector):
        self.diag = diag
        # the elements model values come from, by link or joint name (first given), for
        # the warnings :func:`dyngen.validation.validate` makes on the assembled model
        self.link_elements: dict[str, Element] = {}
        self.inertial_origins: dict[str, Element] = {}  # link → <inertial><origin>
        self.joint_elements: dict[str, Element] = {}
        self.joint_origins: dict[str, Element] = {}  # joint → <origin>

    def model_locations(self, robot: Robot) -> dict[str, Location]:
        """The model's key paths (``links[i].origin.xyz``, ``links[i].com``, ``links[i]``)
        → the URDF elements that give them, each message naming its link or joint: link i
        is the child link of the movable joint ``robot.links[i].joint_name``."""
        out: dict[str, Location] = {}
        for i, link in enumerate(robot.links):
            body = f"link '{link.name}': "
            joint_subject = f"joint '{link.joint_name}': "
            link_el = self.link_elements.get(link.name)
            if link_el is not None:
                out[f"links[{i}]"] = Location(link_el.line, link_el.column, link_el.path, body)
            joint_el = self.joint_elements.get(link.joint_name)
            origin_el = self.joint_origins.get(link.joint_name)
            for key in ("xyz", "rpy"):
                if origin_el is not None:
                    out[f"links[{i}].origin.{key}"] = Location(
                        origin_el.line, origin_el.column, f"{origin_el.path}/{key}", joint_subject
                    )
                elif joint_el is not None:
                    out[f"links[{i}].origin.{key}"] = Location(
                        joint_el.line, joint_el.column, joint_el.path, joint_subject
                    )
            com_el = self.inertial_origins.get(link.name)
            if com_el is not None:
                out[f"links[{i}].com"] = Location(
                    com_el.line, com_el.column, f"{com_el.path}/xyz", body
                )
        return out

    def error(self, el: Element, key: str, message: str) -> None:
        self.diag.error(el.line, el.column, f"{el.path}/{key}" if key else el.path, message)

    def at(self, el: Element, key: str = "") -> Where:
        return el.line, el.column, f"{el.path}/{key}" if key else el.path

    def one(self, el: Element, tag: str, required: bool = False) -> Element | None:
        found = el.find(tag)
        if len(found) > 1:
            self.error(
                found[1],
                "",
                f"<{tag}> given twice in this <{el.tag}> (first on line {found[0].line})",
            )
        if not found:
            if required:
                self.error(el, tag, f"missing <{tag}> element")
            return None
        return found[0]

    def attr(self, el: Element, name: str, required: bool = True) -> str | None:
        if name not in el.attrs:
            if required:
                self.error(el, name, f"missing attribute '{name}'")
            return None
        return el.attrs[name]

    def name(self, el: Element, attr: str = "name") -> str | None:
        text = self.attr(el, attr)
        if text is not None and not text.strip():
            self.error(el, attr, "empty name")
            return None
        return text

    def numbers(self, el: Element, name: str, count: int, default=None, what: str = "a number"):
        """``count`` numbers (as :class:`Quantity`) from a space-separated attribute."""
        text = self.attr(el, name, required=default is None)
        if text is None:
            return default
        if _XACRO_VALUE.search(text):
            return None  # reported as a xacro leftover while parsing
        parts = text.split()
        if len(parts) != count:
            self.error(
                el,
                name,
                f"expected {count} number{'s' if count > 1 else ''} ({what}), got {len(parts)}: {text!r}",
            )
            return None
        out = []
        for part in parts:
            try:
                out.append(parse_quantity(part))
            except QuantityError as exc:
                self.error(el, name, f"cannot read {part!r} as a number: {exc}")
                return None
        return out

    def number(
        self, el: Element, name: str, default: float | None = None, what: str = "a number"
    ) -> float | None:
        values = self.numbers(el, name, 1, None if default is None else [Quantity(default)], what)
        return None if values is None else values[0].value

    def limit(self, el: Element, name: str) -> float | None:
        """A <limit> attribute; None when absent or beyond 1e9 (files write 1e16 for "none")."""
        text = el.attrs.get(name)
        if text is None:
            return None
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if math.isnan(value) or _XACRO_VALUE.search(text):
            if not _XACRO_VALUE.search(text):
                self.error(el, name, f"cannot read {text!r} as a number")
            return None
        return None if abs(value) > 1e9 else value

    # -- elements ------------------------------------------------------------------------
    def origin(self, parent: Element):
        """(xyz floats, rpy Quantities) of ``parent``'s <origin>, zero when absent; None if bad."""
        el = self.one(parent, "origin")
        zero = Quantity(0.0)
        if el is None:
            return (0.0, 0.0, 0.0), (zero, zero, zero)
        xyz = self.numbers(el, "xyz", 3, [zero] * 3, "x y z in m")
        rpy = self.numbers(el, "rpy", 3, [zero] * 3, "roll pitch yaw in rad")
        if xyz is None or rpy is None:
            return None
        return tuple(q.value for q in xyz), tuple(rpy)

    def link(self, el: Element) -> LinkRecord | None:
        name = self.name(el)
        if name is not None:
            self.link_elements.setdefault(name, el)
        inertial = None
        block = self.one(el, "inertial")
        ok = name is not None
        if block is not None:
            inertial = self.inertial(block, name or "?")
            ok = ok and inertial is not None
        if name is None:
            return None
        del ok  # a link with a bad <inertial> still takes part in the structure checks
        return LinkRecord(name, inertial, self.at(el))

    def inertial(self, block: Element, link: str) -> Inertial | None:
        origin = self.origin(block)
        for origin_el in block.find("origin")[:1]:  # one() has reported a second
            self.inertial_origins.setdefault(link, origin_el)
        mass_el = self.one(block, "mass", required=True)
        inertia_el = self.one(block, "inertia", required=True)
        mass = None if mass_el is None else self.number(mass_el, "value", what="a mass in kg")
        problem = None if mass is None else mass_problem(mass)
        if problem:
            self.error(mass_el, "value", f"link '{link}': {problem}")  # type: ignore[arg-type]
            mass = None
        elements = {}
        if inertia_el is not None:
            for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                elements[key] = self.number(inertia_el, key, what="an inertia element in kg m^2")
        if (
            origin is None
            or mass is None
            or inertia_el is None
            or any(v is None for v in elements.values())
        ):
            return None
        e = elements
        m = (
            (e["ixx"], e["ixy"], e["ixz"]),
            (e["ixy"], e["iyy"], e["iyz"]),
            (e["ixz"], e["iyz"], e["izz"]),
        )
        error, warning = inertia_problems(m)  # type: ignore[arg-type]
        if error:
            self.error(inertia_el, "", f"link '{link}': {error}")
            return None
        if warning:
            self.diag.warning(
                inertia_el.line, inertia_el.column, inertia_el.path, f"link '{link}': {warning}"
            )
        xyz, rpy = origin
        r = rpy_matrix(rpy)
        if r != ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)):
            rotated = matmul(matmul(r, m), transpose(r))  # type: ignore[arg-type]
            m = tuple(
                tuple(0.5 * (rotated[i][j] + rotated[j][i]) + 0.0 for j in range(3))
                for i in range(3)
            )  # type: ignore[assignment]
        return Inertial(mass, xyz, m)  # type: ignore[arg-type]

    def joint(self, el: Element) -> JointRecord | None:
        name = self.name(el)
        kind = self.attr(el, "type")
        fields: dict[str, Where] = {"type": self.at(el, "type")}
        if name is not None:
            self.joint_elements.setdefault(name, el)
            for origin_el in el.find("origin")[:1]:  # origin() reports a second
                self.joint_origins.setdefault(name, origin_el)
        links = {}
        for role in ("parent", "child"):
            sub = self.one(el, role, required=True)
            if sub is not None:
                links[role] = self.name(sub, "link")
                fields[role] = self.at(sub, "link")
        origin = self.origin(el)
        for origin_el in el.find("origin")[:1]:
            fields["origin.xyz"] = self.at(origin_el, "xyz")
            fields["origin.rpy"] = self.at(origin_el, "rpy")
        axis_el = self.one(el, "axis")
        axis = (1.0, 0.0, 0.0)  # URDF's default
        if axis_el is not None:
            values = self.numbers(axis_el, "xyz", 3, None, "the axis x y z")
            fields["axis"] = self.at(axis_el, "xyz")
            axis = None if values is None else tuple(q.value for q in values)  # type: ignore[assignment]
        limits = None
        limit_el = self.one(el, "limit")
        if limit_el is not None:
            lower, upper, velocity = (
                self.limit(limit_el, key) for key in ("lower", "upper", "velocity")
            )
            limits = Limits(lower, upper, velocity)
        mimic = None
        mimic_el = self.one(el, "mimic")
        if mimic_el is not None:
            target = self.name(mimic_el, "joint")
            mult = self.number(mimic_el, "multiplier", 1.0)
            off = self.number(mimic_el, "offset", 0.0)
            if target is not None and mult is not None and off is not None:
                mimic = MimicRecord(target, mult, off, self.at(mimic_el, "joint"))
        if name is None or kind is None or len(links) < 2 or None in links.values():
            return None
        # bad numbers are already reported: the record still takes part in the structure checks
        origin = origin or ((0.0, 0.0, 0.0), (Quantity(0.0),) * 3)
        axis = axis or (0.0, 0.0, 1.0)
        if kind == "fixed":
            mimic = None  # a <mimic> on a fixed joint means nothing
        return JointRecord(
            name=name,
            type=kind,
            parent=links["parent"],  # type: ignore[arg-type]
            child=links["child"],  # type: ignore[arg-type]
            where=self.at(el),
            xyz=origin[0],
            rpy=origin[1],
            axis=axis,
            mimic=mimic,
            limits=limits,
            fields=fields,
        )


def robot_records(
    data: bytes, diag: Collector, fallback_name: str | None = None, reader: _Reader | None = None
):
    """(name, links, joints) of a URDF document; None where invalid (problems in ``diag``).
    ``reader`` (a new one by default) keeps where each link and joint was read."""
    if len(data) > MAX_URDF_BYTES:
        diag.error(
            1, 1, "", f"file is {len(data)} bytes; URDF files are limited to {MAX_URDF_BYTES}"
        )
        return None
    root = parse_xml(data, diag)
    if root is None:
        if not diag.errors:
            diag.error(1, 1, "", "the file has no elements (expected <robot name=...>)")
        return None
    if root.tag != "robot":
        diag.error(
            root.line,
            root.column,
            root.tag,
            f"the root element is <{root.tag}>; a URDF's is <robot>",
        )
        return None
    reader = reader or _Reader(diag)
    name = root.attrs.get("name", "")
    if not (is_c_identifier(name) and not keyword.iskeyword(name) and len(name) <= 40):
        if fallback_name is not None:
            name = fallback_name
        else:
            problem = (
                f"robot name {name!r} is not usable as a C identifier and file name prefix "
                "(letters, digits and '_', at most 40)"
                if name
                else "the <robot> element has no name"
            )
            diag.error(
                root.line, root.column, "robot/name", f"{problem}; give one with --prefix NAME"
            )
    links = [reader.link(el) for el in root.find("link")]
    joints = [reader.joint(el) for el in root.find("joint")]
    if not root.find("link"):
        diag.error(root.line, root.column, "robot", "no <link> elements")
        return None
    if None in links or None in joints:
        return None  # a record missing: the structure checks would report phantoms
    return name, links, joints


def load_urdf(
    path: str | Path,
    display_name: str | None = None,
    options: Options | None = None,
    fallback_name: str | None = None,
) -> LoadResult:
    """Read and validate a URDF file; raise :class:`InputError` listing every problem."""
    from .files import read_input

    name = display_name or str(path)
    return parse_urdf(read_input(Path(path), name, "the file"), name, options, fallback_name)


def parse_urdf(
    data: bytes | str,
    file: str = "<robot>",
    options: Options | None = None,
    fallback_name: str | None = None,
    frames: list[FrameRecord] = (),  # type: ignore[assignment]
) -> LoadResult:
    from .assemble import assemble

    diag = Collector(file)
    if isinstance(data, str):
        data = data.encode()
    reader = _Reader(diag)
    records = robot_records(data, diag, fallback_name, reader)
    robot = None
    if records is not None:
        name, links, joints = records
        robot = assemble(name, links, joints, diag, source=file, options=options, frames=frames)
    if diag.errors or robot is None:
        raise InputError(sorted(diag.errors) + sorted(diag.warnings))
    diag.items.extend(validate(robot, reader.model_locations(robot), joints, name_joints=True))
    return LoadResult(robot, sorted(diag.warnings))
