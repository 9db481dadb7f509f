"""The identified robot file: π* → YAML text, and the warnings for what no physical body has."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..derive.regressor import ParameterLayout
from ..errors import Diagnostic
from ..linalg import inertia_defects
from ..model import Matrix3, Parameter, Robot, default_value
from ..pipeline import IdentificationModel
from ..quantity import MAX_MAGNITUDE, Quantity
from .consistency import LinkValues, link_values

ROUND_OFF = 1e-20  # |x| below this is written as 0 (no robot quantity is that small in SI)
RESIDUE = 1e-12  # relative size of the round-off residues left out (see written_values)


def _clean(x: float) -> float:
    """Round-off residues (|x| below ROUND_OFF) as 0, so the file does not carry them."""
    x = float(x)
    return 0.0 if abs(x) < ROUND_OFF else x


def _motor_threshold(model: IdentificationModel) -> float:
    """|I_a| or |F| at or below this is round-off: no motor or friction block is added for it."""
    pi = np.abs(np.asarray(model.standard, dtype=float))
    layout = ParameterLayout.of(model.robot)
    inertias = [
        pi[layout.link_index(i, k)] for i in range(layout.links) for k in layout.INERTIA_DIAGONAL
    ]
    inertias += list(pi[layout.every_joint(layout.ROTOR)])
    return 1e-9 * max(1.0, max(inertias, default=0.0))


def written_values(pi_star: Sequence[float] | np.ndarray, robot: Robot) -> list[LinkValues]:
    """The link values as written: :func:`link_values` without round-off residues.

    Inverting π (c = h/m, I_C = I_O − m(‖c‖² 1 − c cᵀ)) leaves residues of about 1e-16
    of the numbers it subtracts, e.g. 8.7e-15 kg m² on a link whose mass and inertia are
    0. A link's inertia entries all within :data:`RESIDUE` of the robot's largest inertia
    entry are 0; an entry within RESIDUE of the largest of its own link is 0 (an
    off-diagonal 1e-17 beside moments of 0.1); so is a COM coordinate within RESIDUE of
    the link's largest. The principal moments move by at most that much relative to the
    tensor, far inside the loader's 1e-9.
    """
    values = link_values(pi_star, robot)
    largest = max((float(np.max(np.abs(v.inertia))) for v in values), default=0.0)
    out = []
    for v in values:
        inertia = np.array(v.inertia)
        own = float(np.max(np.abs(inertia)))
        if own <= RESIDUE * largest:
            inertia[:] = 0.0
        inertia[np.abs(inertia) <= RESIDUE * own] = 0.0
        com = np.array(v.com)
        com[np.abs(com) <= RESIDUE * float(np.max(np.abs(com)))] = 0.0
        out.append(
            LinkValues(
                v.mass,
                (float(com[0]), float(com[1]), float(com[2])),
                inertia,
                v.rotor,
                v.viscous,
                v.coulomb,
            )
        )
    return out


def _locations(text: str) -> dict[str, tuple[int, int]]:
    """(line, column) of each link's mass, inertia, motor inertia and friction in ``text``."""
    import yaml

    where: dict[str, tuple[int, int]] = {}
    root = yaml.compose(text, Loader=yaml.SafeLoader)
    top = {k.value: v for k, v in root.value} if isinstance(root, yaml.MappingNode) else {}
    links = top.get("links")
    for i, link in enumerate(links.value if isinstance(links, yaml.SequenceNode) else []):
        entries = {k.value: v for k, v in link.value}
        for key in ("mass", "inertia", "friction"):
            if key in entries:
                mark = entries[key].start_mark
                where[f"links[{i}].{key}"] = (mark.line + 1, mark.column + 1)
        if "motor" in entries:
            motor = {k.value: v for k, v in entries["motor"].value}
            mark = motor.get("inertia", entries["motor"]).start_mark
            where[f"links[{i}].motor.inertia"] = (mark.line + 1, mark.column + 1)
    return where


def identified_robot_yaml(
    robot: Robot,
    model: IdentificationModel,
    pi_star: Sequence[float] | np.ndarray,
    source_name: str,
    note: str = "",
    consistent: str | None = None,
) -> str:
    """The robot file with its inertial, motor and friction data replaced by π*.

    A fresh, deterministic YAML document: a header comment naming ``source_name`` (and
    ``note``, one comment line per line); name, convention, gravity and the DH rows of
    ``robot`` (angles that are exact multiples of π as e.g. ``pi/2``, runtime parameters
    as their values); per link ``mass`` m, ``com`` c = (m c)/m (0 for m ≈ 0), ``inertia``
    I_C = I_O − m(‖c‖² 1 − c cᵀ) about the COM, ``motor`` I_m = I_a / k_r² with the
    nominal gear ratio (a link without a motor gets one, gear ratio 1, only when I_a is
    not round-off) and ``friction`` {viscous: F_v, coulomb: [F_c⁺, F_c⁻]}. Numbers are
    written with ``repr`` so that they read back to the same floats, without round-off
    residues (:func:`written_values`). ``consistent``: the constraints π* was fitted under
    (the header then says so), None for π* completed from β̂ (E π* = β̂).
    """
    import dataclasses

    from ..model import Friction, Motor
    from ..robot_file import write_robot_yaml

    values = written_values(pi_star, robot)
    threshold = _motor_threshold(model)
    out: list[str] = []
    emit = out.append

    robot_name = Path(robot.source).name
    emit(f"identified by dyngen from {source_name} (nominal robot: {robot_name})")
    if consistent is None:
        emit("masses, centres of mass, inertias, rotor inertias and friction are the standard")
        emit("parameters closest to the nominal ones (each change relative to its size) that")
        emit(f"reproduce the {model.base.count} identified base parameters exactly (E pi = beta);")
        emit("what the log cannot identify keeps its nominal value.")
    else:
        emit("masses, centres of mass, inertias, rotor inertias and friction are the physically")
        emit(f"consistent standard parameters ({consistent}) that fit the log best, with a")
        emit("small pull towards the nominal ones for what the log cannot identify.")
    if note:
        out += note.splitlines()
    if robot.parameters:
        names = ", ".join(p.name for p in robot.parameters)
        emit(f"runtime parameters of the nominal file ({names}) are written as their values.")
    links = []
    for link, v in zip(robot.links, values, strict=True):
        i_c = v.inertia
        rows = [(_clean(i_c[r, 0]), _clean(i_c[r, 1]), _clean(i_c[r, 2])) for r in range(3)]
        inertia: Matrix3 = (rows[0], rows[1], rows[2])
        rotor_a = 0.0 if abs(v.rotor) <= threshold else v.rotor
        fv, fp, fn = (0.0 if abs(x) <= threshold else x for x in (v.viscous, *v.coulomb))
        motor = None
        if link.motor is not None:
            ratio = default_value(link.motor.gear_ratio)
            rotor = rotor_a / ratio**2 if ratio != 0 else default_value(link.motor.inertia)
            motor = Motor(_clean(rotor), ratio)
        elif rotor_a != 0.0:
            motor = Motor(_clean(rotor_a), 1.0)
        friction = None
        if link.friction is not None or any(x != 0.0 for x in (fv, fp, fn)):
            friction = Friction(_clean(fv), _clean(fp), _clean(fn))
        links.append(
            dataclasses.replace(
                link,
                a=default_value(link.a),
                d=default_value(link.d),
                alpha=_as_angle(link.alpha),
                theta=_as_angle(link.theta),
                mass=_clean(v.mass),
                com=(_clean(v.com[0]), _clean(v.com[1]), _clean(v.com[2])),
                inertia=inertia,
                motor=motor,
                friction=friction,
            )
        )
    identified = dataclasses.replace(
        robot,
        links=tuple(links),
        parameters=(),
        gravity=(
            default_value(robot.gravity[0]),
            default_value(robot.gravity[1]),
            default_value(robot.gravity[2]),
        ),
    )
    return write_robot_yaml(identified, "\n".join(out))


def _as_angle(x) -> Quantity:
    """A DH angle with runtime parameters replaced by their default values."""
    return Quantity(x.default) if isinstance(x, Parameter) else x


def physical_warnings(
    robot: Robot,
    model: IdentificationModel,
    pi_star: Sequence[float] | np.ndarray,
    output_name: str,
    text: str | None = None,
    std: Sequence[float] | np.ndarray | None = None,
) -> list[Diagnostic]:
    """Warnings, located in the identified file ``text``, for what no physical body or drive has.

    A negative mass, an inertia about the COM with a negative principal moment (not
    positive semi-definite), a negative rotor inertia or a negative friction coefficient;
    dyngen refuses such a file (its loader reports them as errors). With the base
    parameters' ``std``, a rotor inertia or friction coefficient that is a base parameter
    by itself is compared with its standard deviation.
    """
    if text is None:
        text = identified_robot_yaml(robot, model, pi_star, output_name)
    where = _locations(text)
    values = written_values(pi_star, robot)
    threshold = _motor_threshold(model)
    alone = _alone(model)
    layout = ParameterLayout.of(robot)
    coordinate = {link: k for k, link in enumerate(robot.coordinate_links)}
    out = []
    refuse = "; dyngen will refuse the file until it is fixed"

    def warn(key: str, message: str) -> None:
        line, column = where.get(key, (1, 1))
        out.append(Diagnostic(output_name, line, column, key, message + refuse, "warning"))

    def significance(k: int, value: float) -> str:
        if std is None or k not in alone:
            return ""
        j = alone[k]
        sigma = float(std[j])
        within = "within" if abs(value) <= 2 * sigma else "beyond"
        return f", b{j + 1} with std {sigma:.3g}: {within} 2 std of 0"

    for i, v in enumerate(values):
        path = f"links[{i}]"
        numbers = [v.mass, *v.com, *v.inertia.ravel(), v.rotor, v.viscous, *v.coulomb]
        largest = max(abs(x) for x in numbers)
        if largest > MAX_MAGNITUDE:
            warn(
                f"{path}.mass",
                f"identified values up to {largest:.3g} are beyond the {MAX_MAGNITUDE:g} dyngen "
                "reads: the log does not fit this robot",
            )
        if v.mass < 0:
            warn(f"{path}.mass", f"identified mass {v.mass:.6g} kg is negative")
        first = np.asarray(pi_star[layout.link(i)][layout.FIRST_MOMENT], dtype=float)
        if v.mass == 0.0 and np.max(np.abs(first)) > threshold:
            out.append(
                Diagnostic(
                    output_name,
                    *where.get(f"{path}.mass", (1, 1)),
                    f"{path}.mass",
                    f"identified first moments m c = {np.round(first, 6).tolist()} kg m with zero "
                    "mass cannot be written as a centre of mass: the file leaves them out",
                    "warning",
                )
            )
        negative_moment, _ = inertia_defects(v.inertia)  # the loader's own check
        if negative_moment is not None:
            warn(
                f"{path}.inertia",
                f"identified inertia about the COM has a negative principal moment "
                f"{negative_moment:.6g} kg m^2 (not positive semi-definite)",
            )
        if i not in coordinate:
            continue
        k = coordinate[i]
        if v.rotor < -threshold:
            warn(
                f"{path}.motor.inertia",
                f"identified rotor inertia k_r^2 I_m = {v.rotor:.6g} kg m^2 is negative"
                + significance(layout.joint_index(k, layout.ROTOR), v.rotor),
            )
        friction = (
            ("F_v", layout.VISCOUS, v.viscous),
            ("F_c+", layout.COULOMB_POSITIVE, v.coulomb[0]),
            ("F_c-", layout.COULOMB_NEGATIVE, v.coulomb[1]),
        )
        negative = [
            f"{label} {x:.6g}{significance(layout.joint_index(k, offset), x)}"
            for label, offset, x in friction
            if x < -threshold
        ]
        if negative:
            warn(f"{path}.friction", f"identified friction is negative ({'; '.join(negative)})")
    return out


def _alone(model: IdentificationModel) -> dict[int, int]:
    """Standard parameter k → base parameter j when β_j = π_k (k alone in its combination)."""
    out = {}
    for j, row in enumerate(model.base.combination):
        nonzero = [k for k, c in enumerate(row) if c != 0.0]
        if len(nonzero) == 1 and row[nonzero[0]] == 1.0:
            out[nonzero[0]] = j
    return out
