"""The generated API: which functions exist, their arrays, and what they compute.

One table serves every target, so the C header, the NumPy module and the docs agree.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from .derive import Dynamics, Method
from .derive.base import BaseParameters
from .expr import Expr
from .optimise import Program, schedule

MATRIX, VECTOR, SCALAR = "matrix", "vector", "scalar"
REGRESSOR, BASE_REGRESSOR = "regressor", "base_regressor"  # N × P and N × r matrices


@dataclass(frozen=True)
class Function:
    name: str
    summary: str
    inputs: tuple[str, ...]  # joint-space input arrays; "params" is appended for parametric robots
    output: str  # output array (matrix/vector) or the returned quantity (scalar)
    kind: str  # MATRIX (N×N, row-major), VECTOR (N), SCALAR (returned), REGRESSOR, BASE_REGRESSOR
    quantity: str  # attribute of Dynamics


FUNCTIONS: tuple[Function, ...] = (
    Function(
        "mass_matrix",
        "Joint-space inertia matrix B(q), symmetric positive definite, motor inertias included",
        ("q",),
        "B",
        MATRIX,
        "mass_matrix",
    ),
    Function(
        "coriolis_matrix",
        "Coriolis/centrifugal matrix C(q, qd) from the Christoffel symbols "
        "of B, so that dB/dt - 2C is skew-symmetric",
        ("q", "qd"),
        "C",
        MATRIX,
        "coriolis_matrix",
    ),
    Function(
        "coriolis_vector",
        "Coriolis/centrifugal torques C(q, qd) qd",
        ("q", "qd"),
        "c",
        VECTOR,
        "coriolis_vector",
    ),
    Function("gravity", "Gravity torques G(q) = dU/dq", ("q",), "G", VECTOR, "gravity"),
    Function(
        "friction",
        "Joint friction tau_f = Fv qd + Fc+ (qd > 0), Fv qd - Fc- (qd < 0), 0 at qd = 0",
        ("qd",),
        "f",
        VECTOR,
        "friction",
    ),
    Function(
        "inverse_dynamics",
        "Joint torques tau = B(q) qdd + C(q, qd) qd + G(q) + tau_f(qd)",
        ("q", "qd", "qdd"),
        "tau",
        VECTOR,
        "inverse_dynamics",
    ),
    Function(
        "bias_torques",
        "Bias torques h = tau at qdd = 0: C(q, qd) qd + G(q) + tau_f(qd), in one pass "
        "(computed-torque control: tau = B(q) a + h)",
        ("q", "qd"),
        "h",
        VECTOR,
        "bias_torques",
    ),
    Function(
        "forward_dynamics",
        "Joint accelerations qdd solving B(q) qdd = tau - C(q, qd) qd - G(q) "
        "- tau_f(qd) by an unrolled square-root-free Cholesky (L D L^T) factorisation of B",
        ("q", "qd", "tau"),
        "qdd",
        VECTOR,
        "forward_dynamics",
    ),
    Function(
        "kinetic_energy",
        "Kinetic energy T = 1/2 qd^T B(q) qd, motors included (J)",
        ("q", "qd"),
        "T",
        SCALAR,
        "kinetic_energy",
    ),
    Function(
        "potential_energy",
        "Potential energy U = -sum_i m_i g^T p_ci (J)",
        ("q",),
        "U",
        SCALAR,
        "potential_energy",
    ),
    Function(
        "regressor",
        "Regressor Y(q, qd, qdd) of the standard parameters, tau = Y pi, row-major "
        "N x NUM_STANDARD_PARAMETERS",
        ("q", "qd", "qdd"),
        "Y",
        REGRESSOR,
        "regressor",
    ),
    Function(
        "base_regressor",
        "Base regressor Yb(q, qd, qdd) of the base parameters, tau = Yb beta, row-major "
        "N x NUM_BASE_PARAMETERS",
        ("q", "qd", "qdd"),
        "Yb",
        BASE_REGRESSOR,
        "base_regressor",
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
    if spec.kind == BASE_REGRESSOR:
        if dynamics.regressor is None or base is None:
            return None
        return tuple(tuple(row[k] for k in base.independent) for row in dynamics.regressor)
    return getattr(dynamics, spec.quantity)


def program_for(spec: Function, dynamics: Dynamics, value) -> tuple[tuple[str, ...], Program]:
    sym = dynamics.symbols
    symbols = {"q": sym.q, "qd": sym.qd, "qdd": sym.qdd, "tau": sym.tau, "params": sym.params}
    inputs = spec.inputs + (("params",) if sym.params else ())
    program = schedule({spec.output: _flatten(value)}, {name: symbols[name] for name in inputs})
    return inputs, program


FUNCTION_NAMES = tuple(f.name for f in FUNCTIONS)


def select_functions(text: str) -> tuple[str, ...]:
    """The function names of a comma-separated list (``--functions``), in FUNCTIONS order.

    Raises ValueError naming an unknown name, with the closest known one when there is one."""
    import difflib

    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise ValueError(f"no function named; choose from {', '.join(FUNCTION_NAMES)}")
    for name in names:
        if name not in FUNCTION_NAMES:
            close = difflib.get_close_matches(name, FUNCTION_NAMES, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ValueError(
                f"unknown function {name!r}{hint}; choose from {', '.join(FUNCTION_NAMES)}"
            )
    return tuple(n for n in FUNCTION_NAMES if n in names)


def generate_functions(
    derivations: list[Dynamics],
    base: BaseParameters | None = None,
    fallback: Dynamics | None = None,
    progress: Callable[[str], object] | None = None,
    only: tuple[str, ...] | None = None,
) -> list[GeneratedFunction]:
    """For each function, the program with the fewest operations among the derivations given.

    Every route computes the same quantities (the tests hold them to each other and to a
    numeric reference), so the choice affects only speed; ties go to the first route. A
    function none provides comes from ``fallback`` (the regressor, which only the recursive
    route writes), or is left out (the base regressor without base parameters). ``only``
    (``--functions``) keeps the named functions and schedules no other.
    """
    result = []
    for spec in FUNCTIONS:
        if only is not None and spec.name not in only:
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
