"""Test support: random robot files (DH chains and trees in the frame form) for property tests.

The files are plain data (dicts that :func:`yaml.safe_dump` writes) that both the pipeline's
loader and the independent reference (:mod:`dyngen.reference`) read.  This module imports
nothing from dyngen, so that the reference can keep offering the old names
(``dyngen.reference.random_robot_yaml``) without sharing code with the pipeline.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any, ParamSpec

import numpy as np
import yaml

__all__ = ["random_robot_dict", "random_robot_yaml", "random_tree_dict"]

P = ParamSpec("P")

_CONVENTIONS = ("standard", "modified")
_JOINTS = ("revolute", "prismatic")
_BASE = "base"


_EXACT_ANGLES: tuple[str | int, ...] = ("pi/2", "-pi/2", 0)


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    """Uniformly distributed rotation matrix (QR of a Gaussian matrix)."""
    qmat, rmat = np.linalg.qr(rng.normal(size=(3, 3)))
    qmat = qmat * np.sign(np.diag(rmat))
    if np.linalg.det(qmat) < 0:
        qmat[:, 0] = -qmat[:, 0]
    return qmat


def _random_angle(rng: np.random.Generator) -> str | int | float:
    if rng.random() < 0.3:
        return _EXACT_ANGLES[int(rng.integers(len(_EXACT_ANGLES)))]
    return float(rng.uniform(-math.pi, math.pi))


def _joint_types(
    rng: np.random.Generator, dof: int, joint_types: str | Sequence[str] | None
) -> list[str]:
    """The ``dof`` joint types: drawn (prismatic with probability 0.3) for None, else as given."""
    if dof < 1:
        raise ValueError("dof must be >= 1")
    if joint_types is None:
        joints = ["prismatic" if rng.random() < 0.3 else "revolute" for _ in range(dof)]
    elif isinstance(joint_types, str):
        joints = [joint_types] * dof
    else:
        joints = list(joint_types)
    if len(joints) != dof or any(j not in _JOINTS for j in joints):
        raise ValueError(f"joint_types must be {dof} of {_JOINTS}, got {joint_types!r}")
    return joints


def random_robot_dict(
    rng: np.random.Generator,
    dof: int,
    convention: str = "standard",
    joint_types: str | Sequence[str] | None = None,
    *,
    motors: bool = False,
    friction: bool = False,
    parameters: bool = False,
    mimic: bool = False,
    fixed: int | None = None,
) -> dict[str, Any]:
    """Random robot description as the dict that :func:`random_robot_yaml` dumps.

    ``convention="frames"`` draws a random tree instead (:func:`random_tree_dict`, which
    takes ``mimic`` and ``fixed``); the DH outputs below do not depend on those two.

    ``a, d ~ U[-0.5, 0.5]``; ``alpha, theta`` uniform in [-pi, pi] or, with
    probability 0.3, one of ``"pi/2"``, ``"-pi/2"``, ``0``; mass ``~ U[0.5, 5]``;
    com ``~ U[-0.2, 0.2]^3``; inertia ``R diag(b+c, a+c, a+b) R^T`` with a random
    rotation R and ``a, b, c > 0`` (a physical body: SPD and strictly satisfying
    the triangle inequality); gravity absent (default) or a random vector.
    ``joint_types``: None (each joint prismatic with probability 0.3), one
    type for all joints, or a sequence of ``dof`` types.

    The optional flags draw further numbers from ``rng`` only *after* the
    rigid robot above, so the rigid part is the same as without them (and
    with all flags off the output is unchanged):

    * ``motors``: each link gets ``motor: {inertia ~ U[1e-5, 1e-3],
      gear_ratio ~ +-U[5, 100]}`` (i.e. U[-100, 100] without |k| < 5);
    * ``friction``: each link gets ``friction: {viscous ~ U[0, 2], coulomb}``
      with coulomb a single ``U[0, 1]`` or, with probability 1/2, a pair;
    * ``parameters``: a few numbers (one mass, one com element, one DH length,
      one DH angle, one gravity element if gravity is given, one motor or
      friction value if any) are replaced by names declared under
      ``parameters:`` with the original value as the default.
    """
    if convention == "frames":
        return random_tree_dict(
            rng,
            dof,
            joint_types,
            fixed=fixed,
            mimic=mimic,
            motors=motors,
            friction=friction,
            parameters=parameters,
        )
    if convention not in _CONVENTIONS:
        raise ValueError(f"convention must be one of {(*_CONVENTIONS, 'frames')}")
    if mimic or fixed:
        raise ValueError("mimic and fixed joints need convention='frames'")
    joints = _joint_types(rng, dof, joint_types)
    links = []
    for joint in joints:
        mass, inertia = _random_mass_inertia(rng)
        links.append(
            {
                "joint": joint,
                "a": float(rng.uniform(-0.5, 0.5)),
                "alpha": _random_angle(rng),
                "d": float(rng.uniform(-0.5, 0.5)),
                "theta": _random_angle(rng),
                "mass": mass,
                "com": [float(x) for x in rng.uniform(-0.2, 0.2, size=3)],
                "inertia": inertia,
            }
        )
    robot: dict[str, Any] = {"name": f"random_{convention}_{dof}dof"}
    if convention == "modified" or rng.random() < 0.5:
        robot["convention"] = convention  # 'standard' is sometimes left to the default
    if rng.random() < 0.5:
        direction = rng.normal(size=3)
        robot["gravity"] = [float(x) for x in 9.81 * direction / np.linalg.norm(direction)]
    robot["links"] = links
    if motors:
        for link in links:
            sign = 1.0 if rng.random() < 0.5 else -1.0
            link["motor"] = {
                "inertia": float(rng.uniform(1e-5, 1e-3)),
                "gear_ratio": sign * float(rng.uniform(5.0, 100.0)),
            }
    if friction:
        for link in links:
            if rng.random() < 0.5:
                coulomb: float | list[float] = float(rng.uniform(0.0, 1.0))
            else:
                coulomb = [float(x) for x in rng.uniform(0.0, 1.0, size=2)]
            link["friction"] = {"viscous": float(rng.uniform(0.0, 2.0)), "coulomb": coulomb}
    if parameters:
        robot = _parameterise(rng, robot)
    return robot


def _parameterise(rng: np.random.Generator, robot: dict[str, Any]) -> dict[str, Any]:
    """Replace a few numbers of ``robot`` by declared parameters (defaults = the numbers)."""
    links = robot["links"]
    declared: dict[str, Any] = {}

    def pick() -> tuple[int, dict[str, Any]]:
        i = int(rng.integers(len(links)))
        return i + 1, links[i]

    def use(name: str, container: dict[str, Any] | list[Any], key: Any) -> None:
        declared[name] = container[key]
        container[key] = name

    i, link = pick()
    use(f"m{i}", link, "mass")
    i, link = pick()
    k = int(rng.integers(3))
    use(f"r{i}{'xyz'[k]}", link["com"], k)
    i, link = pick()
    key = ("a", "d")[int(rng.integers(2))]
    use(f"{key}{i}", link, key)
    i, link = pick()
    key = ("alpha", "theta")[int(rng.integers(2))]
    use(f"{key}{i}", link, key)  # the default may be a pi expression such as "pi/2"
    if "gravity" in robot:
        k = int(rng.integers(3))
        use(f"g{'xyz'[k]}", robot["gravity"], k)
    i, link = pick()
    choices: list[tuple[str, Any, Any]] = []
    if "motor" in link:
        choices += [("Im", link["motor"], "inertia"), ("kr", link["motor"], "gear_ratio")]
    if "friction" in link:
        choices.append(("Fv", link["friction"], "viscous"))
        coulomb = link["friction"]["coulomb"]
        if isinstance(coulomb, list):
            choices += [("Fcp", coulomb, 0), ("Fcn", coulomb, 1)]
        else:
            choices.append(("Fc", link["friction"], "coulomb"))
    if choices:
        prefix, container, key = choices[int(rng.integers(len(choices)))]
        use(f"{prefix}{i}", container, key)
    # 'parameters:' goes before 'links:' so that the file reads top-down.
    out = {key: value for key, value in robot.items() if key != "links"}
    out["parameters"] = declared
    out["links"] = links
    return out


_EXACT_AXES = tuple(
    [float(s * (i == k)) for i in range(3)] for k in range(3) for s in (1.0, -1.0)
)  # +-x, +-y, +-z


def _random_mass_inertia(rng: np.random.Generator) -> tuple[float, dict[str, float]]:
    """mass ~ U[0.5, 5] and the robot file's inertia entries of R diag(b+c, a+c, a+b) R^T,
    R a random rotation and m <x^2>, m <y^2>, m <z^2> = (a, b, c) ~ m U[0.002, 0.05]^3: a
    physical body (SPD, strict triangle inequality)."""
    mass = float(rng.uniform(0.5, 5.0))
    spreads = mass * rng.uniform(0.002, 0.05, size=3)  # m <x^2>, m <y^2>, m <z^2>
    principal = spreads.sum() - spreads  # (b + c, a + c, a + b)
    rot = _random_rotation(rng)
    inertia = rot @ np.diag(principal) @ rot.T
    return mass, {
        "ixx": float(inertia[0, 0]),
        "iyy": float(inertia[1, 1]),
        "izz": float(inertia[2, 2]),
        "ixy": float(inertia[0, 1]),
        "ixz": float(inertia[0, 2]),
        "iyz": float(inertia[1, 2]),
    }


def _random_inertial(rng: np.random.Generator) -> dict[str, Any]:
    """mass and inertia as :func:`_random_mass_inertia`, then com ~ U[-0.2, 0.2]^3."""
    mass, inertia = _random_mass_inertia(rng)
    return {
        "mass": mass,
        "com": [float(x) for x in rng.uniform(-0.2, 0.2, size=3)],
        "inertia": inertia,
    }


def random_tree_dict(
    rng: np.random.Generator,
    dof: int,
    joint_types: str | Sequence[str] | None = None,
    *,
    fixed: int | None = None,
    mimic: bool = False,
    motors: bool = False,
    friction: bool = False,
    parameters: bool = False,
) -> dict[str, Any]:
    """Random tree in the frame form (``convention: frames``) with ``dof`` degrees of freedom.

    ``dof`` movable joints (each prismatic with probability 0.3 unless ``joint_types`` says),
    ``fixed`` fixed joints carrying mass (default: 1 or 2, drawn), and with ``mimic`` one
    more revolute joint ``q = m q_master + o`` (``|m| ~ U[0.5, 2]``, ``o ~ U[-0.5, 0.5]``,
    master a random degree of freedom), in a random order.  Entry k is ``link<k+1>`` (joint
    ``joint<k+1>``); its parent is the previous entry with probability 0.5, otherwise the
    base or any earlier entry.  Origins: xyz ~ U[-0.4, 0.4]^3, each rpy angle U[-pi, pi] or
    (probability 0.3) 0; axes: a uniform unit vector or (probability 0.3) one of +-x, +-y,
    +-z.  Inertial data as in :func:`random_robot_dict`; every entry carries mass.  Motors
    and friction go on the degrees of freedom only; ``parameters`` makes one mass, one com
    element and (if any) one motor or friction value runtime parameters.
    """
    joints = _joint_types(rng, dof, joint_types)
    n_fixed = int(rng.integers(1, 3)) if fixed is None else fixed
    kinds = [*joints, *["fixed"] * n_fixed, *(["mimic"] if mimic else [])]
    order = rng.permutation(len(kinds))
    if mimic and kinds[order[0]] == "mimic":  # a DOF first, so the master exists on a path
        order = np.roll(order, -1)
    kinds = [kinds[i] for i in order]
    links: list[dict[str, Any]] = []
    for k, kind in enumerate(kinds):
        if k == 0:
            parent = _BASE
        elif rng.random() < 0.5:
            parent = f"link{k}"
        else:
            choice = int(rng.integers(k + 1))
            parent = _BASE if choice == 0 else f"link{choice}"
        rpy = [
            0.0 if rng.random() < 0.3 else float(rng.uniform(-math.pi, math.pi)) for _ in range(3)
        ]
        if rng.random() < 0.3:
            axis = list(_EXACT_AXES[int(rng.integers(len(_EXACT_AXES)))])
        else:
            direction = rng.normal(size=3)
            axis = [float(x) for x in direction / np.linalg.norm(direction)]
        entry: dict[str, Any] = {
            "name": f"link{k + 1}",
            "parent": parent,
            "joint": "revolute" if kind == "mimic" else kind,
            "origin": {"xyz": [float(x) for x in rng.uniform(-0.4, 0.4, size=3)], "rpy": rpy},
        }
        if kind != "fixed":
            entry["axis"] = axis
        entry.update(_random_inertial(rng))
        links.append(entry)
    dof_entries = [k for k, kind in enumerate(kinds) if kind not in ("fixed", "mimic")]
    if mimic:
        k = kinds.index("mimic")
        sign = 1.0 if rng.random() < 0.5 else -1.0
        master = dof_entries[int(rng.integers(len(dof_entries)))]
        links[k]["mimic"] = {
            "joint": f"joint{master + 1}",
            "multiplier": sign * float(rng.uniform(0.5, 2.0)),
            "offset": float(rng.uniform(-0.5, 0.5)),
        }
    robot: dict[str, Any] = {"name": f"random_tree_{dof}dof", "convention": "frames"}
    if rng.random() < 0.5:
        direction = rng.normal(size=3)
        robot["gravity"] = [float(x) for x in 9.81 * direction / np.linalg.norm(direction)]
    if motors:
        for k in dof_entries:
            sign = 1.0 if rng.random() < 0.5 else -1.0
            links[k]["motor"] = {
                "inertia": float(rng.uniform(1e-5, 1e-3)),
                "gear_ratio": sign * float(rng.uniform(5.0, 100.0)),
            }
    if friction:
        for k in dof_entries:
            coulomb: float | list[float]
            if rng.random() < 0.5:
                coulomb = float(rng.uniform(0.0, 1.0))
            else:
                coulomb = [float(x) for x in rng.uniform(0.0, 1.0, size=2)]
            links[k]["friction"] = {"viscous": float(rng.uniform(0.0, 2.0)), "coulomb": coulomb}
    if parameters:
        declared: dict[str, Any] = {}
        k = int(rng.integers(len(links)))
        declared[f"m{k + 1}"], links[k]["mass"] = links[k]["mass"], f"m{k + 1}"
        k, axis_k = int(rng.integers(len(links))), int(rng.integers(3))
        name = f"r{k + 1}{'xyz'[axis_k]}"
        declared[name], links[k]["com"][axis_k] = links[k]["com"][axis_k], name
        if motors or friction:
            k = dof_entries[int(rng.integers(len(dof_entries)))]
            block, key, prefix = (
                ("motor", "inertia", "Im") if motors else ("friction", "viscous", "Fv")
            )
            declared[f"{prefix}{k + 1}"] = links[k][block][key]
            links[k][block][key] = f"{prefix}{k + 1}"
        robot["parameters"] = declared
    robot["links"] = links
    return robot


def _dumped(draw: Callable[P, dict[str, Any]], name: str, doc: str) -> Callable[P, str]:
    """``draw`` with its robot dict dumped as YAML: the same parameters, checked as its by
    mypy (ParamSpec); at run time the signature reads (*args, **kwargs)."""

    def dumped(*args: P.args, **kwargs: P.kwargs) -> str:
        return yaml.safe_dump(draw(*args, **kwargs), sort_keys=False, default_flow_style=None)

    dumped.__name__ = dumped.__qualname__ = name
    dumped.__doc__ = doc
    return dumped


random_robot_yaml = _dumped(
    random_robot_dict,
    "random_robot_yaml",
    "Valid random robot YAML (see :func:`random_robot_dict`); floats round-trip exactly.",
)
