"""Excitation trajectories: periodic joint motions that make the base parameters identifiable.

Each joint follows a finite Fourier series (Swevers, Ganseman, Tükel, De Schutter & Van
Brussel 1997, "Optimal robot excitation and identification"), with ω_l = 2π l f₀:

    q_j(t)  = q_j0 + Σ_l ( a_jl / ω_l · sin(ω_l t) − b_jl / ω_l · cos(ω_l t) )
    q̇_j(t)  =        Σ_l ( a_jl · cos(ω_l t) + b_jl · sin(ω_l t) )
    q̈_j(t)  =        Σ_l ω_l ( −a_jl · sin(ω_l t) + b_jl · cos(ω_l t) ),   l = 1..L.

It is periodic with period 1/f₀, so a log of K periods can be averaged per period. q, q̇
and q̈ are linear in the coefficients x = (q_j0, a_jl, b_jl), so the joint limits on a
grid over one period are linear constraints G x ≤ h. The coefficients maximise

    log det (W̃ᵀ W̃),   W̃ = W D⁻¹,

with W the base regressor stacked over the grid and D its column norms (so that units and
scales do not count): the volume of the confidence ellipsoid of the column-scaled
estimate, smooth where the condition number is not (FloBaRoID moved from the condition
number to log-det for that reason). Both are reported, next to the median of random
feasible trajectories of the same length (single draws vary 5–20×).

Limits come from the robot file (``Link.limits``); a safety margin is kept inside them,
and the result is checked on a grid ten times finer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .model import Robot

MARGIN = 0.05  # fraction of each limit kept free (of the range for positions)
GRID_PER_HARMONIC = 40  # constraint grid points per period of the highest harmonic
OBSERVATIONS = 120  # grid points over one period for the observation matrix
RANDOM_DRAWS = 9
STEP = 1e-6  # finite-difference step of the objective's gradient (coefficients in SI units)


class LimitError(ValueError):
    """Joints without the limits an excitation needs."""


@dataclass(frozen=True)
class JointLimits:
    """Per degree of freedom (coordinate order): position range, max speed, max acceleration."""

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


def joint_limits(
    robot: Robot,
    position: tuple[float, float] | None = None,
    velocity: float | None = None,
    acceleration: float | None = None,
) -> JointLimits:
    """The robot file's limits, completed by the given defaults; raise :class:`LimitError`
    naming every joint that still lacks one."""
    lower, upper, speed, accel = [], [], [], []
    missing: dict[str, list[str]] = {"q": [], "qd": [], "qdd": []}
    for k, i in enumerate(robot.coordinate_links):
        limits = robot.links[i].limits
        name = robot.joint_names[k]
        lo = limits.lower if limits is not None else None
        hi = limits.upper if limits is not None else None
        if lo is None or hi is None:
            if position is None:
                missing["q"].append(name)
                lo, hi = 0.0, 0.0
            else:
                lo, hi = position
        v = limits.velocity if limits is not None and limits.velocity is not None else velocity
        a = (
            limits.acceleration
            if limits is not None and limits.acceleration is not None
            else acceleration
        )
        if v is None:
            missing["qd"].append(name)
        if a is None:
            missing["qdd"].append(name)
        lower.append(lo)
        upper.append(hi)
        speed.append(v or 0.0)
        accel.append(a or 0.0)
    words = {"q": "position (q: [lower, upper])", "qd": "speed (qd)", "qdd": "acceleration (qdd)"}
    problems = [
        f"no {words[key]} limit for {', '.join(names)}" for key, names in missing.items() if names
    ]
    bad = [
        robot.joint_names[k]
        for k in range(robot.dof)
        if not (upper[k] > lower[k] and speed[k] > 0 and accel[k] > 0)
    ]
    if not problems and bad:
        problems.append(f"empty or non-positive limits for {', '.join(bad)}")
    if problems:
        raise LimitError(
            "; ".join(problems)
            + ": give them per link in the robot file (limits: {q: [lower, upper], qd: max_speed, "
            "qdd: max_acceleration}) or on the command line (--q-range, --qd-max, --qdd-max)"
        )
    return JointLimits(*(np.array(x, dtype=float) for x in (lower, upper, speed, accel)))


@dataclass(frozen=True)
class Fourier:
    """The series' shape: N joints, L harmonics of f₀ Hz. Coefficients x: (N, 2L + 1)."""

    joints: int
    harmonics: int
    base_frequency: float

    @property
    def period(self) -> float:
        return 1.0 / self.base_frequency

    def basis(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Matrices (S, 2L+1) with q_j = B_q x_j, q̇_j = B_qd x_j, q̈_j = B_qdd x_j."""
        t = np.asarray(t, dtype=float)[:, None]
        w = 2 * math.pi * self.base_frequency * np.arange(1, self.harmonics + 1)
        s, c = np.sin(w * t), np.cos(w * t)
        ones, zeros = np.ones((t.shape[0], 1)), np.zeros((t.shape[0], 1))
        q = np.hstack([ones, s / w, -c / w])
        qd = np.hstack([zeros, c, s])
        qdd = np.hstack([zeros, -w * s, w * c])
        return q, qd, qdd

    def states(self, x: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, q̇, q̈ as (S, N) at times t."""
        x = np.asarray(x, dtype=float).reshape(self.joints, 2 * self.harmonics + 1)
        bq, bqd, bqdd = self.basis(t)
        return bq @ x.T, bqd @ x.T, bqdd @ x.T


def limit_constraints(
    shape: Fourier, limits: JointLimits, t: np.ndarray, margin: float = MARGIN
) -> tuple[np.ndarray, np.ndarray]:
    """G, h with G x ≤ h ⇔ on the grid t, every joint within its limits less the margin."""
    bq, bqd, bqdd = shape.basis(t)
    n, width = shape.joints, 2 * shape.harmonics + 1
    rows, bounds = [], []
    span = limits.upper - limits.lower
    for j in range(n):

        def block(b: np.ndarray, j: int = j) -> np.ndarray:
            out = np.zeros((b.shape[0], n * width))
            out[:, j * width : (j + 1) * width] = b
            return out

        hi = limits.upper[j] - margin * span[j]
        lo = limits.lower[j] + margin * span[j]
        v = (1 - margin) * limits.velocity[j]
        a = (1 - margin) * limits.acceleration[j]
        for matrix, bound in ((bq, hi), (-bq, -lo), (bqd, v), (-bqd, v), (bqdd, a), (-bqdd, a)):
            rows.append(block(matrix))
            bounds.append(np.full(matrix.shape[0], bound))
    return np.vstack(rows), np.concatenate(bounds)


@dataclass(frozen=True)
class Excitation:
    """The optimised trajectory and how good it is."""

    shape: Fourier
    coefficients: np.ndarray  # (N, 2L + 1)
    condition: float  # of the column-scaled observation matrix
    log_det: float
    random_condition: float  # median over random feasible trajectories
    random_log_det: float
    overshoot: float  # largest excess over a limit (without margin) on the fine grid, ≥ 0
    iterations: int


def _scaled_singular_values(model, shape: Fourier, x: np.ndarray, t: np.ndarray) -> np.ndarray:
    q, qd, qdd = shape.states(x, t)
    columns = model.base_regressor_columns(q, qd, qdd)  # (N, r, S)
    w = np.moveaxis(columns, 1, -1).reshape(-1, columns.shape[1])
    norms = np.linalg.norm(w, axis=0)
    norms[norms == 0] = 1.0
    return np.linalg.svd(w / norms, compute_uv=False)


def measures(model, shape: Fourier, x: np.ndarray, t: np.ndarray) -> tuple[float, float]:
    """(condition number, log det W̃ᵀW̃) of the column-scaled observation matrix."""
    s = _scaled_singular_values(model, shape, x, t)
    if s[-1] <= 0:
        return math.inf, -math.inf
    return float(s[0] / s[-1]), float(2 * np.sum(np.log(s)))


def _random_feasible(
    shape: Fourier, g: np.ndarray, h: np.ndarray, center: np.ndarray, rng: np.random.Generator
) -> np.ndarray:
    """Random coefficients (amplitudes ∝ 1/l), scaled down until G x ≤ h."""
    n, width = shape.joints, 2 * shape.harmonics + 1
    x = rng.normal(size=(n, width))  # velocity amplitudes a_jl, b_jl
    x[:, 0] = 0.0
    base = np.zeros((n, width))
    base[:, 0] = center
    direction = x.ravel()
    slack = h - g @ base.ravel()
    growth = g @ direction
    with np.errstate(divide="ignore"):
        factor = np.min(np.where(growth > 0, slack / growth, np.inf))
    return (base.ravel() + 0.999 * factor * direction).reshape(n, width)


def optimise(
    model,
    limits: JointLimits,
    harmonics: int = 5,
    base_frequency: float = 0.1,
    seed: int = 0,
    max_iterations: int = 60,
) -> Excitation:
    """Maximise log det of the column-scaled observation matrix within the limits (SLSQP).

    Start from the best of :data:`RANDOM_DRAWS` random feasible trajectories; the gradient
    by forward differences, all (2L + 1) N perturbed trajectories evaluated in one batch.
    """
    import scipy.optimize
    from threadpoolctl import threadpool_limits

    n = model.robot.dof
    shape = Fourier(n, harmonics, base_frequency)
    width = 2 * harmonics + 1
    grid = np.linspace(0, shape.period, GRID_PER_HARMONIC * harmonics, endpoint=False)
    observe = np.linspace(0, shape.period, OBSERVATIONS, endpoint=False)
    g, h = limit_constraints(shape, limits, grid)
    center = 0.5 * (limits.lower + limits.upper)
    rng = np.random.default_rng(seed)
    with threadpool_limits(limits=1):
        draws = [_random_feasible(shape, g, h, center, rng) for _ in range(RANDOM_DRAWS)]
        scored = [measures(model, shape, x, observe) for x in draws]
        random_condition = float(np.median([c for c, _ in scored]))
        random_log_det = float(np.median([d for _, d in scored]))
        start = draws[int(np.argmax([d for _, d in scored]))].ravel()

        best = [float(-max(d for _, d in scored)), start.copy()]

        def value(x: np.ndarray) -> float:
            _, log_det = measures(model, shape, x, observe)
            f = -log_det if math.isfinite(log_det) else 1e30
            if f < best[0] and np.all(g @ x <= h):  # SLSQP's iterates may leave the limits
                best[0], best[1] = f, x.copy()
            return f

        def gradient(x: np.ndarray) -> np.ndarray:
            # all perturbed trajectories in one regressor evaluation
            bq, bqd, bqdd = shape.basis(observe)
            s = observe.size
            xs = np.repeat(x[None, :], x.size + 1, axis=0)
            xs[1:] += STEP * np.eye(x.size)
            coeffs = xs.reshape(-1, n, width)
            q = np.einsum("sw,knw->ksn", bq, coeffs).reshape(-1, n)
            qd = np.einsum("sw,knw->ksn", bqd, coeffs).reshape(-1, n)
            qdd = np.einsum("sw,knw->ksn", bqdd, coeffs).reshape(-1, n)
            columns = model.base_regressor_columns(q, qd, qdd)  # (N, r, (K+1) S)
            r = columns.shape[1]
            values = np.empty(x.size + 1)
            for k in range(x.size + 1):
                block = columns[:, :, k * s : (k + 1) * s]
                w = np.moveaxis(block, 1, -1).reshape(-1, r)
                norms = np.linalg.norm(w, axis=0)
                norms[norms == 0] = 1.0
                sv = np.linalg.svd(w / norms, compute_uv=False)
                values[k] = -2 * np.sum(np.log(np.maximum(sv, 1e-300)))
            return (values[1:] - values[0]) / STEP

        result = scipy.optimize.minimize(
            value,
            start,
            jac=gradient,
            method="SLSQP",
            constraints=[{"type": "ineq", "fun": lambda x: h - g @ x, "jac": lambda x: -g}],
            options={"maxiter": max_iterations, "ftol": 1e-6},
        )
        # the best feasible point evaluated (SLSQP's last iterate may be infeasible or, on
        # its merit function, worse); then no overshoot on a fine grid without the margin
        x = best[1]
        if float(np.max(g @ x - h)) > 0:
            x = _shrink(x, shape, center, g, h)
        fine = np.linspace(0, shape.period, 10 * GRID_PER_HARMONIC * harmonics, endpoint=False)
        g_fine, h_fine = limit_constraints(shape, limits, fine, margin=0.0)
        overshoot = max(0.0, float(np.max(g_fine @ x - h_fine)))
        condition, log_det = measures(model, shape, x, observe)
    return Excitation(
        shape=shape,
        coefficients=x.reshape(n, width),
        condition=condition,
        log_det=log_det,
        random_condition=random_condition,
        random_log_det=random_log_det,
        overshoot=overshoot,
        iterations=int(result.nit),
    )


def _shrink(x: np.ndarray, shape: Fourier, center: np.ndarray, g, h) -> np.ndarray:
    """The oscillating part scaled down (about the centre) until G x ≤ h."""
    width = 2 * shape.harmonics + 1
    base = np.zeros((shape.joints, width))
    base[:, 0] = center
    direction = x - base.ravel()
    slack = h - g @ base.ravel()
    growth = g @ direction
    with np.errstate(divide="ignore"):
        factor = min(1.0, float(np.min(np.where(growth > 0, slack / growth, np.inf))))
    return base.ravel() + 0.999 * factor * direction


def trajectory_csv(excitation: Excitation, rate: float, periods: int) -> str:
    """CSV ``t, q1..qN, qd1..qN, qdd1..qdN`` over ``periods`` periods at ``rate`` Hz."""
    shape = excitation.shape
    count = round(periods * shape.period * rate)
    t = np.arange(count) / rate
    q, qd, qdd = shape.states(excitation.coefficients, t)
    n = shape.joints
    header = ["t"] + [f"{p}{j + 1}" for p in ("q", "qd", "qdd") for j in range(n)]
    table = np.hstack([t[:, None], q, qd, qdd])
    lines = [",".join(header)] + [",".join(repr(float(v)) for v in row) for row in table]
    return "\n".join(lines) + "\n"


def plot_trajectory(excitation: Excitation, limits: JointLimits, names: tuple[str, ...]) -> bytes:
    """PNG: q, q̇ and q̈ of each joint over one period, with its limits (dashed)."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shape = excitation.shape
    t = np.linspace(0, shape.period, 2000)
    q, qd, qdd = shape.states(excitation.coefficients, t)
    n = shape.joints
    figure, axes = plt.subplots(n, 3, figsize=(12, 1.7 * n + 0.8), sharex=True, squeeze=False)
    for j in range(n):
        rows = (
            (q[:, j], (limits.lower[j], limits.upper[j]), "q"),
            (qd[:, j], (-limits.velocity[j], limits.velocity[j]), "qd"),
            (qdd[:, j], (-limits.acceleration[j], limits.acceleration[j]), "qdd"),
        )
        for k, (values, (lo, hi), label) in enumerate(rows):
            axis = axes[j][k]
            axis.plot(t, values, lw=0.9)
            axis.axhline(lo, color="grey", ls="--", lw=0.7)
            axis.axhline(hi, color="grey", ls="--", lw=0.7)
            axis.set_ylabel(f"{label} {names[j]}")
    for k in range(3):
        axes[-1][k].set_xlabel("t [s]")
    figure.suptitle(
        f"excitation: condition number {excitation.condition:.3g} "
        f"(random median {excitation.random_condition:.3g})"
    )
    figure.tight_layout()
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=90, metadata={"Software": None})
    plt.close(figure)
    return buffer.getvalue()
