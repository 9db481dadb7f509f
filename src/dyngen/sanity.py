"""Plausibility of a loaded robot's units: the mistakes that validate silently otherwise.

A robot file in SI units is what dyngen reads; the commonest slips are angles in degrees
(``alpha: 90``), lengths in millimetres (``d: 400``) and a centre of mass scaled by 1e3
instead of 1e-3 (the Robotics Toolbox's IRB 140 has one at 198 km). None of these is
invalid as a number, so they are warnings (errors under ``--strict``), each naming the
likely fix. The checks work on the :class:`~dyngen.model.Robot` alone plus a map from key
paths (``links[1].alpha``) to file locations, so every front end (YAML, URDF) can call
them. The thresholds, and why:

- **Angles beyond a full turn**, |θ| > 2π (+1e-9): a DH angle or a joint frame's roll,
  pitch or yaw is defined modulo 2π, so nobody writes 3π on purpose, while every common
  degree value (15°, 30°, 45°, 60°, 90°, …, 360°) lies beyond 2π rad. When the number is
  a whole number of degrees that is a multiple of 15°, the message gives the exact π form.
- **Lengths beyond 5 m** (DH a and d, a joint frame's offset): the largest industrial arms
  reach about 4 m (e.g. KUKA's KR 1000 titan, 3.2 m), so a single link offset above 5 m
  is almost surely millimetres; the message gives the value in metres.
- **Centres of mass beyond the robot's size**: a link's centre of mass lies within the
  link, and no point of the robot is farther from its joint than the chain's total length
  L = Σ (|a_i| + |d_i|) over DH rows, Σ (|x_i| + |y_i| + |z_i|) over joint-frame offsets
  (an upper bound of every link's length). A centre of mass with ‖c‖ > max(2 L, 1 m) is
  outside any plausible link (the factor 2 and the 1 m floor leave room for tools and
  counterweights, and for tiny robots whose L is a few centimetres).

Runtime parameters are checked at their default values.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection, Mapping
from fractions import Fraction
from typing import NamedTuple

from .errors import Diagnostic
from .model import Parameter, Robot, default_value

FULL_TURN = 2 * math.pi
ANGLE_TOLERANCE = 1e-9  # 2π written as a float rounded at the 10th digit is still a full turn
MAX_LENGTH = 5.0  # m: above any industrial arm's single link offset (largest reach ~4 m)
COM_SIZE_FACTOR = 2.0  # ‖c‖ > max(2 L, 1 m) is outside any plausible link
COM_FLOOR = 1.0  # m
DEGREE_STEP = 15  # multiples of 15° are the degree values tables use
_ANGLE_KEYS = frozenset(["alpha", "theta", *(f"origin.rpy[{k}]" for k in range(3))])


class Location(NamedTuple):
    """Where a value of the model is written: line and column, the key to show (None: the
    model's key path, as in a robot YAML file; a URDF shows its element, ``joint/origin/xyz``)
    and a subject to put before the message (``"joint 'j2': "``, where the key alone does not
    say which element)."""

    line: int
    column: int
    key: str | None = None
    subject: str = ""


Where = Callable[[str], "tuple[int, int] | Location"]
Locations = Mapping[str, "tuple[int, int] | Location"]


def locate(robot: Robot, locations: Locations | Where, i: int, key: str) -> Location:
    """The location of link ``i``'s ``key`` (``alpha``, ``origin.xyz[2]``, ``""`` for the link).

    ``locations`` maps a key path (``links[0].alpha``, ``links[2].com``,
    ``links[1].origin.xyz[2]``) to its (line, column) in the file or to a :class:`Location`,
    or is a function doing so; a path without a location falls back to its vector's
    (``links[1].origin.xyz``), then to the link's (``links[1]``), then to
    :attr:`~dyngen.model.Link.location`. The key shown is the location's own, else the
    model's key path.
    """
    where = locations if callable(locations) else _lookup(locations)
    path = f"links[{i}].{key}" if key else f"links[{i}]"
    candidates = [path, path.rsplit("[", 1)[0]] if path.endswith("]") else [path]
    if key:
        candidates.append(f"links[{i}]")
    for candidate in candidates:
        try:
            found = Location(*where(candidate))
        except KeyError:
            continue
        return found if found.key is not None else found._replace(key=path)
    line, column = robot.links[i].location
    return Location(line, column, path)


def unit_warnings(
    robot: Robot, locations: Locations | Where, written_geometry: Collection[int] = ()
) -> list[Diagnostic]:
    """Warnings for likely unit mistakes in ``robot`` (see the module docstring), located
    by :func:`locate`. The links in ``written_geometry`` have joint placements composed
    from several joints of the file (fixed joints merged away): their angles and lengths
    are left to the caller, who checks the joints as written
    (:func:`dyngen.validation.written_joint_warnings`)."""
    found: list[Diagnostic] = []

    def warn(i: int, key: str, message: str) -> None:
        line, column, shown, subject = locate(robot, locations, i, key)
        found.append(
            Diagnostic(robot.source, line, column, shown or "", subject + message, "warning")
        )

    size = robot_size(robot)
    for i, link in enumerate(robot.links):
        geometry = [] if i in written_geometry else [*_angles(link), *_lengths(link)]
        for key, value in geometry:
            message = angle_problem(value) if key in _ANGLE_KEYS else length_problem(value)
            if message:
                warn(i, key, message)
        com = [_number(c) for c in link.com]
        if all(c is not None for c in com):
            norm = math.sqrt(sum(float(c) ** 2 for c in com if c is not None))
            limit = max(COM_SIZE_FACTOR * size, COM_FLOOR)
            if norm > limit:
                warn(
                    i,
                    "com",
                    f"the centre of mass is {norm:g} m from the link frame's origin, beyond "
                    f"max(2 x the robot's size {size:.3g} m, 1 m) = {limit:.3g} m, so outside any "
                    "plausible link; check its unit (millimetres? a factor 1e3 for 1e-3?)",
                )
    return found


def robot_size(robot: Robot) -> float:
    """L = Σ (|a_i| + |d_i|) over DH rows, Σ (|x_i| + |y_i| + |z_i|) over joint-frame
    offsets: no point of the robot's skeleton is farther from the base (in m; parameters at
    their defaults)."""
    total = 0.0
    for link in robot.links:
        for _, value in _lengths(link):
            x = _number(value)
            total += abs(x) if x is not None else 0.0
    return total


def _lookup(locations: Locations) -> Where:
    def where(path: str) -> tuple[int, int] | Location:
        return locations[path]

    return where


def _number(value) -> float | None:
    try:
        x = default_value(value)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def _angles(link):
    if link.frame is None:
        return [("alpha", link.alpha), ("theta", link.theta)]
    return [(f"origin.rpy[{k}]", v) for k, v in enumerate(link.frame.rpy)]


def _lengths(link):
    if link.frame is None:
        return [("a", link.a), ("d", link.d)]
    return [(f"origin.xyz[{k}]", v) for k, v in enumerate(link.frame.translation)]


def length_problem(value) -> str | None:
    """The message for a length beyond :data:`MAX_LENGTH` (likely millimetres), or None."""
    x = _number(value)
    if x is None or abs(x) <= MAX_LENGTH:
        return None
    return (
        f"{x:g} m is longer than any robot link ({MAX_LENGTH:g} m; the largest "
        f"industrial arms reach about 4 m); if it is in millimetres, write {x / 1000:g}"
    )


def angle_problem(value) -> str | None:
    """The message for an angle beyond a full turn (likely degrees), or None."""
    x = _number(value)
    if x is None or abs(x) <= FULL_TURN + ANGLE_TOLERANCE:
        return None
    text = f"{x:g} rad is more than a full turn (2*pi rad)"
    if isinstance(value, Parameter):
        text = f"the default {text}"
    if x == round(x) and round(x) % DEGREE_STEP == 0:
        return f"{text}; angles are in radians: for {round(x)} degrees write {_pi_text(round(x))}"
    return f"{text}; angles are in radians: if it is in degrees, write {x * math.pi / 180:.6g}"


def _pi_text(degrees: int) -> str:
    """k*pi/n for a whole number of degrees (180 → pi, -90 → -pi/2, 135 → 3*pi/4)."""
    f = Fraction(degrees, 180)
    sign = "-" if f < 0 else ""
    num, den = abs(f.numerator), f.denominator
    head = "pi" if num == 1 else f"{num}*pi"
    return f"{sign}{head}" if den == 1 else f"{sign}{head}/{den}"
