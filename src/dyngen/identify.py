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
"""

from __future__ import annotations

import difflib
import math
import re
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import Diagnostic, InputError
from .model import JointType, Parameter, Robot, default_value
from .pipeline import IdentificationModel
from .quantity import MAX_MAGNITUDE, Quantity

DEFAULT_CUTOFF = 10.0  # Hz, low-pass cutoff of logs with a time column
FILTER_ORDER = 4  # Butterworth order; applied forwards and backwards (zero phase)
MAX_JITTER = 0.01  # a sample interval may differ from the median one by at most 1 %
MIN_SAMPLES_PER_PARAMETER = 5  # samples (of N equations each) per base parameter, at least
POOR = 10.0  # relative std (%) above which a base parameter is reported as poorly identified
RANK_TOLERANCE = 1e-10  # σ_min / σ_max of the column-scaled W below which W is rank deficient
CHUNK = 2000  # samples per regressor evaluation (progress granularity)
MAX_ERRORS = 20  # diagnostics listed per log before giving up

_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_NON_FINITE = re.compile(r"[+-]?(?:nan|inf|infinity|\.nan|\.inf)", re.IGNORECASE)


# --------------------------------------------------------------------------------------------
# reading the log


@dataclass(frozen=True)
class Log:
    """A validated log: S samples of an N-joint robot, arrays of shape (S, N) (t: (S,)).

    ``qd``/``qdd`` are None when the log gives a time column ``t`` instead; ``t`` is None
    when it gives the velocities and accelerations (or is ignored then). ``lines`` holds
    each sample's line in the file, ``columns`` each column's 1-based character column in
    the header, for locating later errors.
    """

    source: str
    q: np.ndarray
    tau: np.ndarray
    qd: np.ndarray | None
    qdd: np.ndarray | None
    t: np.ndarray | None
    lines: np.ndarray
    columns: dict[str, int]
    header_line: int = 1

    @property
    def samples(self) -> int:
        return int(self.q.shape[0])

    @property
    def has_time(self) -> bool:
        return self.qd is None

    @property
    def rate(self) -> float | None:
        """Sample rate in Hz (1 / median interval) of a log with a time column."""
        if self.t is None or self.t.size < 2:
            return None
        return float(1.0 / np.median(np.diff(self.t)))


def _expected(dof: int) -> dict[str, list[str]]:
    n = range(1, dof + 1)
    return {
        "q": [f"q{i}" for i in n],
        "tau": [f"tau{i}" for i in n],
        "qd": [f"qd{i}" for i in n],
        "qdd": [f"qdd{i}" for i in n],
    }


def _expectation(dof: int) -> str:
    return (
        f"q1..q{dof}, tau1..tau{dof} and either qd1..qd{dof}, qdd1..qdd{dof} or a time column t "
        "(seconds)"
    )


def _split(line: str) -> list[tuple[int, str]]:
    """Comma-separated cells with their 1-based character columns, whitespace stripped."""
    cells = []
    start = 0
    for part in line.split(","):
        lead = len(part) - len(part.lstrip())
        cells.append((start + lead + 1, part.strip()))
        start += len(part) + 1
    return cells


def read_log(path: str | Path, robot: Robot, display_name: str | None = None) -> Log:
    """Read a CSV log for ``robot``; raise :class:`InputError` locating every problem.

    The first line names the columns: ``q1..qN`` (rad or m) and ``tau1..tauN`` (N m or N),
    joints numbered from 1, and either ``qd1..qdN`` and ``qdd1..qddN`` or a time column
    ``t`` in seconds, increasing with a uniform interval (jitter below 1 %). Every further
    non-blank line is one sample of finite numbers. When both are given the measured
    velocities and accelerations are used and ``t`` is only checked.
    """
    from .files import read_input

    path = Path(path)
    name = display_name or str(path)
    data = read_input(path, name, "the log")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise InputError(
            [Diagnostic(name, line, 1, "", f"not UTF-8 text ({exc.reason}); expected a CSV file")]
        ) from exc
    return parse_log(text, robot, name)


def parse_log(text: str, robot: Robot, name: str = "<log>") -> Log:
    """Validate a CSV log given as text (see :func:`read_log`)."""
    errors: list[Diagnostic] = []

    def error(line: int, column: int, key: str, message: str) -> None:
        errors.append(Diagnostic(name, line, column, key, message))

    lines = [line.removesuffix("\r") for line in text.split("\n")]  # as editors number them
    header_index = next((k for k, line in enumerate(lines) if line.strip()), None)
    if header_index is None:
        raise InputError(
            [
                Diagnostic(
                    name,
                    1,
                    1,
                    "",
                    f"the log is empty; expected a header naming {_expectation(robot.dof)}",
                )
            ]
        )
    header_line = header_index + 1
    dof = robot.dof
    expected = _expected(dof)
    known = {c for group in expected.values() for c in group} | {"t"}
    header = _split(lines[header_index])
    if len(header) == 1 and (";" in header[0][1] or "\t" in header[0][1]):
        raise InputError(
            [
                Diagnostic(
                    name,
                    header_line,
                    1,
                    "",
                    "the header has a single column: the log must be comma-separated "
                    f"(found {';' if ';' in header[0][1] else 'tabs'})",
                )
            ]
        )
    columns: dict[str, int] = {}
    index: dict[str, int] = {}
    for k, (col, raw) in enumerate(header):
        cell = raw.strip('"').strip()
        if not cell:
            error(header_line, col, "", f"column {k + 1} of the header has no name")
            continue
        if cell in columns:
            error(
                header_line,
                col,
                cell,
                f"duplicate column (first at column {columns[cell]}); each column may appear once",
            )
            continue
        if cell not in known:
            hint = ""
            match = re.fullmatch(r"(q|qd|qdd|tau)(\d+)", cell)
            if match and int(match.group(2)) == 0:
                hint = "; joints are numbered from 1"
            elif match:
                hint = f"; the robot has {dof} joint{'s' if dof != 1 else ''}"
            else:
                close = difflib.get_close_matches(cell, sorted(known), n=1)
                if not close:
                    close = difflib.get_close_matches(cell.lower(), sorted(known), n=1)
                if close:
                    hint = f"; did you mean {close[0]!r}?"
            error(header_line, col, cell, f"unknown column (expected {_expectation(dof)}){hint}")
            continue
        columns[cell] = col
        index[cell] = k
    missing = [c for c in expected["q"] + expected["tau"] if c not in columns]
    velocity = expected["qd"] + expected["qdd"]
    given = [c for c in velocity if c in columns]
    lacking = [c for c in velocity if c not in columns]
    why = ""
    if given and lacking:
        missing += lacking
        why = (
            " (some qd/qdd columns are there: give all of them, or drop them and give a time "
            "column t to derive them)"
        )
    elif lacking and "t" not in columns:
        missing.append(f"qd1..qd{dof} and qdd1..qdd{dof}, or t")
        why = (
            " (give the measured velocities and accelerations, or a time column t in seconds "
            "to derive them by filtering and differentiation)"
        )
    if missing:
        plural = "s" if len(missing) > 1 or why else ""
        error(header_line, 1, "header", f"missing column{plural} {', '.join(missing)}{why}")
    if errors:
        raise InputError(errors)

    width = len(header)
    rows: list[list[float]] = []
    row_lines: list[int] = []
    for k in range(header_index + 1, len(lines)):
        line = lines[k]
        if not line.strip():
            continue
        number = k + 1
        cells = _split(line)
        if len(cells) != width:
            error(
                number,
                1,
                "",
                f"ragged row: {len(cells)} value{'s' if len(cells) != 1 else ''}, expected {width} "
                "(one per column of the header)",
            )
        else:
            values = []
            for (col, cell), heading in zip(cells, header, strict=True):
                key = heading[1].strip('"').strip()
                if _NUMBER.fullmatch(cell):
                    value = float(cell)
                    if math.isfinite(value):
                        values.append(value)
                        continue
                    error(number, col, key, f"{cell} is beyond the floating-point range")
                elif _NON_FINITE.fullmatch(cell):
                    error(
                        number,
                        col,
                        key,
                        f"{cell} is not a finite number; every value must be finite "
                        "(drop or repair the sample)",
                    )
                elif not cell:
                    error(number, col, key, "empty cell; expected a number")
                else:
                    error(number, col, key, f"{cell!r} is not a number")
                values.append(math.nan)
            rows.append(values)
            row_lines.append(number)
        if len(errors) >= MAX_ERRORS:
            error(number, 1, "", f"more than {MAX_ERRORS} problems; stopped reading the log here")
            raise InputError(errors)
    if errors:
        raise InputError(errors)
    if not rows:
        raise InputError(
            [Diagnostic(name, header_line, 1, "", "the log has a header but no samples")]
        )
    table = np.array(rows, dtype=float)
    line_numbers = np.array(row_lines, dtype=int)

    def block(names: list[str]) -> np.ndarray:
        return table[:, [index[c] for c in names]]

    has_velocity = not lacking
    t = table[:, index["t"]] if "t" in index else None
    if t is not None:
        _check_time(t, line_numbers, name, columns["t"])
    return Log(
        source=name,
        q=block(expected["q"]),
        tau=block(expected["tau"]),
        qd=block(expected["qd"]) if has_velocity else None,
        qdd=block(expected["qdd"]) if has_velocity else None,
        t=t,
        lines=line_numbers,
        columns=columns,
        header_line=header_line,
    )


def _check_time(t: np.ndarray, lines: np.ndarray, name: str, column: int) -> None:
    """t must increase with a uniform interval (jitter below MAX_JITTER)."""
    errors = []
    if t.size < 2:
        return
    dt = np.diff(t)
    bad = np.flatnonzero(dt <= 0)
    for k in bad[:5]:
        errors.append(
            Diagnostic(
                name,
                int(lines[k + 1]),
                column,
                "t",
                f"t = {t[k + 1]!r} s is not after the previous sample's {t[k]!r} s "
                f"(line {lines[k]}): the time column must increase strictly",
            )
        )
    if len(bad) > 5:
        errors.append(
            Diagnostic(name, int(lines[bad[5] + 1]), column, "t", f"… {len(bad) - 5} more")
        )
    if errors:
        raise InputError(errors)
    typical = float(np.median(dt))
    deviation = np.abs(dt - typical) / typical
    off = np.flatnonzero(deviation > MAX_JITTER)
    if off.size:
        k = int(off[0])
        raise InputError(
            [
                Diagnostic(
                    name,
                    int(lines[k + 1]),
                    column,
                    "t",
                    f"sample interval {dt[k]:.6g} s (from line {lines[k]}) differs from the "
                    f"typical {typical:.6g} s by {100 * deviation[k]:.3g} % "
                    f"({off.size} interval{'s' if off.size > 1 else ''} beyond the allowed "
                    f"{100 * MAX_JITTER:g} % jitter): the filter needs uniform sampling; "
                    "resample the log to a constant rate",
                )
            ]
        )


# --------------------------------------------------------------------------------------------
# velocities and accelerations


@dataclass(frozen=True)
class LowPass:
    """H: a Butterworth low-pass of order 4 with cutoff ``cutoff`` Hz for samples taken at
    ``rate`` Hz, run forwards and backwards (``sosfiltfilt``: zero phase, magnitude |H|²),
    over the signal extended at each end by its odd reflection, three cutoff periods long.
    """

    rate: float
    cutoff: float

    @property
    def period(self) -> int:
        """One period of the cutoff in samples, ⌈f_s / f_c⌉."""
        return math.ceil(self.rate / self.cutoff)

    def _sos(self) -> np.ndarray:
        import scipy.signal

        return scipy.signal.butter(FILTER_ORDER, self.cutoff / (self.rate / 2.0), output="sos")

    def __call__(self, x: np.ndarray, axis: int = 0) -> np.ndarray:
        import scipy.signal

        padlen = min(3 * self.period, x.shape[axis] - 1)
        return scipy.signal.sosfiltfilt(self._sos(), x, axis=axis, padlen=padlen)

    def correlation_length(self) -> float:
        """k = 1 / Σ h_n² for the impulse response h of H (Σ h_n = 1): white noise of
        variance σ² leaves H with variance σ²/k, correlated over about k samples."""
        impulse = np.zeros(40 * self.period + 1)
        impulse[impulse.size // 2] = 1.0
        return float(1.0 / np.sum(self(impulse) ** 2))


def edge_samples(rate: float, cutoff: float) -> int:
    """Samples trimmed at each end of a filtered log: two periods of the cutoff, 2 ⌈f_s / f_c⌉.

    The filter runs over the log extended at each end by its odd reflection (three cutoff
    periods long, so that the filter's start-up transient dies out in the extension). The
    reflection keeps q and q̇ continuous but flips the sign of q̈, a kink the filter
    smears over about a cutoff period: measured on smooth multi-sine motions, q̈ is off by
    up to ~50 % of its range within one period of the ends, 0.2 % within two, 0.02 %
    within three.
    """
    return 2 * math.ceil(rate / cutoff)


def derivatives(
    log: Log, cutoff: float = DEFAULT_CUTOFF, parameters: int = 0
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(q, q̇, q̈, τ), each (S', N), the samples used for identification.

    A log with ``qd``/``qdd`` columns is used as it is (S' = S). From a time column:

        q_f = filtfilt(H, q),   τ_f = filtfilt(H, τ),   q̇ = dq_f/dt,   q̈ = dq̇/dt

    with H a Butterworth low-pass of order 4 and cutoff ``cutoff`` Hz, run forwards and
    backwards (zero phase, so q̇, q̈ and τ stay aligned; τ is filtered with the same H so
    that its phase and attenuation match q's), and d/dt the central differences of
    ``np.gradient`` on the actual time stamps. :func:`edge_samples` samples are then
    dropped at each end, where filtering and the one-sided differences distort.

    Raises :class:`InputError` (located in the log) for a cutoff at or above the Nyquist
    frequency f_s/2, or when too few samples remain for ``parameters`` base parameters:
    fewer than 5 per parameter, or (filtered) fewer than 2 r independent equations,
    S' N / k < 2 r with k the filtered noise's correlation length.
    """
    from threadpoolctl import threadpool_limits

    last = int(log.lines[-1])
    need = MIN_SAMPLES_PER_PARAMETER * parameters
    per = f"{MIN_SAMPLES_PER_PARAMETER} per base parameter"
    if not log.has_time:
        if log.samples < need:
            raise InputError([_too_few(log, last, need, "", per)])
        return log.q, log.qd, log.qdd, log.tau  # type: ignore[return-value]
    rate = log.rate
    column = log.columns["t"]
    if rate is None:
        raise InputError([_too_few(log, last, max(need, 2), "", per)])
    nyquist = rate / 2.0
    if cutoff >= nyquist:
        raise InputError(
            [
                Diagnostic(
                    log.source,
                    log.header_line,
                    column,
                    "t",
                    f"--cutoff {cutoff:g} Hz is at or above the Nyquist frequency {nyquist:.6g} Hz "
                    f"of the log (sampled at {rate:.6g} Hz): choose a cutoff below {nyquist:.6g} Hz, "
                    "a few times the highest frequency of the motion",
                )
            ]
        )
    trim = edge_samples(rate, cutoff)
    low_pass = LowPass(rate, cutoff)
    k = low_pass.correlation_length()
    independent = math.ceil(2 * parameters * k / log.q.shape[1])
    if independent > need:
        need = independent
        per = (
            f"the filter correlates the noise over {k:.3g} samples, and the fit needs twice as "
            "many independent equations as base parameters"
        )
    need = max(need, 1) + 2 * trim
    if log.samples < need:
        detail = (
            f" ({log.samples / rate:.3g} s at {rate:.6g} Hz; the filter at {cutoff:g} Hz "
            f"distorts {trim} samples at each end, which are dropped)"
        )
        raise InputError([_too_few(log, last, need, detail, per)])
    with threadpool_limits(limits=1):
        qf = low_pass(log.q)
        tau = low_pass(log.tau)
        qd = np.gradient(qf, log.t, axis=0)
        qdd = np.gradient(qd, log.t, axis=0)
    keep = slice(trim, log.samples - trim)
    return qf[keep], qd[keep], qdd[keep], tau[keep]


def _too_few(log: Log, line: int, need: int, detail: str, why: str) -> Diagnostic:
    return Diagnostic(
        log.source,
        line,
        1,
        "",
        f"too few samples: the log has {log.samples}{detail}; identification needs at least "
        f"{need} ({why}): record a longer log",
    )


# --------------------------------------------------------------------------------------------
# least squares


class NotExcitedError(ValueError):
    """W is rank deficient: the motion does not excite every base parameter."""

    def __init__(self, message: str, parameters: Sequence[int]):
        super().__init__(message)
        self.parameters = tuple(parameters)


@dataclass(frozen=True)
class Estimate:
    """The least-squares estimate of the base parameters and its statistics.

    ``covariance`` = σ² (WᵀW)⁻¹ of the (weighted) system actually solved; ``std`` its
    diagonal's square roots and ``relative_std`` = 100 std / |β̂| in %; ``residual_rms``
    and ``nominal_rms`` per joint of τ − Y_b β̂ and τ − Y_b β_nominal (unweighted);
    ``noise`` the per-joint σ_j estimated from the ordinary fit's residuals (white-noise
    equivalent for a filtered log, see :func:`estimate`);
    ``condition`` the 2-norm condition number of W and ``scaled_condition`` that of W with
    its columns scaled to unit norm (the part not due to units and scales).
    """

    beta: np.ndarray
    covariance: np.ndarray
    std: np.ndarray
    relative_std: np.ndarray
    residual_rms: np.ndarray
    nominal_rms: np.ndarray
    noise: np.ndarray
    condition: float
    scaled_condition: float
    samples: int
    equations: int
    weighted: bool
    correlation: float = 1.0  # k of a filtered log (the covariance's inflation), else 1

    @property
    def degrees_of_freedom(self) -> float:
        """Independent equations left by the fit, S N − k r."""
        return self.equations - self.correlation * self.beta.size

    @property
    def poorly_identified(self) -> list[int]:
        return [int(k) for k in np.flatnonzero(~(self.relative_std <= POOR))]


def base_regressor_stack(
    model: IdentificationModel,
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
    progress: Callable[[int], None] | None = None,
) -> np.ndarray:
    """Y_b at every sample, (S, N, r); evaluated in chunks, ``progress(samples)`` after each."""
    s = q.shape[0]
    out = np.empty((s, model.robot.dof, model.base.count))
    for start in range(0, s, CHUNK):
        stop = min(s, start + CHUNK)
        out[start:stop] = model.base_regressor(q[start:stop], qd[start:stop], qdd[start:stop])
        if progress is not None:
            progress(stop - start)
    return out


def _solve(
    w: np.ndarray, y: np.ndarray, names: Sequence[str]
) -> tuple[np.ndarray, np.ndarray, float, float]:
    """β̂ = argmin ‖W β − y‖, (WᵀW)⁻¹ and the condition numbers of W and of W D⁻¹.

    With D = diag(‖W_:k‖) and W D⁻¹ = Q R (QR of the column-scaled W):
    β̂ = D⁻¹ R⁻¹ Qᵀ y, (WᵀW)⁻¹ = D⁻¹ R⁻¹ R⁻ᵀ D⁻¹; W D⁻¹ has the singular values of R and
    W those of R D (r × r, so no SVD of the tall W is needed).
    """
    import scipy.linalg

    norms = np.linalg.norm(w, axis=0)
    dead = np.flatnonzero(norms == 0)
    if dead.size:
        raise NotExcitedError(_not_excited(dead, names, "its regressor column is zero"), dead)
    q_factor, r_factor = np.linalg.qr(w / norms)
    _, singular, vt = np.linalg.svd(r_factor)
    if singular[-1] <= RANK_TOLERANCE * singular[0]:
        small = vt[singular <= RANK_TOLERANCE * singular[0]]
        involved = np.flatnonzero(np.max(np.abs(small), axis=0) > 0.1)
        raise NotExcitedError(
            _not_excited(
                involved,
                names,
                f"W is rank deficient, σ_min/σ_max = {singular[-1] / singular[0]:.2g}",
            ),
            involved,
        )
    beta_scaled = scipy.linalg.solve_triangular(r_factor, q_factor.T @ y)
    r_inv = scipy.linalg.solve_triangular(r_factor, np.eye(r_factor.shape[0]))
    inverse = (r_inv @ r_inv.T) / np.outer(norms, norms)
    unscaled = np.linalg.svd(r_factor * norms, compute_uv=False)
    return (
        beta_scaled / norms,
        inverse,
        float(unscaled[0] / unscaled[-1]),
        float(singular[0] / singular[-1]),
    )


def _not_excited(indices, names: Sequence[str], why: str) -> str:
    listed = ", ".join(names[k] for k in indices)
    return (
        f"the motion does not excite the base parameter{'s' if len(indices) != 1 else ''} "
        f"{listed} ({why}): move every joint, over a wide range of positions, velocities "
        "and accelerations of both signs"
    )


def estimate(
    model: IdentificationModel,
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
    tau: np.ndarray,
    weighted: bool = False,
    progress: Callable[[int], object] | None = None,
    low_pass: LowPass | None = None,
) -> Estimate:
    """Least-squares estimate of the base parameters from S samples ((S, N) arrays).

    Ordinary: β̂ = argmin ‖W β − y‖ with W the stacked Y_b(q_s, q̇_s, q̈_s) and y the stacked
    τ_s. The noise variance is σ² = ‖y − W β̂‖² / (S N − r) and cov(β̂) = σ² (WᵀW)⁻¹.

    Weighted (``weighted``): per-joint noise σ_j² = ‖r_j‖² / (S − r/N) from the ordinary
    residuals r_j of joint j, then the rows of joint j are scaled by 1/σ_j and the scaled
    system solved again (Gautier's weighted least squares); σ² and cov(β̂) are those of the
    scaled system (σ² ≈ 1 when the noise model fits).

    ``low_pass``: the filter H that ``tau`` went through (:func:`derivatives` of a log with
    a time column). The columns of Y_b are then filtered with it too ("parallel
    filtering"): H τ = (H Y_b) β holds exactly since H is linear, also across the jumps of
    the Coulomb columns at velocity reversals, which H smears in τ (regressing H τ on the
    unfiltered Y_b biases the friction estimates). Filtered residuals are correlated over
    about k = :meth:`LowPass.correlation_length` samples: the fit then leaves S N − k r
    independent equations, σ² = ‖y − W β̂‖² / (S N − k r), and cov(β̂) = k σ² (WᵀW)⁻¹ (for a
    regressor smooth on that scale, the covariance for the white noise before the filter,
    whose variance is k σ²); ``noise`` is likewise the white-noise equivalent. Without a
    filter k = 1 and these are the formulas above.

    Raises :class:`NotExcitedError` when W is rank deficient, ValueError with S N ≤ r.
    """
    from threadpoolctl import threadpool_limits

    q, qd, qdd, tau = (np.asarray(x, dtype=float) for x in (q, qd, qdd, tau))
    s, n = q.shape
    r = model.base.count
    if s * n <= r:
        raise ValueError(f"{s} samples of {n} joints cannot determine {r} base parameters")
    names = model.base.names()
    with threadpool_limits(limits=1):
        y_b = base_regressor_stack(model, q, qd, qdd, progress)
        inflation = 1.0
        if low_pass is not None:
            y_b = low_pass(y_b, axis=0)
            inflation = low_pass.correlation_length()
        w = y_b.reshape(s * n, r)
        y = tau.reshape(s * n)
        beta, inverse, condition, scaled_condition = _solve(w, y, names)
        residual = (y - w @ beta).reshape(s, n)
        dof = s * n - inflation * r  # independent equations left by the fit
        if dof <= 0:
            raise ValueError(
                f"{s} samples (noise correlated over {inflation:.3g}) cannot determine {r} base parameters"
            )
        noise = np.sqrt(inflation * np.sum(residual**2, axis=0) / (dof / n))
        if weighted:
            floor = max(float(np.max(noise)) * 1e-9, np.finfo(float).tiny)
            row_weights = np.tile(1.0 / np.maximum(noise, floor), s)
            wl, yl = w * row_weights[:, None], y * row_weights
            beta, inverse, condition, scaled_condition = _solve(wl, yl, names)
            sigma2 = float(np.sum((yl - wl @ beta) ** 2) / dof)
            residual = (y - w @ beta).reshape(s, n)
        else:
            sigma2 = float(np.sum(residual**2) / dof)
        covariance = inflation * sigma2 * inverse
        std = np.sqrt(np.maximum(np.diag(covariance), 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            relative = np.where(beta != 0, 100.0 * std / np.abs(beta), np.inf)
        nominal = (y - w @ np.asarray(model.base.values)).reshape(s, n)
    return Estimate(
        beta=beta,
        covariance=covariance,
        std=std,
        relative_std=relative,
        residual_rms=np.sqrt(np.mean(residual**2, axis=0)),
        nominal_rms=np.sqrt(np.mean(nominal**2, axis=0)),
        noise=noise,
        condition=condition,
        scaled_condition=scaled_condition,
        samples=s,
        equations=s * n,
        weighted=weighted,
        correlation=inflation,
    )


# --------------------------------------------------------------------------------------------
# standard parameters consistent with the estimate


def parameter_scales(model: IdentificationModel) -> np.ndarray:
    """Per standard parameter, the scale s_k its correction is measured in.

    s_k = max(|π_k|, floor) with π the nominal parameters: for a mass its own value; for
    the first moments m c and the inertia entries of a link a tenth of the largest of that
    kind in the same link; for rotor inertias, viscous and Coulomb coefficients a tenth of
    the largest of that kind in the robot; 1 (SI unit) where all of those are 0.
    """
    pi = np.abs(np.asarray(model.standard, dtype=float))
    n = model.robot.dof
    scales = np.empty_like(pi)
    groups: list[np.ndarray] = []
    for i in range(n):
        base = 10 * i
        groups += [np.array([base]), np.arange(base + 1, base + 4), np.arange(base + 4, base + 10)]
    joints = 10 * n + 4 * np.arange(n)
    groups += [joints, joints + 1, np.concatenate([joints + 2, joints + 3])]
    for group in groups:
        largest = float(np.max(pi[group]))
        floor = 0.1 * largest if largest > 0 else 1.0
        if group.size == 1:  # a mass: its own value, or 1 kg when 0
            floor = largest if largest > 0 else 1.0
        scales[group] = np.maximum(pi[group], floor)
    return scales


def consistent_parameters(
    model: IdentificationModel, beta: Sequence[float], scales: np.ndarray | None = None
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
    n = model.robot.dof
    clamped = [(k, float(pi_star[k])) for k in range(10 * n, 14 * n) if pi_star[k] < 0.0]
    for k, _ in clamped:
        pi_star[k] = 0.0
    return pi_star, clamped


def link_values(pi: Sequence[float], dof: int) -> list[LinkValues]:
    """Invert π: m; c = (m c)/m (0 when m ≈ 0); I_C = I_O − m(‖c‖² 1 − c cᵀ); I_a; F_v; F_c±."""
    pi = np.asarray(pi, dtype=float)
    scale = max(1.0, float(np.max(np.abs(pi[0 : 10 * dof : 10])))) if dof else 1.0
    out = []
    for i in range(dof):
        m, hx, hy, hz, ixx, ixy, ixz, iyy, iyz, izz = pi[10 * i : 10 * i + 10]
        i_o = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        if abs(m) <= 1e-12 * scale:
            c = np.zeros(3)
            m = 0.0
        else:
            c = np.array([hx, hy, hz]) / m
        i_c = i_o - m * (c @ c * np.eye(3) - np.outer(c, c))
        rotor, fv, fp, fn = pi[10 * dof + 4 * i : 10 * dof + 4 * i + 4]
        out.append(
            LinkValues(
                float(m),
                tuple(float(x) for x in c),
                i_c,
                float(rotor),
                float(fv),
                (float(fp), float(fn)),
            )
        )
    return out


# --------------------------------------------------------------------------------------------
# the identified robot file


ROUND_OFF = 1e-20  # |x| below this is written as 0 (no robot quantity is that small in SI)


def _clean(x: float) -> float:
    """Round-off residues (|x| below ROUND_OFF) as 0, so the file does not carry them."""
    x = float(x)
    return 0.0 if abs(x) < ROUND_OFF else x


def _motor_threshold(model: IdentificationModel) -> float:
    """|I_a| or |F| at or below this is round-off: no motor or friction block is added for it."""
    pi = np.abs(np.asarray(model.standard, dtype=float))
    n = model.robot.dof
    inertias = [pi[10 * i + k] for i in range(n) for k in (4, 7, 9)] + list(pi[10 * n :: 4])
    return 1e-9 * max(1.0, max(inertias, default=0.0))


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
    pi_star: Sequence[float],
    source_name: str,
    note: str = "",
) -> str:
    """The robot file with its inertial, motor and friction data replaced by π*.

    A fresh, deterministic YAML document: a header comment naming ``source_name`` (and
    ``note``, one comment line per line), then ``robot`` as :mod:`dyngen.robot_file`
    writes it: DH rows or, for a URDF or tree, joint frames (angles that are exact
    multiples of π as e.g. ``pi/2``, runtime parameters as their values); per link
    ``mass`` m, ``com`` c = (m c)/m (0 for m ≈ 0), ``inertia``
    I_C = I_O − m(‖c‖² 1 − c cᵀ) about the COM, ``motor`` I_m = I_a / k_r² with the
    nominal gear ratio (a link without a motor gets one, gear ratio 1, only when I_a is
    not round-off) and ``friction`` {viscous: F_v, coulomb: [F_c⁺, F_c⁻]}; values below
    ROUND_OFF as 0. Numbers are written with ``repr`` so that they read back to the same
    floats.
    """
    import dataclasses

    from .model import Friction, Motor
    from .robot_file import write_robot_yaml

    values = link_values(pi_star, robot.dof)
    threshold = _motor_threshold(model)
    out: list[str] = []
    emit = out.append

    robot_name = Path(robot.source).name
    emit(f"identified by dyngen from {source_name} (nominal robot: {robot_name})")
    emit("masses, centres of mass, inertias, rotor inertias and friction are the standard")
    emit("parameters closest to the nominal ones (each change relative to its size) that")
    emit(f"reproduce the {model.base.count} identified base parameters exactly (E pi = beta);")
    emit("what the log cannot identify keeps its nominal value.")
    if note:
        out += note.splitlines()
    if robot.parameters:
        names = ", ".join(p.name for p in robot.parameters)
        emit(f"runtime parameters of the nominal file ({names}) are written as their values.")
    links = []
    for link, v in zip(robot.links, values, strict=True):
        i_c = v.inertia
        inertia = tuple(tuple(_clean(i_c[r, c]) for c in range(3)) for r in range(3))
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
                com=tuple(_clean(c) for c in v.com),
                inertia=inertia,
                motor=motor,
                friction=friction,
            )
        )
    identified = dataclasses.replace(
        robot,
        links=tuple(links),
        parameters=(),
        gravity=tuple(default_value(g) for g in robot.gravity),
    )
    return write_robot_yaml(identified, "\n".join(out))


def _as_angle(x) -> Quantity:
    """A DH angle with runtime parameters replaced by their default values."""
    return Quantity(x.default) if isinstance(x, Parameter) else x


def physical_warnings(
    robot: Robot,
    model: IdentificationModel,
    pi_star: Sequence[float],
    output_name: str,
    text: str | None = None,
    std: Sequence[float] | None = None,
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
    values = link_values(pi_star, robot.dof)
    threshold = _motor_threshold(model)
    alone = _alone(model)
    n = robot.dof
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
        first = np.asarray(pi_star[10 * i + 1 : 10 * i + 4], dtype=float)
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
        moments = np.linalg.eigvalsh(v.inertia)
        scale = max(float(np.max(np.abs(moments))), 1e-300)
        if moments[0] < -1e-9 * scale:
            warn(
                f"{path}.inertia",
                f"identified inertia about the COM has a negative principal moment "
                f"{moments[0]:.6g} kg m^2 (not positive semi-definite)",
            )
        joint = 10 * n + 4 * i
        if v.rotor < -threshold:
            warn(
                f"{path}.motor.inertia",
                f"identified rotor inertia k_r^2 I_m = {v.rotor:.6g} kg m^2 is negative"
                + significance(joint, v.rotor),
            )
        friction = (("F_v", v.viscous), ("F_c+", v.coulomb[0]), ("F_c-", v.coulomb[1]))
        negative = [
            f"{label} {x:.6g}{significance(joint + 1 + k, x)}"
            for k, (label, x) in enumerate(friction)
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


# --------------------------------------------------------------------------------------------
# report


def _unit(robot: Robot, j: int) -> str:
    return "N m" if robot.links[j].joint is JointType.REVOLUTE else "N"


def format_report(
    model: IdentificationModel, result: Estimate, source: str = "", setup: str = ""
) -> str:
    """The text report: per base parameter the estimate β̂_k, its standard deviation
    √cov_kk and relative std 100 √cov_kk / |β̂_k| (marked ``poor`` above 10 %), the nominal
    value and the definition; the condition numbers of W; per joint the RMS of
    τ − Y_b β̂ and of τ − Y_b β_nominal.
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
    lines.append(f"  residual RMS per joint{torques}, identified model (nominal model):")
    for j in range(robot.dof):
        unit = _unit(robot, j)
        lines.append(
            f"  joint {j + 1}: residual RMS {result.residual_rms[j]:.4g} {unit} "
            f"(nominal model {result.nominal_rms[j]:.4g} {unit})"
        )
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------
# the command


@dataclass(frozen=True)
class Identification:
    """What ``dyngen identify`` produced: the report, the identified file, its warnings."""

    model: IdentificationModel
    estimate: Estimate
    pi_star: np.ndarray
    yaml: str
    report: str
    warnings: list[Diagnostic]


def identify(
    robot: Robot,
    log_path: str | Path,
    output_name: str = "<identified>",
    cutoff: float | None = None,
    weighted: bool = False,
    show_progress: bool = False,
    log_name: str | None = None,
) -> Identification:
    """Read the log, estimate, complete and render; raises :class:`InputError` (nothing written).

    ``show_progress``: a progress bar on stderr while the regressor is evaluated.
    """
    from .pipeline import identification_problem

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
    try:
        model = identification_problem(robot)
    except ValueError as exc:
        raise InputError([Diagnostic(robot.source, 1, 1, "parameters", str(exc))]) from exc
    warnings: list[Diagnostic] = []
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
    pi_star = consistent_parameters(model, result.beta)
    pi_star, clamped = clamp_joint_parameters(model, pi_star)
    mode = "weighted" if weighted else "ordinary"
    note = f"{mode} least squares over {result.samples} samples; {how}."
    text = identified_robot_yaml(robot, model, pi_star, Path(log_display).name, note)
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
    report = format_report(model, result, log_display, setup)
    return Identification(model, result, pi_star, text, report, warnings)


@contextmanager
def _progress(enabled: bool, length: int) -> Iterator[Callable[[int], object] | None]:
    if not enabled:
        yield None
        return
    import click

    with click.progressbar(length=length, label="evaluating the regressor", file=sys.stderr) as bar:
        yield bar.update


def write_identified(output: str | Path, text: str) -> bool:
    """Write ``text`` to ``output`` atomically (temporary file + os.replace): all or nothing.

    Returns False when the file already had this content (it is then not rewritten).
    """
    from .files import write_outputs

    output = Path(output)
    parent = output.parent if str(output.parent) else Path(".")
    try:
        return bool(write_outputs(parent, {output.name: text}))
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
