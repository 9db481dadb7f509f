"""The stages wired together as pure functions: robot model in, file contents out."""

from __future__ import annotations

import dataclasses
import difflib
from dataclasses import dataclass

from .closed_form import ClosedForm, closed_form
from .derive import Dynamics, Method, derive
from .derive.base import BaseParameters, base_parameters
from .derive.regressor import parameter_names, standard_parameters
from .emit import CodeUnit, Target, render
from .emit.c import Precision, Trigonometry
from .errors import Diagnostic, InputError
from .expr import ancestors, evaluate, evaluate_batch
from .functions import (
    DERIVATIVE_FUNCTIONS,
    FUNCTIONS,
    Function,
    check_selection,
    frame_functions,
    generate_functions,
)
from .model import Robot
from .progress import NO_STAGES, Stages


@dataclass(frozen=True)
class GenerateConfig:
    """What to generate: targets, symbol/file prefix (default: the robot's name), route.

    Plain data of enums, as the command line's flags give it (``cli`` maps them).
    """

    targets: tuple[Target, ...] = (Target.C, Target.NUMPY)
    prefix: str | None = None
    method: Method | None = None  # None (--method auto): per function, the fewest operations
    precision: Precision = Precision.DOUBLE  # of the C target
    trig: Trigonometry = Trigonometry.INLINE  # of the C target
    frames: tuple[str, ...] | None = None  # frames with pose/Jacobian functions (None: the tip)
    derivatives: bool = False  # also ∂τ/∂(q, q̇), ∂q̈/∂(q, q̇) and B⁻¹ (large: opt-in)
    functions: tuple[str, ...] | None = None  # --functions: only these (None: all)
    library: bool = False  # --compile: also build the NumPy module's library (emit.library)


def frame_symbol(name: str) -> str:
    """A frame's name as it appears in C symbols: letters, digits and '_' (others become '_')."""
    text = "".join(c if c.isascii() and (c.isalnum() or c == "_") else "_" for c in name)
    return text if text and not text[0].isdigit() else f"_{text}"


def function_specs(
    robot: Robot,
    frames: tuple[str, ...] | None,
    derivatives: bool = False,
    only: tuple[str, ...] | None = None,
) -> list[Function]:
    """Every function to generate: the dynamics, their derivatives, and the frames' kinematics.

        ``frames`` names link frames (``link1``… or the links' names) or the robot file's
        ``frames``; None selects the tip: the link ``--tip`` named (a frame, when it was merged
    into the last link), or the last link. ``only`` (``--functions``) must name
        functions among these; naming a derivative function includes it without
        ``--derivatives``. An unknown name is an input error.
    """
    from .derive.frames import default_frame, frame_names

    known = frame_names(robot)
    chosen = list(frames) if frames is not None else [default_frame(robot)]
    problems = []
    for name in chosen:
        if name not in known:
            close = difflib.get_close_matches(name, known, n=1, cutoff=0.6)
            hint = f"; did you mean '{close[0]}'?" if close else f" (frames: {', '.join(known)})"
            problems.append(
                Diagnostic(robot.source, 1, 1, "--frames", f"no frame named {name!r}{hint}")
            )
    symbols: dict[str, str] = {}
    for name in dict.fromkeys(chosen):
        symbol = frame_symbol(name)
        if symbol in symbols:
            problems.append(
                Diagnostic(
                    robot.source,
                    1,
                    1,
                    "--frames",
                    f"frames {symbols[symbol]!r} and {name!r} would both be called {symbol!r} in C",
                )
            )
        symbols[symbol] = name
    wanted = set(only or ())
    with_derivatives = derivatives or any(f.name in wanted for f in DERIVATIVE_FUNCTIONS)
    specs = [*FUNCTIONS, *(DERIVATIVE_FUNCTIONS if with_derivatives else ())]
    for symbol, name in symbols.items():
        specs += frame_functions(name, symbol)
    if only is not None:
        available = [f.name for f in FUNCTIONS + DERIVATIVE_FUNCTIONS]
        available += [f.name for f in specs if f.frame is not None]
        for message in check_selection(only, available):
            problems.append(Diagnostic(robot.source, 1, 1, "--functions", message))
    if problems:
        raise InputError(problems)
    return specs


#: ``--method auto`` derives by both routes up to this many coordinates; beyond, the
#: Lagrangian route (O(n⁴) terms before folding) never gives the fewer operations and
#: only costs time (Baxter's 17: 2.3 s), so the recursive route alone is taken.
AUTO_LAGRANGE_DOF = 8


def methods_for(method: Method | None, dof: int = 0) -> list[Method]:
    """The routes to derive by: the one chosen, or for ``None`` (auto) both up to
    :data:`AUTO_LAGRANGE_DOF` coordinates and the recursive one beyond."""
    if method is not None:
        return [Method(method)]
    return list(Method) if dof <= AUTO_LAGRANGE_DOF else [Method.RECURSIVE]


def identification_model(
    robot: Robot, dynamics: Dynamics
) -> tuple[list[float], BaseParameters | None]:
    """The standard parameters π of the robot file and its base parameters.

    Base parameters are left out (None) when the regressor depends on runtime parameters
    (kinematic or gravity values given as parameters): their combinations would hold only
    for the defaults.
    """
    pi = standard_parameters(robot)
    y = dynamics.regressor
    assert y is not None
    params = set(dynamics.symbols.params)
    if params and any(node in params for node in ancestors([e for row in y for e in row])):
        return pi, None
    return pi, base_parameters(robot, dynamics.symbols, y, pi)


def code_unit(robot: Robot, config: GenerateConfig, stages: Stages = NO_STAGES) -> CodeUnit:
    """Derive, find the base parameters and schedule every function (no text yet)."""
    derivations = []
    for method in methods_for(config.method, robot.dof):
        with stages.stage(f"derive ({method.value})"):
            derivations.append(derive(robot, method))
    recursive = next((d for d in derivations if d.regressor is not None), None)
    if recursive is None:
        with stages.stage("derive (recursive, for the regressor)"):
            recursive = derive(robot, Method.RECURSIVE)
    with stages.stage("base parameters"):
        pi, base = identification_model(robot, recursive)
    with stages.stage("check the mass matrix"):
        pivots = singular_pivots(robot, recursive)
        warnings = mass_matrix_warnings(robot, recursive, pivots)
        singular = structurally_singular_joint(robot, recursive, pivots)
    omitted = (
        {}
        if singular is None
        else {
            "forward_dynamics": f"B(q) is structurally singular: joint {singular + 1} moves no "
            "inertia at any configuration (check the masses and inertias from link "
            f"{robot.coordinate_links[singular] + 1} on)"
        }
    )
    equations = None
    if {Target.LATEX, Target.MARKDOWN} & set(config.targets):
        lagrangian = next((d for d in derivations if d.method is Method.LAGRANGE), None)
        with stages.stage("closed form (simplify)"):
            equations = closed_form_equations(robot, lagrangian)
    specs = function_specs(robot, config.frames, config.derivatives, config.functions)
    with stages.stage("optimise (schedule programs)"):
        report = stages.report
        progress = None if report is None else (lambda name: report(f"optimise: {name}"))
        functions = tuple(
            generate_functions(
                derivations,
                base,
                fallback=recursive,
                progress=progress,
                specs=specs,
                omit=frozenset(omitted),
                only=config.functions,
            )
        )
    routes = sorted({f.method.value for f in functions})
    return CodeUnit(
        robot,
        config.prefix or robot.name,
        functions,
        " and ".join(routes),
        config.precision,
        standard=tuple(pi),
        base=base,
        warnings=tuple(warnings),
        trig=config.trig,
        omitted=tuple(sorted(omitted.items())),
        not_requested=()
        if config.functions is None
        else tuple(s.name for s in specs if s.name not in config.functions),
        equations=equations,
    )


def closed_form_equations(robot: Robot, lagrangian: Dynamics | None = None) -> ClosedForm:
    """The closed form the latex and markdown targets print, simplified from ``lagrangian``
    (the pipeline's own Lagrangian derivation; derived here when the route was recursive).
    More than 3 joints, or no sympy, is an input error located at the robot file."""
    try:
        return closed_form(robot, lagrangian)
    except ImportError as exc:  # sympy is an optional extra
        raise InputError([Diagnostic(robot.source, 1, 1, "", str(exc))]) from exc
    except ValueError as exc:
        line, column = robot.links[-1].location
        raise InputError([Diagnostic(robot.source, line, column, "links", str(exc))]) from exc


def generate(
    robot: Robot, config: GenerateConfig, stages: Stages = NO_STAGES
) -> tuple[dict[str, str], list[Diagnostic]]:
    """File name → content for every requested target, rendered entirely in memory, and the
    warnings that only the derived model reveals (a singular mass matrix)."""
    files, _, warnings = generate_with_library(
        robot, dataclasses.replace(config, library=False), stages
    )
    return files, warnings


def generate_with_library(
    robot: Robot, config: GenerateConfig, stages: Stages = NO_STAGES
) -> tuple[dict[str, str], dict[str, bytes], list[Diagnostic]]:
    """As :func:`generate`, and with ``config.library`` the NumPy module's compiled library
    (file name → bytes, built in a temporary folder; :class:`emit.library.BuildError` if
    the compiler fails). The library needs the NumPy target: a ValueError otherwise."""
    if config.library and Target.NUMPY not in config.targets:
        raise ValueError("the library is built for the NumPy module: add the numpy target")
    unit = code_unit(robot, config, stages)
    files: dict[str, str] = {}
    for target in config.targets:
        with stages.stage(f"emit ({target.value})"):
            files.update(render(target, unit))
    binaries: dict[str, bytes] = {}
    if config.library:
        from .emit import library, numpy

        with stages.stage("compile the library"):
            name, data = library.build(unit, files[numpy.module_name(unit.prefix)])
        binaries[name] = data
    return files, binaries, list(unit.warnings)


def generate_sources(
    robot: Robot, config: GenerateConfig, stages: Stages = NO_STAGES
) -> dict[str, str]:
    """File name → content for every requested target (see :func:`generate`)."""
    return generate(robot, config, stages)[0]


SINGULARITY_SAMPLES = 5
SINGULARITY_TOLERANCE = 1e-12  # pivot of B relative to its largest diagonal element


@dataclass(frozen=True)
class SingularPivot:
    """Joint ``joint`` (0-based) has pivot D_j ≤ 1e-12 max B_ii of B = L D Lᵀ at ``q``."""

    joint: int
    q: tuple[float, ...]


def singular_pivots(robot: Robot, dynamics: Dynamics) -> list[SingularPivot | None]:
    """Per seeded random configuration, the first (near-)zero pivot of B(q), or None.

    B = L D Lᵀ numerically: D_j = B_jj − Σ_{k<j} L_jk² D_k; a pivot D_j ≤ 1e-12 max B_ii
    means joint j moves (almost) nothing with inertia there, so forward dynamics is undefined.
    """
    import random

    rng = random.Random(0)
    flat = [e for row in dynamics.mass_matrix for e in row]
    n = robot.dof
    result: list[SingularPivot | None] = []
    for _ in range(SINGULARITY_SAMPLES):
        values = {s.value: rng.uniform(-3.0, 3.0) for s in dynamics.symbols.q}
        values.update(
            {
                s.value: p.default
                for s, p in zip(dynamics.symbols.params, robot.parameters, strict=True)
            }
        )
        q = tuple(values[s.value] for s in dynamics.symbols.q)
        v = evaluate(flat, values)
        b = [v[i * n : (i + 1) * n] for i in range(n)]
        scale = max(max(abs(b[i][i]) for i in range(n)), 1e-300)
        low = [[0.0] * n for _ in range(n)]
        d = [0.0] * n
        found = None
        for j in range(n):
            d[j] = b[j][j] - sum(low[j][k] ** 2 * d[k] for k in range(j))
            if d[j] <= SINGULARITY_TOLERANCE * scale:
                found = SingularPivot(j, q)
                break
            for i in range(j + 1, n):
                low[i][j] = (b[i][j] - sum(low[i][k] * low[j][k] * d[k] for k in range(j))) / d[j]
        result.append(found)
    return result


def structurally_singular_joint(
    robot: Robot, dynamics: Dynamics, pivots: list[SingularPivot | None] | None = None
) -> int | None:
    """The joint (0-based) at which B(q) is singular at every configuration, or None.

    Decided once, from the model, for every route and target: B is structurally singular
    when the recursive route's L D Lᵀ meets a pivot that folds to exactly 0 (its B has exact
    structural zeros), or when B is numerically singular at every one of the seeded random
    configurations (a rank drop at random q happens with probability 0 unless it holds for
    all q; this also catches a route whose B_jj is identically zero without folding to 0,
    such as the Lagrangian's 0.35 (t² + …) − 0.35 (…) of a point mass on its joint's axis).
    Then no route may write forward dynamics.
    """
    pivots = singular_pivots(robot, dynamics) if pivots is None else pivots
    if pivots and all(p is not None for p in pivots):
        return min(p.joint for p in pivots if p is not None)
    if dynamics.forward_dynamics is None:
        first = next((p for p in pivots if p is not None), None)
        return first.joint if first is not None else robot.dof - 1
    return None


def mass_matrix_warnings(
    robot: Robot, dynamics: Dynamics, pivots: list[SingularPivot | None] | None = None
) -> list[Diagnostic]:
    """A warning when B(q) is singular at one of a few seeded random configurations."""
    pivots = singular_pivots(robot, dynamics) if pivots is None else pivots
    first = next((p for p in pivots if p is not None), None)
    if first is None:
        return []
    j = first.joint
    index = robot.coordinate_links[j]  # coordinate j moves link `index`
    link = robot.links[index]
    q = ", ".join(f"{x:.3g}" for x in first.q)
    left_out = (
        "; forward_dynamics is left out"
        if structurally_singular_joint(robot, dynamics, pivots) is not None
        else ""
    )
    return [
        Diagnostic(
            robot.source,
            *link.location,
            f"links[{index}]",
            f"the mass matrix B(q) is singular at q = [{q}]: joint {j + 1} moves too little inertia "
            "(forward dynamics is undefined there; check the masses and inertias from this link on)"
            + left_out,
            "warning",
        )
    ]


@dataclass(frozen=True)
class IdentificationModel:
    """What identification needs of a robot: π, the base parameters and a batch regressor."""

    robot: Robot
    standard_names: tuple[str, ...]
    standard: tuple[float, ...]
    base: BaseParameters
    dynamics: Dynamics

    def base_regressor(self, q, qd, qdd):
        """Y_b at S samples: q, qd, qdd of shape (S, N) → array (S, N, r)."""
        import numpy as np

        columns = self.base_regressor_columns(q, qd, qdd)
        return np.ascontiguousarray(np.moveaxis(columns, -1, 0))

    def base_regressor_columns(self, q, qd, qdd):
        """Y_b at S samples as (N, r, S): entry (i, j) of Y_b over the samples, contiguous.

        The regressor's expressions are evaluated once for all S samples (NumPy arrays per
        node), and each entry's samples are stored contiguously, the layout filtering along
        time and the per-joint QR read fastest.
        """
        import numpy as np

        q, qd, qdd = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, qd, qdd))
        s = q.shape[0]
        sym = self.dynamics.symbols
        values = {}
        for i in range(self.robot.dof):
            values[sym.q[i].value] = q[:, i]
            values[sym.qd[i].value] = qd[:, i]
            values[sym.qdd[i].value] = qdd[:, i]
        for k, p in enumerate(self.robot.parameters):
            values[sym.params[k].value] = np.full(s, p.default)
        y = self.dynamics.regressor
        assert y is not None
        columns = [row[k] for row in y for k in self.base.independent]
        flat = evaluate_batch(columns, values)
        r = self.base.count
        out = np.empty((self.robot.dof * r, s))
        for k, column in enumerate(flat):
            out[k] = column  # a constant entry broadcasts
        return out.reshape(self.robot.dof, r, s)


def identification_problem(robot: Robot) -> IdentificationModel:
    """Derive what :mod:`dyngen.identify` needs; raises ValueError without base parameters."""
    dynamics = derive(robot, Method.RECURSIVE)
    pi, base = identification_model(robot, dynamics)
    if base is None:
        raise ValueError(
            "the regressor depends on runtime parameters (kinematic or gravity values given as "
            "parameters): identify needs them as numbers"
        )
    return IdentificationModel(robot, tuple(parameter_names(robot)), tuple(pi), base, dynamics)
