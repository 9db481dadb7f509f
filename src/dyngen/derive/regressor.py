"""The dynamics are linear in the dynamic parameters: τ = Y(q, q̇, q̈) π.

Standard parameters, per link i in link frame i about its origin (the robot file's frame):
    [m, m c_x, m c_y, m c_z, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz]   with I_O = I_C + m(‖c‖² 1 − c cᵀ)
then per joint i:
    [I_a = k_r² I_m, F_v, F_c⁺, F_c⁻]
so P = 10 L + 4 N for L links and N degrees of freedom (L > N when mimic joints follow
others), links first (link 1's ten, link 2's ten, …), then the coordinates' four each:
:class:`ParameterLayout`.

Y is obtained by writing the recursive Newton–Euler with every standard parameter as a
symbol and differentiating: Y_:k = ∂τ/∂π_k (exact, since τ is linear in π).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import ClassVar

from ..expr import Expr, ancestors, derivative
from ..kinematics import Symbols, joint_chain, joint_motion
from ..model import Robot, default_value
from ..rigid_body import SpatialInertia
from .common import Reduction, friction_torques
from .recursive import rnea

LINK_PARAMETERS = ("m", "mc_x", "mc_y", "mc_z", "I_xx", "I_xy", "I_xz", "I_yy", "I_yz", "I_zz")
JOINT_PARAMETERS = ("I_a", "F_v", "F_c+", "F_c-")


@dataclass(frozen=True)
class ParameterLayout:
    """Where each standard parameter sits in π: ten per link, then four per coordinate.

        π = [link 0's ten, …, link L−1's ten, coordinate 0's four, …, coordinate N−1's four]

    Within a link's block (:data:`LINK_PARAMETERS`): the mass at ``MASS``, the first moment
    m c at ``FIRST_MOMENT``, I_O's six entries at ``INERTIA`` (its diagonal I_xx, I_yy,
    I_zz at ``INERTIA_DIAGONAL``). Within a coordinate's block (:data:`JOINT_PARAMETERS`):
    I_a at ``ROTOR``, F_v at ``VISCOUS``, F_c⁺ and F_c⁻ at ``COULOMB_POSITIVE`` and
    ``COULOMB_NEGATIVE``. Every index of π is computed here.
    """

    LINK_SIZE: ClassVar[int] = len(LINK_PARAMETERS)
    JOINT_SIZE: ClassVar[int] = len(JOINT_PARAMETERS)
    MASS: ClassVar[int] = LINK_PARAMETERS.index("m")
    FIRST_MOMENT: ClassVar[slice] = slice(
        LINK_PARAMETERS.index("mc_x"), LINK_PARAMETERS.index("I_xx")
    )
    INERTIA: ClassVar[slice] = slice(LINK_PARAMETERS.index("I_xx"), len(LINK_PARAMETERS))
    INERTIA_DIAGONAL: ClassVar[tuple[int, int, int]] = (
        LINK_PARAMETERS.index("I_xx"),
        LINK_PARAMETERS.index("I_yy"),
        LINK_PARAMETERS.index("I_zz"),
    )
    ROTOR: ClassVar[int] = JOINT_PARAMETERS.index("I_a")
    VISCOUS: ClassVar[int] = JOINT_PARAMETERS.index("F_v")
    COULOMB_POSITIVE: ClassVar[int] = JOINT_PARAMETERS.index("F_c+")
    COULOMB_NEGATIVE: ClassVar[int] = JOINT_PARAMETERS.index("F_c-")

    links: int
    dof: int

    @classmethod
    def of(cls, robot: Robot) -> ParameterLayout:
        return cls(len(robot.links), robot.dof)

    @property
    def count(self) -> int:
        """P = 10 L + 4 N."""
        return self.LINK_SIZE * self.links + self.JOINT_SIZE * self.dof

    def link(self, i: int) -> slice:
        """The ten inertial parameters of link i."""
        return slice(self.LINK_SIZE * i, self.LINK_SIZE * (i + 1))

    def joint(self, k: int) -> slice:
        """I_a, F_v, F_c⁺, F_c⁻ of coordinate k."""
        start = self.LINK_SIZE * self.links + self.JOINT_SIZE * k
        return slice(start, start + self.JOINT_SIZE)

    def link_index(self, i: int, offset: int) -> int:
        """The index in π of link i's parameter at ``offset`` (``MASS``, …) in its block."""
        return self.LINK_SIZE * i + offset

    def joint_index(self, k: int, offset: int) -> int:
        """The index in π of coordinate k's parameter at ``offset`` (``ROTOR``, …)."""
        return self.LINK_SIZE * self.links + self.JOINT_SIZE * k + offset

    def every_link(self, offset: int) -> slice:
        """The parameter at ``offset`` of every link, in link order (``MASS``: the masses)."""
        return slice(offset, self.LINK_SIZE * self.links, self.LINK_SIZE)

    def every_joint(self, offset: int) -> slice:
        """The parameter at ``offset`` of every coordinate (``ROTOR``: the rotor inertias)."""
        return slice(self.LINK_SIZE * self.links + offset, self.count, self.JOINT_SIZE)

    @property
    def link_parameters(self) -> slice:
        """Every link's ten: π[:10 L]."""
        return slice(0, self.LINK_SIZE * self.links)

    @property
    def joint_parameters(self) -> slice:
        """Every coordinate's four: π[10 L:]."""
        return slice(self.LINK_SIZE * self.links, self.count)

    def is_joint_parameter(self, index: int) -> bool:
        return index >= self.LINK_SIZE * self.links

    def link_position(self, index: int) -> tuple[int, int]:
        """(i, offset) of a link parameter's index in π: π[index] = π[link(i)][offset]."""
        if not 0 <= index < self.LINK_SIZE * self.links:
            raise IndexError(f"{index} is not a link parameter of {self.links} links")
        return divmod(index, self.LINK_SIZE)

    def names(self) -> list[str]:
        """Names in order, numbered from 1 as links and joints are (m1, mc_x1, …, I_a1, …)."""
        links = [f"{name}{i + 1}" for i in range(self.links) for name in LINK_PARAMETERS]
        joints = [f"{name}{k + 1}" for k in range(self.dof) for name in JOINT_PARAMETERS]
        return links + joints


def parameter_names(robot_or_dof: Robot | int) -> list[str]:
    """Names of the standard parameters in order (see :class:`ParameterLayout`)."""
    if isinstance(robot_or_dof, int):
        return ParameterLayout(robot_or_dof, robot_or_dof).names()
    return ParameterLayout.of(robot_or_dof).names()


def standard_parameters(robot: Robot) -> list[float]:
    """The robot file's π (runtime parameters at their defaults)."""
    links: list[float] = []
    joints: list[float] = []
    coordinate = set(robot.coordinate_links)
    for i, link in enumerate(robot.links):
        m = default_value(link.mass)
        c = [default_value(x) for x in link.com]
        i_c = [[default_value(x) for x in row] for row in link.inertia]
        cc = sum(x * x for x in c)
        i_o = [
            [i_c[r][k] + m * ((cc if r == k else 0.0) - c[r] * c[k]) for k in range(3)]
            for r in range(3)
        ]
        links += [
            m,
            m * c[0],
            m * c[1],
            m * c[2],
            i_o[0][0],
            i_o[0][1],
            i_o[0][2],
            i_o[1][1],
            i_o[1][2],
            i_o[2][2],
        ]
        rotor = 0.0
        if link.motor is not None:
            rotor = default_value(link.motor.gear_ratio) ** 2 * default_value(link.motor.inertia)
        f = link.friction
        friction = (
            [0.0, 0.0, 0.0]
            if f is None
            else [
                default_value(f.viscous),
                default_value(f.coulomb_positive),
                default_value(f.coulomb_negative),
            ]
        )
        if i in coordinate:
            joints += [rotor, *friction]
    return links + joints


def regressor(robot: Robot, sym: Symbols) -> tuple[tuple[Expr, ...], ...]:
    """Y(q, q̇, q̈), N × P, with τ = Y π for the standard parameters π."""
    graph = sym.graph
    layout = ParameterLayout.of(robot)
    pi = [graph.symbol(f"std{k}") for k in range(layout.count)]
    inertias = []
    for i in range(layout.links):
        m, hx, hy, hz, ixx, ixy, ixz, iyy, iyz, izz = pi[layout.link(i)]
        inertias.append(
            SpatialInertia(m, (hx, hy, hz), ((ixx, ixy, ixz), (ixy, iyy, iyz), (ixz, iyz, izz)))
        )
    rotors: list[Expr | float] = [0.0] * layout.links
    for k, i in enumerate(robot.coordinate_links):
        rotors[i] = pi[layout.joint(k)][0]
    bodies = [
        replace(b, rotor=r) for b, r in zip(joint_chain(robot, sym, inertias), rotors, strict=True)
    ]
    motions = [joint_motion(graph, b, q) for b, q in zip(bodies, sym.link_q, strict=True)]
    rigid = rnea(graph, bodies, motions, sym.link_qd, sym.link_qdd, sym.vector(robot.gravity))
    # friction written in the standard parameters: F_v q̇ + F_c⁺ (s + s²)/2 + F_c⁻ (s − s²)/2
    tau = list(Reduction(sym).vector(rigid))
    for k, qd in enumerate(sym.qd):
        _, fv, fp, fn = pi[layout.joint(k)]
        s = graph.sign(qd)
        s2 = graph.mul(s, s)
        tau[k] = tau[k] + fv * qd + fp * graph.mul(0.5, s + s2) + fn * graph.mul(0.5, s - s2)
    order = ancestors(tau)
    columns = [derivative(tau, {pi[k]: 1.0}, order) for k in range(len(pi))]
    return tuple(tuple(columns[k][i] for k in range(len(pi))) for i in range(len(tau)))


__all__ = [
    "ParameterLayout",
    "friction_torques",
    "parameter_names",
    "regressor",
    "standard_parameters",
]
