"""The one writer of robot YAML files: a :class:`Robot` → text that :mod:`dyngen.load` reads
back to the same model.

Both forms are written: DH rows (``convention: standard|modified``) and joint frames
(``convention: frames``, the form ``dyngen convert`` writes for a URDF). Numbers are written
with ``repr``, which round-trips a float exactly; exact multiples of π as ``pi/2`` and the
like; runtime parameters by their names (declared under ``parameters:``). Motors, friction,
limits and named frames are written where the model has them. The model is already reduced
(fixed joints merged, held joints folded in), so ``tip:`` and ``lock:`` are never written.
"""

from __future__ import annotations

import json
import math
import re
from fractions import Fraction

from .assemble import matrix_rpy
from .model import Convention, Frame, Link, Parameter, Robot
from .quantity import Quantity

_PLAIN = re.compile(r"[A-Za-z_][A-Za-z0-9_.\-]*\Z")
_YAML_WORDS = {"true", "false", "yes", "no", "on", "off", "null", "y", "n", "pi"}


def _name(text: str) -> str:
    """A name as a YAML scalar: plain when safe, else a double-quoted (JSON) string."""
    if _PLAIN.match(text) and text.lower() not in _YAML_WORDS:
        return text
    return json.dumps(text)


def _number(x) -> str:
    """A float exactly (repr), a parameter by name, an exact π multiple as written."""
    if isinstance(x, Parameter):
        return x.name
    if isinstance(x, Quantity):
        p = x.pi_multiple
        if p is not None:
            if p == 0:
                return "0"
            head = {1: "pi", -1: "-pi"}.get(p.numerator, f"{p.numerator}*pi")
            return head if p.denominator == 1 else f"{head}/{p.denominator}"
        x = x.value
    value = float(x) + 0.0
    return repr(value)


def _angle(x: float) -> str:
    """An angle in rad; a multiple of π/2 (as :func:`matrix_rpy` returns them) written exactly."""
    for k in range(-4, 5):
        if x == k * (math.pi / 2):
            return _number(Quantity(x, Fraction(k, 2)))
    return _number(x)


def _list(values) -> str:
    return "[" + ", ".join(_number(v) for v in values) + "]"


def _inertia(m) -> str:
    keys = (
        ("ixx", 0, 0),
        ("iyy", 1, 1),
        ("izz", 2, 2),
        ("ixy", 0, 1),
        ("ixz", 0, 2),
        ("iyz", 1, 2),
    )
    return "{" + ", ".join(f"{k}: {_number(m[i][j])}" for k, i, j in keys) + "}"


def _common(robot: Robot, i: int, link: Link, out: list[str]) -> None:
    """mass, com, inertia, motor, friction, limits: the same keys in both forms."""
    out.append(f"    mass: {_number(link.mass)}")
    out.append(f"    com: {_list(link.com)}")
    out.append(f"    inertia: {_inertia(link.inertia)}")
    if link.motor is not None:
        out.append(
            f"    motor: {{inertia: {_number(link.motor.inertia)}, "
            f"gear_ratio: {_number(link.motor.gear_ratio)}}}"
        )
    if link.friction is not None:
        f = link.friction
        coulomb = (
            _number(f.coulomb_positive)
            if f.coulomb_positive == f.coulomb_negative
            else _list((f.coulomb_positive, f.coulomb_negative))
        )
        out.append(f"    friction: {{viscous: {_number(f.viscous)}, coulomb: {coulomb}}}")
    lim = link.limits
    if lim is not None:
        parts = []
        if lim.lower is not None and lim.upper is not None:
            parts.append(f"q: {_list((lim.lower, lim.upper))}")
        if lim.velocity is not None:
            parts.append(f"qd: {_number(lim.velocity)}")
        if lim.acceleration is not None:
            parts.append(f"qdd: {_number(lim.acceleration)}")
        if parts:
            out.append("    limits: {" + ", ".join(parts) + "}")


def _rpy(rotation) -> list[str]:
    return [_angle(a) for a in matrix_rpy(rotation)]


def write_robot_yaml(robot: Robot, header: str = "") -> str:
    """The robot file of ``robot`` (see the module docstring)."""
    out: list[str] = []
    if header:
        out += [f"# {line}" if line else "#" for line in header.splitlines()]
    out.append(f"name: {robot.name}")
    out.append(f"convention: {robot.convention.value}")
    out.append(f"gravity: {_list(robot.gravity)}")
    if robot.parameters:
        out.append("parameters:")
        out += [f"  {p.name}: {_number(p.default)}" for p in robot.parameters]
    frames_form = robot.convention is Convention.FRAMES
    base = "base"
    names = {robot.link_name(i) for i in range(len(robot.links))} | {f.name for f in robot.frames}
    if frames_form and "base" in names:  # the default name of the base is taken: name it
        base = robot.base_name
        out.append(f"base: {_name(base)}")
    if robot.frames:
        out.append("frames:")
        for frame in robot.frames:
            out.append(f"  {_name(frame.name)}: {_frame(robot, frame, base)}")
    out.append("links:")
    parents = robot.parents
    for i, link in enumerate(robot.links):
        if frames_form:
            assert link.frame is not None
            out.append(f"  - name: {_name(robot.link_name(i))}")
            out.append(f"    joint_name: {_name(robot.joint_name(i))}")
            parent = base if parents[i] < 0 else robot.link_name(parents[i])
            out.append(f"    parent: {_name(parent)}")
            out.append(f"    joint: {link.joint.value}")
            rpy = ", ".join(_angle(a) for a in link.frame.rpy)
            out.append(f"    origin: {{xyz: {_list(link.frame.translation)}, rpy: [{rpy}]}}")
            out.append(f"    axis: {_list(link.frame.axis)}")
            if link.mimic is not None:
                master = _name(robot.joint_name(link.mimic.master))
                out.append(
                    f"    mimic: {{joint: {master}, multiplier: {_number(link.mimic.multiplier)}, "
                    f"offset: {_number(link.mimic.offset)}}}"
                )
        else:
            out.append(f"  - joint: {link.joint.value}")
            if link.name:
                out.append(f"    name: {_name(link.name)}")
            if link.joint_name:
                out.append(f"    joint_name: {_name(link.joint_name)}")
            out.append(f"    a: {_number(link.a)}")
            out.append(f"    alpha: {_number(link.alpha)}")
            out.append(f"    d: {_number(link.d)}")
            out.append(f"    theta: {_number(link.theta)}")
        _common(robot, i, link, out)
    return "\n".join(out) + "\n"


def _frame(robot: Robot, frame: Frame, base: str) -> str:
    parent = base if frame.link < 0 else robot.link_name(frame.link)
    return (
        f"{{parent: {_name(parent)}, xyz: {_list(frame.translation)}, "
        f"rpy: [{', '.join(_rpy(frame.rotation))}]}}"
    )
