"""Standard parameters π* consistent with the estimated base parameters."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..derive.regressor import ParameterLayout
from ..model import Robot
from ..pipeline import IdentificationModel


def parameter_scales(model: IdentificationModel) -> np.ndarray:
    """Per standard parameter, the scale s_k its correction is measured in.

    s_k = max(|π_k|, floor) with π the nominal parameters: for a mass its own value; for
    the first moments m c and the inertia entries of a link a tenth of the largest of that
    kind in the same link; for rotor inertias, viscous and Coulomb coefficients a tenth of
    the largest of that kind in the robot; 1 (SI unit) where all of those are 0.
    """
    pi = np.abs(np.asarray(model.standard, dtype=float))
    layout = ParameterLayout.of(model.robot)
    index = np.arange(pi.size)
    scales = np.empty_like(pi)
    groups: list[np.ndarray] = []
    for i in range(layout.links):
        block = index[layout.link(i)]
        groups += [block[[layout.MASS]], block[layout.FIRST_MOMENT], block[layout.INERTIA]]
    joint = layout.every_joint
    groups += [
        index[joint(layout.ROTOR)],
        index[joint(layout.VISCOUS)],
        np.concatenate(
            [index[joint(layout.COULOMB_POSITIVE)], index[joint(layout.COULOMB_NEGATIVE)]]
        ),
    ]
    for group in groups:
        largest = float(np.max(pi[group]))
        floor = 0.1 * largest if largest > 0 else 1.0
        if group.size == 1:  # a mass: its own value, or 1 kg when 0
            floor = largest if largest > 0 else 1.0
        scales[group] = np.maximum(pi[group], floor)
    return scales


def consistent_parameters(
    model: IdentificationModel,
    beta: Sequence[float] | np.ndarray,
    scales: np.ndarray | None = None,
) -> np.ndarray:
    """Standard parameters π* with E π* = β̂, closest to the nominal π:

        π* = argmin ‖S⁻¹ (π* − π)‖  subject to  E π* = β̂
           = π + S (E S)⁺ (β̂ − E π),      S = diag(s_k) of :func:`parameter_scales`.

    The norm is relative to each parameter's size so that a base parameter combining a
    heavy link's and a light wrist link's inertias is corrected mostly on the heavy link
    (an unweighted norm would mix kg, kg m and kg m² and move a small value by as much
    as a large one, easily making it negative: on 16 random 4-DOF arms identified from
    noisy simulated logs, 20 links came out non-physical unweighted, 11 weighted).
    Directions the log cannot identify (the null space of E) keep their nominal values.
    E S has full row rank (E holds the identity on the independent columns), so
    E π* = β̂ holds to rounding.
    """
    from threadpoolctl import threadpool_limits

    e = np.asarray(model.base.combination, dtype=float)
    pi = np.asarray(model.standard, dtype=float)
    s = parameter_scales(model) if scales is None else np.asarray(scales, dtype=float)
    with threadpool_limits(limits=1):
        z = np.linalg.lstsq(e * s, np.asarray(beta, dtype=float) - e @ pi, rcond=None)[0]
    return pi + s * z


@dataclass(frozen=True)
class LinkValues:
    """The robot-file quantities of one link and its joint, from standard parameters."""

    mass: float
    com: tuple[float, float, float]
    inertia: np.ndarray  # about the COM, 3 × 3
    rotor: float  # I_a = k_r² I_m
    viscous: float
    coulomb: tuple[float, float]


def clamp_joint_parameters(model, pi_star) -> tuple[np.ndarray, list[tuple[int, float]]]:
    """π* with negative joint parameters (I_a, F_v, F_c⁺, F_c⁻) set to 0, and what was changed.

    These are physically non-negative and each is (nearly always) its own base parameter,
    so a negative value is noise around a small true value; keeping it would make the
    identified file one that dyngen refuses.
    """
    pi_star = np.array(pi_star, dtype=float)
    joints = ParameterLayout.of(model.robot).joint_parameters
    clamped = [
        (k, float(pi_star[k])) for k in range(joints.start, pi_star.size) if pi_star[k] < 0.0
    ]
    for k, _ in clamped:
        pi_star[k] = 0.0
    return pi_star, clamped


def link_values(pi_values: Sequence[float] | np.ndarray, robot: Robot) -> list[LinkValues]:
    """Invert π per link: m; c = (m c)/m (0 when m ≈ 0); I_C = I_O − m(‖c‖² 1 − c cᵀ); and
    its joint's I_a, F_v, F_c± (in π as :class:`ParameterLayout` places them; 0 for a mimic
    link, which has no joint parameters of its own)."""
    pi = np.asarray(pi_values, dtype=float)
    layout = ParameterLayout.of(robot)
    masses = pi[layout.every_link(layout.MASS)]
    scale = max(1.0, float(np.max(np.abs(masses)))) if layout.links else 1.0
    coordinate = {link: k for k, link in enumerate(robot.coordinate_links)}
    out = []
    for i in range(layout.links):
        m, hx, hy, hz, ixx, ixy, ixz, iyy, iyz, izz = pi[layout.link(i)]
        i_o = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        if abs(m) <= 1e-12 * scale:
            c = np.zeros(3)
            m = 0.0
        else:
            c = np.array([hx, hy, hz]) / m
        i_c = i_o - m * (c @ c * np.eye(3) - np.outer(c, c))
        if i in coordinate:
            rotor, fv, fp, fn = pi[layout.joint(coordinate[i])]
        else:
            rotor = fv = fp = fn = 0.0
        out.append(
            LinkValues(
                float(m),
                (float(c[0]), float(c[1]), float(c[2])),
                i_c,
                float(rotor),
                float(fv),
                (float(fp), float(fn)),
            )
        )
    return out
