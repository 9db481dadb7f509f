"""Independent numeric reference for the dynamics of a robot arm: a DH chain or a tree.

This module is the oracle that dyngen's generated code is tested against.  It
shares no code with dyngen and uses no Jacobian formulas and no recursive
Newton-Euler: everything is computed from the *definitions* with numpy, PyYAML
and the standard library only.  It keeps its own readers of the robot file
(YAML and URDF) on purpose: a reader shared with the pipeline would carry the
pipeline's misreadings into the oracle.

Model
-----
Forward kinematics is the literal product of elementary transforms.  For DH rows

* ``standard`` (Sciavicco-Siciliano, Spong):
  ``A_i = Rz(theta_i + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``
* ``modified`` (Craig), the row's ``a``/``alpha`` holding ``a_{i-1}``/``alpha_{i-1}``:
  ``A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i + q_i) Tz(d_i)``

with ``q_i`` added to ``d_i`` instead of ``theta_i`` for a prismatic joint, and
``T_0i = A_1 ... A_i``.  For a tree of joint frames (the YAML frame form, URDF)
every link is a body with

* ``T_0(child) = T_0(parent) T(xyz) R(rpy) M(axis, q_joint)``, ``R(rpy) = Rz(yaw)
  Ry(pitch) Rx(roll)``, ``M`` Rodrigues' rotation ``I + sin q [u]x + (1 - cos q)
  [u]x^2`` about the unit axis ``u`` (revolute, continuous), the translation
  ``q u`` (prismatic) or the identity (fixed), ``T_0(base) = I``;
* ``q_joint = m q_k + o``: ``m = 1, o = 0`` for a degree of freedom ``k``; a mimic
  joint composes its master's map (``q = m_i (m_j q_k + o_j) + o_i``); a held joint
  (off the path base -> ``tip``, or named in ``lock``) is the constant ``o`` = its
  ``lock`` value (default 0; a held mimic joint ``m * held(master) + o``); a fixed
  joint's child stays a separate body at a constant transform (nothing is merged).
  So the complex-step Lagrangian below gives the reduced dynamics directly
  (``B_r = G^T B G`` etc. for ``q_full = G q + o``);
* degrees of freedom numbered depth-first from the base, children in file order
  (with ``tip``: the path's joints, base first);
* a body that no coordinate moves (rigid with the base, e.g. a fixed or held
  joint on the base) is part of the base: like the base (the URDF root link) its
  inertia plays no part, not even as a constant in ``U``;
* a joint's rotor and friction act on ``q_joint``: the rotor adds
  ``1/2 k_r^2 I_m (m qd_k)^2`` to ``T`` and the friction force ``tau_f(m qd_k)``
  enters coordinate ``k`` as ``m tau_f`` (virtual work); a held joint has neither.

A body (mass ``m_i``, COM ``r_i`` and COM inertia ``I_i`` expressed in its frame
``i``) has its COM at ``p_ci = T_0i [r_i; 1]``.

* Kinetic energy ``T = sum_i 1/2 m_i |pdot_ci|^2 + 1/2 w_i^T (R_i I_i R_i^T) w_i``
  where the velocities are the derivative of the kinematics along ``qd``,
  taken by the *complex step*: the kinematics is evaluated at
  ``q + i*h*qd`` (``h = 2**-100``) so that ``pdot = Im(p)/h``,
  ``Rdot = Im(R)/h`` and ``w = vee(Rdot R^T)``.  This is exact to rounding
  (the truncation error is O(h^2) ~ 1e-60), hence T is exactly quadratic in qd.
* Potential energy ``U = -sum_i m_i g^T p_ci``.
* Mass matrix ``B = d^2 T / dqd^2`` by polarisation of the quadratic form:
  ``B_ii = 2 T(e_i)``, ``B_ij = T(e_i + e_j) - T(e_i) - T(e_j)``.
* Gravity ``G = dU/dq`` by the complex step ``G_k = Im U(q + i h e_k) / h``
  (exact to rounding; no finite difference).
* Coriolis vector ``c = C(q,qd) qd = d/dt(dT/dqd) - dT/dq`` at ``qdd = 0``
  (the Lagrange equations without gravity), with
  ``p(q,qd) = dT/dqd`` by central differences in qd (exact for a quadratic;
  the step is ``|qd|_inf`` to minimise rounding), ``d/dt p`` along
  ``q(t) = q + t qd`` and ``dT/dq`` by finite differences in q.
* Christoffel matrix
  ``C_ij = sum_k 1/2 (dB_ij/dq_k + dB_ik/dq_j - dB_jk/dq_i) qd_k``
  with ``dB/dq_k`` by finite differences of :meth:`ReferenceRobot.mass_matrix`.
* Motors (simplified rotor model, gyroscopic coupling of the rotors
  neglected): rotor ``i`` (inertia ``I_m,i`` about its own axis, gear ratio
  ``k_r,i``) spins at ``k_r,i qd_i`` and adds ``1/2 k_r,i^2 I_m,i qd_i^2`` to
  ``T``.  It is part of :meth:`ReferenceRobot.kinetic_energy` and so, through
  the polarisation, of ``B`` (a constant ``k_r^2 I_m`` on the diagonal); it
  has no potential energy and (being constant in q) leaves ``C``, ``c`` and
  ``G`` unchanged.
* Friction, a generalized force on the joint side:
  ``tau_f,i = F_v,i qd_i + F_c+,i`` if ``qd_i > 0``, ``F_v,i qd_i - F_c-,i`` if
  ``qd_i < 0`` and exactly ``0`` if ``qd_i == 0``.
* ``tau = B qdd + c + G + tau_f`` (:meth:`ReferenceRobot.inverse_dynamics` uses
  the Lagrangian Coriolis vector ``c``, not ``C @ qd``);
  :meth:`ReferenceRobot.forward_dynamics` solves ``B qdd = tau - c - G - tau_f``
  with :func:`numpy.linalg.solve`.

Named frames (:meth:`ReferenceRobot.frame_pose`): the base, every link
(``link1..`` for DH rows, else its ``name``) and the frames of ``frames:``
(``T_0(parent) T(xyz) R(rpy)``).  :meth:`ReferenceRobot.frame_jacobian` is the 6xn
``[v; w]`` of the frame origin in base axes, column ``k`` by the complex step of
the pose along ``e_k`` (``v = Im p / h``, ``w = vee(Im R / h R^T)``; no ``z x r``
formula); ``frame_jacobian_local`` is ``blockdiag(R^T, R^T) J``;
``frame_jdot_qd`` is ``d/dt (J(q + t qd) qd)`` at ``t = 0`` (the origin's classical
acceleration and the angular acceleration at ``qdd = 0``) by the fourth-order
stencil in ``t`` on complex-step twists.

All finite differences in q use the fourth-order central stencil
``f'(x) ~ [f(x-2h) - 8 f(x-h) + 8 f(x+h) - f(x+2h)] / 12h`` with
``h = FD_STEP = 1e-3`` (rad for revolute, m for prismatic joints; along qd the
time step is ``FD_STEP / |qd|_inf`` so that the fastest joint moves by
FD_STEP, which makes the relative error independent of the size of qd).
This h balances the O(h^4) truncation against the O(eps/h) rounding (measured
optimum between 3e-4 and 2e-3); the plain two-point stencil with its best
h ~ 1e-5 only reaches ~1e-10.

Measured accuracy
-----------------
Measured on 200 random robots (1 to 7 DOF, both conventions, mixed joints,
``|q| <= pi``, ``|qd| <= 2``) against an independent exact derivation
(closed-form DH matrices, forward-mode tangents for the velocities and the
complex step in q on the resulting analytic B(q) and U(q)), errors relative to
the Frobenius norm of the exact quantity:

==========================  =======================  =================
quantity                    method                   median / worst
==========================  =======================  =================
link_frames, com_positions  matrix products          ~1e-16
kinetic_energy              complex step             2e-16 / 1e-15
potential_energy            direct                   2e-16 / 5e-16 [1]
mass_matrix B               complex step + polar.    2e-16 / 6e-16
gravity G                   complex step             2e-16 / 8e-16
coriolis_matrix C           4th-order FD of B        8e-13 / 2e-11
coriolis_vector c           4th-order FD Lagrange    1e-12 / 1e-10 [2]
inverse_dynamics tau        B qdd + c + G            1e-13 / 7e-12
==========================  =======================  =================

[1] relative to ``|g| sum m_i``.  [2] relative to ``|c|``; relative to the
natural scale ``|B| |qd|^2`` the worst case is 4e-12 (the 1e-10 is a state
where c nearly vanishes).

Trees and frames, measured (``tests/test_reference.py``,
``bench/results/reference_vs_pinocchio.md``): DH robots written by hand in the
frame form give B, G to ~1e-15 and C, c, tau to <= 1.2e-12 of the DH reference;
against Pinocchio 4.1 on public URDFs (Panda with its mimic finger, UR5, Z1,
SO-101, xArm7, a continuous double pendulum, the 17-DOF Baxter tree, whole and
with ``tip``), relative to the largest entry: B, G <= 1.4e-15; c, C, tau
<= 5.7e-12; pose, J (base and local axes) <= 3.1e-15; Jdot qd <= 7.2e-12.  For a
planar 2R arm J matches the closed form to 1e-15 and Jdot qd to 1e-11.

Suggested test tolerances: ~1e-12 relative for B, G, the energies and the
kinematics; ~1e-9 for C, c and tau, measured against a scale such as
``|B| |qd|^2`` (c) or ``|B| |qd|`` (C) rather than the quantity's own norm,
which can be near zero.  The FD truncation error grows with the q-derivatives
of B, so prismatic extensions far outside [-1, 1] m or link lengths far from
~1 m deserve looser relative tolerances.

YAML input
----------
Parsed with ``yaml.safe_load``; numbers may be strings of arithmetic on numeric
constants and ``pi`` (``"pi/2"``, ``"-3*pi/4"``, ``"1e-3"`` which PyYAML returns
as a string), evaluated by the ``ast``-based :func:`parse_number` (never
``eval``).  Defaults: ``convention: standard``, ``gravity: [0, 0, -9.81]``,
``joint: revolute``, ``a = alpha = d = theta = 0``, ``mass = 0``, ``com = 0``,
``inertia = 0``, no motor, no friction.  By default parsing is strict: unknown
keys, a non-symmetric inertia, a negative mass, motor inertia or friction
coefficient, an inertia mapping without its three diagonal entries or a motor
without ``inertia`` raise ``ValueError`` (``strict=False`` ignores unknown keys
and treats missing diagonal moments and motor inertias as 0).

Optional per-link keys::

    motor: {inertia: 200e-6, gear_ratio: -62.61}     # I_m (required), k_r (default 1)
    friction: {viscous: 5.8, coulomb: [2.47, 2.72]}  # F_v (default 0); F_c or [F_c+, F_c-]

The frame form (any link with ``origin``, ``axis``, ``parent``, ``mimic`` or
``joint: fixed``/``continuous``, or ``convention: frames``; then every link is in
it and DH keys are an error): per link ``name`` (default ``link<k>``),
``joint_name`` (``joint<k>``), ``parent`` (default the previous entry; the fixed
base is ``base``), ``joint`` (revolute | continuous | prismatic | fixed),
``origin: {xyz, rpy}`` (default 0), ``axis`` (default ``[0, 0, 1]``, normalised;
zero is an error), ``mimic: {joint, multiplier, offset}`` (ignored on a fixed
joint), ``limits: {q: [lower, upper], qd, qdd}`` (checked, not used), and the
inertial, motor and friction keys as above; top level ``base: NAME`` (the base
link's name, default ``base``), ``tip: LINK``, ``lock: {JOINT: value}`` and
``frames: {NAME: {parent, xyz, rpy}}`` (``frames`` also for DH files).  Origins,
axes and mimic maps take numbers only (no parameters).  Errors name the entry and
suggest the closest known name.

URDF (:meth:`ReferenceRobot.from_urdf`, or :meth:`ReferenceRobot.from_file` for a
``.urdf`` file or text starting with ``<``): read with :mod:`xml.parsers.expat`
(a DOCTYPE or entity declaration is refused), only ``<link>``/``<inertial>``
(origin xyz rpy, mass, inertia, rotated into link axes as ``R I R^T``) and
``<joint>`` (type, parent, child, origin, axis with URDF's default ``1 0 0``,
limit, mimic); floating and planar joints are refused; the root link is the base.

Parameters: an optional top-level mapping ``parameters: {name: default}``
(defaults are numbers or ``pi`` expressions; names are identifiers other than
``pi``).  Any number in the file (DH entries, mass, com, inertia, gravity,
motor and friction values) may instead be a *bare* declared name, which takes
the parameter's value: its default, or the value given in ``params`` to
:meth:`ReferenceRobot.from_yaml` (an unknown name there is a ``ValueError``).
Arithmetic on parameter names (``"2*m3"``) is not part of the schema and is
rejected, as is an undeclared bare name.
"""

from __future__ import annotations

import ast
import difflib
import math
import operator
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from xml.parsers import expat

import numpy as np
import yaml

__all__ = [
    "DEFAULT_GRAVITY",
    "FD_STEP",
    "Body",
    "Link",
    "ReferenceRobot",
    "parse_number",
]

#: Gravitational acceleration in the base frame when the YAML has none, m/s^2.
DEFAULT_GRAVITY: tuple[float, float, float] = (0.0, 0.0, -9.81)

#: Complex step; a power of two so that the division by it is exact.
COMPLEX_STEP: float = 2.0**-100

#: Finite-difference step in q (rad or m) of the fourth-order central stencil.
FD_STEP: float = 1e-3

_FD_OFFSETS = np.array([-2.0, -1.0, 1.0, 2.0])
_FD_WEIGHTS = np.array([1.0, -8.0, 8.0, -1.0]) / 12.0

_CONVENTIONS = ("standard", "modified")
_JOINTS = ("revolute", "prismatic")
_TOP_KEYS = frozenset(
    {"name", "convention", "gravity", "parameters", "links", "frames", "tip", "lock", "base"}
)
_LINK_KEYS = frozenset(
    {
        "name", "joint_name", "joint", "a", "alpha", "d", "theta", "mass", "com", "inertia",
        "motor", "friction", "limits",
    }
)  # fmt: skip
_FRAME_LINK_KEYS = frozenset(
    {
        "name", "joint_name", "parent", "joint", "origin", "axis", "mimic", "limits", "mass",
        "com", "inertia", "motor", "friction",
    }
)  # fmt: skip
_DH_ONLY_KEYS = ("a", "alpha", "d", "theta")
_FRAME_ONLY_KEYS = ("origin", "axis", "parent", "mimic")
_FRAME_JOINTS = ("revolute", "continuous", "prismatic", "fixed")
_ORIGIN_KEYS = frozenset({"xyz", "rpy"})
_MIMIC_KEYS = frozenset({"joint", "multiplier", "offset"})
_LIMIT_KEYS = frozenset({"q", "qd", "qdd"})
_NAMED_FRAME_KEYS = frozenset({"parent", "xyz", "rpy"})
_BASE = "base"
_MOTOR_KEYS = frozenset({"inertia", "gear_ratio"})
_FRICTION_KEYS = frozenset({"viscous", "coulomb"})
_INERTIA_DIAGONAL = ("ixx", "iyy", "izz")
_INERTIA_PRODUCTS = ("ixy", "ixz", "iyz")
_INERTIA_KEYS = frozenset(_INERTIA_DIAGONAL + _INERTIA_PRODUCTS)

ArrayLike = Sequence[float] | np.ndarray


# --------------------------------------------------------------------------
# Safe number parsing
# --------------------------------------------------------------------------

_BINARY_OPS: dict[type, Callable[[float, float], float]] = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
}
_UNARY_OPS: dict[type, Callable[[float], float]] = {
    ast.USub: operator.neg,
    ast.UAdd: operator.pos,
}
_MAX_EXPRESSION_LENGTH = 200


def _eval_node(node: ast.AST) -> float:
    """Evaluate one node of the restricted arithmetic grammar."""
    if isinstance(node, ast.Expression):
        return _eval_node(node.body)
    if isinstance(node, ast.Constant):
        value = node.value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"constant {value!r} is not a real number")
        return float(value)
    if isinstance(node, ast.Name):
        if node.id == "pi":
            return math.pi
        raise ValueError(f"unknown name {node.id!r} (only 'pi' is allowed)")
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY_OPS:
        left, right = _eval_node(node.left), _eval_node(node.right)
        try:
            return _BINARY_OPS[type(node.op)](left, right)
        except ZeroDivisionError as exc:
            raise ValueError("division by zero") from exc
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY_OPS:
        return _UNARY_OPS[type(node.op)](_eval_node(node.operand))
    raise ValueError(f"disallowed syntax: {type(node).__name__}")


def parse_number(value: Any, what: str = "value") -> float:
    """Return ``value`` as a finite float.

    Accepts ints and floats (not bools) and strings built from numeric
    constants, the name ``pi``, ``+ - * /``, unary minus/plus and parentheses,
    e.g. ``"pi/2"``, ``"-3*pi/4"``, ``"1e-3"``.  The string is parsed with
    :mod:`ast` and walked by a whitelist evaluator; it is never ``eval``-ed.
    """
    if isinstance(value, bool):
        raise ValueError(f"{what}: boolean {value!r} is not a number")
    if isinstance(value, (int, float, np.integer, np.floating)):
        result = float(value)
    elif isinstance(value, str):
        text = value.strip()
        if not text or len(text) > _MAX_EXPRESSION_LENGTH:
            raise ValueError(f"{what}: bad numeric expression {value!r}")
        try:
            tree = ast.parse(text, mode="eval")
        except SyntaxError as exc:
            raise ValueError(f"{what}: cannot parse {value!r}") from exc
        try:
            result = _eval_node(tree)
        except ValueError as exc:
            raise ValueError(f"{what}: {exc} in {value!r}") from exc
    else:
        raise ValueError(f"{what}: {value!r} is not a number")
    if not math.isfinite(result):
        raise ValueError(f"{what}: {value!r} is not finite")
    return result


NumberParser = Callable[[Any, str], float]


def _parameter_resolver(values: Mapping[str, float]) -> NumberParser:
    """A number parser that maps a bare declared parameter name to its value."""

    def number(value: Any, what: str = "value") -> float:
        if isinstance(value, str) and value.strip() in values:
            return values[value.strip()]
        return parse_number(value, what)

    return number


def _parse_parameters(
    block: Any, overrides: Mapping[str, Any] | None
) -> tuple[tuple[str, ...], dict[str, float], dict[str, float]]:
    """(names in declaration order, defaults, values in effect) of a ``parameters:`` block."""
    if block is None:
        block = {}
    if not isinstance(block, Mapping):
        raise ValueError("'parameters' must be a mapping of name -> default value")
    defaults: dict[str, float] = {}
    for name, default in block.items():
        if not isinstance(name, str) or not name.isidentifier() or name == "pi":
            raise ValueError(f"parameters: {name!r} is not a valid parameter name")
        defaults[name] = parse_number(default, f"parameters.{name}")
    values = dict(defaults)
    for name, value in (overrides or {}).items():
        if name not in defaults:
            raise ValueError(f"unknown parameter {name!r} (declared: {sorted(defaults) or 'none'})")
        values[name] = parse_number(value, f"params[{name!r}]")
    return tuple(defaults), defaults, values


def _parse_vector3(value: Any, what: str, number: NumberParser = parse_number) -> np.ndarray:
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise ValueError(f"{what}: expected a list of 3 numbers, got {value!r}")
    return np.array([number(v, f"{what}[{k}]") for k, v in enumerate(value)])


def _parse_motor(value: Any, what: str, strict: bool, number: NumberParser) -> tuple[float, float]:
    """(I_m, k_r) of a ``motor:`` mapping; no motor is (0, 1)."""
    if value is None:
        return 0.0, 1.0
    if not isinstance(value, Mapping):
        raise ValueError(f"{what}: expected a mapping {{inertia, gear_ratio}}, got {value!r}")
    unknown = set(value) - _MOTOR_KEYS
    if unknown and strict:
        raise ValueError(f"{what}: unknown motor keys {sorted(unknown)}")
    if "inertia" not in value and strict:
        raise ValueError(f"{what}: the motor needs its rotor 'inertia'")
    inertia = number(value.get("inertia", 0), f"{what}.inertia")
    if inertia < 0:
        raise ValueError(f"{what}.inertia must be >= 0")
    return inertia, number(value.get("gear_ratio", 1), f"{what}.gear_ratio")


def _parse_friction(
    value: Any, what: str, strict: bool, number: NumberParser
) -> tuple[float, float, float]:
    """(F_v, F_c+, F_c-) of a ``friction:`` mapping; no friction is (0, 0, 0)."""
    if value is None:
        return 0.0, 0.0, 0.0
    if not isinstance(value, Mapping):
        raise ValueError(f"{what}: expected a mapping {{viscous, coulomb}}, got {value!r}")
    unknown = set(value) - _FRICTION_KEYS
    if unknown and strict:
        raise ValueError(f"{what}: unknown friction keys {sorted(unknown)}")
    viscous = number(value.get("viscous", 0), f"{what}.viscous")
    coulomb = value.get("coulomb", 0)
    if isinstance(coulomb, (list, tuple)):
        if len(coulomb) != 2:
            raise ValueError(f"{what}.coulomb: expected F_c or [F_c+, F_c-], got {coulomb!r}")
        c_pos = number(coulomb[0], f"{what}.coulomb[0]")
        c_neg = number(coulomb[1], f"{what}.coulomb[1]")
    else:
        c_pos = c_neg = number(coulomb, f"{what}.coulomb")
    if min(viscous, c_pos, c_neg) < 0:
        raise ValueError(f"{what}: friction coefficients must be >= 0 (coulomb are magnitudes)")
    return viscous, c_pos, c_neg


def _parse_inertia(
    value: Any, what: str, strict: bool, number: NumberParser = parse_number
) -> np.ndarray:
    """Inertia about the COM in link axes: 6-key mapping or 3x3 nested list."""
    if value is None:
        return np.zeros((3, 3))
    if isinstance(value, Mapping):
        unknown = set(value) - _INERTIA_KEYS
        if unknown and strict:
            raise ValueError(f"{what}: unknown inertia keys {sorted(unknown)}")
        missing = [k for k in _INERTIA_DIAGONAL if k not in value]
        if missing and strict:
            raise ValueError(f"{what}: missing diagonal moments {missing}")
        get = {k: number(value.get(k, 0), f"{what}.{k}") for k in _INERTIA_KEYS}
        return np.array(
            [
                [get["ixx"], get["ixy"], get["ixz"]],
                [get["ixy"], get["iyy"], get["iyz"]],
                [get["ixz"], get["iyz"], get["izz"]],
            ]
        )
    if isinstance(value, (list, tuple)) and len(value) == 3:
        rows = [_parse_vector3(row, f"{what}[{r}]", number) for r, row in enumerate(value)]
        matrix = np.array(rows)
        if not np.allclose(matrix, matrix.T, rtol=1e-12, atol=1e-15):
            raise ValueError(f"{what}: inertia matrix is not symmetric")
        return 0.5 * (matrix + matrix.T)
    raise ValueError(f"{what}: expected a mapping or a 3x3 list, got {value!r}")


# --------------------------------------------------------------------------
# Elementary homogeneous transforms, batched over the leading axes
# --------------------------------------------------------------------------


def _identity_like(x: np.ndarray) -> np.ndarray:
    out = np.zeros((*x.shape, 4, 4), dtype=np.result_type(x, np.float64))
    out[..., 0, 0] = out[..., 1, 1] = out[..., 2, 2] = out[..., 3, 3] = 1.0
    return out


def _rot_z(angle: np.ndarray) -> np.ndarray:
    """Rz(angle) = [[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]."""
    out = _identity_like(angle)
    c, s = np.cos(angle), np.sin(angle)
    out[..., 0, 0], out[..., 0, 1] = c, -s
    out[..., 1, 0], out[..., 1, 1] = s, c
    return out


def _rot_x(angle: np.ndarray) -> np.ndarray:
    """Rx(angle) = [[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]]."""
    out = _identity_like(angle)
    c, s = np.cos(angle), np.sin(angle)
    out[..., 1, 1], out[..., 1, 2] = c, -s
    out[..., 2, 1], out[..., 2, 2] = s, c
    return out


def _trans_z(dist: np.ndarray) -> np.ndarray:
    """Tz(dist): translation by ``dist`` along z."""
    out = _identity_like(dist)
    out[..., 2, 3] = dist
    return out


def _trans_x(dist: np.ndarray) -> np.ndarray:
    """Tx(dist): translation by ``dist`` along x."""
    out = _identity_like(dist)
    out[..., 0, 3] = dist
    return out


def _vee(skew: np.ndarray) -> np.ndarray:
    """Axial vector of the skew part of ``skew`` (..., 3, 3) -> (..., 3)."""
    return 0.5 * np.stack(
        [
            skew[..., 2, 1] - skew[..., 1, 2],
            skew[..., 0, 2] - skew[..., 2, 0],
            skew[..., 1, 0] - skew[..., 0, 1],
        ],
        axis=-1,
    )


def _skew(u: np.ndarray) -> np.ndarray:
    """[u]x, the cross-product matrix: [u]x v = u x v."""
    return np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])


def _rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    """R(rpy) = Rz(yaw) Ry(pitch) Rx(roll) (URDF's fixed-axis roll, pitch, yaw), 3x3."""
    roll, pitch, yaw = (float(x) for x in rpy)
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    r_x = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    r_y = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    r_z = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    return r_z @ r_y @ r_x


def _placement(xyz: np.ndarray, rpy: np.ndarray) -> np.ndarray:
    """T(xyz) R(rpy) as a 4x4 homogeneous transform."""
    out = np.eye(4)
    out[:3, :3] = _rpy_matrix(rpy)
    out[:3, 3] = xyz
    return out


def _axis_motion(kind: str, axis: np.ndarray, value: np.ndarray) -> np.ndarray:
    """M(axis, q) for q of shape (N,), real or complex -> (N, 4, 4).

    revolute: Rodrigues' rotation ``I + sin q [u]x + (1 - cos q) [u]x^2`` about the unit
    ``axis`` u; prismatic: the translation ``q u``.
    """
    out = _identity_like(value)
    if kind == "revolute":
        k = _skew(axis)
        out[:, :3, :3] += np.sin(value)[:, None, None] * k
        out[:, :3, :3] += (1.0 - np.cos(value))[:, None, None] * (k @ k)
    else:
        out[:, :3, 3] = value[:, None] * axis
    return out


# --------------------------------------------------------------------------
# Robot
# --------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Link:
    """One row of the DH table plus the inertial data of the link it moves.

    ``a`` and ``alpha`` are ``a_i, alpha_i`` (standard) or ``a_{i-1},
    alpha_{i-1}`` (modified).  ``com`` and ``inertia`` (about the COM) are in
    link frame ``i``.  ``motor_inertia`` (``I_m``) and ``gear_ratio`` (``k_r``)
    describe the rotor driving joint ``i`` (none: ``I_m = 0``); ``viscous``,
    ``coulomb_pos``, ``coulomb_neg`` are the joint-side friction ``F_v``,
    ``F_c+``, ``F_c-`` (magnitudes).
    """

    joint: str
    a: float
    alpha: float
    d: float
    theta: float
    mass: float
    com: np.ndarray
    inertia: np.ndarray
    motor_inertia: float = 0.0
    gear_ratio: float = 1.0
    viscous: float = 0.0
    coulomb_pos: float = 0.0
    coulomb_neg: float = 0.0
    name: str | None = None
    joint_name: str | None = None


@dataclass(frozen=True, eq=False)
class Body:
    """One link of a tree given by its joint frame (the YAML frame form and URDF).

    Its frame is ``T_0(name) = T_0(parent) T(xyz) R(rpy) M(axis, q_joint)``, ``M`` a rotation
    by ``q_joint`` about the unit ``axis`` (revolute; ``continuous`` is read as revolute), a
    translation ``q_joint axis`` (prismatic) or the identity (fixed).  ``com`` and ``inertia``
    (about the COM) are in this link frame.  ``mimic`` = (master joint name, multiplier,
    offset): ``q_joint = multiplier q_master + offset``.  ``limits`` = (lower, upper, qd, qdd),
    None where not given (read for completeness; the dynamics do not use them).  Motor and
    friction as in :class:`Link`, acting on the joint's own coordinate ``q_joint``.
    """

    name: str
    joint_name: str
    parent: str
    joint: str
    xyz: np.ndarray
    rpy: np.ndarray
    axis: np.ndarray
    mass: float
    com: np.ndarray
    inertia: np.ndarray
    motor_inertia: float = 0.0
    gear_ratio: float = 1.0
    viscous: float = 0.0
    coulomb_pos: float = 0.0
    coulomb_neg: float = 0.0
    mimic: tuple[str, float, float] | None = None
    limits: tuple[float | None, float | None, float | None, float | None] | None = None


def _did_you_mean(name: str, known: Sequence[str]) -> str:
    close = difflib.get_close_matches(name, list(known), n=1)
    return f" (did you mean {close[0]!r}?)" if close else f" (known: {sorted(known)})"


def _unit_axis(axis: np.ndarray, what: str) -> np.ndarray:
    norm = float(np.linalg.norm(axis))
    if norm == 0.0 or not math.isfinite(norm):
        raise ValueError(f"{what}: the joint axis must be a nonzero vector, got {list(axis)}")
    return axis / norm


def _parse_limits(value: Any, what: str, strict: bool) -> tuple[Any, ...] | None:
    """(lower, upper, qd, qdd) of a ``limits: {q: [lo, hi], qd, qdd}`` mapping."""
    if value is None:
        return None
    if not isinstance(value, Mapping):
        raise ValueError(f"{what}: expected a mapping {{q: [lower, upper], qd, qdd}}")
    unknown = set(value) - _LIMIT_KEYS
    if unknown and strict:
        raise ValueError(f"{what}: unknown limit keys {sorted(unknown)}")
    lower = upper = None
    if "q" in value:
        pair = value["q"]
        if not isinstance(pair, (list, tuple)) or len(pair) != 2:
            raise ValueError(f"{what}.q: expected [lower, upper], got {pair!r}")
        lower, upper = parse_number(pair[0], f"{what}.q[0]"), parse_number(pair[1], f"{what}.q[1]")
        if lower > upper:
            raise ValueError(f"{what}.q: lower {lower} > upper {upper}")
    rates = []
    for key in ("qd", "qdd"):
        rate = None if value.get(key) is None else parse_number(value[key], f"{what}.{key}")
        if rate is not None and rate <= 0:
            raise ValueError(f"{what}.{key} must be > 0")
        rates.append(rate)
    return lower, upper, rates[0], rates[1]


def _parse_frame_link(
    row: Mapping[str, Any], k: int, previous: str, strict: bool, number: NumberParser
) -> Body:
    """One entry of a frame-form ``links:`` list (position ``k`` from 0)."""
    what = f"links[{k}]"
    unknown = set(row) - _FRAME_LINK_KEYS
    dh = [key for key in _DH_ONLY_KEYS if key in row]
    if dh:
        raise ValueError(
            f"{what}: DH keys {dh} in a file whose links use the frame form "
            f"(origin/axis/parent or joint fixed/continuous, or convention: frames); "
            "write every link either as a DH row (a, alpha, d, theta) or by its joint frame"
        )
    if unknown and strict:
        raise ValueError(f"{what}: unknown keys {sorted(unknown)}")
    joint = row.get("joint", "revolute")
    if joint not in _FRAME_JOINTS:
        raise ValueError(f"{what}.joint must be one of {_FRAME_JOINTS}, got {joint!r}")
    joint = "revolute" if joint == "continuous" else str(joint)
    names = []
    for key, default in (
        ("name", f"link{k + 1}"),
        ("joint_name", f"joint{k + 1}"),
        ("parent", previous),
    ):
        value = row.get(key, default)
        if not isinstance(value, str) or not value:
            raise ValueError(f"{what}.{key} must be a non-empty string, got {value!r}")
        names.append(value)
    origin = row.get("origin") or {}
    if not isinstance(origin, Mapping):
        raise ValueError(f"{what}.origin: expected a mapping {{xyz, rpy}}, got {origin!r}")
    if set(origin) - _ORIGIN_KEYS:
        raise ValueError(f"{what}.origin: unknown keys {sorted(set(origin) - _ORIGIN_KEYS)}")
    xyz = _parse_vector3(origin.get("xyz", [0, 0, 0]), f"{what}.origin.xyz")
    rpy = _parse_vector3(origin.get("rpy", [0, 0, 0]), f"{what}.origin.rpy")
    axis = _unit_axis(_parse_vector3(row.get("axis", [0, 0, 1]), f"{what}.axis"), f"{what}.axis")
    mimic = None
    if row.get("mimic") is not None:
        spec = row["mimic"]
        if not isinstance(spec, Mapping) or "joint" not in spec or set(spec) - _MIMIC_KEYS:
            raise ValueError(f"{what}.mimic: expected {{joint, multiplier, offset}}, got {spec!r}")
        mimic = (
            str(spec["joint"]),
            parse_number(spec.get("multiplier", 1), f"{what}.mimic.multiplier"),
            parse_number(spec.get("offset", 0), f"{what}.mimic.offset"),
        )
    mass = number(row.get("mass", 0), f"{what}.mass")
    if mass < 0:
        raise ValueError(f"{what}.mass must be >= 0")
    if joint == "fixed" and (row.get("motor") is not None or row.get("friction") is not None):
        raise ValueError(f"{what}: a fixed joint has no motor or friction")
    motor_inertia, gear_ratio = _parse_motor(row.get("motor"), f"{what}.motor", strict, number)
    viscous, c_pos, c_neg = _parse_friction(row.get("friction"), f"{what}.friction", strict, number)
    com = row.get("com")
    return Body(
        name=names[0],
        joint_name=names[1],
        parent=names[2],
        joint=joint,
        xyz=xyz,
        rpy=rpy,
        axis=axis,
        mass=mass,
        com=np.zeros(3) if com is None else _parse_vector3(com, f"{what}.com", number),
        inertia=_parse_inertia(row.get("inertia"), f"{what}.inertia", strict, number),
        motor_inertia=motor_inertia,
        gear_ratio=gear_ratio,
        viscous=viscous,
        coulomb_pos=c_pos,
        coulomb_neg=c_neg,
        mimic=None if joint == "fixed" else mimic,  # a mimic on a fixed joint is ignored
        limits=_parse_limits(row.get("limits"), f"{what}.limits", strict),
    )


def _parse_named_frames(block: Any) -> dict[str, tuple[str, np.ndarray, np.ndarray]]:
    """``frames: {name: {parent, xyz, rpy}}`` -> {name: (parent link, xyz, rpy)}."""
    if block is None:
        return {}
    if not isinstance(block, Mapping):
        raise ValueError("'frames' must be a mapping of name -> {parent, xyz, rpy}")
    out = {}
    for name, spec in block.items():
        what = f"frames.{name}"
        if not isinstance(name, str) or not name:
            raise ValueError(f"frames: {name!r} is not a frame name")
        if not isinstance(spec, Mapping) or "parent" not in spec or set(spec) - _NAMED_FRAME_KEYS:
            raise ValueError(f"{what}: expected {{parent, xyz, rpy}}, got {spec!r}")
        out[name] = (
            str(spec["parent"]),
            _parse_vector3(spec.get("xyz", [0, 0, 0]), f"{what}.xyz"),
            _parse_vector3(spec.get("rpy", [0, 0, 0]), f"{what}.rpy"),
        )
    return out


def _parse_lock(block: Any) -> dict[str, float]:
    if block is None:
        return {}
    if not isinstance(block, Mapping):
        raise ValueError("'lock' must be a mapping of joint name -> value")
    return {str(name): parse_number(value, f"lock.{name}") for name, value in block.items()}


# --------------------------------------------------------------------------
# URDF, read directly with expat (no DTD, no entities)
# --------------------------------------------------------------------------


@dataclass
class _Element:
    tag: str
    attrib: dict[str, str]
    line: int
    children: list[_Element]

    def find(self, tag: str) -> _Element | None:
        return next((child for child in self.children if child.tag == tag), None)


def _read_xml(text: str | bytes, source: str) -> _Element:
    """Parse XML into a tree of :class:`_Element`; any DOCTYPE or entity declaration is refused."""
    parser = expat.ParserCreate()
    parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
    stack: list[_Element] = []
    roots: list[_Element] = []

    def start(tag: str, attrib: dict[str, str]) -> None:
        element = _Element(tag, dict(attrib), parser.CurrentLineNumber, [])
        (stack[-1].children if stack else roots).append(element)
        stack.append(element)

    def end(tag: str) -> None:
        stack.pop()

    def refuse(*args: Any) -> Any:
        raise ValueError(
            f"{source}:{parser.CurrentLineNumber}: DOCTYPE and entity declarations are not "
            "allowed in a URDF"
        )

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.StartDoctypeDeclHandler = refuse
    parser.EntityDeclHandler = refuse
    parser.ExternalEntityRefHandler = refuse
    try:
        parser.Parse(text, True)
    except expat.ExpatError as exc:
        raise ValueError(f"{source}:{exc.lineno}:{exc.offset + 1}: XML syntax: {exc}") from exc
    return roots[0]


def _urdf_numbers(
    element: _Element | None, key: str, count: int, default: str, where: str
) -> np.ndarray:
    text = default if element is None else element.attrib.get(key, default)
    try:
        values = [float(x) for x in text.split()]
    except ValueError:
        values = []
    if len(values) != count or not all(math.isfinite(v) for v in values):
        raise ValueError(f"{where}: {key}={text!r} must be {count} finite numbers")
    return np.array(values)


def _urdf_bodies(root: _Element, source: str) -> tuple[str, str, list[Body]]:
    """(robot name, root link name, one :class:`Body` per joint in file order) of a URDF."""
    if root.tag != "robot":
        raise ValueError(
            f"{source}:{root.line}: the root element must be <robot>, not <{root.tag}>"
        )
    inertials: dict[str, tuple[float, np.ndarray, np.ndarray]] = {}
    for link in (e for e in root.children if e.tag == "link"):
        where = f"{source}:{link.line}: <link>"
        name = link.attrib.get("name")
        if not name:
            raise ValueError(f"{where}: missing attribute 'name'")
        if name in inertials:
            raise ValueError(f"{where}: duplicate link name {name!r}")
        inertial = link.find("inertial")
        mass, com, inertia = 0.0, np.zeros(3), np.zeros((3, 3))
        if inertial is not None:
            where = f"{source}:{inertial.line}: <link name={name!r}>/inertial"
            origin = inertial.find("origin")
            com = _urdf_numbers(origin, "xyz", 3, "0 0 0", f"{where}/origin")
            rot = _rpy_matrix(_urdf_numbers(origin, "rpy", 3, "0 0 0", f"{where}/origin"))
            mass = float(_urdf_numbers(inertial.find("mass"), "value", 1, "0", f"{where}/mass")[0])
            if mass < 0:
                raise ValueError(f"{where}/mass: negative mass {mass}")
            tensor = inertial.find("inertia")
            get = {
                key: float(_urdf_numbers(tensor, key, 1, "0", f"{where}/inertia")[0])
                for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
            }
            local = np.array(
                [
                    [get["ixx"], get["ixy"], get["ixz"]],
                    [get["ixy"], get["iyy"], get["iyz"]],
                    [get["ixz"], get["iyz"], get["izz"]],
                ]
            )
            inertia = rot @ local @ rot.T  # the inertial frame's tensor in link axes
        inertials[name] = (mass, com, inertia)
    bodies: list[Body] = []
    parent_of: dict[str, str] = {}
    joint_names: set[str] = set()
    for joint in (e for e in root.children if e.tag == "joint"):
        where = f"{source}:{joint.line}: <joint>"
        name, kind = joint.attrib.get("name"), joint.attrib.get("type")
        if not name or not kind:
            raise ValueError(f"{where}: missing attribute 'name' or 'type'")
        if name in joint_names:
            raise ValueError(f"{where}: duplicate joint name {name!r}")
        joint_names.add(name)
        if kind in ("floating", "planar"):
            raise ValueError(f"{where}: {kind} joints are not supported (joint {name!r})")
        if kind not in _FRAME_JOINTS:
            raise ValueError(
                f"{where}: unknown joint type {kind!r}{_did_you_mean(kind, _FRAME_JOINTS)}"
            )
        ends = []
        for tag in ("parent", "child"):
            element = joint.find(tag)
            link_name = None if element is None else element.attrib.get("link")
            if not link_name:
                raise ValueError(f"{where}: <{tag} link=...> missing (joint {name!r})")
            if link_name not in inertials:
                raise ValueError(
                    f"{where}/{tag}: unknown link {link_name!r}{_did_you_mean(link_name, list(inertials))}"
                )
            ends.append(link_name)
        parent, child = ends
        if child in parent_of:
            raise ValueError(
                f"{where}: link {child!r} has two parents ({parent_of[child]!r}, {parent!r})"
            )
        parent_of[child] = parent
        origin = joint.find("origin")
        axis = _urdf_numbers(joint.find("axis"), "xyz", 3, "1 0 0", f"{where}/axis")
        mimic = None
        mimic_element = joint.find("mimic")
        if mimic_element is not None and kind != "fixed":
            master = mimic_element.attrib.get("joint")
            if not master:
                raise ValueError(f"{where}/mimic: missing attribute 'joint'")
            mimic = (
                master,
                float(_urdf_numbers(mimic_element, "multiplier", 1, "1", f"{where}/mimic")[0]),
                float(_urdf_numbers(mimic_element, "offset", 1, "0", f"{where}/mimic")[0]),
            )
        limit = joint.find("limit")
        limits = None
        if limit is not None:
            values = [
                float(_urdf_numbers(limit, key, 1, limit.attrib[key], f"{where}/limit")[0])
                if key in limit.attrib
                else None
                for key in ("lower", "upper", "velocity")
            ]
            limits = (values[0], values[1], values[2], None)
        mass, com, inertia = inertials[child]
        bodies.append(
            Body(
                name=child,
                joint_name=name,
                parent=parent,
                joint="revolute" if kind == "continuous" else kind,
                xyz=_urdf_numbers(origin, "xyz", 3, "0 0 0", f"{where}/origin"),
                rpy=_urdf_numbers(origin, "rpy", 3, "0 0 0", f"{where}/origin"),
                axis=np.array([1.0, 0.0, 0.0])
                if kind == "fixed"
                else _unit_axis(axis, f"{where}/axis"),
                mass=mass,
                com=com,
                inertia=inertia,
                mimic=mimic,
                limits=limits,
            )
        )
    roots = [name for name in inertials if name not in parent_of]
    if len(roots) != 1:
        raise ValueError(f"{source}: a URDF needs exactly one root link, found {roots}")
    return root.attrib.get("name", "robot"), roots[0], bodies


class ReferenceRobot:
    """Numeric kinematics, energies and Lagrangian dynamics of a DH chain or a tree.

    ``convention`` "standard"/"modified" takes :class:`Link` rows, "frames" takes
    :class:`Body` entries (with ``tip``, ``lock`` and ``base``, the base link's name).
    All public methods take a single configuration (``q``, ``qd``, ``qdd`` of
    length :attr:`dof`) and return real numpy values.  :attr:`joint_names` names the
    coordinates, :attr:`body_names` the bodies (depth-first), :attr:`frame_names`
    what :meth:`frame_pose` takes.
    """

    def __init__(
        self,
        links: Sequence[Link] | Sequence[Body],
        convention: str = "standard",
        gravity: ArrayLike = DEFAULT_GRAVITY,
        name: str = "robot",
        parameter_defaults: Mapping[str, float] | None = None,
        parameter_values: Mapping[str, float] | None = None,
        *,
        frames: Mapping[str, tuple[str, ArrayLike, ArrayLike]] | None = None,
        tip: str | None = None,
        lock: Mapping[str, float] | None = None,
        base: str = _BASE,
    ) -> None:
        if convention not in (*_CONVENTIONS, "frames"):
            raise ValueError(
                f"convention must be one of {(*_CONVENTIONS, 'frames')}, got {convention!r}"
            )
        if not links:
            raise ValueError("a robot needs at least one link")
        self.name: str = name
        self.convention: str = convention
        self.links: tuple[Any, ...] = tuple(links)
        self.base: str = base
        self.g: np.ndarray = np.asarray(gravity, dtype=float).reshape(3)
        #: Declared parameter names (declaration order), their defaults and the values in effect.
        self.parameter_defaults: dict[str, float] = dict(parameter_defaults or {})
        self.parameter_names: tuple[str, ...] = tuple(self.parameter_defaults)
        self.parameter_values: dict[str, float] = dict(
            parameter_values if parameter_values is not None else self.parameter_defaults
        )
        if convention == "frames":
            bodies: Sequence[Any] = self._setup_tree(links, tip, dict(lock or {}))
        else:
            if tip is not None or lock:
                raise ValueError("'tip' and 'lock' need links in the frame form, not DH rows")
            bodies = self._setup_dh(links)
        # A body rigidly attached to the base (no coordinate moves it) is part of the base: its
        # inertia plays no part, not even as a constant in U.
        moving = self._moving_bodies()
        self._masses = np.array(
            [body.mass if m else 0.0 for body, m in zip(bodies, moving, strict=True)]
        )
        self._coms = np.array([body.com for body in bodies])  # (bodies, 3)
        self._inertias = np.array(
            [body.inertia * m for body, m in zip(bodies, moving, strict=True)]
        )
        # Named frames: link frames (and the base), then the extra frames of 'frames:'.
        self._named: dict[str, tuple[int, np.ndarray]] = {base: (-1, np.eye(4))}
        for k, body_name in enumerate(self.body_names):
            self._named[body_name] = (k, np.eye(4))
        for frame_name, (parent, xyz, rpy) in (frames or {}).items():
            if frame_name in self._named:
                raise ValueError(
                    f"frames.{frame_name}: the name is already a link's (or the base's)"
                )
            if parent not in self._named or parent in (frames or {}):
                raise ValueError(
                    f"frames.{frame_name}.parent: unknown link {parent!r}"
                    + _did_you_mean(str(parent), self.body_names)
                )
            index = self._named[parent][0]
            place = _placement(np.asarray(xyz, dtype=float), np.asarray(rpy, dtype=float))
            self._named[frame_name] = (index, place)
        # Velocity directions used by the polarisation of T: e_i, then e_i + e_j (i < j).
        n = self.dof
        pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
        directions = np.zeros((n + len(pairs), n))
        directions[np.arange(n), np.arange(n)] = 1.0
        for k, (i, j) in enumerate(pairs):
            directions[n + k, [i, j]] = 1.0
        self._polar_dirs = directions
        self._polar_pairs = np.array(pairs, dtype=int).reshape(-1, 2)

    def _moving_bodies(self) -> list[bool]:
        """Per body: does any coordinate move it (its joint or one between it and the base)?"""
        if self.convention != "frames":
            return [True] * self.dof
        moving: list[bool] = []
        for parent, _, _, _, k, _, _ in self._tree:
            moving.append(k >= 0 or (parent >= 0 and moving[parent]))
        return moving

    def _setup_dh(self, links: Sequence[Any]) -> Sequence[Link]:
        """A DH chain: link i is body i and coordinate i."""
        for i, link in enumerate(links):
            if not isinstance(link, Link):
                raise ValueError(
                    f"links[{i}]: a DH robot takes Link rows, got {type(link).__name__}"
                )
            if link.joint not in _JOINTS:
                raise ValueError(f"links[{i}].joint must be one of {_JOINTS}, got {link.joint!r}")
        self.dof: int = len(links)
        self.body_names: tuple[str, ...] = tuple(
            link.name or f"link{i + 1}" for i, link in enumerate(links)
        )
        self.joint_names: tuple[str, ...] = tuple(
            link.joint_name or f"joint{i + 1}" for i, link in enumerate(links)
        )
        #: Per body: (coordinate k or -1, multiplier, offset), q_joint = m q_k + o.
        self.coordinates: tuple[tuple[int, float, float], ...] = tuple(
            (i, 1.0, 0.0) for i in range(len(links))
        )
        #: Per movable joint name: (coordinate k or -1, multiplier, offset).
        self.joint_coordinates: dict[str, tuple[int, float, float]] = dict(
            zip(self.joint_names, self.coordinates, strict=True)
        )
        self._revolute = np.array([link.joint == "revolute" for link in links])
        # Rotor terms k_r^2 I_m (T gains 1/2 sum_i k_r,i^2 I_m,i qd_i^2) and friction.
        self._joint_map: np.ndarray | None = None  # joint velocity = coordinate velocity
        self._rotor = np.array([link.gear_ratio**2 * link.motor_inertia for link in links])
        self._viscous = np.array([link.viscous for link in links])
        self._coulomb_pos = np.array([link.coulomb_pos for link in links])
        self._coulomb_neg = np.array([link.coulomb_neg for link in links])
        # Constant factors Tx(a) Rx(alpha) (standard) or Rx(alpha) Tx(a) (modified).
        self._const = []
        for link in links:
            tx, rx = _trans_x(np.asarray(link.a)), _rot_x(np.asarray(link.alpha))
            self._const.append(tx @ rx if self.convention == "standard" else rx @ tx)
        return links

    def _setup_tree(
        self, bodies: Sequence[Any], tip: str | None, lock: dict[str, float]
    ) -> list[Body]:
        """A tree of :class:`Body`: order, coordinates, held joints; returns the bodies in order.

        Bodies are ordered depth-first from the base, children in the order given.  The
        degrees of freedom are the movable non-mimic joints that are not held, in that order;
        held: not on the path base -> ``tip`` (when given) or named in ``lock``.  Each body's
        joint value is ``q_joint = m q_k + o`` (``k`` a coordinate) or a constant ``o``:
        a held joint stays at its ``lock`` value (default 0; a held mimic joint at
        ``m * held(master) + o``), a mimic joint composes its master's map (a fixed
        master counts as held at 0, as the URDF front end reads it).
        """
        base = self.base
        index: dict[str, int] = {}
        by_joint: dict[str, int] = {}
        for i, body in enumerate(bodies):
            if not isinstance(body, Body):
                raise ValueError(f"links[{i}]: a frames robot takes Body entries")
            if body.name in index or body.name == base:
                raise ValueError(f"links[{i}]: duplicate link name {body.name!r}")
            if body.joint_name in by_joint:
                raise ValueError(f"links[{i}]: duplicate joint name {body.joint_name!r}")
            if body.joint not in ("revolute", "prismatic", "fixed"):
                raise ValueError(
                    f"links[{i}].joint: {body.joint!r} is not revolute/prismatic/fixed"
                )
            index[body.name] = i
            by_joint[body.joint_name] = i
        children: dict[str, list[int]] = {base: [], **{b.name: [] for b in bodies}}
        for i, body in enumerate(bodies):
            if body.parent not in children:
                raise ValueError(
                    f"links[{i}].parent: unknown link {body.parent!r}"
                    + _did_you_mean(body.parent, [base, *index])
                )
            children[body.parent].append(i)
        order: list[int] = []
        stack = list(reversed(children[base]))
        while stack:  # depth-first, children in the order given
            i = stack.pop()
            order.append(i)
            stack.extend(reversed(children[bodies[i].name]))
        if len(order) != len(bodies):
            lost = sorted(bodies[i].name for i in set(range(len(bodies))) - set(order))
            raise ValueError(f"links {lost} do not hang from {base!r} (a cycle of parents)")
        on_path: set[str] | None = None
        if tip is not None:
            if tip == base:
                raise ValueError(f"tip: {tip!r} is the fixed base; name a link that moves")
            if tip not in index:
                raise ValueError(f"tip: unknown link {tip!r}{_did_you_mean(tip, list(index))}")
            on_path, name = set(), tip
            while name != base:
                on_path.add(bodies[index[name]].joint_name)
                name = bodies[index[name]].parent
        for joint_name in lock:
            if joint_name not in by_joint:
                raise ValueError(
                    f"lock: unknown joint {joint_name!r}{_did_you_mean(joint_name, list(by_joint))}"
                )
            if bodies[by_joint[joint_name]].joint == "fixed":
                raise ValueError(f"lock: joint {joint_name!r} is fixed")
        for i, body in enumerate(bodies):
            if body.mimic is not None and body.joint != "fixed":
                master = body.mimic[0]
                if master not in by_joint:
                    raise ValueError(
                        f"links[{i}].mimic: unknown joint {master!r}{_did_you_mean(master, list(by_joint))}"
                    )

        def held(body: Body) -> bool:
            return body.joint_name in lock or (
                on_path is not None and body.joint_name not in on_path
            )

        dof_bodies = [
            i for i in order
            if bodies[i].joint != "fixed" and bodies[i].mimic is None and not held(bodies[i])
        ]  # fmt: skip
        if not dof_bodies:
            raise ValueError(
                "the robot has no degree of freedom (every joint fixed, held or mimic)"
            )
        coordinate_of = {i: k for k, i in enumerate(dof_bodies)}

        def held_value(i: int, seen: tuple[int, ...]) -> float:
            body = bodies[i]
            if body.joint_name in lock:
                return lock[body.joint_name]
            if body.mimic is None:
                return 0.0
            master = by_joint[body.mimic[0]]
            if master in seen:
                raise ValueError(f"mimic joints form a cycle through {body.joint_name!r}")
            return body.mimic[1] * held_value(master, (*seen, i)) + body.mimic[2]

        def coordinate(i: int, seen: tuple[int, ...] = ()) -> tuple[int, float, float]:
            body = bodies[i]
            if body.joint == "fixed":
                return -1, 0.0, 0.0
            if held(body):
                return -1, 0.0, held_value(i, ())
            if body.mimic is None:
                return coordinate_of[i], 1.0, 0.0
            master = by_joint[body.mimic[0]]
            if master in seen or master == i:
                raise ValueError(f"mimic joints form a cycle through {body.joint_name!r}")
            k, mult, off = coordinate(master, (*seen, i))
            return k, body.mimic[1] * mult, body.mimic[1] * off + body.mimic[2]

        self.dof = len(dof_bodies)
        ordered = [bodies[i] for i in order]
        position = {i: p for p, i in enumerate(order)}
        self.body_names = tuple(body.name for body in ordered)
        self.joint_names = tuple(bodies[i].joint_name for i in dof_bodies)
        self.coordinates = tuple(coordinate(i) for i in order)  # in body_names order
        self.joint_coordinates = {
            body.joint_name: coord
            for body, coord in zip(ordered, self.coordinates, strict=True)
            if body.joint != "fixed"
        }
        self._tree = [
            (
                -1 if body.parent == base else position[index[body.parent]],
                _placement(body.xyz, body.rpy),
                body.joint,
                np.asarray(body.axis, dtype=float),
                *coord,
            )
            for body, coord in zip(ordered, self.coordinates, strict=True)
        ]
        # Drives of the joints that move with a coordinate: joint velocity = m qd_k.
        driven = [(b, c) for b, c in zip(ordered, self.coordinates, strict=True) if c[0] >= 0]
        self._joint_map = np.zeros((len(driven), self.dof))
        for row, (_, (k, mult, _)) in enumerate(driven):
            self._joint_map[row, k] = mult
        self._rotor = np.array([b.gear_ratio**2 * b.motor_inertia for b, _ in driven])
        self._viscous = np.array([b.viscous for b, _ in driven])
        self._coulomb_pos = np.array([b.coulomb_pos for b, _ in driven])
        self._coulomb_neg = np.array([b.coulomb_neg for b, _ in driven])
        return ordered

    # ---------------------------------------------------------------- parsing
    @classmethod
    def from_yaml(
        cls,
        text: str,
        params: Mapping[str, Any] | None = None,
        *,
        strict: bool = True,
        tip: str | None = None,
        lock: Mapping[str, float] | None = None,
    ) -> ReferenceRobot:
        """Build a robot from the YAML description (see the module docstring).

        ``params`` maps declared parameter names to values overriding their
        defaults; a name not declared under ``parameters:`` raises ``ValueError``.
        """
        data = yaml.safe_load(text)
        if not isinstance(data, Mapping):
            raise ValueError("the robot description must be a YAML mapping")
        unknown = set(data) - _TOP_KEYS
        if unknown and strict:
            raise ValueError(f"unknown top-level keys {sorted(unknown)}")
        _, defaults, values = _parse_parameters(data.get("parameters"), params)
        number = _parameter_resolver(values)
        convention = data.get("convention", "standard")
        if convention is None:
            convention = "standard"
        gravity = data.get("gravity")
        g = (
            np.array(DEFAULT_GRAVITY)
            if gravity is None
            else _parse_vector3(gravity, "gravity", number)
        )
        rows = data.get("links")
        if not isinstance(rows, list) or not rows:
            raise ValueError("'links' must be a non-empty list")
        if not all(isinstance(row, Mapping) for row in rows):
            raise ValueError("every entry of 'links' must be a mapping")
        frame_rows = [
            i for i, row in enumerate(rows)
            if any(k in row for k in _FRAME_ONLY_KEYS) or row.get("joint") in ("fixed", "continuous")
        ]  # fmt: skip
        common: dict[str, Any] = {
            "gravity": g,
            "name": str(data.get("name", "robot")),
            "parameter_defaults": defaults,
            "parameter_values": values,
            "frames": _parse_named_frames(data.get("frames")),
        }
        if convention == "frames" or frame_rows:
            if convention != "frames" and "convention" in data:
                raise ValueError(
                    f"convention: {convention!r}, but links {frame_rows} use the frame form "
                    "(origin/axis/parent/mimic or joint fixed/continuous); write 'convention: "
                    "frames' or leave it out"
                )
            base = data.get("base", _BASE)
            if not isinstance(base, str) or not base:
                raise ValueError(f"base: the base link's name must be a string, got {base!r}")
            bodies = []
            previous = base
            for k, row in enumerate(rows):
                bodies.append(_parse_frame_link(row, k, previous, strict, number))
                previous = bodies[-1].name
            tip = tip if tip is not None else data.get("tip")
            return cls(
                bodies,
                "frames",
                tip=None if tip is None else str(tip),
                lock={**_parse_lock(data.get("lock")), **(lock or {})},
                base=base,
                **common,
            )
        if "tip" in data or "lock" in data or "base" in data:
            raise ValueError("'tip', 'lock' and 'base' need links in the frame form, not DH rows")
        links = []
        for i, row in enumerate(rows):
            what = f"links[{i}]"
            if not isinstance(row, Mapping):
                raise ValueError(f"{what} must be a mapping")
            unknown = set(row) - _LINK_KEYS
            if unknown and strict:
                raise ValueError(f"{what}: unknown keys {sorted(unknown)}")
            _parse_limits(row.get("limits"), f"{what}.limits", strict)  # checked, not used
            joint_name = row.get("joint_name")
            if joint_name is not None and not isinstance(joint_name, str):
                raise ValueError(f"{what}.joint_name must be a string, got {joint_name!r}")
            mass = number(row.get("mass", 0), f"{what}.mass")
            if mass < 0:
                raise ValueError(f"{what}.mass must be >= 0")
            com = row.get("com")
            motor_inertia, gear_ratio = _parse_motor(
                row.get("motor"), f"{what}.motor", strict, number
            )
            viscous, coulomb_pos, coulomb_neg = _parse_friction(
                row.get("friction"), f"{what}.friction", strict, number
            )
            link_name = row.get("name")
            if link_name is not None and not isinstance(link_name, str) and strict:
                raise ValueError(f"{what}.name must be a string, got {link_name!r}")
            links.append(
                Link(
                    joint=str(row.get("joint", "revolute")),
                    a=number(row.get("a", 0), f"{what}.a"),
                    alpha=number(row.get("alpha", 0), f"{what}.alpha"),
                    d=number(row.get("d", 0), f"{what}.d"),
                    theta=number(row.get("theta", 0), f"{what}.theta"),
                    mass=mass,
                    com=np.zeros(3) if com is None else _parse_vector3(com, f"{what}.com", number),
                    inertia=_parse_inertia(row.get("inertia"), f"{what}.inertia", strict, number),
                    motor_inertia=motor_inertia,
                    gear_ratio=gear_ratio,
                    viscous=viscous,
                    coulomb_pos=coulomb_pos,
                    coulomb_neg=coulomb_neg,
                    name=None if link_name is None else str(link_name),
                    joint_name=joint_name,
                )
            )
        return cls(links, convention=str(convention), tip=tip, lock=lock, **common)

    @classmethod
    def from_urdf(
        cls,
        text: str | bytes,
        *,
        tip: str | None = None,
        lock: Mapping[str, float] | None = None,
        gravity: ArrayLike = DEFAULT_GRAVITY,
        source: str = "<urdf>",
    ) -> ReferenceRobot:
        """Build a robot from URDF text, read here with expat (a DOCTYPE is refused).

        Only ``<link>`` (``<inertial>``: origin xyz/rpy, mass, inertia) and ``<joint>``
        (type, parent, child, origin, axis, limit, mimic) are read; the root link is the
        fixed base (its inertia plays no part), a link without ``<inertial>`` is massless,
        the inertial frame's tensor is rotated into link axes (``I = R I' R^T``),
        ``continuous`` is revolute and ``<mimic>`` on a fixed joint is ignored.
        """
        name, root, bodies = _urdf_bodies(_read_xml(text, source), source)
        return cls(
            bodies, "frames", gravity=gravity, name=name, tip=tip, lock=dict(lock or {}), base=root
        )

    @classmethod
    def from_file(
        cls,
        path: str | Path,
        params: Mapping[str, Any] | None = None,
        *,
        strict: bool = True,
        tip: str | None = None,
        lock: Mapping[str, float] | None = None,
    ) -> ReferenceRobot:
        """Build a robot from a YAML or URDF file (URDF: ``.urdf`` or text starting with ``<``).

        ``params`` as in :meth:`from_yaml`; ``tip`` and ``lock`` choose the degrees of freedom
        (they override the YAML file's own ``tip:`` and add to its ``lock:``).
        """
        text = Path(path).read_text(encoding="utf-8")
        if Path(path).suffix.lower() == ".urdf" or text.lstrip().startswith("<"):
            if params:
                raise ValueError("a URDF has no runtime parameters")
            return cls.from_urdf(text, tip=tip, lock=lock, source=str(path))
        return cls.from_yaml(text, params, strict=strict, tip=tip, lock=lock)

    # ------------------------------------------------------- batched kernels
    def _vec(self, x: ArrayLike, what: str) -> np.ndarray:
        arr = np.asarray(x, dtype=float)
        if arr.shape != (self.dof,):
            raise ValueError(f"{what} must have shape ({self.dof},), got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{what} must be finite")
        return arr

    def _frames_batch(self, q: np.ndarray) -> np.ndarray:
        """T_0b of every body for q of shape (N, n), real or complex -> (N, bodies, 4, 4)."""
        if self.convention == "frames":
            return self._tree_frames_batch(q)
        return self._dh_frames_batch(q)

    def _tree_frames_batch(self, q: np.ndarray) -> np.ndarray:
        """``T_0b = T_0(parent) T(xyz) R(rpy) M(axis, m q_k + o)`` over the bodies in order."""
        dtype = np.result_type(q, np.float64)
        frames = np.empty((len(q), len(self._tree), 4, 4), dtype=dtype)
        for b, (parent, place, kind, axis, k, mult, off) in enumerate(self._tree):
            local = np.broadcast_to(place, (len(q), 4, 4))
            if kind != "fixed":
                value = mult * q[:, k] + off if k >= 0 else np.full(len(q), off, dtype=dtype)
                local = place @ _axis_motion(kind, axis, value)
            frames[:, b] = local if parent < 0 else frames[:, parent] @ local
        return frames

    def _dh_frames_batch(self, q: np.ndarray) -> np.ndarray:
        """T_0i for q of shape (N, n), real or complex -> (N, n, 4, 4).

        ``A_i = Rz(theta + q) Tz(d) [Tx(a) Rx(alpha)]`` (standard) or
        ``[Rx(alpha) Tx(a)] Rz(theta + q) Tz(d)`` (modified), with ``q`` added
        to ``d`` instead of ``theta`` for a prismatic joint.
        """
        frames = np.empty((*q.shape, 4, 4), dtype=np.result_type(q, np.float64))
        zero = np.zeros_like(q[:, 0])
        current: np.ndarray | None = None
        for i, link in enumerate(self.links):
            qi = q[:, i]
            if self._revolute[i]:
                angle, dist = link.theta + qi, link.d + zero
            else:
                angle, dist = link.theta + zero, link.d + qi
            moving = _rot_z(angle) @ _trans_z(dist)
            a_i = (
                moving @ self._const[i]
                if self.convention == "standard"
                else self._const[i] @ moving
            )
            current = a_i if current is None else current @ a_i
            frames[:, i] = current
        return frames

    def _com_batch(self, frames: np.ndarray) -> np.ndarray:
        """p_ci = R_0i r_i + o_0i, (N, n, 4, 4) -> (N, n, 3)."""
        return np.einsum("blij,lj->bli", frames[..., :3, :3], self._coms) + frames[..., :3, 3]

    def _kinetic_batch(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """T(q, qd) for rows of q, qd (N, n) -> (N,), velocities by complex step.

        Includes the rotor energy 1/2 sum_i k_r,i^2 I_m,i qd_i^2 (qd is real).
        """
        h = COMPLEX_STEP
        frames = self._frames_batch(q + 1j * h * qd)
        p = self._com_batch(frames)
        v = p.imag / h  # pdot_ci
        rot = frames[..., :3, :3].real
        rot_dot = frames[..., :3, :3].imag / h
        omega = _vee(rot_dot @ np.swapaxes(rot, -1, -2))  # w = vee(Rdot R^T)
        inertia_world = rot @ self._inertias @ np.swapaxes(rot, -1, -2)  # R I R^T
        translational = 0.5 * np.einsum("l,bli,bli->b", self._masses, v, v)
        rotational = 0.5 * np.einsum("bli,blij,blj->b", omega, inertia_world, omega)
        joint_qd = qd if self._joint_map is None else qd @ self._joint_map.T
        rotors = 0.5 * np.einsum("l,bl,bl->b", self._rotor, joint_qd, joint_qd)
        return translational + rotational + rotors

    def _potential_batch(self, q: np.ndarray) -> np.ndarray:
        """U(q) = -sum_i m_i g^T p_ci for rows of q (N, n), real or complex."""
        p = self._com_batch(self._frames_batch(q))
        return -np.einsum("l,bli,i->b", self._masses, p, self.g)

    def _mass_matrix_batch(self, q: np.ndarray) -> np.ndarray:
        """B(q) for rows of q (N, n) -> (N, n, n) by polarisation of T."""
        n_q, n = q.shape
        dirs = self._polar_dirs
        k = dirs.shape[0]
        t = self._kinetic_batch(np.repeat(q, k, axis=0), np.tile(dirs, (n_q, 1))).reshape(n_q, k)
        b = np.empty((n_q, n, n))
        idx = np.arange(n)
        b[:, idx, idx] = 2.0 * t[:, :n]  # B_ii = 2 T(e_i)
        if len(self._polar_pairs):
            i, j = self._polar_pairs[:, 0], self._polar_pairs[:, 1]
            off = t[:, n:] - t[:, i] - t[:, j]  # B_ij = T(e_i+e_j) - T(e_i) - T(e_j)
            b[:, i, j] = off
            b[:, j, i] = off
        return b

    # ------------------------------------------------------------ kinematics
    def link_frames(self, q: ArrayLike) -> list[np.ndarray]:
        """[T_01, ..., T_0n], 4x4 homogeneous transforms of the link frames (one per body,
        in :attr:`body_names` order)."""
        frames = self._frames_batch(self._vec(q, "q")[None, :])[0]
        return [frame.copy() for frame in frames]

    def com_positions(self, q: ArrayLike) -> list[np.ndarray]:
        """COM positions p_ci = T_0i [r_i; 1] in the base frame (per body)."""
        p = self._com_batch(self._frames_batch(self._vec(q, "q")[None, :]))[0]
        return [row.copy() for row in p]

    # ------------------------------------------------------------ named frames
    @property
    def frame_names(self) -> tuple[str, ...]:
        """Every name :meth:`frame_pose` takes: the base, the links, then ``frames:``."""
        return tuple(self._named)

    def _pose_batch(self, name: str, q: np.ndarray) -> np.ndarray:
        """Pose of frame ``name`` for rows of q (N, n), real or complex -> (N, 4, 4)."""
        if name not in self._named:
            raise ValueError(f"unknown frame {name!r}{_did_you_mean(name, list(self._named))}")
        body, place = self._named[name]
        if body < 0:
            return np.broadcast_to(place.astype(np.result_type(q, np.float64)), (len(q), 4, 4))
        return self._frames_batch(q)[:, body] @ place

    def _twist_batch(self, name: str, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """[v; w] of frame ``name`` for rows of q, qd (N, n) -> (N, 6), by the complex step.

        ``T(q + i h qd)``: ``v = Im p / h`` (the origin's velocity), ``w = vee(Rdot R^T)``
        with ``Rdot = Im R / h``; exact to rounding.
        """
        h = COMPLEX_STEP
        pose = self._pose_batch(name, q + 1j * h * qd)
        rot = pose[:, :3, :3].real
        omega = _vee((pose[:, :3, :3].imag / h) @ np.swapaxes(rot, -1, -2))
        return np.concatenate([pose[:, :3, 3].imag / h, omega], axis=1)

    def frame_pose(self, name: str, q: ArrayLike) -> np.ndarray:
        """4x4 pose in the base frame of a link frame (``link1..`` for DH rows, else the
        link's name), the base, or a frame of ``frames:`` (``T_0(parent) T(xyz) R(rpy)``)."""
        return self._pose_batch(name, self._vec(q, "q")[None, :])[0].copy()

    def frame_jacobian(self, name: str, q: ArrayLike) -> np.ndarray:
        """6xn geometric Jacobian J, rows [v; w] of the frame origin in base axes.

        Column k is the twist for qd = e_k (:meth:`_twist_batch`): the complex-step
        derivative of the pose, not a z x r formula.
        """
        q = self._vec(q, "q")
        n = self.dof
        return self._twist_batch(name, np.tile(q, (n, 1)), np.eye(n)).T.copy()

    def frame_jacobian_local(self, name: str, q: ArrayLike) -> np.ndarray:
        """The Jacobian in the frame's own axes: ``blockdiag(R^T, R^T) J``."""
        rot = self.frame_pose(name, q)[:3, :3]
        jac = self.frame_jacobian(name, q)
        return np.vstack([rot.T @ jac[:3], rot.T @ jac[3:]])

    def frame_jdot_qd(self, name: str, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        """Jdot qd: [a; alpha], the origin's classical acceleration and the angular
        acceleration at qdd = 0, i.e. d/dt (J(q + t qd) qd) at t = 0, by the fourth-order
        stencil in t (step FD_STEP / |qd|_inf) on complex-step twists."""
        q, qd = self._vec(q, "q"), self._vec(qd, "qd")
        speed = float(np.max(np.abs(qd)))
        if speed == 0.0:
            return np.zeros(6)
        tau = FD_STEP / speed
        points = q + np.outer(_FD_OFFSETS * tau, qd)
        twists = self._twist_batch(name, points, np.tile(qd, (len(points), 1)))
        return _FD_WEIGHTS @ twists / tau

    # -------------------------------------------------------------- energies
    def kinetic_energy(self, q: ArrayLike, qd: ArrayLike) -> float:
        """T = sum_i 1/2 m_i |pdot_ci|^2 + 1/2 w_i^T (R_i I_i R_i^T) w_i + 1/2 k_r,i^2 I_m,i qd_i^2."""
        return float(
            self._kinetic_batch(self._vec(q, "q")[None, :], self._vec(qd, "qd")[None, :])[0]
        )

    def potential_energy(self, q: ArrayLike) -> float:
        """U = -sum_i m_i g^T p_ci."""
        return float(self._potential_batch(self._vec(q, "q")[None, :])[0])

    # -------------------------------------------------------------- dynamics
    def mass_matrix(self, q: ArrayLike) -> np.ndarray:
        """B(q) = d^2 T / dqd^2, by polarisation: B_ii = 2T(e_i), B_ij = T(e_i+e_j) - T(e_i) - T(e_j)."""
        return self._mass_matrix_batch(self._vec(q, "q")[None, :])[0]

    def gravity(self, q: ArrayLike) -> np.ndarray:
        """G(q) = dU/dq by the complex step G_k = Im U(q + i h e_k) / h (exact to rounding)."""
        q = self._vec(q, "q")
        h = COMPLEX_STEP
        return self._potential_batch(q[None, :] + 1j * h * np.eye(self.dof)).imag / h

    def coriolis_vector(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        """c = C(q,qd) qd = d/dt (dT/dqd) - dT/dq along q(t) = q + t qd (qdd = 0, no gravity).

        * ``p_k(q', qd) = [T(q', qd + s e_k) - T(q', qd - s e_k)] / 2s``, s = |qd|_inf
          (exact: T is quadratic in qd);
        * ``dp/dt = sum_c w_c p(q + c tau qd, qd) / tau``, tau = FD_STEP / |qd|_inf;
        * ``dT/dq_k = sum_c w_c T(q + c FD_STEP e_k, qd) / FD_STEP``;
        with the fourth-order stencil offsets c = -2, -1, 1, 2 and weights w_c = (1, -8, 8, -1)/12.
        """
        q, qd = self._vec(q, "q"), self._vec(qd, "qd")
        n = self.dof
        speed = float(np.max(np.abs(qd)))
        if speed == 0.0:
            return np.zeros(n)
        n_off = len(_FD_OFFSETS)
        eye = np.eye(n)
        tau = FD_STEP / speed
        # Momentum evaluation points: 4 configurations x 2n velocities.
        q_mom = q + np.outer(_FD_OFFSETS * tau, qd)  # (4, n)
        qd_mom = np.concatenate([qd + speed * eye, qd - speed * eye])  # (2n, n)
        q_a = np.repeat(q_mom, 2 * n, axis=0)
        qd_a = np.tile(qd_mom, (n_off, 1))
        # dT/dq points: 4 offsets x n directions, velocity qd.
        q_b = (q + FD_STEP * _FD_OFFSETS[:, None, None] * eye[None, :, :]).reshape(-1, n)
        qd_b = np.tile(qd, (n_off * n, 1))
        t = self._kinetic_batch(np.concatenate([q_a, q_b]), np.concatenate([qd_a, qd_b]))
        t_mom = t[: len(q_a)].reshape(n_off, 2, n)
        momentum = (t_mom[:, 0] - t_mom[:, 1]) / (2.0 * speed)  # (4, n): p at q_mom
        dp_dt = _FD_WEIGHTS @ momentum / tau
        dt_dq = _FD_WEIGHTS @ t[len(q_a) :].reshape(n_off, n) / FD_STEP
        return dp_dt - dt_dq

    def mass_matrix_derivatives(self, q: ArrayLike) -> np.ndarray:
        """D[k] = dB/dq_k, shape (n, n, n), by the fourth-order stencil on :meth:`mass_matrix`."""
        q = self._vec(q, "q")
        n = self.dof
        pts = (q + FD_STEP * _FD_OFFSETS[:, None, None] * np.eye(n)[None, :, :]).reshape(-1, n)
        b = self._mass_matrix_batch(pts).reshape(len(_FD_OFFSETS), n, n, n)
        return np.einsum("c,ckij->kij", _FD_WEIGHTS, b) / FD_STEP

    def coriolis_matrix(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        """Christoffel C_ij = sum_k 1/2 (dB_ij/dq_k + dB_ik/dq_j - dB_jk/dq_i) qd_k."""
        qd = self._vec(qd, "qd")
        d = self.mass_matrix_derivatives(q)  # d[k, i, j] = dB_ij / dq_k
        term_k = np.einsum("kij,k->ij", d, qd)  # dB_ij/dq_k qd_k
        term_j = np.einsum("jik,k->ij", d, qd)  # dB_ik/dq_j qd_k
        term_i = np.einsum("ijk,k->ij", d, qd)  # dB_jk/dq_i qd_k
        return 0.5 * (term_k + term_j - term_i)

    def friction(self, qd: ArrayLike) -> np.ndarray:
        """tau_f,i = F_v qd_i + F_c+ (qd_i > 0), F_v qd_i - F_c- (qd_i < 0), 0 (qd_i == 0)."""
        qd = self._vec(qd, "qd")
        if self._joint_map is not None:  # joint j at v_j = m_j qd_k: virtual work gives m_j tau_f,j
            v = self._joint_map @ qd
            return self._joint_map.T @ self._joint_friction(v)
        return self._joint_friction(qd)

    def _joint_friction(self, qd: np.ndarray) -> np.ndarray:
        coulomb = np.where(qd > 0, self._coulomb_pos, np.where(qd < 0, -self._coulomb_neg, 0.0))
        return np.where(qd == 0, 0.0, self._viscous * qd + coulomb)

    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> np.ndarray:
        """tau = B(q) qdd + C(q,qd) qd + G(q) + tau_f(qd), with C qd = :meth:`coriolis_vector`."""
        qdd = self._vec(qdd, "qdd")
        return (
            self.mass_matrix(q) @ qdd
            + self.coriolis_vector(q, qd)
            + self.gravity(q)
            + self.friction(qd)
        )

    def forward_dynamics(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> np.ndarray:
        """qdd solving B(q) qdd = tau - C(q,qd) qd - G(q) - tau_f(qd) (numpy.linalg.solve)."""
        tau = self._vec(tau, "tau")
        rhs = tau - self.coriolis_vector(q, qd) - self.gravity(q) - self.friction(qd)
        return np.linalg.solve(self.mass_matrix(q), rhs)


# --------------------------------------------------------------------------
# The random-robot generator moved to dyngen.testing
# --------------------------------------------------------------------------

_MOVED_TO_TESTING = frozenset({"random_robot_dict", "random_robot_yaml", "random_tree_dict"})


def __getattr__(name: str) -> Any:
    """``dyngen.reference.random_robot_yaml`` etc. still work: the generator of random robot
    files is test support and lives in :mod:`dyngen.testing` (which imports nothing from
    dyngen either); it is loaded only when one of those names is asked for."""
    if name in _MOVED_TO_TESTING:
        import dyngen.testing

        return getattr(dyngen.testing, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
