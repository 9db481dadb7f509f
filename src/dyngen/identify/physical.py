"""Physically consistent estimates: the weighted least-squares fit over the standard
parameters π, constrained to what rigid bodies and drives can have, solved as a
semidefinite program by Clarabel (an interior-point conic solver, called directly).

    minimise   ‖W (Y π − τ)‖ / ‖W τ‖ + ½ λ ‖N ᵀ S⁻¹ (π − π₀)‖²
    subject to J_i(π) ⪰ 0 per link i                           (``full``)
               or  M_i(π) ⪰ 0 per link i                       (``semidefinite``)
               I_a, F_v, F_c⁺, F_c⁻ ≥ 0 per joint

Y π = Y_b E π (E the base-parameter combination), so the data term only sees E π and is
evaluated from the per-joint QR triangles of :class:`~.estimation.Compressed`:
‖W_j (Y_b β − τ)_j‖² = w_j² ‖T_j[:, :r] β − T_j[:, r]‖², whatever the number of samples;
its matrix is compressed once more to p × p by QR. W = diag(w_j) weights joint j's rows
(1, or 1/σ_j with ``--weighted``).

The residual enters as a norm (a second-order cone, t ≥ ‖·‖), not squared: its minimiser
is the same, but the solver's tolerance then applies to the residual itself rather than to
its square, and at an exact fit (a noise-free log of a physical robot) the norm's kink
keeps a small pull from moving the fit at all. The pull towards the nominal π₀ (in the
scales S of :func:`~.consistency.parameter_scales`) fixes what the log cannot identify: it
acts only in the null space N of E S, the directions the torques do not depend on, so
that it biases no identified combination, not even a poorly excited one (a squared
residual with a pull in every direction, at 1e-6 of the data's mean curvature, moved the
PUMA's weakest combinations enough for 0.2–1 % torque errors from a noise-free log).

J_i = [[Σ, h], [hᵀ, m]] with Σ = ½ tr(I_O)·1 − I_O, h = m c (Wensing, Kim & Slotine 2017,
"Linear matrix inequalities for physically consistent inertial parameter identification"):
J ⪰ 0 ⇔ m ≥ 0, I_C ⪰ 0 and the triangle inequalities of I_C's principal moments. The
spatial inertia M_i = [[I_O, S(h)], [S(h)ᵀ, m·1]] ⪰ 0 ⇔ m ≥ 0 and I_C ⪰ 0 only. A massless
link (J = 0) satisfies both: no margin forces mass onto it. The interior-point solution
meets the cones to the solver's tolerance (1e-10); what the log cannot see is then moved
back to its nominal value as far as the cones allow (no torque changes), and every link is
projected onto its cone in the centre-of-mass frame with a relative margin of 1e-12 (see
:func:`_project_body`), so that the loader's checks (1e-9 relative) always pass.
"""

from __future__ import annotations

import enum
import time
from dataclasses import dataclass

import numpy as np

from ..derive.regressor import ParameterLayout
from ..pipeline import IdentificationModel
from .consistency import parameter_scales
from .estimation import Estimate

PULL = 1e-6  # λ, in units of the residual norm relative to ‖W τ‖ per unit of x = S⁻¹ π
MARGIN = 1e-12  # relative floor of I_C's (or Σ_C's) eigenvalues: see _project_body
BOUNDARY = 1e-6  # a rotor inertia or friction below this fraction of its scale: 0
RESIDUE = 1e-9  # a link's mass and inertia below this fraction of the robot's largest: 0
# Clarabel's defaults but 100× tighter tolerances (1e-10): the problem is small (p ≤ ~150
# variables) and each further iteration costs about a millisecond
SOLVER_SETTINGS: dict[str, object] = {
    "verbose": False,
    "max_iter": 200,
    "tol_gap_abs": 1e-10,
    "tol_gap_rel": 1e-10,
    "tol_feas": 1e-10,
}
ACCEPTED = ("Solved", "AlmostSolved")


class Consistency(str, enum.Enum):
    """What the identified parameters are constrained to (``--consistency``)."""

    FULL = "full"
    SEMIDEFINITE = "semidefinite"
    NONE = "none"

    def describe(self) -> str:
        if self is Consistency.FULL:
            return (
                "per link the pseudo-inertia J = [[tr(I_O)/2 - I_O, m c], [m c^T, m]] >= 0 (mass, "
                "inertia and triangle inequality), rotor inertia and friction >= 0"
            )
        if self is Consistency.SEMIDEFINITE:
            return (
                "per link the spatial inertia >= 0 (mass and inertia; the triangle inequality "
                "is not enforced), rotor inertia and friction >= 0"
            )
        return "none (least squares; negative rotor inertia and friction written as 0)"


class ConsistencyError(ValueError):
    """The solver found no physically consistent estimate."""


@dataclass(frozen=True)
class ConsistentFit:
    """The consistent standard parameters and how they were found."""

    pi: np.ndarray
    mode: Consistency
    residual_rms: np.ndarray  # per joint, τ − Y_b E π (of the filtered torques if filtered)
    least_squares_rms: np.ndarray  # per joint, τ − Y_b β̂ of the plain least squares
    status: str
    iterations: int
    seconds: float
    joint_weights: np.ndarray  # w_j of the objective (1, or 1/σ_j when weighted)

    @property
    def cost(self) -> np.ndarray:
        """Per joint, the relative increase of the residual RMS over least squares."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(
                self.least_squares_rms > 0,
                self.residual_rms / self.least_squares_rms - 1.0,
                0.0,
            )

    def costly_joints(self, threshold: float) -> list[int]:
        """Joints whose residual consistency raises by more than ``threshold`` (relative).

        Measured in the objective's own terms: joint j's weighted RMS w_j rms_j against
        the larger of its least-squares value and the RMS over all joints of those, so that
        a joint the objective barely counts (a wrist with torques 100× smaller than the
        shoulder's, unweighted) is not flagged for a change far below every other joint's
        residual.
        """
        consistent = self.joint_weights * self.residual_rms
        plain = self.joint_weights * self.least_squares_rms
        reference = np.maximum(plain, float(np.sqrt(np.mean(plain**2))))
        return [int(j) for j in np.flatnonzero(consistent > (1.0 + threshold) * reference)]


# --------------------------------------------------------------------------------------------
# the link matrices as linear maps of a link's ten parameters (m, h, I_O upper triangle)


def pseudo_inertia(p: np.ndarray, length: float = 1.0) -> np.ndarray:
    """D J D for one link's (m, hx, hy, hz, ixx, ixy, ixz, iyy, iyz, izz), D = diag(1, 1, 1, ℓ).

    The congruence by D (ℓ > 0 a length) keeps J ⪰ 0 equivalent and brings m ℓ² and ℓ h to
    the size of the inertias, which conditions the solver's cone.
    """
    m, hx, hy, hz, ixx, ixy, ixz, iyy, iyz, izz = p
    i_o = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    j = np.empty((4, 4))
    j[:3, :3] = 0.5 * np.trace(i_o) * np.eye(3) - i_o
    j[:3, 3] = j[3, :3] = length * np.array([hx, hy, hz])
    j[3, 3] = length**2 * m
    return j


def from_pseudo_inertia(j: np.ndarray) -> np.ndarray:
    """The inverse of :func:`pseudo_inertia` (ℓ = 1): I_O = tr(Σ)·1 − Σ."""
    sigma = j[:3, :3]
    i_o = np.trace(sigma) * np.eye(3) - sigma
    h = j[:3, 3]
    return np.array([j[3, 3], *h, i_o[0, 0], i_o[0, 1], i_o[0, 2], i_o[1, 1], i_o[1, 2], i_o[2, 2]])


def spatial_inertia(p: np.ndarray, length: float = 1.0) -> np.ndarray:
    """D M D, M = [[I_O, S(h)], [S(h)ᵀ, m·1]] (S(h) x = h × x), D = diag(1, 1, 1, ℓ, ℓ, ℓ)."""
    m, hx, hy, hz, ixx, ixy, ixz, iyy, iyz, izz = p
    skew = np.array([[0.0, -hz, hy], [hz, 0.0, -hx], [-hy, hx, 0.0]])
    out = np.zeros((6, 6))
    out[:3, :3] = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]
    out[:3, 3:] = length * skew
    out[3:, :3] = length * skew.T
    out[3:, 3:] = length**2 * m * np.eye(3)
    return out


def _svec_map(matrix_of, size: int, length: float) -> np.ndarray:
    """G with svec(matrix_of(p)) = G p: Clarabel's PSD triangle (upper triangle by columns,
    off-diagonal entries times √2)."""
    rows, cols = np.triu_indices(size)
    order = np.lexsort((rows, cols))  # column by column
    rows, cols = rows[order], cols[order]
    factor = np.where(rows == cols, 1.0, np.sqrt(2.0))
    g = np.empty((rows.size, ParameterLayout.LINK_SIZE))
    for k in range(ParameterLayout.LINK_SIZE):
        unit = np.zeros(ParameterLayout.LINK_SIZE)
        unit[k] = 1.0
        g[:, k] = matrix_of(unit, length)[rows, cols] * factor
    return g


# --------------------------------------------------------------------------------------------
# the program


def _length_scale(p: np.ndarray) -> float:
    """√(tr Σ / m) of the nominal link (its radius of gyration about the origin), else 1."""
    m = p[ParameterLayout.MASS]
    ixx, iyy, izz = (p[k] for k in ParameterLayout.INERTIA_DIAGONAL)
    trace = 0.5 * (ixx + iyy + izz)  # tr Σ = ½ tr I_O
    if m > 0 and trace > 0:
        return float(np.sqrt(trace / m))
    return 1.0


def consistent_fit(
    model: IdentificationModel,
    result: Estimate,
    mode: Consistency = Consistency.FULL,
) -> ConsistentFit:
    """Solve the program above; raise :class:`ConsistencyError` when Clarabel fails."""
    import clarabel
    import scipy.linalg
    import scipy.sparse
    from threadpoolctl import threadpool_limits

    assert mode is not Consistency.NONE
    assert result.compressed is not None
    layout = ParameterLayout.of(model.robot)
    links, joints = layout.links, layout.dof
    e = np.asarray(model.base.combination, dtype=float)
    pi0 = np.asarray(model.standard, dtype=float)
    p = pi0.size
    if p != layout.count:
        raise ValueError(f"{p} standard parameters for {links} links and {joints} joints")
    scales = parameter_scales(model)
    packed = result.compressed
    rows = packed.triangles.shape[1]
    if result.weighted:
        floor = max(float(np.max(result.noise)) * 1e-9, np.finfo(float).tiny)
        weights = np.repeat(1.0 / np.maximum(result.noise, floor), rows)
    else:
        weights = np.ones(joints * rows)
    with threadpool_limits(limits=1):
        m_data = (weights[:, None] * packed.matrix) @ (e * scales)  # in x = S⁻¹ π
        b_data = weights * packed.rhs
        x0 = pi0 / scales
        # ‖M x − b‖ = ‖(R x − Qᵀ b, ρ)‖ with M = Q R (p × p) and ρ = ‖b − Q Qᵀ b‖
        q_factor, r_factor = np.linalg.qr(m_data)
        projected = q_factor.T @ b_data
        rho = float(np.sqrt(max(float(b_data @ b_data - projected @ projected), 0.0)))
        size = float(np.linalg.norm(b_data)) or 1.0  # the residual in units of ‖b‖
        unseen = scipy.linalg.null_space(e * scales)  # directions E π does not depend on
        pull = PULL * (unseen @ unseen.T)

        # variables z = (x, t); objective t + ½ zᵀ P z + qᵀ z; constraints s = b_c − A z ∈ K
        hessian = np.zeros((p + 1, p + 1))
        hessian[:p, :p] = pull
        gradient = np.zeros(p + 1)
        gradient[:p] = -pull @ x0
        gradient[p] = 1.0
        blocks: list[np.ndarray] = []
        offsets: list[np.ndarray] = []
        cones: list[object] = []
        cone = np.zeros((p + 2, p + 1))  # (t, R x − Qᵀ b, ρ) in the second-order cone
        cone[0, p] = -1.0
        cone[1 : p + 1, :p] = -r_factor / size
        blocks.append(cone)
        offsets.append(np.concatenate([[0.0], -projected / size, [rho / size]]))
        cones.append(clarabel.SecondOrderConeT(p + 2))
        cone_size = 4 if mode is Consistency.FULL else 6
        matrix_of = pseudo_inertia if mode is Consistency.FULL else spatial_inertia
        for i in range(links):
            block = layout.link(i)
            g = _svec_map(matrix_of, cone_size, _length_scale(pi0[block]))
            a = np.zeros((g.shape[0], p + 1))
            a[:, block] = -g * scales[block]
            blocks.append(a)
            offsets.append(np.zeros(g.shape[0]))
            cones.append(clarabel.PSDTriangleConeT(cone_size))
        drives, drive_count = layout.joint_parameters, layout.JOINT_SIZE * joints  # I_a, F ≥ 0
        joint_part = np.zeros((drive_count, p + 1))
        joint_part[:, drives] = -np.diag(scales[drives])
        blocks.append(joint_part)
        offsets.append(np.zeros(drive_count))
        cones.append(clarabel.NonnegativeConeT(drive_count))

        settings = clarabel.DefaultSettings()
        for key, value in SOLVER_SETTINGS.items():
            setattr(settings, key, value)
        start = time.perf_counter()
        solver = clarabel.DefaultSolver(
            scipy.sparse.triu(scipy.sparse.csc_matrix(hessian), format="csc"),
            gradient,
            scipy.sparse.csc_matrix(np.vstack(blocks)),
            np.concatenate(offsets),
            cones,
            settings,
        )
        solution = solver.solve()
        seconds = time.perf_counter() - start
        status = str(solution.status)
        if status not in ACCEPTED:
            raise ConsistencyError(
                f"the physically consistent fit failed: Clarabel {clarabel.__version__} stopped "
                f"with status {status} after {solution.iterations} iterations"
            )
        pi = np.asarray(solution.x)[:p] * scales
        pi = _toward_nominal(pi, pi0, scales, unseen, layout, mode)
        pi = _unseen_to_nominal(pi, pi0, e, layout, mode)
        pi = project(pi, layout, mode, scales)
    beta = e @ pi
    return ConsistentFit(
        pi=pi,
        mode=mode,
        residual_rms=packed.rms(beta),
        least_squares_rms=packed.rms(result.beta),
        status=status,
        iterations=int(solution.iterations),
        seconds=seconds,
        joint_weights=weights[::rows].copy(),
    )


def _feasible(p: np.ndarray, mode: Consistency) -> bool:
    """One link's parameters inside its cone, to round-off."""
    matrix = pseudo_inertia(p) if mode is Consistency.FULL else spatial_inertia(p)
    values = np.linalg.eigvalsh(matrix)
    return bool(values[0] >= -1e-12 * max(1.0, float(np.max(np.abs(values)))))


def _all_feasible(pi: np.ndarray, layout: ParameterLayout, mode: Consistency) -> bool:
    joints = pi[layout.joint_parameters]
    scale = max(1.0, float(np.max(np.abs(joints), initial=0.0)))
    return bool(np.all(joints >= -1e-12 * scale)) and all(
        _feasible(pi[layout.link(i)], mode) for i in range(layout.links)
    )


def _toward_nominal(
    pi: np.ndarray,
    pi0: np.ndarray,
    scales: np.ndarray,
    unseen: np.ndarray,
    layout: ParameterLayout,
    mode: Consistency,
) -> np.ndarray:
    """π + α d with d = S N Nᵀ S⁻¹ (π₀ − π), the largest α ∈ [0, 1] inside the cones.

    d lies in the null space of E: it changes no torque, only what the log cannot see,
    bringing that to its nominal value. The interior-point solution stays strictly inside
    the cones, so a nominal value on their boundary (no rotor, no friction, no mass) is
    otherwise reached only to the solver's tolerance (a planar arm identified from its own
    noise-free torques got a rotor of 0.024 kg m² split off its link's inertia).
    """
    d = scales * (unseen @ (unseen.T @ ((pi0 - pi) / scales)))
    if _all_feasible(pi + d, layout, mode):
        return pi + d
    low, high = 0.0, 1.0
    for _ in range(30):
        middle = 0.5 * (low + high)
        low, high = (
            (middle, high) if _all_feasible(pi + middle * d, layout, mode) else (low, middle)
        )
    return pi + low * d


def _unseen_to_nominal(
    pi: np.ndarray, pi0: np.ndarray, e: np.ndarray, layout: ParameterLayout, mode: Consistency
) -> np.ndarray:
    """Parameters the torques do not depend on at all (a zero column of E, such as the mass
    and first moments of a first link turning about the vertical) moved back to their
    nominal values, or as far towards them as their link's cone allows.

    This changes no torque. An interior-point solution stays strictly inside the cones, so
    without this a massless link's unseen mass came out 1e-2 kg (1e-4 at the tightest
    tolerance): the pull alone cannot bring it to the boundary. First moments go before
    masses, so that a mass can reach 0 once m c has.
    """
    pi = np.array(pi, dtype=float)
    unseen = [int(k) for k in np.flatnonzero(np.all(e == 0.0, axis=0))]

    def is_mass(k: int) -> bool:
        return not layout.is_joint_parameter(k) and layout.link_position(k)[1] == layout.MASS

    order = sorted(unseen, key=lambda k: (is_mass(k), k))
    for _ in range(2):
        for k in order:
            if pi[k] == pi0[k]:
                continue
            if layout.is_joint_parameter(k):  # rotor inertia or friction: ≥ 0
                pi[k] = max(pi0[k], 0.0)
                continue
            link, offset = layout.link_position(k)
            block = layout.link(link)
            here, there = pi[k], pi0[k]

            def at(
                fraction: float, block=block, offset=offset, here=here, there=there
            ) -> np.ndarray:
                trial = pi[block].copy()
                trial[offset] = here + fraction * (there - here)
                return trial

            low, high = 0.0, 1.0  # at(low) is feasible (it is the solution), at(high) maybe not
            if not _feasible(at(high), mode):
                for _ in range(40):  # bisection on the fraction of the way to the nominal value
                    middle = 0.5 * (low + high)
                    low, high = (middle, high) if _feasible(at(middle), mode) else (low, middle)
                high = low
            pi[block] = at(high)
    return pi


def project(
    pi: np.ndarray,
    layout: ParameterLayout,
    mode: Consistency,
    scales: np.ndarray | None = None,
) -> np.ndarray:
    """π moved onto the constraint set exactly (see the module docstring); with ``scales``,
    rotor inertias and friction below :data:`BOUNDARY` of their scale set to 0 (the
    interior point's distance from the bound I_a, F ≥ 0, not an estimate)."""
    pi = np.array(pi, dtype=float)
    masses = np.abs(pi[layout.every_link(layout.MASS)])
    mass_scale = float(np.max(masses, initial=0.0))
    for i in range(layout.links):
        block = layout.link(i)
        pi[block] = _project_body(pi[block], mode, RESIDUE * mass_scale)
    masses = np.abs(pi[layout.every_link(layout.MASS)])
    inertias = np.abs(
        np.concatenate([pi[layout.link(i)][layout.INERTIA] for i in range(layout.links)])
    )
    mass_scale = float(np.max(masses, initial=0.0))
    inertia_scale = float(np.max(inertias, initial=0.0))
    for i in range(layout.links):
        body = pi[layout.link(i)]
        if (
            abs(body[layout.MASS]) <= RESIDUE * mass_scale
            and np.max(np.abs(body[layout.INERTIA])) <= RESIDUE * inertia_scale
        ):
            pi[layout.link(i)] = 0.0
    drives = layout.joint_parameters
    pi[drives] = np.maximum(pi[drives], 0.0)
    if scales is not None:
        near = pi[drives] < BOUNDARY * scales[drives]
        pi[drives][near] = 0.0
    return pi


def _project_body(p: np.ndarray, mode: Consistency, no_mass: float) -> np.ndarray:
    """One link onto its cone, in the centre-of-mass frame where the loader checks it.

    m ≤ ``no_mass`` becomes 0 with h = 0 (J ⪰ 0 then needs m c = 0). Otherwise c = h / m,
    I_C = I_O − m(‖c‖² 1 − c cᵀ), and ``full``: Σ_C = ½ tr(I_C)·1 − I_C (J ⪰ 0 ⇔ Σ_C ⪰ 0
    for m > 0), ``semidefinite``: I_C itself, gets its eigenvalues raised to at least
    MARGIN · max(|λ|max, m ‖c‖²). That margin (1e-12) is 1e4 times the round-off of
    writing I_C back from I_O (about 1e-16 m ‖c‖², a cancellation when the COM is far from
    the origin and I_C small), so that the file's I_C passes the loader's checks, and it
    forces nothing onto a massless link (m = 0, I = 0 stays 0).
    """
    m = float(p[ParameterLayout.MASS])
    ixx, ixy, ixz, iyy, iyz, izz = p[ParameterLayout.INERTIA]
    i_o = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    if m <= no_mass:
        m, c = 0.0, np.zeros(3)
    else:
        c = p[ParameterLayout.FIRST_MOMENT] / m
    shift = m * (c @ c * np.eye(3) - np.outer(c, c))
    i_c = i_o - shift
    full = mode is Consistency.FULL
    target = 0.5 * np.trace(i_c) * np.eye(3) - i_c if full else i_c
    values, vectors = np.linalg.eigh(0.5 * (target + target.T))
    floor = MARGIN * max(float(np.max(np.abs(values))), m * float(c @ c))
    fixed = (vectors * np.maximum(values, floor)) @ vectors.T
    fixed = 0.5 * (fixed + fixed.T)
    i_c = np.trace(fixed) * np.eye(3) - fixed if full else fixed
    i_o = i_c + shift
    h = m * c
    return np.array([m, *h, i_o[0, 0], i_o[0, 1], i_o[0, 2], i_o[1, 1], i_o[1, 2], i_o[2, 2]])
