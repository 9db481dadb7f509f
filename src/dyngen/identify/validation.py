"""Validation a user can look at: the fit over time as a figure, and a second log.

The torque a model predicts at the log's samples is Y_b(q, q̇, q̈) β, with β = E π for the
standard parameters π of a robot file (E the base-parameter combination): β_nominal for
the nominal file, E π* for the identified one (the file written). For a log with a time
column, q̇ and q̈ come from the same filtering and differentiation as in identification and
the regressor is filtered alike, so predicted and measured torques are compared after the
same low-pass H.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import Diagnostic, InputError
from ..model import JointType, Robot
from ..pipeline import IdentificationModel
from .estimation import base_regressor_stack
from .filtering import DEFAULT_CUTOFF, LowPass, derivatives, edge_samples
from .log import read_log


def predict(regressor: np.ndarray, beta: np.ndarray) -> np.ndarray:
    """Y_b β at every sample, (S, N), from the regressor as (N, r, S)."""
    return np.einsum("nrs,r->sn", regressor, beta)


@dataclass(frozen=True)
class Validation:
    """Per joint, the torque RMS error of the identified and of the nominal model on a log."""

    source: str
    samples: int
    identified_rms: np.ndarray
    nominal_rms: np.ndarray
    torque_rms: np.ndarray  # RMS of the (filtered) measured torque itself, for scale
    filtered: bool


def validate(
    model: IdentificationModel,
    path: str | Path,
    beta: np.ndarray,
    cutoff: float | None = None,
    display_name: str | None = None,
) -> Validation:
    """The RMS of τ − Y_b β (identified) and τ − Y_b β_nominal on the log at ``path``."""
    from threadpoolctl import threadpool_limits

    log = read_log(path, model.robot, display_name)
    frequency = DEFAULT_CUTOFF if cutoff is None else cutoff
    q, qd, qdd, tau = derivatives(log, frequency, 0)
    if q.shape[0] == 0:
        raise InputError(
            [Diagnostic(log.source, log.header_line, 1, "", "no samples left to validate on")]
        )
    with threadpool_limits(limits=1):
        regressor = base_regressor_stack(model, q, qd, qdd)
        if log.has_time:
            low_pass = LowPass(log.rate or 0.0, frequency)
            for j in range(regressor.shape[0]):
                regressor[j] = low_pass(regressor[j], axis=-1)
        identified = tau - predict(regressor, np.asarray(beta, dtype=float))
        nominal = tau - predict(regressor, np.asarray(model.base.values, dtype=float))
    return Validation(
        source=log.source,
        samples=q.shape[0],
        identified_rms=np.sqrt(np.mean(identified**2, axis=0)),
        nominal_rms=np.sqrt(np.mean(nominal**2, axis=0)),
        torque_rms=np.sqrt(np.mean(tau**2, axis=0)),
        filtered=log.has_time,
    )


def format_validation(robot: Robot, result: Validation) -> str:
    """The report's validation section: per joint identified and nominal RMS error."""
    what = "filtered torques" if result.filtered else "torques"
    lines = [
        f"  validation on {result.source} ({result.samples} samples, {what}): torque RMS error "
        "per joint, identified model (nominal model; RMS of the torque)"
    ]
    for j in range(robot.dof):
        unit = "N m" if robot.joints[j] is JointType.REVOLUTE else "N"
        lines.append(
            f"  joint {j + 1}: {result.identified_rms[j]:.4g} {unit} "
            f"(nominal {result.nominal_rms[j]:.4g} {unit}; torque {result.torque_rms[j]:.4g} {unit})"
        )
    return "\n".join(lines) + "\n"


def sample_times(
    log_t: np.ndarray | None, rate: float | None, cutoff: float, count: int
) -> np.ndarray:
    """The time of each sample used (the filtered log's ends dropped), or its index."""
    if log_t is None:
        return np.arange(count, dtype=float)
    trim = edge_samples(rate or 1.0, cutoff)
    return np.asarray(log_t[trim : trim + count], dtype=float)


def plot_fit(
    robot: Robot,
    times: np.ndarray,
    measured: np.ndarray,
    identified: np.ndarray,
    nominal: np.ndarray,
    seconds: bool,
) -> bytes:
    """PNG: per joint the measured torque with the identified and nominal predictions (left),
    and the two residuals (right)."""
    try:
        import matplotlib
    except ImportError as exc:
        raise InputError(
            [
                Diagnostic(
                    "--plot",
                    1,
                    1,
                    "",
                    "--plot needs matplotlib: pip install 'dyngen[show]' (or matplotlib)",
                )
            ]
        ) from exc
    matplotlib.use("Agg")
    import io

    import matplotlib.pyplot as plt

    n = robot.dof
    figure, axes = plt.subplots(n, 2, figsize=(12, 1.9 * n + 0.8), sharex=True, squeeze=False)
    for j in range(n):
        unit = "N m" if robot.joints[j] is JointType.REVOLUTE else "N"
        left, right = axes[j]
        left.plot(times, measured[:, j], color="black", lw=0.8, label="measured")
        left.plot(times, identified[:, j], color="tab:blue", lw=0.8, label="identified")
        left.plot(times, nominal[:, j], color="tab:orange", lw=0.8, ls="--", label="nominal")
        left.set_ylabel(f"tau{j + 1} [{unit}]")
        right.plot(times, measured[:, j] - identified[:, j], color="tab:blue", lw=0.6)
        right.plot(times, measured[:, j] - nominal[:, j], color="tab:orange", lw=0.6, ls="--")
        right.set_ylabel(f"residual {j + 1} [{unit}]")
    axes[0][0].legend(loc="upper right", fontsize="small")
    axes[0][0].set_title("torque: measured, identified and nominal model")
    axes[0][1].set_title("residual: measured - model")
    label = "t [s]" if seconds else "sample"
    axes[-1][0].set_xlabel(label)
    axes[-1][1].set_xlabel(label)
    figure.tight_layout()
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=90, metadata={"Software": None})
    plt.close(figure)
    return buffer.getvalue()
