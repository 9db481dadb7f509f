"""The validated robot model: plain, immutable data that every later stage reads.

A number of the robot file is either a constant (``float``, or :class:`Quantity` for
angles, which keeps multiples of π exact) or a :class:`Parameter` whose value the generated
code takes at run time.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from fractions import Fraction

from .quantity import Quantity


@dataclass(frozen=True)
class Parameter:
    """A named runtime parameter: element ``index`` of the generated code's params array."""

    name: str
    index: int
    default: float


ZERO_ANGLE = Quantity(0.0, Fraction(0))

Scalar = float | Parameter
Angle = Quantity | Parameter
Vector3 = tuple[Scalar, Scalar, Scalar]
Matrix3 = tuple[Vector3, Vector3, Vector3]


def default_value(x: Scalar | Angle) -> float:
    """The numeric value of a scalar, a parameter taking its default."""
    if isinstance(x, Parameter):
        return x.default
    if isinstance(x, Quantity):
        return x.value
    return float(x)


class Convention(str, Enum):
    """How the links' joints are placed.

    standard: A_i = Rz(θ_i + q_i) Tz(d_i) Tx(a_i) Rx(α_i)  (Sciavicco–Siciliano, Spong)
    modified: A_i = Rx(α_{i−1}) Tx(a_{i−1}) Rz(θ_i + q_i) Tz(d_i)  (Craig)
    frames:   A_i = T(xyz_i) R(rpy_i) M(axis_i, q_i), URDF's joint frames (:class:`JointFrame`)
    """

    STANDARD = "standard"
    MODIFIED = "modified"
    FRAMES = "frames"

    @property
    def is_dh(self) -> bool:
        return self is not Convention.FRAMES


class JointType(str, Enum):
    REVOLUTE = "revolute"  # q_i adds to θ_i, rad
    PRISMATIC = "prismatic"  # q_i adds to d_i, m


@dataclass(frozen=True)
class Motor:
    """Rotor inertia about its own axis (kg m²) and gear ratio k_r (rotor turns at k_r q̇).

    The simplified rotor model: it adds k_r² I_m to B_ii and neglects the rotors'
    gyroscopic coupling with the links.
    """

    inertia: Scalar
    gear_ratio: Scalar


@dataclass(frozen=True)
class Friction:
    """Joint-side friction τ_f = F_v q̇ + F_c⁺ (q̇ > 0), F_v q̇ − F_c⁻ (q̇ < 0), 0 at q̇ = 0."""

    viscous: Scalar
    coulomb_positive: Scalar
    coulomb_negative: Scalar


@dataclass(frozen=True)
class JointFrame:
    """A joint placed as URDF places it: link frame i = parent link frame · A_i with

    A_i = [R(rpy) | xyz] · M(q_i),  M(q) = rotation by q about ``axis`` (revolute) or
    translation q·axis (prismatic), ``axis`` a unit vector in link frame i.

    ``rotation`` is R(rpy) = Rz(yaw) Ry(pitch) Rx(roll), computed once by the front end
    (exact for multiples of π/2); ``rpy`` keeps the angles for writing the file back.
    """

    translation: tuple[float, float, float]
    rotation: tuple[
        tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]
    ]
    axis: tuple[float, float, float]
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Mimic:
    """The joint follows another: q_i = multiplier · q_master + offset (not a degree of freedom).

    ``master`` is the index in :attr:`Robot.links` of a link that is not itself a mimic.
    """

    master: int
    multiplier: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True)
class Limits:
    """Joint limits, SI units (rad or m, per s, per s²); None where the file gives none."""

    lower: float | None = None
    upper: float | None = None
    velocity: float | None = None
    acceleration: float | None = None


@dataclass(frozen=True)
class Link:
    """One joint, the rigid body it moves, and the joint's drive.

    The joint is placed by a DH row (``a``, ``alpha``, ``d``, ``theta`` in the robot's DH
    convention) or, when ``frame`` is given, by a :class:`JointFrame`. ``parent`` is the
    index of the link this one hangs from (−1: the fixed base; None: the previous link, as in
    a DH table); parents come before their children. ``com`` is the centre of mass in link
    frame i (the frame after A_i), ``inertia`` the tensor about the centre of mass in
    link-frame axes, kg m².
    """

    joint: JointType
    a: Scalar = 0.0
    alpha: Angle = ZERO_ANGLE
    d: Scalar = 0.0
    theta: Angle = ZERO_ANGLE
    mass: Scalar = 0.0
    com: Vector3 = (0.0, 0.0, 0.0)
    inertia: Matrix3 = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    motor: Motor | None = None
    friction: Friction | None = None
    location: tuple[int, int] = (1, 1)  # line and column of the link in the robot file
    name: str = ""  # the link's name ("" in a DH table: link1, link2, … by position)
    joint_name: str = ""  # the joint's name ("" in a DH table: joint1, joint2, …)
    parent: int | None = None
    frame: JointFrame | None = None
    mimic: Mimic | None = None
    limits: Limits | None = None


@dataclass(frozen=True)
class Frame:
    """A named frame rigidly attached to link ``link`` (−1: the base): x_link = R x_frame + p."""

    name: str
    link: int
    translation: tuple[float, float, float]
    rotation: tuple[
        tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]
    ]


@dataclass(frozen=True)
class Robot:
    """A tree of links, each after its parent (a DH table is the chain 0 ← 1 ← … ← n−1);
    ``gravity`` in the base frame, m/s².

    Every link has a movable joint (fixed joints are merged away by the front ends). The
    degrees of freedom are the links without :class:`Mimic`, in link order: coordinate k is
    link ``coordinate_links[k]``.
    """

    name: str
    convention: Convention
    gravity: Vector3
    links: tuple[Link, ...]
    parameters: tuple[Parameter, ...] = ()
    source: str = "<robot>"
    frames: tuple[Frame, ...] = ()
    base_name: str = "base"
    notes: tuple[str, ...] = ()  # what the front end did that a user should know (info prints it)

    @property
    def parents(self) -> tuple[int, ...]:
        """λ(i): index of link i's parent link, −1 for the fixed base."""
        return tuple(
            i - 1 if link.parent is None else link.parent for i, link in enumerate(self.links)
        )

    @property
    def coordinate_links(self) -> tuple[int, ...]:
        """The links whose joints are the degrees of freedom, in coordinate order."""
        return tuple(i for i, link in enumerate(self.links) if link.mimic is None)

    @property
    def coordinates(self) -> tuple[tuple[int, float, float], ...]:
        """Per link (coordinate k, multiplier, offset): q_link = multiplier · q_k + offset."""
        index = {link: k for k, link in enumerate(self.coordinate_links)}
        out = []
        for i, link in enumerate(self.links):
            if link.mimic is None:
                out.append((index[i], 1.0, 0.0))
            else:
                out.append((index[link.mimic.master], link.mimic.multiplier, link.mimic.offset))
        return tuple(out)

    @property
    def has_mimic(self) -> bool:
        return any(link.mimic is not None for link in self.links)

    @property
    def is_chain(self) -> bool:
        return all(p == i - 1 for i, p in enumerate(self.parents))

    @property
    def dof(self) -> int:
        return len(self.coordinate_links)

    @property
    def joints(self) -> tuple[JointType, ...]:
        """The joint type of each degree of freedom."""
        return tuple(self.links[i].joint for i in self.coordinate_links)

    def link_name(self, i: int) -> str:
        return self.links[i].name or f"link{i + 1}"

    def joint_name(self, i: int) -> str:
        return self.links[i].joint_name or f"joint{i + 1}"

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Names of the degrees of freedom, in coordinate order."""
        return tuple(self.joint_name(i) for i in self.coordinate_links)

    @property
    def total_mass(self) -> float:
        return sum(default_value(link.mass) for link in self.links)

    @property
    def has_friction(self) -> bool:
        return any(link.friction is not None for link in self.links)
