"""The text report printed by ``dyngen identify``."""

from __future__ import annotations

import math

from ..model import JointType, Robot
from ..pipeline import IdentificationModel
from .estimation import POOR, Estimate
from .physical import ConsistentFit


def _unit(robot: Robot, j: int) -> str:
    return "N m" if robot.links[j].joint is JointType.REVOLUTE else "N"


def format_report(
    model: IdentificationModel,
    result: Estimate,
    source: str = "",
    setup: str = "",
    fit: ConsistentFit | None = None,
) -> str:
    """The text report: per base parameter the estimate β̂_k, its standard deviation
    √cov_kk and relative std 100 √cov_kk / |β̂_k| (marked ``poor`` above 10 %), the nominal
    value and the definition; the condition numbers of W; per joint the RMS of
    τ − Y_b β̂ and of τ − Y_b β_nominal; with the consistent ``fit``, its constraints, the
    solver's effort and per joint its residual RMS next to the least-squares one.
    """
    robot = model.robot
    lines = [
        f"identified {robot.name} ({robot.dof} joints) from {source}"
        if source
        else f"identified {robot.name}"
    ]
    if setup:
        lines += [f"  {line}" for line in setup.splitlines()]
    kind = "weighted (rows of joint j scaled by 1/sigma_j)" if result.weighted else "ordinary"
    lines.append(
        f"  least squares: {kind}; {result.samples} samples, {result.equations} equations, "
        f"{result.beta.size} base parameters, {result.degrees_of_freedom:.0f} degrees of freedom"
    )
    rows = ", rows weighted" if result.weighted else ""
    lines.append(
        f"  condition number of W: {result.condition:.4g} "
        f"(columns scaled to unit norm: {result.scaled_condition:.4g}{rows})"
    )
    noise = ", ".join(f"{s:.4g} {_unit(robot, j)}" for j, s in enumerate(result.noise))
    filtered = result.correlation != 1.0
    how = "; white-noise equivalent before the filter" if filtered else ""
    lines.append(f"  noise sigma_j per joint (from the ordinary fit's residuals{how}): {noise}")
    if filtered:
        lines.append(
            f"  std include the filtered residuals' correlation over {result.correlation:.3g} samples"
        )
    lines.append("")
    lines.append(
        f"  {'':<5} {'estimate':>13} {'std':>10} {'rel.std':>9}  {'':4} {'nominal':>13}  definition"
    )
    definitions = model.base.describe(model.standard_names)
    poor = set(result.poorly_identified)
    for k, definition in enumerate(definitions):
        rel = result.relative_std[k]
        rel_text = f"{rel:7.3g} %" if math.isfinite(rel) else "    inf %"
        mark = "poor" if k in poor else ""
        lines.append(
            f"  b{k + 1:<4} {result.beta[k]:>13.6g} {result.std[k]:>10.3g} {rel_text:>9}  {mark:4} "
            f"{model.base.values[k]:>13.6g}  {definition}"
        )
    lines.append("")
    if poor:
        listed = ", ".join(f"b{k + 1}" for k in sorted(poor))
        lines.append(
            f"  poorly identified (relative std > {POOR:g} %): {listed}; a richer motion would pin them down"
        )
    else:
        lines.append(f"  every base parameter has a relative std <= {POOR:g} %")
    torques = " of the filtered torques" if filtered else ""
    if fit is None:
        lines.append(f"  residual RMS per joint{torques}, identified model (nominal model):")
        for j in range(robot.dof):
            unit = _unit(robot, j)
            lines.append(
                f"  joint {j + 1}: residual RMS {result.residual_rms[j]:.4g} {unit} "
                f"(nominal model {result.nominal_rms[j]:.4g} {unit})"
            )
        return "\n".join(lines) + "\n"
    lines.append(f"  physical consistency ({fit.mode.value}): {fit.mode.describe()}")
    lines.append(
        f"  consistent fit: Clarabel, {fit.status} in {fit.iterations} iterations, "
        f"{1000 * fit.seconds:.3g} ms; the file written holds it"
    )
    lines.append(
        f"  residual RMS per joint{torques}: consistent fit (least squares; nominal model):"
    )
    for j in range(robot.dof):
        unit = _unit(robot, j)
        cost = 100 * fit.cost[j]
        lines.append(
            f"  joint {j + 1}: residual RMS {fit.residual_rms[j]:.4g} {unit} "
            f"(least squares {result.residual_rms[j]:.4g} {unit}, {cost:+.2g} %; "
            f"nominal model {result.nominal_rms[j]:.4g} {unit})"
        )
    return "\n".join(lines) + "\n"
