"""Least squares on the stacked base regressor: the estimate β̂ and its statistics."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..pipeline import IdentificationModel
from .filtering import LowPass

POOR = 10.0  # relative std (%) above which a base parameter is reported as poorly identified
RANK_TOLERANCE = 1e-10  # σ_min / σ_max of the column-scaled W below which W is rank deficient
CHUNK = 2000  # samples per regressor evaluation (progress granularity)


class NotExcitedError(ValueError):
    """W is rank deficient: the motion does not excite every base parameter."""

    def __init__(self, message: str, parameters: Sequence[int] | np.ndarray):
        super().__init__(message)
        self.parameters = tuple(parameters)


@dataclass(frozen=True)
class Compressed:
    """The tall system W β ≈ y compressed per joint, without loss for least squares.

    For joint j, the S rows W_j (its regressor rows) and y_j (its torques) have the QR
    factorisation [W_j y_j] = Q_j T_j with T_j upper triangular, (r+1) × (r+1). Q_j has
    orthonormal columns, so for every β

        ‖W_j β − y_j‖² = ‖T_j[:, :r] β − T_j[:, r]‖²,

    and every statistic of a fit (residual per joint, column norms, condition numbers,
    weighted rows, the consistent fit's objective) follows from the N small triangles: the
    problem size does not grow with the number of samples. ``samples`` is S.
    """

    triangles: np.ndarray  # (N, r+1, r+1)
    samples: int

    @property
    def matrix(self) -> np.ndarray:
        """The stacked T_j[:, :r], N(r+1) × r: it stands for W in every norm."""
        n, k, _ = self.triangles.shape
        return self.triangles[:, :, :-1].reshape(n * k, k - 1)

    @property
    def rhs(self) -> np.ndarray:
        n, k, _ = self.triangles.shape
        return self.triangles[:, :, -1].reshape(n * k)

    def joint_residuals(self, beta: np.ndarray) -> np.ndarray:
        """‖W_j β − y_j‖² per joint j."""
        residual = self.triangles[:, :, :-1] @ beta - self.triangles[:, :, -1]
        return np.sum(residual**2, axis=1)

    def rms(self, beta: np.ndarray) -> np.ndarray:
        """RMS over the samples of τ_j − (Y_b β)_j per joint."""
        return np.sqrt(self.joint_residuals(beta) / self.samples)


def compress(y_b: np.ndarray, tau: np.ndarray) -> Compressed:
    """Per joint the triangle T_j of [W_j y_j] (see :class:`Compressed`) from Y_b as (N, r, S)
    and τ as (S, N): scipy's QR, mode 'r' (Householder, backward stable, no Q formed;
    about 4× faster than forming W's Q)."""
    import scipy.linalg

    n, r, s = y_b.shape
    triangles = np.zeros((n, r + 1, r + 1))
    for j in range(n):
        block = np.empty((r + 1, s))
        block[:r] = y_b[j]
        block[r] = tau[:, j]
        block = block.T  # Fortran order: LAPACK's layout, no copy inside scipy
        (t_j,) = scipy.linalg.qr(block, mode="r", overwrite_a=True, check_finite=False)
        rows = min(s, r + 1)
        triangles[j, :rows] = t_j[:rows]
    return Compressed(triangles, s)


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
    compressed: Compressed | None = field(default=None, repr=False, compare=False)
    regressor: np.ndarray | None = field(default=None, repr=False, compare=False)  # (N, r, S)
    torques: np.ndarray | None = field(default=None, repr=False, compare=False)  # (S, N)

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
    progress: Callable[[int], object] | None = None,
) -> np.ndarray:
    """Y_b at every sample as (N, r, S) (entry (i, j) over time contiguous); evaluated in
    batches of :data:`CHUNK` samples, ``progress(samples)`` after each."""
    s = q.shape[0]
    out = np.empty((model.robot.dof, model.base.count, s))
    for start in range(0, s, CHUNK):
        stop = min(s, start + CHUNK)
        out[:, :, start:stop] = model.base_regressor_columns(
            q[start:stop], qd[start:stop], qdd[start:stop]
        )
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
            for j in range(n):  # joint by joint: half the time of one call (cache), same result
                y_b[j] = low_pass(y_b[j], axis=-1)
            inflation = low_pass.correlation_length()
        packed = compress(y_b, tau)
        w, y = packed.matrix, packed.rhs
        beta, inverse, condition, scaled_condition = _solve(w, y, names)
        squares = packed.joint_residuals(beta)
        dof = s * n - inflation * r  # independent equations left by the fit
        if dof <= 0:
            raise ValueError(
                f"{s} samples (noise correlated over {inflation:.3g}) cannot determine {r} base parameters"
            )
        noise = np.sqrt(inflation * squares / (dof / n))
        if weighted:
            floor = max(float(np.max(noise)) * 1e-9, np.finfo(float).tiny)
            row_weights = np.repeat(1.0 / np.maximum(noise, floor), r + 1)
            wl, yl = w * row_weights[:, None], y * row_weights
            beta, inverse, condition, scaled_condition = _solve(wl, yl, names)
            sigma2 = float(np.sum((yl - wl @ beta) ** 2) / dof)
            squares = packed.joint_residuals(beta)
        else:
            sigma2 = float(np.sum(squares) / dof)
        covariance = inflation * sigma2 * inverse
        std = np.sqrt(np.maximum(np.diag(covariance), 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            relative = np.where(beta != 0, 100.0 * std / np.abs(beta), np.inf)
        nominal = packed.rms(np.asarray(model.base.values, dtype=float))
    return Estimate(
        beta=beta,
        covariance=covariance,
        std=std,
        relative_std=relative,
        residual_rms=np.sqrt(squares / s),
        nominal_rms=nominal,
        noise=noise,
        condition=condition,
        scaled_condition=scaled_condition,
        samples=s,
        equations=s * n,
        weighted=weighted,
        correlation=inflation,
        compressed=packed,
        regressor=y_b,
        torques=tau,
    )
