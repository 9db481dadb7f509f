"""Velocities and accelerations: zero-phase low-pass filtering and differentiation of a log."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import Diagnostic, InputError
from .log import Log

DEFAULT_CUTOFF = 10.0  # Hz, low-pass cutoff of logs with a time column
FILTER_ORDER = 4  # Butterworth order; applied forwards and backwards (zero phase)
MIN_SAMPLES_PER_PARAMETER = 5  # samples (of N equations each) per base parameter, at least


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
    assert log.t is not None  # a log without qd/qdd has a time column
    t = np.asarray(log.t, dtype=float)
    with threadpool_limits(limits=1):
        qf = low_pass(log.q)
        tau = low_pass(log.tau)
        qd = np.asarray(np.gradient(qf, t, axis=0))
        qdd = np.asarray(np.gradient(qd, t, axis=0))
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
