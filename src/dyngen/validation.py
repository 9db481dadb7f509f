"""Physical validation of a robot, the same for every front end (robot YAML, URDF).

Two kinds of check, both written once here:

- **Of each body as written**, :func:`mass_problem` and :func:`inertia_problems`: a mass
  m ≥ 0, and an inertia tensor about the centre of mass that a body can have: positive
  semi-definite (an error) and with principal moments meeting the triangle inequality
  λ₃ ≤ λ₁ + λ₂ (a warning: several published parameter sets violate it). The front ends
  call these where they read a body (a YAML link's ``inertia:``, a URDF ``<inertial>``),
  because that is where the tensor is as written and located, and because a bad body must
  be reported in the same run as the structural errors that keep a model from being built.
  Merging bodies across fixed joints keeps them physical (a sum of bodies' second moments
  is a body's), so the merged links need no second check.
- **Of the loaded model**, :func:`validate`, on the :class:`~dyngen.model.Robot` plus a
  map from its key paths (``links[2].com``, ``links[1].origin.xyz[2]``, ``links[0]``) to
  file locations, which each front end builds in its own terms (a YAML key path, a URDF
  element): a degree of freedom that moves no mass (its row of B is zero, so B is
  singular), and the unit-plausibility checks of :mod:`dyngen.sanity` (angles beyond a
  full turn, lengths in millimetres, centres of mass beyond the robot). These are warnings
  (errors under ``--strict``), made once the model has loaded without errors.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from .assemble import JointRecord
from .errors import Diagnostic
from .linalg import inertia_defects, principal_moments
from .model import Link, Robot, Scalar, default_value
from .quantity import snap_angle
from .sanity import Location, angle_problem, length_problem, locate, unit_warnings

__all__ = [
    "Location",
    "inertia_problems",
    "mass_problem",
    "massless_warnings",
    "validate",
    "written_joint_warnings",
]

Locations = Mapping[str, tuple[int, int] | Location]


def mass_problem(mass: Scalar) -> str | None:
    """The message for a negative mass (at the parameter's default), or None."""
    value = default_value(mass)
    return f"mass is {value:g} kg; it must be >= 0" if value < 0 else None


def inertia_problems(m: Sequence[Sequence[Scalar]]) -> tuple[str | None, str | None]:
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


def validate(
    robot: Robot,
    locations: Locations,
    joints: Sequence[JointRecord] = (),
    name_joints: bool = False,
) -> list[Diagnostic]:
    """Warnings about a loaded model (module docstring): degrees of freedom without
    dynamics, then likely unit mistakes. ``locations`` maps key paths to (line, column) or
    to a :class:`Location` that also gives the key and element to show; a path without a
    location falls back to its vector's, then to the link's (``links[i]``, then
    :attr:`Link.location`).

    ``joints`` are a tree's joints as written (:mod:`dyngen.assemble`'s records): where
    the model no longer has a joint's placement as written (a fixed or held joint merged
    away, or a joint whose origin was composed with one), the angles and lengths are
    checked on the record instead (:func:`written_joint_warnings`; ``name_joints``
    puts "joint 'NAME': " before those messages).
    """
    composed = composed_links(robot, joints)
    covered = {robot.links[i].joint_name for i in range(len(robot.links)) if i not in composed}
    return (
        massless_warnings(robot, locations)
        + unit_warnings(robot, locations, composed)
        + written_joint_warnings(robot, [j for j in joints if j.name not in covered], name_joints)
    )


def composed_links(robot: Robot, joints: Sequence[JointRecord]) -> set[int]:
    """The links whose joint frame differs from their joint's record: origins composed
    across fixed or held joints (rpy then recomputed from the rotation, within ±π)."""
    by_name = {j.name: j for j in joints}
    out = set()
    for i, link in enumerate(robot.links):
        record = by_name.get(link.joint_name)
        if link.frame is None or record is None:
            continue
        xyz = tuple(float(x) + 0.0 for x in record.xyz)
        rpy = tuple(snap_angle(a).value + 0.0 for a in record.rpy)
        if link.frame.translation != xyz or link.frame.rpy != rpy:
            out.add(i)
    return out


def written_joint_warnings(
    robot: Robot, joints: Sequence[JointRecord], name_joints: bool = False
) -> list[Diagnostic]:
    """:mod:`dyngen.sanity`'s angle and length checks on joints as written, located by
    their records' ``fields`` (``origin.xyz[k]``, else ``origin.xyz``, else the joint)."""
    found = []
    for joint in joints:
        subject = f"joint '{joint.name}': " if name_joints else ""
        problems = [("xyz", k, length_problem(x)) for k, x in enumerate(joint.xyz)]
        problems += [("rpy", k, angle_problem(a)) for k, a in enumerate(joint.rpy)]
        for key, k, message in problems:
            if message is None:
                continue
            line, column, path = joint.fields.get(
                f"origin.{key}[{k}]", joint.fields.get(f"origin.{key}", joint.where)
            )
            found.append(Diagnostic(robot.source, line, column, path, subject + message, "warning"))
    return found


def massless_warnings(robot: Robot, locations: Locations) -> list[Diagnostic]:
    """A degree of freedom whose links, and every link further out, carry no mass, inertia
    or rotor has no dynamics: its row and column of B(q) are zero, B is singular and
    q̈ = B⁻¹(τ − C q̇ − G) does not exist. A joint's links are its child link and those of
    the joints that mimic it. Reported once per massless subtree, at its innermost joint
    (in a chain: the first joint of the massless tail)."""
    n = len(robot.links)
    parents = robot.parents
    empty = [_massless(link) for link in robot.links]  # link i and its whole subtree massless
    for i in reversed(range(n)):
        if not empty[i] and parents[i] >= 0:
            empty[parents[i]] = False
    coordinates = robot.coordinates
    moved: dict[int, list[int]] = {}  # coordinate → the links it moves directly (with mimics)
    for i, (k, _, _) in enumerate(coordinates):
        moved.setdefault(k, []).append(i)
    dead = {k for k, links in moved.items() if all(empty[j] for j in links)}
    found = []
    for i in robot.coordinate_links:
        if coordinates[i][0] not in dead:
            continue
        if parents[i] >= 0 and coordinates[parents[i]][0] in dead:
            continue  # beyond a joint already reported: one warning per massless subtree
        joint = f"joint {i + 1}" if robot.convention.is_dh else f"joint '{robot.joint_name(i)}'"
        line, column, key, subject = locate(robot, locations, i, "")
        found.append(
            Diagnostic(
                robot.source,
                line,
                column,
                key or "",
                subject + "this link and every link beyond it have zero mass and inertia: "
                f"{joint} has no dynamics (its rows of B are zero)",
                "warning",
            )
        )
    return found


def _massless(link: Link) -> bool:
    no_rotor = link.motor is None or default_value(link.motor.inertia) == 0
    return (
        default_value(link.mass) == 0
        and no_rotor
        and not any(default_value(v) for row in link.inertia for v in row)
    )
