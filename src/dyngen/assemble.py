"""Front-end-neutral tree builder: links and joints as plain records → a :class:`Robot`.

The URDF reader (:mod:`dyngen.urdf`) and the YAML frame form (:mod:`dyngen.robot_yaml`) both
produce :class:`LinkRecord` and :class:`JointRecord` lists and call :func:`assemble`, which

1. checks the structure: duplicate link or joint names, unknown parent/child links, a link
   with two parents, several roots, cycles, unknown or refused joint types, mimic targets;
2. decides which joints are degrees of freedom: every movable (revolute, continuous,
   prismatic) non-mimic joint, or with ``tip`` only those on the path root → tip; every
   other movable joint is *held* at 0 or at its ``lock`` value;
3. merges rigid joints (fixed and held) away: the child's mass, first moment and inertia
   are folded into the surviving ancestor link's frame,

       c = Σ m_k c_k / M,   I_c = Σ_k (R_k I_k R_kᵀ + m_k (|d_k|² 1 − d_k d_kᵀ)),  d_k = c_k − c

   (rotation and parallel axis theorem), and the child's children are re-parented with
   composed origins T_host,child = T_host,parent · [R(rpy)|xyz] · M(q_held);
4. resolves ``<mimic>``: q = multiplier · q_master + offset, a mimic of a mimic composed,
   a mimic whose master is held held itself, a mimic on a fixed joint ignored;
5. numbers the links depth-first from the root with children in file order, so the
   degrees of freedom are the non-mimic links in that order.

The root link is the fixed base: its own inertia plays no part in the dynamics. Every
problem is collected with its location into the front end's :class:`Collector`.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

from .errors import Collector
from .model import (
    Convention,
    Frame,
    Friction,
    JointFrame,
    JointType,
    Limits,
    Link,
    Matrix3,
    Mimic,
    Motor,
    Parameter,
    Robot,
    Scalar,
    Vector3,
    default_value,
)
from .quantity import Quantity, cos_sin, snap_angle

Where = tuple[int, int, str]  # line, column, key path (element/attribute) of a value
Mat = tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]
Vec = tuple[float, float, float]

MOVABLE = ("revolute", "continuous", "prismatic")
JOINT_TYPES = (*MOVABLE, "fixed")
REFUSED_TYPES = ("floating", "planar")
MAX_LINKS = 100
IDENTITY: Mat = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
ZERO3: Vec = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Inertial:
    """Mass (kg), centre of mass and inertia about it, both in the link frame (kg m²)."""

    mass: Scalar
    com: Vector3 = (0.0, 0.0, 0.0)
    inertia: Matrix3 = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


@dataclass(frozen=True)
class LinkRecord:
    name: str
    inertial: Inertial | None
    where: Where


@dataclass(frozen=True)
class MimicRecord:
    joint: str
    multiplier: float = 1.0
    offset: float = 0.0
    where: Where = (1, 1, "")


@dataclass(frozen=True)
class JointRecord:
    """One joint as written: ``xyz``/``rpy`` its origin in the parent link frame, ``axis``
    in the child link frame (any non-zero length; normalised here)."""

    name: str
    type: str
    parent: str
    child: str
    where: Where
    xyz: Vec = ZERO3
    rpy: tuple[Quantity, Quantity, Quantity] = (Quantity(0.0), Quantity(0.0), Quantity(0.0))
    axis: Vec = (0.0, 0.0, 1.0)
    mimic: MimicRecord | None = None
    limits: Limits | None = None
    motor: Motor | None = None
    friction: Friction | None = None
    fields: Mapping[str, Where] = field(default_factory=dict)  # where parent/child/type/axis are

    def at(self, key: str) -> Where:
        return self.fields.get(key, self.where)


@dataclass(frozen=True)
class FrameRecord:
    """A named frame on link ``parent``: x_parent = R(rpy) x_frame + xyz."""

    name: str
    parent: str
    where: Where
    xyz: Vec = ZERO3
    rpy: tuple[Quantity, Quantity, Quantity] = (Quantity(0.0), Quantity(0.0), Quantity(0.0))


@dataclass(frozen=True)
class Options:
    """Which joints are degrees of freedom; ``where`` locates the options for diagnostics."""

    tip: str | None = None
    lock: Mapping[str, float] = field(default_factory=dict)
    tip_where: Where = (1, 1, "--tip")
    lock_where: Mapping[str, Where] = field(default_factory=dict)


# -- small exact linear algebra (floats; 0 and ±1 entries stay exact) -----------------------
def _clean(x: float) -> float:
    return x + 0.0  # −0.0 → 0.0, so that equal models print equal code


def _vector(entry: Callable[[int], float]) -> Vec:
    """(entry(0), entry(1), entry(2))."""
    return entry(0), entry(1), entry(2)


def _matrix(entry: Callable[[int, int], float]) -> Mat:
    """The 3 × 3 matrix of entry(i, j), row by row."""
    return (
        _vector(lambda j: entry(0, j)),
        _vector(lambda j: entry(1, j)),
        _vector(lambda j: entry(2, j)),
    )


def _cleaned(v: Sequence[float]) -> Vec:
    return _vector(lambda i: _clean(float(v[i])))


def matmul(a: Mat, b: Mat) -> Mat:
    return _matrix(
        lambda i, j: _clean(sum(a[i][k] * b[k][j] for k in range(3) if a[i][k] and b[k][j]))
    )


def matvec(a: Mat, v: Vec) -> Vec:
    return _vector(lambda i: _clean(sum(a[i][k] * v[k] for k in range(3) if a[i][k] and v[k])))


def transpose(a: Mat) -> Mat:
    return _matrix(lambda i, j: a[j][i])


def add(a: Vec, b: Vec) -> Vec:
    return _vector(lambda i: _clean(a[i] + b[i]))


Transform = tuple[Mat, Vec]
IDENTITY_TRANSFORM: Transform = (IDENTITY, ZERO3)


def compose(a: Transform, b: Transform) -> Transform:
    """[R_a|p_a]·[R_b|p_b] = [R_a R_b | R_a p_b + p_a]."""
    if a == IDENTITY_TRANSFORM:
        return b
    return matmul(a[0], b[0]), add(matvec(a[0], b[1]), a[1])


def rpy_matrix(rpy: tuple[Quantity, Quantity, Quantity]) -> Mat:
    """R(rpy) = Rz(yaw) Ry(pitch) Rx(roll), exact for multiples of π/2 (after the 1e-12 snap)."""
    cr, sr = cos_sin(snap_angle(rpy[0]))
    cp, sp = cos_sin(snap_angle(rpy[1]))
    cy, sy = cos_sin(snap_angle(rpy[2]))
    rz: Mat = ((cy, -sy, 0.0), (sy, cy, 0.0), (0.0, 0.0, 1.0))
    ry: Mat = ((cp, 0.0, sp), (0.0, 1.0, 0.0), (-sp, 0.0, cp))
    rx: Mat = ((1.0, 0.0, 0.0), (0.0, cr, -sr), (0.0, sr, cr))
    return matmul(matmul(rz, ry), rx)


def matrix_rpy(r: Mat) -> tuple[float, float, float]:
    """Roll, pitch, yaw with R = Rz(yaw) Ry(pitch) Rx(roll) (roll = 0 at gimbal lock)."""
    pitch = math.atan2(-r[2][0], math.hypot(r[0][0], r[1][0]))
    if math.hypot(r[0][0], r[1][0]) < 1e-12:
        return 0.0, pitch, math.atan2(-r[0][1], r[1][1])
    return math.atan2(r[2][1], r[2][2]), pitch, math.atan2(r[1][0], r[0][0])


def canonical_rotation(r: Mat) -> tuple[Mat, tuple[float, float, float]]:
    """R(rpy) and rpy for the roll, pitch, yaw of ``r``: within round-off of ``r``, and
    exactly what a robot file giving those angles (as :mod:`dyngen.robot_file` writes
    them) reads back to, so that a converted file models the same numbers bit for bit."""
    roll, pitch, yaw = (snap_angle(Quantity(a)) for a in matrix_rpy(r))
    return rpy_matrix((roll, pitch, yaw)), (roll.value, pitch.value, yaw.value)


def joint_motion(kind: str, axis: Vec, q: float) -> Transform:
    """M(q): rotation by q about the unit ``axis`` (Rodrigues) or translation q·axis."""
    if kind == "prismatic":
        return IDENTITY, _vector(lambda i: _clean(q * axis[i]))
    c, s = cos_sin(snap_angle(Quantity(q)))
    x, y, z = axis
    k: Mat = ((0.0, -z, y), (z, 0.0, -x), (-y, x, 0.0))
    return _matrix(
        lambda i, j: _clean((c if i == j else 0.0) + (1 - c) * axis[i] * axis[j] + s * k[i][j])
    ), ZERO3


# -- the builder ----------------------------------------------------------------------------
def _did_you_mean(name: str, choices) -> str:
    close = difflib.get_close_matches(name, list(choices), n=1, cutoff=0.6)
    return f"; did you mean '{close[0]}'?" if close else ""


@dataclass
class _Piece:
    """One contribution to a surviving link's inertia, in that link's frame."""

    mass: Scalar
    com: Vector3
    inertia: Matrix3
    source: str  # the link it came from


def _constant(x: Scalar) -> float:
    """The number ``x`` is; callers have refused runtime parameters there (a located error)."""
    if isinstance(x, Parameter):
        raise AssertionError(f"runtime parameter '{x.name}' where only numbers were accepted")
    return float(x)


def _constant_vector(v: Vector3) -> Vec:
    return _constant(v[0]), _constant(v[1]), _constant(v[2])


def _constant_matrix(m: Matrix3) -> Mat:
    return _constant_vector(m[0]), _constant_vector(m[1]), _constant_vector(m[2])


def _is_zero(inertial: Inertial | None) -> bool:
    if inertial is None:
        return True
    values = [inertial.mass, *inertial.com, *(v for row in inertial.inertia for v in row)]
    return all(not isinstance(v, Parameter) and float(v) == 0.0 for v in values)


def assemble(
    name: str,
    links: list[LinkRecord],
    joints: list[JointRecord],
    diag: Collector,
    *,
    gravity: Vector3 = (0.0, 0.0, -9.81),
    parameters: tuple[Parameter, ...] = (),
    source: str = "<robot>",
    options: Options | None = None,
    frames: Sequence[FrameRecord] = (),
    frames_for_merged_links: bool = True,
) -> Robot | None:
    """The tree model of ``links`` and ``joints``; None (with errors in ``diag``) if invalid."""
    errors_before = len(diag.errors)
    options = options or Options()

    def error(where: Where, message: str) -> None:
        diag.error(where[0], where[1], where[2], message)

    def warning(where: Where, message: str) -> None:
        diag.warning(where[0], where[1], where[2], message)

    # 1. structure ----------------------------------------------------------------------
    link_by_name: dict[str, LinkRecord] = {}
    for link in links:
        if link.name in link_by_name:
            first = link_by_name[link.name].where
            error(
                link.where, f"duplicate link name '{link.name}' (first defined on line {first[0]})"
            )
            continue
        link_by_name[link.name] = link
    joint_by_name: dict[str, JointRecord] = {}
    parent_joint: dict[str, JointRecord] = {}  # child link → its joint
    children: dict[str, list[JointRecord]] = {n: [] for n in link_by_name}
    for joint in joints:
        ok = True
        if joint.name in joint_by_name:
            first = joint_by_name[joint.name].where
            error(
                joint.where,
                f"duplicate joint name '{joint.name}' (first defined on line {first[0]})",
            )
            ok = False
        else:
            joint_by_name[joint.name] = joint
        if joint.type in REFUSED_TYPES:
            error(
                joint.at("type"),
                f"joint '{joint.name}' is {joint.type}: {joint.type} joints are not supported "
                "(dyngen derives fixed-base manipulators; use revolute, continuous, prismatic or fixed)",
            )
            ok = False
        elif joint.type not in JOINT_TYPES:
            error(
                joint.at("type"),
                f"unknown joint type '{joint.type}'{_did_you_mean(joint.type, JOINT_TYPES)} "
                f"(expected one of: {', '.join(JOINT_TYPES)})",
            )
            ok = False
        for role in ("parent", "child"):
            target = getattr(joint, role)
            if target not in link_by_name:
                error(
                    joint.at(role),
                    f"joint '{joint.name}': {role} link '{target}' is not defined"
                    f"{_did_you_mean(target, link_by_name)}",
                )
                ok = False
        if joint.parent == joint.child and joint.parent in link_by_name:
            error(
                joint.at("child"), f"joint '{joint.name}' connects link '{joint.child}' to itself"
            )
            ok = False
        if joint.type in MOVABLE and not any(joint.axis):
            error(
                joint.at("axis"),
                f"joint '{joint.name}': the axis is zero (expected a non-zero vector)",
            )
            ok = False
        if not ok:
            continue
        if joint.child in parent_joint:
            other = parent_joint[joint.child]
            error(
                joint.at("child"),
                f"link '{joint.child}' has two parents: joint '{other.name}' (line {other.where[0]}) "
                f"and joint '{joint.name}' both name it as child (a robot must be a tree)",
            )
            continue
        parent_joint[joint.child] = joint
        children[joint.parent].append(joint)
    if len(diag.errors) > errors_before:
        return None
    roots = [n for n in link_by_name if n not in parent_joint]
    if not roots:
        j = joints[0] if joints else None
        where = j.where if j else (1, 1, "")
        error(
            where,
            "the links form a cycle: every link is some joint's child, so there is no root (base) link",
        )
        return None
    if len(roots) > 1:
        for extra in roots[1:]:
            error(
                link_by_name[extra].where,
                f"several root links: '{roots[0]}' and '{extra}' are no joint's child "
                "(a robot has one base; connect them with a joint)",
            )
        return None
    root = roots[0]
    order: list[str] = []  # depth-first, children in file order
    stack = [root]
    while stack:
        current = stack.pop()
        order.append(current)
        stack.extend(j.child for j in reversed(children[current]))
    unreached = [n for n in link_by_name if n not in set(order)]
    if unreached:
        seen: set[str] = set()
        for n in unreached:
            if n in seen:
                continue
            cycle = []
            cur = n
            while cur not in cycle:
                cycle.append(cur)
                cur = parent_joint[cur].parent
            seen.update(cycle)
            start = cycle.index(cur)
            loop = cycle[start:]
            error(
                parent_joint[loop[0]].where,
                "the joints form a cycle: "
                + " -> ".join([*reversed(loop), loop[-1]])
                + " (a robot must be a tree; close loops are not supported)",
            )
        return None
    movable = sum(parent_joint[n].type in MOVABLE for n in order[1:])
    if movable > MAX_LINKS:
        error((1, 1, ""), f"{movable} movable joints; at most {MAX_LINKS} are supported")
        return None

    # 2. degrees of freedom ---------------------------------------------------------------
    on_path: set[str] | None = None  # joint names on the path root → tip
    if options.tip is not None:
        if options.tip not in link_by_name:
            error(
                options.tip_where,
                f"no link named '{options.tip}'{_did_you_mean(options.tip, link_by_name)}",
            )
        else:
            on_path = set()
            cur = options.tip
            while cur != root:
                on_path.add(parent_joint[cur].name)
                cur = parent_joint[cur].parent
    lock: dict[str, float] = {}
    for jname, value in options.lock.items():
        where = options.lock_where.get(jname, (1, 1, "--lock"))
        if jname not in joint_by_name:
            error(where, f"no joint named '{jname}'{_did_you_mean(jname, joint_by_name)}")
            continue
        joint = joint_by_name[jname]
        if joint.type == "fixed":
            warning(where, f"joint '{jname}' is fixed; the lock value is ignored")
            continue
        if joint.mimic is not None:
            error(
                where,
                f"joint '{jname}' is a mimic of '{joint.mimic.joint}'; lock that joint instead",
            )
            continue
        lim = joint.limits
        if (
            joint.type != "continuous"
            and lim is not None
            and (
                (lim.lower is not None and value < lim.lower)
                or (lim.upper is not None and value > lim.upper)
            )
        ):
            warning(
                where,
                f"lock value {value!r} of joint '{jname}' is outside its limits [{lim.lower!r}, {lim.upper!r}]",
            )
        lock[jname] = value
    # mimic resolution: master chains composed; q_j = mult · q_master + offset
    mimic_of: dict[str, tuple[str, float, float]] = {}
    for joint in joints:
        if joint.type not in MOVABLE or joint.mimic is None:
            continue
        target = joint.mimic.joint
        if target not in joint_by_name:
            error(
                joint.mimic.where,
                f"joint '{joint.name}' mimics '{target}', which is not a joint"
                f"{_did_you_mean(target, [n for n in joint_by_name if n != joint.name])}",
            )
            continue
        if target == joint.name:
            error(joint.mimic.where, f"joint '{joint.name}' mimics itself")
            continue
        mimic_of[joint.name] = (target, joint.mimic.multiplier, joint.mimic.offset)
    if len(diag.errors) > errors_before:
        return None
    resolved: dict[str, tuple[str, float, float]] = {}
    for jname in mimic_of:
        master, mult, off = mimic_of[jname]
        visited = [jname]
        while master in mimic_of and joint_by_name[master].type in MOVABLE:
            if master in visited:
                mimic = joint_by_name[jname].mimic
                assert mimic is not None  # jname is in mimic_of: it has a <mimic>
                error(
                    mimic.where,
                    "mimic joints follow each other in a loop: " + " -> ".join([*visited, master]),
                )
                return None
            visited.append(master)
            m2, mult2, off2 = mimic_of[master]
            master, mult, off = m2, mult * mult2, mult * off2 + off
        resolved[jname] = (master, mult, off)

    held_value: dict[str, float] = {}  # joint → value for every held movable joint

    def is_dof(jname: str) -> bool:
        j = joint_by_name[jname]
        return j.type in MOVABLE and jname not in lock and (on_path is None or jname in on_path)

    for jname in (j.name for j in joints):
        joint = joint_by_name[jname]
        if joint.type not in MOVABLE:
            continue
        if jname in resolved:
            master, mult, off = resolved[jname]
            on = on_path is None or jname in on_path
            if is_dof(master) and on:
                continue
            base = lock.get(master, 0.0) if joint_by_name[master].type in MOVABLE else 0.0
            held_value[jname] = mult * base + off
        elif not is_dof(jname):
            held_value[jname] = lock.get(jname, 0.0)
    if len(diag.errors) > errors_before:
        return None

    # 3. merge rigid joints, number the rest -----------------------------------------------
    host: dict[str, int] = {root: -1}
    placement: dict[str, Transform] = {root: IDENTITY_TRANSFORM}  # host frame → link frame
    pieces: dict[int, list[_Piece]] = {-1: []}
    new_links: list[dict] = []
    index_of_joint: dict[str, int] = {}
    merged_notes: list[str] = []
    frame_list: list[Frame] = []

    def add_piece(target: int, lname: str, t: Transform) -> None:
        inertial = link_by_name[lname].inertial
        if _is_zero(inertial):
            return
        assert inertial is not None
        if t == IDENTITY_TRANSFORM:
            pieces[target].append(_Piece(inertial.mass, inertial.com, inertial.inertia, lname))
            return
        values = [inertial.mass, *inertial.com, *(v for row in inertial.inertia for v in row)]
        if any(isinstance(v, Parameter) for v in values):
            error(
                link_by_name[lname].where,
                f"link '{lname}' carries runtime parameters but is merged into its parent across a "
                "fixed or held joint; give its values as numbers or make its joint movable",
            )
            return
        r, p = t
        com = add(matvec(r, _constant_vector(inertial.com)), p)
        rotated = matmul(matmul(r, _constant_matrix(inertial.inertia)), transpose(r))
        pieces[target].append(_Piece(_constant(inertial.mass), com, rotated, lname))

    for lname in order[1:]:
        joint = parent_joint[lname]
        parent_host = host[joint.parent]
        origin: Transform = (rpy_matrix(joint.rpy), _cleaned(joint.xyz))
        t_parent = placement[joint.parent]
        composed = compose(t_parent, origin)
        if joint.type in MOVABLE and joint.name not in held_value:
            norm = math.sqrt(sum(a * a for a in joint.axis))
            axis = _unit(joint.axis) if norm != 1.0 else _cleaned(joint.axis)
            if t_parent == IDENTITY_TRANSFORM:
                roll, pitch, yaw = (snap_angle(a).value for a in joint.rpy)
                rotation, rpy = composed[0], (roll, pitch, yaw)
            else:
                rotation, rpy = canonical_rotation(composed[0])
            frame = JointFrame(composed[1], rotation, axis, _cleaned(rpy))
            idx = len(new_links)
            index_of_joint[joint.name] = idx
            limits = joint.limits
            if joint.type == "continuous" and limits is not None:
                limits = Limits(None, None, limits.velocity, limits.acceleration)
            new_links.append(
                dict(
                    joint=JointType.PRISMATIC if joint.type == "prismatic" else JointType.REVOLUTE,
                    location=joint.where[:2],
                    name=lname,
                    joint_name=joint.name,
                    parent=parent_host,
                    frame=frame,
                    limits=limits,
                    motor=joint.motor,
                    friction=joint.friction,
                )
            )
            host[lname] = idx
            placement[lname] = IDENTITY_TRANSFORM
            pieces[idx] = []
            add_piece(idx, lname, IDENTITY_TRANSFORM)
        else:
            if joint.type in MOVABLE:
                composed = compose(
                    composed, joint_motion(joint.type, _unit(joint.axis), held_value[joint.name])
                )
            if joint.motor is not None or joint.friction is not None:
                warning(
                    joint.where,
                    f"joint '{joint.name}' is {'held' if joint.type in MOVABLE else 'fixed'}: "
                    "its motor and friction are ignored",
                )
            host[lname] = parent_host
            placement[lname] = composed
            before = len(pieces[parent_host])
            add_piece(parent_host, lname, composed)
            if len(pieces[parent_host]) > before and parent_host >= 0:
                target = new_links[parent_host]["name"]
                merged = default_value(pieces[parent_host][-1].mass)
                merged_notes.append(f"'{lname}' ({merged:g} kg) into '{target}'")
            if frames_for_merged_links:
                frame_list.append(
                    Frame(lname, parent_host, composed[1], canonical_rotation(composed[0])[0])
                )
    if len(diag.errors) > errors_before:
        return None
    if not new_links:
        error(
            (1, 1, ""),
            "the robot has no movable joint (expected at least one revolute, continuous or prismatic joint)",
        )
        return None

    # mimic links refer to the index of their master
    for i, entry in enumerate(new_links):
        jname = entry["joint_name"]
        if jname in resolved:
            master, mult, off = resolved[jname]
            entry["mimic"] = Mimic(index_of_joint[master], mult, off)
        if (
            jname in resolved
            and new_links[index_of_joint[resolved[jname][0]]]["joint"] != entry["joint"]
        ):
            warning(
                joint_by_name[jname].where,
                f"joint '{jname}' ({entry['joint'].value}) mimics a joint of the other kind; "
                "its multiplier then converts rad to m or m to rad",
            )
        del i

    # explicit named frames
    frame_names = {f.name for f in frame_list} | set(link_by_name)
    explicit: list[Frame] = []
    for fr in frames:
        if fr.name in frame_names:
            error(fr.where, f"frame name '{fr.name}' is already a link or frame name")
            continue
        if fr.parent not in link_by_name:
            error(
                fr.where,
                f"frame '{fr.name}': parent link '{fr.parent}' is not defined{_did_you_mean(fr.parent, link_by_name)}",
            )
            continue
        frame_names.add(fr.name)
        t = compose(placement[fr.parent], (rpy_matrix(fr.rpy), _cleaned(fr.xyz)))
        explicit.append(Frame(fr.name, host[fr.parent], t[1], canonical_rotation(t[0])[0]))
    if len(diag.errors) > errors_before:
        return None

    for i, entry in enumerate(new_links):
        symbolic = [p for p in pieces[i] if _has_parameter(p)]
        if symbolic and len(pieces[i]) > 1:
            others = ", ".join(f"'{p.source}'" for p in pieces[i] if p not in symbolic)
            error(
                link_by_name[entry["name"]].where,
                f"link '{entry['name']}' has runtime parameters in its inertial data, and mass is "
                f"merged into it across fixed or held joints (from {others}); give its values as "
                "numbers, or put the parameters on a link that nothing is merged into",
            )
    if len(diag.errors) > errors_before:
        return None
    built: list[Link] = []
    for i, entry in enumerate(new_links):
        mass, com, inertia = _combine(pieces[i])
        built.append(Link(mass=mass, com=com, inertia=inertia, **entry))

    notes: list[str] = []
    base_mass = sum(default_value(p.mass) for p in pieces[-1])
    notes.append(
        f"the root link '{root}' is the fixed base: its mass and inertia play no part"
        + (f" ({base_mass:g} kg there, links merged into it included)" if base_mass else "")
    )
    if merged_notes:
        notes.append("mass merged across fixed or held joints: " + ", ".join(merged_notes))
    if held_value:
        notes.append(
            "held joints (not degrees of freedom): "
            + ", ".join(f"{j} = {v:g}" for j, v in held_value.items())
        )
    return Robot(
        name=name,
        convention=Convention.FRAMES,
        gravity=gravity,
        links=tuple(built),
        parameters=parameters,
        source=source,
        frames=tuple(frame_list + explicit),
        base_name=root,
        notes=tuple(notes),
    )


def _has_parameter(piece: _Piece) -> bool:
    values = [piece.mass, *piece.com, *(v for row in piece.inertia for v in row)]
    return any(isinstance(v, Parameter) for v in values)


def _unit(axis: Vec) -> Vec:
    norm = math.sqrt(sum(a * a for a in axis))
    return _vector(lambda i: _clean(axis[i] / norm))


def _combine(pieces: list[_Piece]) -> tuple[Scalar, Vector3, Matrix3]:
    """Mass, centre of mass and inertia about it of rigidly joined bodies (module docstring)."""
    if not pieces:
        return 0.0, ZERO3, ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    if len(pieces) == 1:
        p = pieces[0]
        return p.mass, p.com, p.inertia
    # more than one piece: assemble() refused runtime parameters in any of them
    masses = [_constant(p.mass) for p in pieces]
    total = sum(masses)
    coms = [_constant_vector(p.com) for p in pieces]
    c: Vec = ZERO3
    if total > 0:
        x, y, z = (
            sum(m * ck[i] for m, ck in zip(masses, coms, strict=True)) / total for i in range(3)
        )
        c = (x, y, z)
    inertia = [[0.0] * 3 for _ in range(3)]
    for m, ck, p in zip(masses, coms, pieces, strict=True):
        d = [ck[i] - c[i] for i in range(3)]
        dd = sum(x * x for x in d)
        for i in range(3):
            for j in range(3):
                inertia[i][j] += _constant(p.inertia[i][j]) + m * (
                    (dd if i == j else 0.0) - d[i] * d[j]
                )
    sym = _matrix(lambda i, j: _clean(0.5 * (inertia[i][j] + inertia[j][i])))
    return total, _cleaned(c), sym
