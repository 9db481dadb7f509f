"""``dyngen identify`` as one function: read, estimate, complete, render."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import Diagnostic, InputError
from ..model import Robot
from ..pipeline import IdentificationModel
from .consistency import clamp_joint_parameters, consistent_parameters
from .estimation import Estimate, NotExcitedError, estimate
from .filtering import DEFAULT_CUTOFF, FILTER_ORDER, LowPass, derivatives, edge_samples
from .log import read_log
from .physical import Consistency, ConsistencyError, ConsistentFit, consistent_fit
from .report import format_report
from .validation import (
    Validation,
    format_validation,
    plot_fit,
    predict,
    sample_times,
    validate,
)
from .writing import identified_robot_yaml, physical_warnings

CONSISTENCY_COST = 0.05  # warn when consistency raises a joint's residual RMS by more than 5 %


@dataclass(frozen=True)
class Identification:
    """What ``dyngen identify`` produced: the report, the identified file, its warnings."""

    model: IdentificationModel
    estimate: Estimate
    pi_star: np.ndarray
    yaml: str
    report: str
    warnings: list[Diagnostic]
    fit: ConsistentFit | None = None
    validation: Validation | None = None
    plot: bytes | None = None  # the --plot figure, PNG


def identify(
    robot: Robot,
    log_path: str | Path,
    output_name: str = "<identified>",
    cutoff: float | None = None,
    weighted: bool = False,
    show_progress: bool = False,
    log_name: str | None = None,
    consistency: Consistency = Consistency.FULL,
    validate_path: str | Path | None = None,
    plot: bool = False,
) -> Identification:
    """Read the log, estimate, complete and render; raises :class:`InputError` (nothing written).

    ``show_progress``: a progress bar on stderr while the regressor is evaluated.
    """
    from ..pipeline import identification_problem

    log_display = log_name or str(log_path)
    if Path(output_name).resolve() == Path(log_path).resolve():
        raise InputError(
            [
                Diagnostic(
                    log_display, 1, 1, "", "the output would overwrite the log; choose another -o"
                )
            ]
        )
    log = read_log(log_path, robot, log_display)
    warnings: list[Diagnostic] = list(log.notes)
    try:
        model = identification_problem(robot)
    except ValueError as exc:
        raise InputError([Diagnostic(robot.source, 1, 1, "parameters", str(exc))]) from exc
    low_pass = None
    if log.has_time:
        frequency = DEFAULT_CUTOFF if cutoff is None else cutoff
        q, qd, qdd, tau = derivatives(log, frequency, model.base.count)
        rate = log.rate or 0.0
        low_pass = LowPass(rate, frequency)
        setup = (
            f"log: {log.samples} samples at {rate:.6g} Hz; q and tau low-pass filtered at "
            f"{frequency:g} Hz (Butterworth order {FILTER_ORDER}, zero phase), qd and qdd by\n"
            f"central differences, the regressor filtered alike; {edge_samples(rate, frequency)} "
            "samples dropped at each end (distorted by the filter)"
        )
        how = f"q, tau and the regressor low-pass filtered at {frequency:g} Hz"
    else:
        if cutoff is not None:
            warnings.append(
                Diagnostic(
                    log.source,
                    log.header_line,
                    1,
                    "",
                    "--cutoff is not used: the log gives qd and qdd, which are taken as they are",
                    "warning",
                )
            )
        q, qd, qdd, tau = derivatives(log, DEFAULT_CUTOFF, model.base.count)
        setup = f"log: {log.samples} samples with measured qd and qdd"
        how = "measured qd and qdd"
    try:
        with _progress(show_progress, q.shape[0]) as progress:
            result = estimate(model, q, qd, qdd, tau, weighted, progress, low_pass)
    except NotExcitedError as exc:
        raise InputError([Diagnostic(log.source, log.header_line, 1, "", str(exc))]) from exc
    mode = "weighted" if weighted else "ordinary"
    fit = None
    clamped: list[tuple[int, float]] = []
    if consistency is Consistency.NONE:
        pi_star = consistent_parameters(model, result.beta)
        pi_star, clamped = clamp_joint_parameters(model, pi_star)
        note = f"{mode} least squares over {result.samples} samples; {how}."
        constraints = None
    else:
        try:
            fit = consistent_fit(model, result, consistency)
        except ConsistencyError as exc:
            raise InputError(
                [
                    Diagnostic(
                        log.source,
                        log.header_line,
                        1,
                        "",
                        f"{exc}: the log may not fit this robot; --consistency none writes the "
                        "plain least-squares estimate",
                    )
                ]
            ) from exc
        pi_star = fit.pi
        note = f"{mode} residual over {result.samples} samples; {how}."
        constraints = consistency.describe()
        costly = fit.costly_joints(CONSISTENCY_COST)
        if costly:
            listed = ", ".join(f"joint {j + 1} +{100 * fit.cost[j]:.3g} %" for j in costly)
            warnings.append(
                Diagnostic(
                    log.source,
                    log.header_line,
                    1,
                    "",
                    f"physical consistency costs more than {100 * CONSISTENCY_COST:g} % of the "
                    f"least-squares residual RMS ({listed}): a sign of a log that excites too "
                    "little, or of a robot file that does not fit the robot",
                    "warning",
                )
            )
    text = identified_robot_yaml(robot, model, pi_star, Path(log_display).name, note, constraints)
    warnings += physical_warnings(robot, model, pi_star, output_name, text, result.std)
    if clamped:
        names = ", ".join(f"{model.standard_names[k]} = {v:.3g}" for k, v in clamped)
        warnings.append(
            Diagnostic(
                output_name,
                1,
                1,
                "",
                f"negative estimates written as 0 (friction and rotor inertia "
                f"cannot be negative; the motion barely excites them): {names}",
                "warning",
            )
        )
    if fit is not None:
        _check_loads(text, output_name, full=consistency is Consistency.FULL)
    report = format_report(model, result, log_display, setup, fit)
    beta_identified = np.asarray(model.base.combination, dtype=float) @ pi_star
    validation = None
    if validate_path is not None:
        validation = validate(model, validate_path, beta_identified, cutoff)
        report += format_validation(robot, validation)
    figure = None
    if plot:
        assert result.regressor is not None and result.torques is not None
        frequency = DEFAULT_CUTOFF if cutoff is None else cutoff
        times = sample_times(log.t if log.has_time else None, log.rate, frequency, result.samples)
        figure = plot_fit(
            robot,
            times,
            result.torques,
            predict(result.regressor, beta_identified),
            predict(result.regressor, np.asarray(model.base.values, dtype=float)),
            log.has_time,
        )
    return Identification(model, result, pi_star, text, report, warnings, fit, validation, figure)


def _check_loads(text: str, output_name: str, full: bool) -> None:
    """The consistent file must pass the loader's checks (``full``: without a triangle
    inequality warning either); if not, that is dyngen's bug, not the user's."""
    from ..load import parse_robot

    try:
        loaded = parse_robot(text, output_name)
    except InputError as exc:
        raise AssertionError(f"the physically consistent file does not load: {exc}") from exc
    refused = [d for d in loaded.warnings if full and "triangle" in d.message]
    assert not refused, refused


@contextmanager
def _progress(enabled: bool, length: int) -> Iterator[Callable[[int], object] | None]:
    if not enabled:
        yield None
        return
    import click

    with click.progressbar(length=length, label="evaluating the regressor", file=sys.stderr) as bar:
        yield bar.update


def write_identified(
    output: str | Path, text: str, extra: dict[Path, str | bytes] | None = None
) -> bool:
    """Write ``text`` to ``output`` (and ``extra``, such as the --plot figure, at their
    paths) atomically (temporary files + os.replace): all or nothing.

    Returns False when nothing changed (the files are then not rewritten).
    """
    from ..files import write_outputs

    output = Path(output)
    parent = output.parent if str(output.parent) else Path(".")
    try:
        return bool(write_outputs(parent, {output.name: text}, extra))
    except OSError as exc:
        raise InputError(
            [
                Diagnostic(
                    str(output),
                    1,
                    1,
                    "",
                    f"cannot write the identified file: {exc.strerror or exc}",
                )
            ]
        ) from exc
