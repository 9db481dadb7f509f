"""The stages wired together as pure functions: robot model in, file contents out."""

from __future__ import annotations

from dataclasses import dataclass

from .derive import Dynamics, Method, derive
from .derive.base import BaseParameters, base_parameters
from .derive.regressor import parameter_names, standard_parameters
from .emit import CodeUnit, Target, render
from .errors import Diagnostic
from .expr import ancestors, evaluate, evaluate_batch
from .functions import FUNCTION_NAMES, SCALAR, generate_functions
from .model import Robot
from .progress import NO_STAGES, Stages

AUTO = "auto"


@dataclass(frozen=True)
class GenerateConfig:
    """What to generate: targets, symbol/file prefix (default: the robot's name), route."""

    targets: tuple[Target, ...] = (Target.C, Target.NUMPY)
    prefix: str | None = None
    method: str = AUTO  # "auto": per function, the route giving the fewest operations
    precision: str = "double"  # of the C target: "double" or "float"
    trig: str = "inline"  # of the C target: "inline" sincos helper, "libm" calls, or "nolibm"
    functions: tuple[str, ...] | None = None  # --functions: only these (None: all)


def methods_for(method: str) -> list[Method]:
    return list(Method) if method == AUTO else [Method(method)]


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
    for method in methods_for(config.method):
        with stages.stage(f"derive ({method.value})"):
            derivations.append(derive(robot, method))
    recursive = next((d for d in derivations if d.regressor is not None), None)
    if recursive is None:
        with stages.stage("derive (recursive, for the regressor)"):
            recursive = derive(robot, Method.RECURSIVE)
    with stages.stage("base parameters"):
        pi, base = identification_model(robot, recursive)
    with stages.stage("check the mass matrix"):
        warnings = mass_matrix_warnings(robot, recursive)
    with stages.stage("optimise (schedule programs)"):
        progress = (
            None if stages.report is None else (lambda name: stages.report(f"optimise: {name}"))
        )
        functions = tuple(
            generate_functions(
                derivations, base, fallback=recursive, progress=progress, only=config.functions
            )
        )
    if Target.C in config.targets:
        with stages.stage("optimise (C statement order)"):
            for f in functions:
                if f.spec.kind != SCALAR:  # the C template prints a scalar's trees
                    _ = f.program.statements  # cached on the program: computed once, here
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
        omitted=()
        if config.functions is None
        else tuple(n for n in FUNCTION_NAMES if n not in config.functions),
    )


def generate(
    robot: Robot, config: GenerateConfig, stages: Stages = NO_STAGES
) -> tuple[dict[str, str], list[Diagnostic]]:
    """File name → content for every requested target, rendered entirely in memory, and the
    warnings that only the derived model reveals (a singular mass matrix)."""
    unit = code_unit(robot, config, stages)
    files: dict[str, str] = {}
    for target in config.targets:
        with stages.stage(f"emit ({target.value})"):
            files.update(render(target, unit))
    return files, list(unit.warnings)


def generate_sources(
    robot: Robot, config: GenerateConfig, stages: Stages = NO_STAGES
) -> dict[str, str]:
    """File name → content for every requested target (see :func:`generate`)."""
    return generate(robot, config, stages)[0]


SINGULARITY_SAMPLES = 5
SINGULARITY_TOLERANCE = 1e-12  # pivot of B relative to its largest diagonal element


def mass_matrix_warnings(robot: Robot, dynamics: Dynamics) -> list[Diagnostic]:
    """A warning when B(q) is singular at one of a few seeded random configurations.

    B = L D Lᵀ numerically; a pivot D_j ≤ 1e-12 max B_ii means joint j moves (almost)
    nothing with inertia there, so forward dynamics is undefined.
    """
    import random

    rng = random.Random(0)
    flat = [e for row in dynamics.mass_matrix for e in row]
    n = robot.dof
    for _ in range(SINGULARITY_SAMPLES):
        values = {s.value: rng.uniform(-3.0, 3.0) for s in dynamics.symbols.q}
        values.update(
            {
                s.value: p.default
                for s, p in zip(dynamics.symbols.params, robot.parameters, strict=True)
            }
        )
        v = evaluate(flat, values)
        b = [v[i * n : (i + 1) * n] for i in range(n)]
        scale = max(max(abs(b[i][i]) for i in range(n)), 1e-300)
        low = [[0.0] * n for _ in range(n)]
        d = [0.0] * n
        for j in range(n):
            d[j] = b[j][j] - sum(low[j][k] ** 2 * d[k] for k in range(j))
            if d[j] <= SINGULARITY_TOLERANCE * scale:
                link = robot.links[j]
                q = ", ".join(f"{values[s.value]:.3g}" for s in dynamics.symbols.q)
                return [
                    Diagnostic(
                        robot.source,
                        *link.location,
                        f"links[{j}]",
                        f"the mass matrix B(q) is singular at q = [{q}]: joint {j + 1} moves too little inertia "
                        "(forward dynamics is undefined there; check the masses and inertias from this link on)",
                        "warning",
                    )
                ]
            for i in range(j + 1, n):
                low[i][j] = (b[i][j] - sum(low[i][k] * low[j][k] * d[k] for k in range(j))) / d[j]
    return []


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

        q, qd, qdd = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, qd, qdd))
        sym = self.dynamics.symbols
        values = {}
        for i in range(self.robot.dof):
            values[sym.q[i].value] = q[:, i]
            values[sym.qd[i].value] = qd[:, i]
            values[sym.qdd[i].value] = qdd[:, i]
        for k, p in enumerate(self.robot.parameters):
            values[sym.params[k].value] = np.full(q.shape[0], p.default)
        y = self.dynamics.regressor
        assert y is not None
        columns = [row[k] for row in y for k in self.base.independent]
        flat = evaluate_batch(columns, values)
        r = self.base.count
        out = np.empty((q.shape[0], self.robot.dof, r))
        for i in range(self.robot.dof):
            for j in range(r):
                out[:, i, j] = flat[i * r + j]
        return out


def identification_problem(robot: Robot) -> IdentificationModel:
    """Derive what :mod:`dyngen.identify` needs; raises ValueError without base parameters."""
    dynamics = derive(robot, Method.RECURSIVE)
    pi, base = identification_model(robot, dynamics)
    if base is None:
        raise ValueError(
            "the regressor depends on runtime parameters (kinematic or gravity values given as "
            "parameters): identify needs them as numbers"
        )
    return IdentificationModel(robot, tuple(parameter_names(robot.dof)), tuple(pi), base, dynamics)
