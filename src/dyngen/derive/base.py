"""Base parameters: the identifiable linear combinations of the standard parameters.

Found numerically (after Gautier 1990): Y is stacked at random states into W; scanning
its columns in :func:`scan_order` (Khalil's kept parameters first), a column that is not a
combination of the ones kept before it is independent (Gram–Schmidt; the same rank as QR
with column pivoting, but a canonical choice). The others are combinations Y_d = Y_b K, so Y π = Y_b β with the
base parameters β = π_b + K π_d.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from ..expr import Expr, evaluate_batch
from ..kinematics import Symbols
from ..model import JointType, Robot
from .regressor import LINK_PARAMETERS, ParameterLayout

SAMPLES = 40  # random states stacked into W
SEED = 20260101  # fixed: the output must not depend on the run
ZERO_COLUMN = 1e-10  # a column this small relative to the largest is zero (round-off only)
INDEPENDENCE_TOLERANCE = (
    1e-8  # relative residual below which a column is a combination of earlier ones
)
DIGITS = 10  # K is rounded so that round-off of the factorisation cannot change the output


@dataclass(frozen=True)
class BaseParameters:
    """β = E π with E = [1 on the independent columns, K on the dependent ones]."""

    independent: tuple[int, ...]  # indices into the standard parameters, ascending
    combination: tuple[tuple[float, ...], ...]  # E, r × P
    values: tuple[float, ...]  # β of the robot file

    @property
    def count(self) -> int:
        return len(self.independent)

    def names(self) -> list[str]:
        return [f"b{j + 1}" for j in range(self.count)]

    def describe(self, standard_names: Sequence[str]) -> list[str]:
        """One line per base parameter, e.g. ``b3 = I_zz2 + I_zz3 + 0.4318*mc_x3``."""
        lines = []
        for j, row in enumerate(self.combination):
            terms = []
            for k, coefficient in enumerate(row):
                if coefficient == 0.0:
                    continue
                sign = "-" if coefficient < 0 else "+"
                magnitude = abs(coefficient)
                factor = "" if magnitude == 1.0 else f"{magnitude:.6g}*"
                terms.append((sign, f"{factor}{standard_names[k]}"))
            text = " ".join(f"{s} {t}" for s, t in terms).lstrip("+ ")
            if text.startswith("- "):
                text = "-" + text[2:]
            lines.append(f"b{j + 1} = {text}")
        return lines


def observation_matrix(robot: Robot, y: Sequence[Sequence[Expr]]):
    """W: the regressor stacked at SAMPLES seeded random states, (SAMPLES·N) × P."""
    import numpy as np

    n, p = robot.dof, len(y[0])
    rng = np.random.default_rng(SEED)
    values: dict[str, np.ndarray] = {}
    for i, joint in enumerate(robot.joints):
        span = np.pi if joint is JointType.REVOLUTE else 1.0
        values[f"q{i}"] = rng.uniform(-span, span, SAMPLES)
        values[f"qd{i}"] = rng.uniform(-3.0, 3.0, SAMPLES)
        values[f"qdd{i}"] = rng.uniform(-3.0, 3.0, SAMPLES)
    for k, param in enumerate(robot.parameters):
        values[f"param{k}"] = np.full(SAMPLES, param.default)
    columns = evaluate_batch([e for row in y for e in row], values)
    w = np.empty((SAMPLES, n, p))
    for i in range(n):
        for k in range(p):
            w[:, i, k] = columns[i * p + k]
    return w.reshape(SAMPLES * n, p)


#: Within a link's ten (m, mc_x, mc_y, mc_z, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz): the
#: parameters Khalil's regrouping keeps, and those it folds into others (Khalil & Dombre,
#: *Modeling, Identification and Control of Robots*, §12.5), as offsets in the block.
KHALIL_KEPT = tuple(
    LINK_PARAMETERS.index(name) for name in ("I_xx", "I_xy", "I_xz", "I_yz", "I_zz", "mc_x", "mc_y")
)  # XX, XY, XZ, YZ, ZZ, MX, MY
KHALIL_FOLDED = tuple(LINK_PARAMETERS.index(name) for name in ("I_yy", "mc_z", "m"))  # YY, MZ, M


def scan_order(layout: ParameterLayout) -> list[int]:
    """The order in which columns are offered as independent: every link's XX, XY, XZ, YZ,
    ZZ, MX, MY (link 1 first), then the joints' I_a, F_v, F_c⁺, F_c⁻, then every link's YY,
    MZ, M. Khalil's rules eliminate exactly the last group, so the combinations come out as
    his (XXR = XX − YY + …, MXR = MX + a·M …, ZZR = ZZ + …) with coefficients of the size
    of the geometry, instead of pivots such as 2426.65·I_yy3 that scanning m first gives
    on the PUMA 560 (a 1/a² blow-up).
    """
    order = [layout.link_index(i, k) for i in range(layout.links) for k in KHALIL_KEPT]
    order += list(range(layout.count)[layout.joint_parameters])
    order += [layout.link_index(i, k) for i in range(layout.links) for k in KHALIL_FOLDED]
    return order


def independent_columns(w, tolerance: float = INDEPENDENCE_TOLERANCE) -> list[int]:
    """The columns of W kept as independent, scanned in standard-parameter order.

    Column k is kept when the part of it orthogonal to the columns already kept is larger
    than ``tolerance`` times its norm (modified Gram–Schmidt, twice for stability). The
    scan order makes the choice canonical: unlike the pivots of a QR factorisation, it
    cannot flip between machines when columns tie exactly (equal columns are common:
    a1 = 1 m makes m1 and m c_x1 identical), since dependent residuals are ~1e-15 and
    independent ones orders of magnitude above the tolerance.
    """
    import numpy as np

    basis: list = []
    kept: list[int] = []
    largest = float(np.linalg.norm(w, axis=0).max(initial=0.0))
    for k in range(w.shape[1]):
        column = w[:, k]
        norm = float(np.linalg.norm(column))
        if norm <= ZERO_COLUMN * largest:  # a column of round-off: the parameter has no effect
            continue
        v = column / norm
        for _ in range(2):
            for b in basis:
                v = v - (b @ v) * b
        residual = float(np.linalg.norm(v))
        if residual > tolerance:
            basis.append(v / residual)
            kept.append(k)
    return kept


def _round(x: float) -> float:
    if abs(x) < 1e-10:
        return 0.0
    return float(f"{x:.{DIGITS}g}")


def base_parameters(
    robot: Robot, sym: Symbols, y: Sequence[Sequence[Expr]], pi: Sequence[float]
) -> BaseParameters:
    """Base parameters of ``robot`` from its regressor ``y`` (see the module docstring)."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        return _base_parameters(robot, y, pi)


def _base_parameters(
    robot: Robot, y: Sequence[Sequence[Expr]], pi: Sequence[float]
) -> BaseParameters:
    import numpy as np

    p = len(pi)
    w = observation_matrix(robot, y)
    order = scan_order(ParameterLayout.of(robot))
    independent = sorted(order[k] for k in independent_columns(w[:, order]))
    rank = len(independent)
    dependent = [k for k in range(p) if k not in set(independent)]
    # K from column-scaled W (the columns' sizes differ by 1e4), so that it is accurate far
    # below the rounding to DIGITS digits and the output cannot depend on the BLAS
    scale = np.linalg.norm(w, axis=0)
    scale[scale == 0.0] = 1.0
    w_b = w[:, independent]
    if dependent:
        scaled = np.linalg.lstsq(
            w_b / scale[independent], w[:, dependent] / scale[dependent], rcond=None
        )[0]
        k_matrix = scaled / scale[independent][:, None] * scale[dependent][None, :]
    else:
        k_matrix = np.zeros((rank, 0))
    residual = np.abs(w[:, dependent] - w_b @ k_matrix).max() if dependent else 0.0
    if residual > 1e-6 * max(1.0, np.abs(w).max()):
        raise ArithmeticError(
            f"base parameters: dependent columns not reproduced (residual {residual:.3g})"
        )
    e = np.zeros((rank, p))
    for j, k in enumerate(independent):
        e[j, k] = 1.0
    for c, k in enumerate(dependent):
        e[:, k] = k_matrix[:, c]
    combination = tuple(tuple(_round(x) for x in row) for row in e)
    beta = tuple(float(sum(c * v for c, v in zip(row, pi, strict=True))) for row in combination)
    return BaseParameters(tuple(independent), combination, beta)
