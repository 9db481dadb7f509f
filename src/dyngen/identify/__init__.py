"""Identification: estimate a robot's dynamic parameters from a log of joint motion and torque.

The dynamics are linear in the base parameters β (:mod:`dyngen.derive.base`):

    τ(t_s) = Y_b(q_s, q̇_s, q̈_s) β      for every sample s.

Stacking the S samples of the N joints gives the overdetermined system W β = y
(W = [Y_b(s=1); …; Y_b(s=S)], (S·N) × r; y the stacked torques) solved by least squares.
The estimate is then completed to standard parameters π* (the masses, centres of mass,
inertias, rotor inertias and friction of the robot file) with E π* = β̂, as close to the
nominal π as possible, and written back as a robot file.

The steps are pure functions on plain data, so that tests and scripts can call them alone:

=====================================  =================================================
:func:`read_log`                       CSV → :class:`Log` (validated, located errors)
:func:`derivatives`                    Log → (q, q̇, q̈, τ): measured, or filtered and
                                       differentiated from a time column
:func:`estimate`                       (ordinary or weighted) least squares → :class:`Estimate`
:func:`consistent_parameters`          β̂ → π*
:func:`identified_robot_yaml`          π* → the identified robot file's text
:func:`physical_warnings`              what about π* no physical body has
:func:`format_report`                  the report printed by ``dyngen identify``
:func:`identify`                       all of it, as the command runs it
=====================================  =================================================

The package follows those steps, one module each: :mod:`.log` (reading the log),
:mod:`.filtering` (velocities and accelerations), :mod:`.estimation` (least squares),
:mod:`.consistency` (standard parameters from the estimate), :mod:`.writing` (the identified
robot file and its warnings), :mod:`.report` and :mod:`.command`.
"""

from .command import Identification, identify, write_identified
from .consistency import (
    LinkValues,
    clamp_joint_parameters,
    consistent_parameters,
    link_values,
    parameter_scales,
)
from .estimation import (
    CHUNK,
    POOR,
    RANK_TOLERANCE,
    Estimate,
    NotExcitedError,
    base_regressor_stack,
    estimate,
)
from .filtering import (
    DEFAULT_CUTOFF,
    FILTER_ORDER,
    MIN_SAMPLES_PER_PARAMETER,
    LowPass,
    derivatives,
    edge_samples,
)
from .log import MAX_ERRORS, MAX_JITTER, Log, parse_log, read_log
from .physical import Consistency, ConsistencyError, ConsistentFit, consistent_fit
from .report import format_report
from .validation import Validation, predict, validate
from .writing import ROUND_OFF, identified_robot_yaml, physical_warnings

__all__ = [
    "CHUNK",
    "DEFAULT_CUTOFF",
    "FILTER_ORDER",
    "MAX_ERRORS",
    "MAX_JITTER",
    "MIN_SAMPLES_PER_PARAMETER",
    "POOR",
    "RANK_TOLERANCE",
    "ROUND_OFF",
    "Consistency",
    "ConsistencyError",
    "ConsistentFit",
    "Estimate",
    "Identification",
    "LinkValues",
    "Log",
    "LowPass",
    "NotExcitedError",
    "Validation",
    "base_regressor_stack",
    "clamp_joint_parameters",
    "consistent_fit",
    "consistent_parameters",
    "derivatives",
    "edge_samples",
    "estimate",
    "format_report",
    "identified_robot_yaml",
    "identify",
    "link_values",
    "parameter_scales",
    "parse_log",
    "physical_warnings",
    "predict",
    "read_log",
    "validate",
    "write_identified",
]
