"""``dyngen check``: compile the generated C here and hold it to the independent reference.

The reference (:mod:`dyngen.reference`) is a numeric Lagrangian written from the
definitions (finite and complex-step differences of T and U); it imports nothing from the
derivation it checks. This is how a user trusts an upgrade or a hand-edited robot file.
"""

from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np

STRICT_C_FLAGS = ("-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror")
# the Cortex-M4F firmware build the tests and bench/firmware.py hold the code to (issue 7).
# -fno-lra-remat: at -Os, gcc 12's register allocator recomputes divisions instead of keeping
# their results (PUMA forward dynamics: 19 vdiv executed for the source's 6, 2218 -> 2067
# cycles on the target; nothing else changes by more than 0.3 %, code +8 bytes).
CORTEX_M4F_FLAGS = (
    "-std=c99",
    "-Os",
    "-fno-lra-remat",
    "-mcpu=cortex-m4",
    "-mfpu=fpv4-sp-d16",
    "-mfloat-abi=hard",
    "-Wall",
    "-Wextra",
    "-Werror",
    "-Wdouble-promotion",
)


def stack_usage(su_file: Path) -> dict[str, tuple[int, str]]:
    """function → (bytes, kind) from gcc's -fstack-usage output (``file:line:col:name bytes kind``)."""
    usage = {}
    for line in su_file.read_text().splitlines():
        location, size, kind = line.rsplit(None, 2)
        usage[location.rsplit(":", 1)[-1]] = (int(size), kind)
    return usage


# Tolerances relative to max(1, max |expected|), set from the reference's measured accuracy:
# B, G, T, U are exact to rounding there; C, C qd, tau come from 4th-order differences.
TOLERANCES = {
    "mass_matrix": 1e-10,
    "gravity": 1e-10,
    "coriolis_vector": 1e-7,
    "coriolis_matrix": 1e-7,
    "friction": 1e-12,
    "inverse_dynamics": 1e-7,
    "bias_torques": 1e-7,
    "forward_dynamics": 1e-6,
    "kinetic_energy": 1e-10,
    "potential_energy": 1e-10,
    # Y pi and Yb beta against the reference's tau: as tau, from 4th-order differences
    "regressor": 1e-7,
    "base_regressor": 1e-7,
    # the tip frame's kinematics: pose and Jacobians exact to rounding in the reference
    # (complex step), J̇ q̇ from its 4th-order differences
    "pose": 1e-12,
    "jacobian": 1e-10,
    "jacobian_local": 1e-10,
    "jacobian_dot_qd": 1e-7,
    # B, h, T and J in one call, each held to the reference as above: h's tolerance
    "control_terms": 1e-7,
}
FRAME_FUNCTIONS = ("pose", "jacobian", "jacobian_local", "jacobian_dot_qd", "control_terms")


class CompileError(RuntimeError):
    pass


def find_compiler() -> str:
    """$CC, else cc, gcc or clang, whichever is found first."""
    chosen = os.environ.get("CC")
    if chosen:  # the user named one: use it or say why not, never silently another
        if shutil.which(chosen):
            return chosen
        raise CompileError(f"CC={chosen!r} is not an executable on PATH")
    for candidate in ("cc", "gcc", "clang"):
        if candidate and shutil.which(candidate):
            return candidate
    raise CompileError("no C compiler found (set CC, or install gcc or clang)")


def compile_shared(
    source: Path, compiler: str, extra: tuple[str, ...] = (), out: Path | None = None
) -> Path:
    """Compile a generated C file into a shared library with the strict warning flags."""
    lib = out or source.with_suffix(".so")
    cmd = [
        compiler,
        *STRICT_C_FLAGS,
        "-O1",
        "-shared",
        "-fPIC",
        *extra,
        str(source),
        "-o",
        str(lib),
        "-lm",
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0 or proc.stderr:
        raise CompileError(f"{' '.join(cmd)}\n{proc.stderr}")
    return lib


class CDynamics:
    """ctypes view of a compiled ``<name>_dynamics.c`` with the NumPy module's signatures.

    ``params`` (a parametric robot's runtime parameters) is passed to every call when set.
    """

    def __init__(self, lib_path: Path, prefix: str, dof: int, real=ctypes.c_double, params=None):
        import numpy as np

        self.lib = ctypes.CDLL(str(lib_path))
        self.prefix, self.dof, self.real = prefix, dof, real
        self.dtype = np.float64 if real is ctypes.c_double else np.float32
        self.params = params

    def _call(self, name: str, inputs, out_len: int | None):
        import numpy as np

        fn = getattr(self.lib, f"{self.prefix}_{name}")
        if self.params is not None:
            inputs = [*inputs, self.params]
        arrays = [np.ascontiguousarray(x, dtype=self.dtype) for x in inputs]
        ptr = ctypes.POINTER(self.real)
        if out_len is None:  # a scalar, returned
            fn.restype = self.real
            return float(fn(*[a.ctypes.data_as(ptr) for a in arrays]))
        out = np.full(out_len, np.nan, dtype=self.dtype)
        fn.restype = None
        fn(*[a.ctypes.data_as(ptr) for a in arrays], out.ctypes.data_as(ptr))
        return out.astype(np.float64)

    def call(self, name: str, inputs, shapes: list[tuple[int, ...]]):
        """Any generated void function: one output array per shape, returned as a tuple."""
        import numpy as np

        fn = getattr(self.lib, f"{self.prefix}_{name}")
        if self.params is not None:
            inputs = [*inputs, self.params]
        arrays = [np.ascontiguousarray(x, dtype=self.dtype) for x in inputs]
        outputs = [np.full(int(np.prod(s)), np.nan, dtype=self.dtype) for s in shapes]
        ptr = ctypes.POINTER(self.real)
        fn.restype = None
        fn(*[a.ctypes.data_as(ptr) for a in [*arrays, *outputs]])
        return tuple(o.astype(np.float64).reshape(s) for o, s in zip(outputs, shapes, strict=True))

    def mass_matrix(self, q):
        return self._call("mass_matrix", [q], self.dof**2).reshape(self.dof, self.dof)

    def coriolis_matrix(self, q, qd):
        return self._call("coriolis_matrix", [q, qd], self.dof**2).reshape(self.dof, self.dof)

    def coriolis_vector(self, q, qd):
        return self._call("coriolis_vector", [q, qd], self.dof)

    def gravity(self, q):
        return self._call("gravity", [q], self.dof)

    def bias_torques(self, q, qd):
        return self._call("bias_torques", [q, qd], self.dof)

    def friction(self, qd):
        return self._call("friction", [qd], self.dof)

    def inverse_dynamics(self, q, qd, qdd):
        return self._call("inverse_dynamics", [q, qd, qdd], self.dof)

    def forward_dynamics(self, q, qd, tau):
        return self._call("forward_dynamics", [q, qd, tau], self.dof)

    def kinetic_energy(self, q, qd):
        return self._call("kinetic_energy", [q, qd], None)

    def regressor(self, q, qd, qdd, columns: int):
        return self._call("regressor", [q, qd, qdd], self.dof * columns).reshape(self.dof, -1)

    def base_regressor(self, q, qd, qdd, columns: int):
        return self._call("base_regressor", [q, qd, qdd], self.dof * columns).reshape(self.dof, -1)

    def potential_energy(self, q):
        return self._call("potential_energy", [q], None)


@dataclass(frozen=True)
class CheckResult:
    errors: dict[str, float]  # function → worst error relative to max(1, |expected|)
    compiler: str
    states: int

    @property
    def passed(self) -> bool:
        return all(self.errors[name] <= TOLERANCES[name] for name in self.errors)

    def format(self) -> str:
        lines = [f"{'function':<20}{'worst error':>13}{'tolerance':>11}  verdict"]
        for name, err in self.errors.items():
            verdict = "ok" if err <= TOLERANCES[name] else "FAIL"
            lines.append(f"{name:<20}{err:>13.2e}{TOLERANCES[name]:>11.0e}  {verdict}")
        lines.append(
            f"{'PASS' if self.passed else 'FAIL'}: {self.states} random states, C compiled with {self.compiler}"
        )
        return "\n".join(lines)

    def as_json(self) -> dict:
        """The same verdicts for scripts: per function its worst error, tolerance and verdict."""
        return {
            "passed": self.passed,
            "states": self.states,
            "compiler": self.compiler,
            "functions": {
                name: {
                    "worst_error": err if err != float("inf") else None,
                    "tolerance": TOLERANCES[name],
                    "passed": err <= TOLERANCES[name],
                }
                for name, err in self.errors.items()
            },
        }


def standard_parameters_of(reference) -> np.ndarray:
    """π of a :class:`~dyngen.reference.ReferenceRobot`, from its links alone (not dyngen's).

    Per link in link frame i about its origin: m, m c, and I_O = I_C + m (‖c‖² 1 − c cᵀ) as
    I_xx, I_xy, I_xz, I_yy, I_yz, I_zz; then per joint k_r² I_m, F_v, F_c⁺, F_c⁻.
    """
    import numpy as np

    values: list[float] = []
    for link in reference.links:
        m, c = float(link.mass), np.asarray(link.com, dtype=float)
        i_o = np.asarray(link.inertia, dtype=float) + m * (
            float(c @ c) * np.eye(3) - np.outer(c, c)
        )
        values += [m, *(m * c)]
        values += [i_o[0, 0], i_o[0, 1], i_o[0, 2], i_o[1, 1], i_o[1, 2], i_o[2, 2]]
    for link in reference.links:
        values += [
            link.gear_ratio**2 * link.motor_inertia,
            link.viscous,
            link.coulomb_pos,
            link.coulomb_neg,
        ]
    return np.array(values)


def check_robot(
    robot_path: Path,
    robot,
    sources: dict[str, str],
    states: int = 20,
    seed: int = 0,
    reference_text: str | None = None,
    base_values: tuple[float, ...] | None = None,
    standard_values: tuple[float, ...] | None = None,
) -> CheckResult:
    """Compile ``sources`` (the C target) and compare every function with the reference.

    The reference reads the robot file itself, or ``reference_text`` (a robot YAML, e.g.
    what ``dyngen convert`` writes for a URDF or for a tree reduced by --tip/--lock).
    The regressor is held to τ through Y π = τ, with π computed here from the reference's
    links for a DH chain (for a tree, whose bodies the reference merges and reorders, the
    generated π, ``standard_values``); the base regressor through Y_b β = τ with the
    generated β (``base_values``).
    """
    import numpy as np

    from .reference import ReferenceRobot

    compiler = find_compiler()
    with tempfile.TemporaryDirectory(prefix="dyngen-check-") as tmp:
        folder = Path(tmp)
        for name, text in sources.items():
            (folder / name).write_text(text)
        source = next(folder.glob("*_dynamics.c"))
        lib = compile_shared(source, compiler)
        params = np.array([p.default for p in robot.parameters]) if robot.parameters else None
        code = CDynamics(lib, source.name[: -len("_dynamics.c")], robot.dof, params=params)
        reference = (
            ReferenceRobot.from_file(robot_path)
            if reference_text is None
            else ReferenceRobot.from_yaml(reference_text)
        )
        rng = np.random.default_rng(seed)
        from .derive.frames import default_frame
        from .pipeline import frame_symbol

        tip = default_frame(robot)
        suffix = {name: f"_{frame_symbol(tip)}" for name in FRAME_FUNCTIONS}
        present = {
            name
            for name in TOLERANCES
            if hasattr(code.lib, f"{code.prefix}_{name}{suffix.get(name, '')}")
        }
        if base_values is None:
            present.discard("base_regressor")
        errors = {name: 0.0 for name in TOLERANCES if name in present}
        if reference.convention != "frames":
            pi = standard_parameters_of(reference)
        elif standard_values is not None:
            pi = np.asarray(standard_values, dtype=float)
        else:
            present.discard("regressor")
            pi = np.zeros(0)

        def record(name, actual, expected):
            expected = np.asarray(expected, dtype=float)
            scale = max(1.0, float(np.max(np.abs(expected))))
            err = float(np.max(np.abs(np.asarray(actual) - expected))) / scale
            errors[name] = max(errors[name], err if np.isfinite(err) else np.inf)

        for _ in range(states):
            q = rng.uniform(-np.pi, np.pi, robot.dof)
            qd = rng.uniform(-2, 2, robot.dof)
            qdd = rng.uniform(-3, 3, robot.dof)
            tau = reference.inverse_dynamics(q, qd, qdd)
            record("mass_matrix", code.mass_matrix(q), reference.mass_matrix(q))
            record("gravity", code.gravity(q), reference.gravity(q))
            record("coriolis_vector", code.coriolis_vector(q, qd), reference.coriolis_vector(q, qd))
            record("coriolis_matrix", code.coriolis_matrix(q, qd), reference.coriolis_matrix(q, qd))
            record("friction", code.friction(qd), reference.friction(qd))
            record("inverse_dynamics", code.inverse_dynamics(q, qd, qdd), tau)
            record(
                "bias_torques", code.bias_torques(q, qd), reference.inverse_dynamics(q, qd, 0 * qdd)
            )
            if "forward_dynamics" in present:  # left out when B is structurally singular
                record("forward_dynamics", code.forward_dynamics(q, qd, tau), qdd)
            if "regressor" in present:
                record("regressor", code.regressor(q, qd, qdd, len(pi)) @ pi, tau)
            if "base_regressor" in present and base_values is not None:
                beta = np.asarray(base_values, dtype=float)
                record("base_regressor", code.base_regressor(q, qd, qdd, len(beta)) @ beta, tau)
            record("kinetic_energy", code.kinetic_energy(q, qd), reference.kinetic_energy(q, qd))
            record("potential_energy", code.potential_energy(q), reference.potential_energy(q))
            n = robot.dof
            frame: dict[str, tuple[list, tuple[int, ...], Callable[..., object], tuple]] = {
                "pose": ([q], (4, 4), reference.frame_pose, (tip, q)),
                "jacobian": ([q], (6, n), reference.frame_jacobian, (tip, q)),
                "jacobian_local": ([q], (6, n), reference.frame_jacobian_local, (tip, q)),
                "jacobian_dot_qd": ([q, qd], (6,), reference.frame_jdot_qd, (tip, q, qd)),
            }
            for name, (inputs, shape, expected, args) in frame.items():
                if name in present:
                    (value,) = code.call(name + suffix[name], inputs, [shape])
                    record(name, value, expected(*args))
            if "control_terms" in present:  # each output relative to its own scale
                outputs = code.call(
                    "control_terms" + suffix["control_terms"],
                    [q, qd],
                    [(n, n), (n,), (4, 4), (6, n)],
                )
                expected_terms = (
                    reference.mass_matrix(q),
                    reference.inverse_dynamics(q, qd, 0 * qdd),
                    reference.frame_pose(tip, q),
                    reference.frame_jacobian(tip, q),
                )
                for value, want in zip(outputs, expected_terms, strict=True):
                    record("control_terms", value, want)
        return CheckResult(errors, compiler, states)
