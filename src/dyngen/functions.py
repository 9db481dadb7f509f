"""The generated API: which functions exist, their arrays, and what they compute.

One table serves every target, so the C header, the NumPy module and the docs agree.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import NamedTuple

from .derive import Dynamics, Method
from .derive.base import BaseParameters
from .expr import Expr
from .optimise import Program, schedule

MATRIX, VECTOR, SCALAR = "matrix", "vector", "scalar"
REGRESSOR, BASE_REGRESSOR = "regressor", "base_regressor"  # N × P and N × r matrices
POSE, JACOBIAN, SPATIAL = "pose", "jacobian", "spatial"  # 4 × 4, 6 × N and 6 (frames)


#: A dimension of an output array: a count of the robot's (its degrees of freedom N, standard
#: parameters P, base parameters r) or a number.
DOF, STANDARD, BASE = "dof", "standard", "base"

#: Per output kind, its array's dimensions, row-major: the one table the C sizes and the
#: NumPy shapes are printed from (a SCALAR is returned, not written).
DIMENSIONS: dict[str, tuple[str | int, ...]] = {
    MATRIX: (DOF, DOF),
    VECTOR: (DOF,),
    SCALAR: (),
    REGRESSOR: (DOF, STANDARD),
    BASE_REGRESSOR: (DOF, BASE),
    POSE: (4, 4),
    JACOBIAN: (6, DOF),
    SPATIAL: (6,),
}


class Output(NamedTuple):
    """One output of a generated function: its name and what it holds.

    ``kind`` is MATRIX (N x N, row-major), VECTOR (N), SCALAR (returned, not written),
    REGRESSOR (N x P), BASE_REGRESSOR (N x r), POSE (4 x 4 row-major), JACOBIAN (6 x N
    row-major) or SPATIAL (6). Each target derives its array sizes, shapes and documentation
    from these pairs, so a function with several outputs of different kinds (the control
    terms B, h, T, J) needs nothing of its own in the emitters.
    """

    name: str
    kind: str


@dataclass(frozen=True)
class Function:
    """One generated function: its inputs, its outputs (written in argument order after the
    inputs in C; returned, as a tuple when there are several, in NumPy) and what it computes."""

    name: str
    summary: str
    inputs: tuple[str, ...]  # joint-space input arrays; "params" is appended for parametric robots
    outputs: tuple[Output, ...]  # the output arrays in argument order, or one SCALAR (returned)
    quantity: str | Callable[[Dynamics], object]  # attribute of Dynamics, or computes the value
    # (for several outputs: a tuple, one value per output)
    frame: str | None = None  # the frame a kinematics function is about

    def __post_init__(self) -> None:
        if not self.outputs or (
            len(self.outputs) > 1 and any(o.kind == SCALAR for o in self.outputs)
        ):
            raise ValueError(f"{self.name}: one scalar output, or one or more arrays")

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(o.name for o in self.outputs)

    @property
    def scalar(self) -> bool:
        """The function returns its one output (a SCALAR) instead of writing an array."""
        return self.outputs[0].kind == SCALAR


FUNCTIONS: tuple[Function, ...] = (
    Function(
        "mass_matrix",
        "Joint-space inertia matrix B(q), symmetric positive definite, motor inertias included",
        ("q",),
        (Output("B", MATRIX),),
        "mass_matrix",
    ),
    Function(
        "coriolis_matrix",
        "Coriolis/centrifugal matrix C(q, qd) from the Christoffel symbols "
        "of B, so that dB/dt - 2C is skew-symmetric",
        ("q", "qd"),
        (Output("C", MATRIX),),
        "coriolis_matrix",
    ),
    Function(
        "coriolis_vector",
        "Coriolis/centrifugal torques C(q, qd) qd",
        ("q", "qd"),
        (Output("c", VECTOR),),
        "coriolis_vector",
    ),
    Function("gravity", "Gravity torques G(q) = dU/dq", ("q",), (Output("G", VECTOR),), "gravity"),
    Function(
        "friction",
        "Joint friction tau_f = Fv qd + Fc+ (qd > 0), Fv qd - Fc- (qd < 0), 0 at qd = 0",
        ("qd",),
        (Output("f", VECTOR),),
        "friction",
    ),
    Function(
        "inverse_dynamics",
        "Joint torques tau = B(q) qdd + C(q, qd) qd + G(q) + tau_f(qd)",
        ("q", "qd", "qdd"),
        (Output("tau", VECTOR),),
        "inverse_dynamics",
    ),
    Function(
        "bias_torques",
        "Bias torques h = tau at qdd = 0: C(q, qd) qd + G(q) + tau_f(qd), in one pass "
        "(computed-torque control: tau = B(q) a + h)",
        ("q", "qd"),
        (Output("h", VECTOR),),
        "bias_torques",
    ),
    Function(
        "forward_dynamics",
        "Joint accelerations qdd solving B(q) qdd = tau - C(q, qd) qd - G(q) "
        "- tau_f(qd) by an unrolled square-root-free factorisation B = L^T D L (Featherstone's "
        "LTDL: no fill-in outside each joint's ancestors)",
        ("q", "qd", "tau"),
        (Output("qdd", VECTOR),),
        "forward_dynamics",
    ),
    Function(
        "kinetic_energy",
        "Kinetic energy T = 1/2 qd^T B(q) qd, motors included (J)",
        ("q", "qd"),
        (Output("T", SCALAR),),
        "kinetic_energy",
    ),
    Function(
        "potential_energy",
        "Potential energy U = -sum_i m_i g^T p_ci (J)",
        ("q",),
        (Output("U", SCALAR),),
        "potential_energy",
    ),
    Function(
        "regressor",
        "Regressor Y(q, qd, qdd) of the standard parameters, tau = Y pi, row-major "
        "N x NUM_STANDARD_PARAMETERS",
        ("q", "qd", "qdd"),
        (Output("Y", REGRESSOR),),
        "regressor",
    ),
    Function(
        "base_regressor",
        "Base regressor Yb(q, qd, qdd) of the base parameters, tau = Yb beta, row-major "
        "N x NUM_BASE_PARAMETERS",
        ("q", "qd", "qdd"),
        (Output("Yb", BASE_REGRESSOR),),
        "base_regressor",
    ),
)


def _derivatives(name: str) -> Callable[[Dynamics], object]:
    def compute(dynamics: Dynamics):
        from .derive import derivatives

        if dynamics.method is not Method.RECURSIVE:  # one route is enough: same values
            return None
        return _cached(dynamics, name, lambda: getattr(derivatives, name)(dynamics))

    return compute


def _cached(dynamics: Dynamics, key: str, compute: Callable[[], object]) -> object:
    """Per-derivation memo (the four functions of a frame share one kinematics pass)."""
    if key not in dynamics.memo:
        dynamics.memo[key] = compute()
    return dynamics.memo[key]


DERIVATIVE_FUNCTIONS: tuple[Function, ...] = (
    Function(
        "inverse_dynamics_derivatives",
        "Partial derivatives of tau(q, qd, qdd): dtau_dq[i*N + j] = d tau_i / d q_j and "
        "dtau_dqd[i*N + j] = d tau_i / d qd_j (d tau / d qdd is B); the Coulomb friction's "
        "derivative is taken as 0",
        ("q", "qd", "qdd"),
        (Output("dtau_dq", MATRIX), Output("dtau_dqd", MATRIX)),
        _derivatives("inverse_dynamics_derivatives"),
    ),
    Function(
        "forward_dynamics_derivatives",
        "Partial derivatives of qdd(q, qd, tau): dqdd_dq = -B^-1 dtau/dq and "
        "dqdd_dqd = -B^-1 dtau/dqd at qdd = forward_dynamics(q, qd, tau), through the "
        "L^T D L factorisation (d qdd / d tau is mass_matrix_inverse)",
        ("q", "qd", "tau"),
        (Output("dqdd_dq", MATRIX), Output("dqdd_dqd", MATRIX)),
        _derivatives("forward_dynamics_derivatives"),
    ),
    Function(
        "mass_matrix_inverse",
        "Inverse mass matrix B(q)^-1 (= d qdd / d tau), the full symmetric matrix, from the "
        "L^T D L factorisation of B",
        ("q",),
        (Output("Binv", MATRIX),),
        _derivatives("mass_matrix_inverse"),
    ),
)


def frame_functions(frame: str, symbol: str) -> tuple[Function, ...]:
    """The kinematics functions of one named frame; ``symbol`` is the frame's C-safe name."""

    def kinematics(dynamics: Dynamics):
        from .derive.frames import frame_kinematics

        return _cached(
            dynamics,
            f"frame:{frame}",
            lambda: frame_kinematics(dynamics.robot, dynamics.symbols, [frame])[0],
        )

    def part(attribute: str) -> Callable[[Dynamics], object]:
        def compute(dynamics: Dynamics):
            if dynamics.method is not Method.RECURSIVE:  # one route is enough: same values
                return None
            return getattr(kinematics(dynamics), attribute)

        return compute

    def control_terms(dynamics: Dynamics):
        # every route: the frame's kinematics are written in that route's graph, so B and h
        # share its sines, cosines and rotations; the route with fewer operations is kept
        frame_terms = kinematics(dynamics)
        return (dynamics.mass_matrix, dynamics.bias_torques, frame_terms.pose, frame_terms.jacobian)

    return (
        Function(
            f"pose_{symbol}",
            f"Pose of frame '{frame}' in the base frame: the 4 x 4 homogeneous transform "
            "T[r*4 + c], x_base = R x_frame + p",
            ("q",),
            (Output("T", POSE),),
            part("pose"),
            frame=frame,
        ),
        Function(
            f"jacobian_{symbol}",
            f"Geometric Jacobian of frame '{frame}', 6 x N row-major, rows [v; w]: the linear "
            "velocity of the frame's origin and the angular velocity, in base-frame axes",
            ("q",),
            (Output("J", JACOBIAN),),
            part("jacobian"),
            frame=frame,
        ),
        Function(
            f"jacobian_local_{symbol}",
            f"Geometric Jacobian of frame '{frame}' in the frame's own axes, 6 x N row-major, "
            "rows [v; w] (R^T times jacobian)",
            ("q",),
            (Output("J", JACOBIAN),),
            part("jacobian_local"),
            frame=frame,
        ),
        Function(
            f"jacobian_dot_qd_{symbol}",
            f"Jdot qd of frame '{frame}' in base-frame axes, [a; alpha]: the classical "
            "acceleration of the frame's origin and the angular acceleration at qdd = 0",
            ("q", "qd"),
            (Output("a", SPATIAL),),
            part("jacobian_dot_qd"),
            frame=frame,
        ),
        Function(
            f"control_terms_{symbol}",
            f"What an operational-space or impedance controller needs of frame '{frame}' each "
            "step, in one pass that computes the shared sines, cosines and rotations once: "
            "B(q) as mass_matrix, h = C(q, qd) qd + G(q) + tau_f(qd) as bias_torques, the "
            f"pose T as pose_{symbol} and the Jacobian J (6 x N, rows [v; w], base axes) as "
            f"jacobian_{symbol}",
            ("q", "qd"),
            (
                Output("B", MATRIX),
                Output("h", VECTOR),
                Output("T", POSE),
                Output("J", JACOBIAN),
            ),
            control_terms,
            frame=frame,
        ),
    )


INPUTS = {
    "q": "joint positions (rad for revolute joints, m for prismatic ones)",
    "qd": "joint velocities (rad/s or m/s)",
    "qdd": "joint accelerations (rad/s^2 or m/s^2)",
    "tau": "joint torques (N m) or forces (N)",
    "params": "runtime parameters of the robot file, in the order of its 'parameters:' mapping",
}


@dataclass(frozen=True)
class GeneratedFunction:
    spec: Function
    inputs: tuple[str, ...]  # spec.inputs, plus "params" for a robot with parameters
    program: Program
    method: Method  # the derivation route the program was written from


def _flatten(value) -> list[Expr]:
    if isinstance(value, Expr):
        return [value]
    if value and isinstance(value[0], tuple):
        return [e for row in value for e in row]
    return list(value)


def quantity(spec: Function, dynamics: Dynamics, base: BaseParameters | None):
    """The expressions a function computes, or None when this derivation does not provide them."""
    if spec.outputs[0].kind == BASE_REGRESSOR:
        if dynamics.regressor is None or base is None:
            return None
        return tuple(tuple(row[k] for k in base.independent) for row in dynamics.regressor)
    if callable(spec.quantity):
        return spec.quantity(dynamics)
    return getattr(dynamics, spec.quantity)


def program_for(spec: Function, dynamics: Dynamics, value) -> tuple[tuple[str, ...], Program]:
    sym = dynamics.symbols
    symbols = {"q": sym.q, "qd": sym.qd, "qdd": sym.qdd, "tau": sym.tau, "params": sym.params}
    inputs = spec.inputs + (("params",) if sym.params else ())
    values = value if len(spec.outputs) > 1 else (value,)
    outputs = {o.name: _flatten(v) for o, v in zip(spec.outputs, values, strict=True)}
    program = schedule(outputs, {name: symbols[name] for name in inputs})
    return inputs, program


FUNCTION_NAMES = tuple(f.name for f in FUNCTIONS)


def select_functions(text: str) -> tuple[str, ...]:
    """The function names of a comma-separated list (``--functions``), as given.

    Raises ValueError for an empty list; the names are checked against the functions the
    robot has (its frames' included) by :func:`dyngen.pipeline.function_specs`."""
    names = tuple(dict.fromkeys(n.strip() for n in text.split(",") if n.strip()))
    if not names:
        raise ValueError(f"no function named; choose from {', '.join(FUNCTION_NAMES)}")
    return names


def check_selection(names: Sequence[str], available: Sequence[str]) -> list[str]:
    """A message for each name in ``names`` that is not among ``available`` (did-you-mean)."""
    import difflib

    problems = []
    for name in names:
        if name not in available:
            close = difflib.get_close_matches(name, available, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            problems.append(f"unknown function {name!r}{hint}; choose from {', '.join(available)}")
    return problems


def generate_functions(
    derivations: list[Dynamics],
    base: BaseParameters | None = None,
    fallback: Dynamics | None = None,
    progress: Callable[[str], object] | None = None,
    specs: Sequence[Function] = FUNCTIONS,
    omit: frozenset[str] = frozenset(),
    only: tuple[str, ...] | None = None,
) -> list[GeneratedFunction]:
    """For each function, the program with the fewest operations among the derivations given.

    Every route computes the same quantities (the tests hold them to each other and to a
    numeric reference), so the choice affects only speed; ties go to the first route. A
    function none provides comes from ``fallback`` (the regressor, which only the recursive
    route writes), or is left out (the base regressor without base parameters). Functions
    named in ``omit`` are left out whatever the routes provide: forward dynamics when the
    model's B is structurally singular, decided once for all routes (see
    :func:`dyngen.pipeline.structurally_singular_joint`). ``only`` (``--functions``) keeps
    the named functions and schedules no other.
    """
    result = []
    for spec in specs:
        if spec.name in omit or (only is not None and spec.name not in only):
            continue
        if progress is not None:
            progress(spec.name)
        candidates = []
        for d in derivations:
            value = quantity(spec, d, base)
            if value is not None:
                candidates.append((program_for(spec, d, value), d.method))
        if not candidates and fallback is not None:
            value = quantity(spec, fallback, base)
            if value is not None:
                candidates.append((program_for(spec, fallback, value), fallback.method))
        if not candidates:
            continue
        (inputs, program), method = min(candidates, key=lambda c: c[0][1].operations)
        result.append(GeneratedFunction(spec, inputs, program, method))
    return result
