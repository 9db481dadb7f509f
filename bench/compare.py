"""dyngen's generated C side by side with Pinocchio (C++), per robot and function.

    pip install pin            # Pinocchio; this script also needs g++, gcc and valgrind
    python bench/compare.py [robots/puma560.yaml robots/panda.yaml FILE.urdf:TIP ...] [options]

A robot is a dyngen robot YAML (DH rows) or a URDF, optionally ``:TIP`` (dyngen's ``--tip``;
the symbol prefix is then the file's stem + ``_urdf``, e.g. ``panda_urdf``). Pinocchio loads
the same URDF (``buildModelFromUrdf``; the joints off the path to TIP locked at 0 with
``buildReducedModel``, so that what they carry is rigid mass, as in dyngen) and the C++ side
rebuilds that model joint by joint (bench/urdf_pinocchio.py). Default: the PUMA 560, the DH
Panda, the URDF Panda (tests/data/urdf/panda.urdf:panda_hand) and the Robotics Toolbox's DH
Panda (bench/robots/panda_rtb.yaml: the Panda's second public parameter set, which the
issue-16 targets must also meet).

In one run, for every robot:

1. checks the Pinocchio model built from the YAML (bench/pinocchio_model.py) against
   dyngen's NumPy module in Python;
2. generates dyngen's C and compiles it with gcc -O3 -march=native -mno-avx512f;
3. emits C++ that builds the same pinocchio::Model (the same numeric joint placements and
   joint-frame inertias as the Python model) and compiles the C++ driver
   (bench/harness/pin_driver.cpp) twice:
   - "pinocchio": header-only, every algorithm instantiated and inlined in the driver,
     g++ -O3 -march=native -mno-avx512f -DNDEBUG (the same flags as dyngen's C);
   - "pin. lib": the algorithms called in the wheel's libpinocchio_default.so (as shipped,
     built for generic x86-64); the driver is built with -O3 -DNDEBUG and no -march so that
     its Eigen alignment matches the library's ABI;
4. checks that the C++ Pinocchio and dyngen's C give the same values at the same states;
5. times each function (median of BATCHES batches of CALLS calls on pre-generated random
   states, the results summed into a checksum so nothing is optimised away);
6. counts instructions per call with valgrind --tool=callgrind: two runs of the same
   function with N1 and N2 calls, (Ir(N2) - Ir(N1)) / (N2 - N1), so that start-up, model
   construction and lazy symbol binding cancel; the count includes the driver's loop
   (about 10 instructions: state index, two loads and adds of the checksum).

Functions, dyngen / Pinocchio:
  mass_matrix        B(q)             / crba (upper triangle only; not symmetrised when timed)
  coriolis_matrix    C(q, qd)         / computeCoriolisMatrix
  coriolis_vector    C(q, qd) qd      / rnea(q, qd, 0) on a copy of the model without gravity
  gravity            G(q)             / computeGeneralizedGravity
  inverse_dynamics   tau              / rnea(q, qd, qdd), + joint friction for robots that have it
  nle                C qd + G (+ tau_f) / nonLinearEffects, + joint friction (dyngen: bias_torques)
  pose               tip pose T (4x4)  / forwardKinematics (+ updateFramePlacement when the tip
                                         frame is not the last joint's frame)
  jacobian           tip J, base axes  / computeJointJacobians + getJointJacobian (or
                                         getFrameJacobian), LOCAL_WORLD_ALIGNED
  jacobian_local     tip J, own axes   / the same, LOCAL
  jacobian_dot_qd    Jdot qd           / forwardKinematics(q, qd, 0) + getClassicalAcceleration
                                         (or getFrameClassicalAcceleration), LOCAL_WORLD_ALIGNED
  inverse_dynamics_derivatives  dtau/dq, dtau/dqd / computeRNEADerivatives (+ diag(F_v))
  forward_dynamics_derivatives  dqdd/dq, dqdd/dqd at tau = the state's third vector /
                                computeABADerivatives at tau - tau_f(qd) (- B^-1 diag(F_v))
  mass_matrix_inverse           B^-1 / computeMinverse, the lower triangle filled from the upper
  control_terms      B, h = C qd + G (+ tau_f), tip T and J (base axes) in one call /
                     computeAllTerms (+ joint friction) + the tip's pose and Jacobian as above;
                     its own table sets it beside the sum of mass_matrix, nle, pose and jacobian

dyngen's tip frame is link frame n: for modified DH the last joint's frame, for standard DH
that frame times S_n = Rz(theta_n) Tz(d_n) Tx(a_n) Rx(alpha_n), for a URDF dyngen's default
frame, the chain's last link (panda_link7 with --tip panda_hand); Pinocchio's model carries it
as the frame "tip". Friction: Pinocchio has none, so its
derivative diag(F_v) (the Coulomb term's derivative is 0 away from qd = 0, and dyngen defines
it as 0 there) is added to Pinocchio's results, inside the timed loop.

Motor inertias are Pinocchio's model.armature (crba and rnea include it).

Writes bench/results/compare.md and bench/results/compare.json; build products go to
bench/build/.
"""

from __future__ import annotations

import argparse
import datetime as dt
import hashlib
import json
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

import pinocchio_model as pm  # noqa: E402
import urdf_pinocchio as up  # noqa: E402

FUNCS = (
    "mass_matrix",
    "coriolis_matrix",
    "coriolis_vector",
    "gravity",
    "inverse_dynamics",
    "nle",
    "pose",
    "jacobian",
    "jacobian_local",
    "jacobian_dot_qd",
    "inverse_dynamics_derivatives",
    "forward_dynamics_derivatives",
    "mass_matrix_inverse",
    "control_terms",
)
FRAME_FUNCS = ("pose", "jacobian", "jacobian_local", "jacobian_dot_qd", "control_terms")
# the functions whose work control_terms does in one call (its row shows their sum beside it)
CONTROL_TERMS_PARTS = ("mass_matrix", "nle", "pose", "jacobian")
PIN_NAMES = {
    "mass_matrix": "crba",
    "coriolis_matrix": "computeCoriolisMatrix",
    "coriolis_vector": "rnea(q,qd,0), g=0",
    "gravity": "computeGeneralizedGravity",
    "inverse_dynamics": "rnea (+ joint friction, added after it, for robots that have it)",
    "nle": "nonLinearEffects",
    "pose": "forwardKinematics (+ updateFramePlacement if the tip is not a joint frame)",
    "jacobian": "computeJointJacobians + getJointJacobian / getFrameJacobian, LOCAL_WORLD_ALIGNED",
    "jacobian_local": "computeJointJacobians + getJointJacobian / getFrameJacobian, LOCAL",
    "jacobian_dot_qd": "forwardKinematics(q, qd, 0) + getClassicalAcceleration"
    " / getFrameClassicalAcceleration, LOCAL_WORLD_ALIGNED",
    "inverse_dynamics_derivatives": "computeRNEADerivatives (+ diag(F_v))",
    "forward_dynamics_derivatives": "computeABADerivatives at tau - tau_f (- B^-1 diag(F_v))",
    "mass_matrix_inverse": "computeMinverse + lower triangle filled",
    "control_terms": "computeAllTerms (+ joint friction) + the tip's pose and"
    " getJointJacobian / getFrameJacobian, LOCAL_WORLD_ALIGNED",
}
SIDES = ("dyngen", "pinocchio", "pinlib")
SIDE_TITLES = {"dyngen": "dyngen", "pinocchio": "pinocchio", "pinlib": "pin. lib"}
CFLAGS = ["-O3", "-march=native", "-mno-avx512f"]
# The Panda figures of the issue: targets for dyngen (instructions per call) and the
# Pinocchio-CasADi reference numbers they were set against (the targets are 0.3 x those).
PANDA_TARGETS = {
    "mass_matrix": 667,
    "inverse_dynamics": 751,
    "gravity": 360,
    "coriolis_matrix": 2064,
    # issue 16: C qd + G (bias_torques) at most 0.3 x CasADi's 2436, on every Panda parameter set
    "nle": 731,
    # issue 16 (0.15 x / 0.2 x Pinocchio's figures below)
    "inverse_dynamics_derivatives": 3670,
    "forward_dynamics_derivatives": 7260,
    "mass_matrix_inverse": 1800,
    "pose": 400,
    "jacobian": 480,
    "jacobian_dot_qd": 630,
}
# Issue 16's Pinocchio 4.1.0 figures (header-only, gcc 12 -O3 -march=native -mno-avx512f),
# instructions per call, Panda and PUMA, next to this run's own measurement.
ISSUE16_PINOCCHIO = {
    "panda": {
        "inverse_dynamics_derivatives": 24487,
        "forward_dynamics_derivatives": 36284,
        "mass_matrix_inverse": 11984,
        "pose": 2641,
        "jacobian": 3178,
        "jacobian_dot_qd": 4209,
    },
    "puma560": {
        "inverse_dynamics_derivatives": 20475,
        "forward_dynamics_derivatives": 30923,
        "mass_matrix_inverse": 9894,
        "pose": 2262,
        "jacobian": 2738,
        "jacobian_dot_qd": 3622,
    },
}
# issue 16: Pinocchio traced through CasADi, generated C of the Jacobian of RNEA w.r.t. (q, qd)
CASADI_RNEA_JACOBIAN = {"panda": (12844, 15751), "puma560": (7076, 7730)}  # reverse, forward
# issue 13 section 7: the URDF Panda against the DH Panda
URDF_INSTR_RATIO = 1.1
URDF_DERIVE_RATIO = 1.2
CASADI_REFERENCE = {
    "mass_matrix": 2223,
    "nle": 2436,
    "gravity": 1202,
    "coriolis_matrix": 6879,
    "inverse_dynamics": 2505,
}


def fail(message: str) -> None:
    sys.exit(f"error: {message}")


def run(cmd: list[str], **kw) -> subprocess.CompletedProcess:
    res = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if res.returncode != 0:
        fail(
            f"command failed ({res.returncode}): {' '.join(map(str, cmd))}\n{res.stdout}{res.stderr}"
        )
    return res


# --- requirements ----------------------------------------------------------------------------


def find_pinocchio() -> dict:
    """Pinocchio's version, include directories (Pinocchio, Eigen, Boost) and library directory."""
    try:
        import pinocchio
    except ImportError as exc:
        fail(f"cannot import pinocchio ({exc}).\n{pm.PIN_HINT}")
    roots = []
    try:
        import cmeel

        roots += [Path(p).parent / "cmeel.prefix" for p in cmeel.__path__]
    except ImportError:
        pass
    roots += [Path(p) / "cmeel.prefix" for p in sys.path if p.endswith("site-packages")]
    roots += [Path(pinocchio.__file__).resolve().parents[i] for i in range(2, 6)]

    def first(rel: str) -> Path | None:
        for root in roots:
            for base in (root / "include", root / "include" / "eigen3"):
                if (base / rel).is_file():
                    return base
        return None

    pin_inc = first("pinocchio/multibody.hpp")
    eigen_inc = first("Eigen/Core")
    boost_inc = first("boost/version.hpp")
    if pin_inc is None:
        fail(
            "Pinocchio's C++ headers (pinocchio/multibody.hpp) not found next to the pinocchio module.\n"
            + pm.PIN_HINT
        )
    if eigen_inc is None:
        fail("Eigen headers (Eigen/Core) not found: pip install cmeel-eigen")
    if boost_inc is None:
        fail("Boost headers (boost/version.hpp) not found: pip install cmeel-boost")
    lib = next(
        (
            p
            for p in (pin_inc.parent / "lib", pin_inc.parent / "lib64")
            if (p / "libpinocchio_default.so").exists()
        ),
        None,
    )
    return {
        "version": pinocchio.__version__,
        "includes": sorted({pin_inc, eigen_inc, boost_inc}),
        "lib": lib,
    }


def tool_versions(need_valgrind: bool) -> dict:
    for tool in ("gcc", "g++") + (("valgrind",) if need_valgrind else ()):
        if shutil.which(tool) is None:
            hint = (
                "apt-get install valgrind (or pass --no-callgrind)"
                if tool == "valgrind"
                else f"install {tool}"
            )
            fail(f"{tool} not found: {hint}")
    versions = {t: run([t, "--version"]).stdout.splitlines()[0] for t in ("gcc", "g++")}
    if need_valgrind:
        versions["valgrind"] = run(["valgrind", "--version"]).stdout.strip()
    return versions


def dyngen_source(src: Path | None) -> str:
    """Where the dyngen that was measured came from: --dyngen-src, or the work tree's commit."""
    if src is not None:
        return f"--dyngen-src {src}"
    try:
        head = run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"]).stdout.strip()
        dirty = run(
            ["git", "-C", str(ROOT), "status", "--porcelain", "--", "src", "templates"]
        ).stdout.strip()
    except SystemExit:
        return "installed dyngen (not a git work tree)"
    return f"work tree at {head}" + (
        " with uncommitted changes in src/ or templates/" if dirty else ""
    )


def machine_note() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()} (shared machine: ns are rough)"


# --- robots ----------------------------------------------------------------------------------


@dataclass
class BenchRobot:
    """One robot of the comparison: a DH robot YAML or a URDF (optionally with ``--tip``)."""

    name: str  # dyngen's symbol prefix and the key of every table
    path: Path
    tip: str | None  # URDF only: dyngen's --tip and the frame Pinocchio measures
    dof: int
    label: str  # for the report
    cpp: str  # C++ source of build_<name>(pinocchio::Model &), with the frame "tip"
    friction: tuple[float, ...] | None  # F_v, F_c+, F_c- per joint
    tip_is_joint: bool  # the tip frame is the last joint's frame (Pinocchio's joint calls apply)
    dh: pm.DHRobot | None = None
    frame: str | None = None  # the frame compared (URDF: the last link's, --frames)

    @property
    def generate_args(self) -> list[str]:
        """dyngen generate's arguments for this robot (besides target and output)."""
        extra = ["--prefix", self.name] if self.dh is None else []
        extra += ["--frames", self.frame] if self.frame else []
        return [str(self.path), *(["--tip", self.tip] if self.tip else []), *extra]


def load_bench_robot(spec: Path) -> BenchRobot:
    """A robot argument: ``FILE.yaml`` (DH rows) or ``FILE.urdf[:TIP]``."""
    text = str(spec)
    path_text, _sep, tip = text.rpartition(":") if ".urdf:" in text else (text, "", "")
    path = Path(path_text)
    if not path.is_file():
        fail(f"{path}: no such robot file")
    if path.suffix != ".urdf":
        r = pm.load_dh(path)
        tip_ok = bool(np.allclose(pm.tip_placement(r), np.eye(4), rtol=0, atol=0))
        builder = pm.cpp_builder(r, f"build_{r.name}")
        friction = (
            tuple(c for lk in r.links for c in (lk.friction or (0.0, 0.0, 0.0)))
            if r.has_friction
            else None
        )
        label = (
            f"{r.name} ({r.dof} joints, {r.convention} DH"
            + (", motors (armature)" if any(lk.armature for lk in r.links) else "")
            + (", joint friction" if r.has_friction else "")
            + ")"
        )
        return BenchRobot(r.name, path, None, r.dof, label, builder, friction, tip_ok, r)
    from dyngen.frontend import load_robot_file

    name = f"{path.stem}_urdf"
    robot = load_robot_file(path, tip=tip or None, fallback_name=name).robot
    if getattr(robot, "parameters", None):
        fail(f"{path}: runtime parameters are not driven by this benchmark")
    model = up.reduced_model(path, tip or None, list(robot.joint_names))
    if model.nv != robot.dof or model.nq != model.nv:
        fail(
            f"{path}: Pinocchio's model has nq = {model.nq}, nv = {model.nv}, dyngen {robot.dof} "
            "degrees of freedom (continuous joints, nq = 2 in Pinocchio, are not driven here)"
        )
    if list(model.names[1:]) != list(robot.joint_names):
        fail(
            f"{path}: joint order differs: Pinocchio {list(model.names[1:])}, dyngen {robot.joint_names}"
        )
    # the last link of the chain (with --tip panda_hand: panda_link7, the hand merged into
    # it; dyngen's default would be panda_hand), the same URDF link frame as Pinocchio's
    # frame of that name, which is its last joint's frame
    frame = robot.link_name(len(robot.links) - 1)
    if not model.existFrame(frame):
        fail(f"{path}: Pinocchio's model has no frame {frame!r}")
    placement = model.frames[model.getFrameId(frame)].placement
    tip_ok = bool(np.array_equal(placement.homogeneous, np.eye(4)))
    builder = up.cpp_builder(model, frame, f"build_{name}")
    label = (
        f"{name} ({robot.dof} joints, URDF {path.name}"
        + (f" --tip {tip}" if tip else "")
        + f", tip frame {frame})"
    )
    return BenchRobot(name, path, tip or None, robot.dof, label, builder, None, tip_ok, frame=frame)


def python_check(robot: BenchRobot, states: int) -> dict[str, float]:
    """Pinocchio in Python against dyngen's NumPy module: max abs error per function (DH:
    bench/pinocchio_model.py) or max error relative to max(1, |Pinocchio|) (URDF:
    bench/urdf_pinocchio.py)."""
    if robot.dh is not None:
        return {f: e for f, (e, _s) in pm.compare_python(robot.path, states).items()}
    return up.compare(robot.path, robot.tip, states)


def tip_symbol(header: Path, name: str) -> str:
    """The tip frame's symbol in the generated header (``<name>_pose_<F>``)."""
    found = re.findall(rf"\bvoid {re.escape(name)}_pose_(\w+)\(", header.read_text())
    if len(found) != 1:
        fail(f"{header}: expected one {name}_pose_<frame> function, found {found}")
    return found[0]


# --- build ------------------------------------------------------------------------------------


def write_if_changed(path: Path, text: str) -> None:
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


def dyngen_robots_inc(robots: list[BenchRobot], gen: Path) -> str:
    """bench/harness/dyngen_driver.c's robot table: each robot's header and its functions
    (the frame functions those of its tip), generated into ``gen``."""
    inc = [f'#include "{r.name}_dynamics.h"' for r in robots]
    rows = []
    for r in robots:
        n = r.name
        t = tip_symbol(gen / f"{n}_dynamics.h", n)
        rows.append(
            f'    {{"{n}", {n.upper()}_DOF, {n}_mass_matrix, {n}_coriolis_matrix, '
            f"{n}_coriolis_vector, {n}_gravity, {n}_inverse_dynamics, {n}_bias_torques, "
            f"{n}_pose_{t}, {n}_jacobian_{t}, {n}_jacobian_local_{t}, {n}_jacobian_dot_qd_{t}, "
            f"{n}_inverse_dynamics_derivatives, {n}_forward_dynamics_derivatives, "
            f"{n}_mass_matrix_inverse, {n}_control_terms_{t}}},"
        )
    return "\n".join([*inc, "static const struct robot ROBOTS[] = {", *rows, "};", ""])


def build_all(robots: list[BenchRobot], build: Path, pin: dict, want_lib: bool) -> dict[str, Path]:
    gen = build / "gen"
    gen.mkdir(parents=True, exist_ok=True)
    for r in robots:
        run(
            [
                sys.executable,
                "-m",
                "dyngen",
                "generate",
                *r.generate_args,
                "--derivatives",
                "--target",
                "c",
                "-o",
                str(gen),
                "--quiet",
            ]
        )

    write_if_changed(build / "dyngen_robots.inc", dyngen_robots_inc(robots, gen))
    builders = [r.cpp for r in robots]
    entries = []
    for r in robots:
        friction = f"build_{r.name}_friction" if r.friction else "nullptr"
        tip = "true" if r.tip_is_joint else "false"
        entries.append(f'  {{"{r.name}", build_{r.name}, {friction}, {tip}}},')
    table = ["static const ModelEntry MODELS[] = {", *entries, "};", ""]
    write_if_changed(build / "pin_models.inc", "\n".join(builders + table))

    harness = HERE / "harness"
    exes = {}
    # dyngen's code is C99 and is measured as such; "dyngen_gnu" is the same source in gcc's
    # default GNU C mode, where -ffp-contract=fast lets gcc fuse a*b + c across statements too
    for side, std in (("dyngen", ["-std=c99"]), ("dyngen_gnu", [])):
        objs = []
        for r in robots:
            obj = build / f"{r.name}_dynamics{'' if std else '_gnu'}.o"
            run(["gcc", *CFLAGS, *std, "-c", str(gen / f"{r.name}_dynamics.c"), "-o", str(obj)])
            objs.append(str(obj))
        exes[side] = build / f"{side}_driver"
        run(
            [
                "gcc",
                *CFLAGS,
                *std,
                f"-I{build}",
                f"-I{gen}",
                f"-I{harness}",
                str(harness / "dyngen_driver.c"),
                *objs,
                "-lm",
                "-o",
                str(exes[side]),
            ]
        )

    defs = [
        "-DBOOST_MPL_LIMIT_LIST_SIZE=30",
        "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
        "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
        "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
    ]
    incs = [f"-I{p}" for p in pin["includes"]] + [f"-I{build}", f"-I{harness}"]
    src = str(harness / "pin_driver.cpp")
    cmds = {
        "pinocchio": [
            "g++",
            "-std=c++17",
            *CFLAGS,
            "-DNDEBUG",
            *defs,
            *incs,
            src,
            "-o",
            str(build / "pin_driver"),
        ]
    }
    if want_lib:
        if pin["lib"] is None:
            fail(
                "libpinocchio_default.so not found next to the headers (pass --no-lib to skip that variant)"
            )
        cmds["pinlib"] = [
            "g++",
            "-std=c++17",
            "-O3",
            "-DNDEBUG",
            "-DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION",
            *defs,
            *incs,
            src,
            f"-L{pin['lib']}",
            "-lpinocchio_default",
            f"-Wl,-rpath,{pin['lib']}",
            "-o",
            str(build / "pin_driver_lib"),
        ]
    # The C++ builds take minutes: skip one whose command and inputs are unchanged.
    inputs = [harness / "pin_driver.cpp", harness / "common.h", build / "pin_models.inc"]
    procs = {}
    for k, c in cmds.items():
        exe = Path(c[c.index("-o") + 1])
        exes[k] = exe
        digest = hashlib.sha256("\0".join([*c, pin["version"]]).encode())
        for f in inputs:
            digest.update(f.read_bytes())
        stamp = exe.with_suffix(".stamp")
        if exe.exists() and stamp.exists() and stamp.read_text() == digest.hexdigest():
            print(f"     {exe.name}: up to date")
            continue
        stamp.unlink(missing_ok=True)
        procs[k] = (
            subprocess.Popen(c, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True),
            stamp,
            digest,
        )
    for k, (p, stamp, digest) in procs.items():
        out, _ = p.communicate()
        if p.returncode != 0:
            fail(f"C++ build failed: {' '.join(cmds[k])}\n{out[-6000:]}")
        stamp.write_text(digest.hexdigest())
    return exes


# --- measurements ---------------------------------------------------------------------------


def write_states(robot: BenchRobot, count: int, path: Path, seed: int) -> None:
    q, qd, qdd = pm.random_states(robot.dof, count, seed)
    lines = [f"{count} {robot.dof}"]
    for k in range(count):
        lines.append(" ".join(repr(float(x)) for x in np.concatenate([q[k], qd[k], qdd[k]])))
    write_if_changed(path, "\n".join(lines) + "\n")


def read_values(path: Path) -> dict[str, np.ndarray]:
    rows: dict[str, list[list[float]]] = {}
    for line in path.read_text().splitlines():
        name, _k, *vals = line.split()
        rows.setdefault(name, []).append([float(v) for v in vals])
    return {k: np.array(v) for k, v in rows.items()}


def timing(exe: Path, robot: str, states: Path, batches: int, calls: int) -> dict[str, float]:
    """Median ns per call of every function (one process, all functions in turn)."""
    out = run([str(exe), robot, str(states), "time", str(batches), str(calls)]).stdout
    return {name: float(med) for name, med, _best in (line.split() for line in out.splitlines())}


_LIBM = re.compile(r"/libm[.-]")


def callgrind_costs(path: Path) -> tuple[int, int]:
    """Total Ir of a callgrind profile, and the Ir spent inside libm (sin, cos, sincos).

    Self costs are the cost lines of the profile except the one after each ``calls=`` line
    (that one is the inclusive cost of the call); ``ob=`` names the object they belong to.
    """
    names: dict[str, str] = {}
    total = libm = 0
    obj, after_call = "", False
    for line in path.read_text().splitlines():
        if line.startswith(("ob=", "cob=")):
            m = re.match(r"c?ob=(\(\d+\))?\s*(.*)", line)
            key, name = m.group(1), m.group(2)
            if key and name:
                names[key] = name
            name = name or names.get(key, "")
            if line.startswith("ob="):
                obj = name
        elif line.startswith("calls="):
            after_call = True
        elif line.startswith("totals:") or line.startswith("summary:"):
            total = int(line.split()[1])
        elif line[:1].isdigit() or line[:1] in "+-*":
            if after_call:
                after_call = False
                continue
            parts = line.split()
            if len(parts) > 1 and _LIBM.search(obj):
                libm += int(parts[-1])
    if not total:
        fail(f"no totals in {path}")
    return total, libm


def callgrind_run(
    exe: Path, robot: str, states: Path, func: str, n: int, outfile: Path
) -> tuple[int, int]:
    run(
        [
            "valgrind",
            "--tool=callgrind",
            "-q",
            f"--callgrind-out-file={outfile}",
            str(exe),
            robot,
            str(states),
            "run",
            func,
            str(n),
        ]
    )
    costs = callgrind_costs(outfile)
    outfile.unlink()
    return costs


def instructions(
    exe: Path, robot: str, states: Path, func: str, n1: int, n2: int, tmp: Path
) -> tuple[float, float]:
    """Instructions per call, all and those inside libm, from the difference of two runs."""
    a = callgrind_run(exe, robot, states, func, n1, tmp)
    b = callgrind_run(exe, robot, states, func, n2, tmp)
    return (b[0] - a[0]) / (n2 - n1), (b[1] - a[1]) / (n2 - n1)


def operation_counts(robot: BenchRobot, tip: str) -> dict[str, int]:
    """dyngen's own count of arithmetic operations and libm calls per function (as
    bench/derive.py prints them), keyed by this script's function names; empty if this
    dyngen's internals differ."""
    try:
        from dyngen.frontend import load_robot_file
        from dyngen.pipeline import GenerateConfig, code_unit

        loaded = load_robot_file(robot.path, tip=robot.tip, fallback_name=robot.name).robot
        unit = code_unit(loaded, GenerateConfig(derivatives=True))
        ops = {f.spec.name: int(f.program.operations) for f in unit.functions}
        for f in FRAME_FUNCS:  # pose_<tip> etc.: the one frame generated by default
            ops[f] = ops.get(f"{f}_{tip}")
        ops["nle"] = ops.get("bias_torques")
        return ops
    except Exception as exc:
        print(f"     (no operation counts: {type(exc).__name__}: {exc})")
        return {}


_TOTAL = re.compile(r"^\s*total\s+([0-9.]+) s", re.M)


def derive_seconds(robot: BenchRobot, runs: int) -> dict | None:
    """``dyngen generate ROBOT -v`` (default targets, c and numpy; no --derivatives) RUNS
    times into a scratch folder: the median and all of the 'total' stage time it prints.
    The machine is shared, hence several runs and the median."""
    if runs <= 0:
        return None
    totals = []
    for _ in range(runs):
        with tempfile.TemporaryDirectory() as tmp:
            res = run(
                [sys.executable, "-m", "dyngen", "generate", *robot.generate_args, "-o", tmp, "-v"]
            )
            out = res.stdout + res.stderr
        m = _TOTAL.search(out)
        if m is None:
            fail(f"no 'total' line in the -v output of dyngen generate {robot.path}:\n{out}")
        totals.append(float(m.group(1)))
    return {"median": statistics.median(totals), "runs": totals}


# --- report ----------------------------------------------------------------------------------


def fmt(x: float | None, spec: str) -> str:
    return "-" if x is None else format(x, spec)


def ratio(p: float | None, d: float | None) -> float | None:
    return None if p is None or d is None or d == 0 else p / d


def table_rows(res: dict, sides: tuple[str, ...]) -> tuple[list[str], list[list[str]]]:
    head = [
        "robot",
        "function",
        "ns dyngen",
        "ns pinocchio",
        "ratio",
        "instr dyngen",
        "instr pinocchio",
        "ratio",
        "in libm dyngen",
        "in libm pinocchio",
    ]
    if "pinlib" in sides:
        head += ["ns pin. lib", "instr pin. lib"]
    head += ["max abs diff"]
    rows = []
    for robot, funcs in res.items():
        for f in FUNCS:
            r = funcs[f]
            ns, ir = r["ns"], r["instr"]
            row = [
                robot,
                f,
                fmt(ns.get("dyngen"), ".1f"),
                fmt(ns.get("pinocchio"), ".1f"),
                fmt(ratio(ns.get("pinocchio"), ns.get("dyngen")), ".2f"),
                fmt(ir.get("dyngen"), ".0f"),
                fmt(ir.get("pinocchio"), ".0f"),
                fmt(ratio(ir.get("pinocchio"), ir.get("dyngen")), ".2f"),
                fmt(r["instr_libm"].get("dyngen"), ".0f"),
                fmt(r["instr_libm"].get("pinocchio"), ".0f"),
            ]
            if "pinlib" in sides:
                row += [fmt(ns.get("pinlib"), ".1f"), fmt(ir.get("pinlib"), ".0f")]
            row += [fmt(r["max_abs_diff"]["pinocchio"], ".1e")]
            rows.append(row)
    return head, rows


def text_table(head: list[str], rows: list[list[str]]) -> str:
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(head)]

    def line(cells: list[str]) -> str:
        return "  ".join(
            c.ljust(w) if i < 2 else c.rjust(w)
            for i, (c, w) in enumerate(zip(cells, widths, strict=True))
        )

    return "\n".join([line(head), line(["-" * w for w in widths])] + [line(r) for r in rows])


def md_table(head: list[str], rows: list[list[str]]) -> str:
    out = [
        "| " + " | ".join(head) + " |",
        "|" + "|".join("---" if i < 2 else "---:" for i in range(len(head))) + "|",
    ]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def panda_rows(res: dict) -> tuple[list[str], list[list[str]]] | None:
    if "panda" not in res:
        return None
    p = res["panda"]
    head = [
        "function",
        "issue target",
        "dyngen instr",
        "met",
        "dyngen instr w/o libm",
        "met",
        "dyngen instr, GNU C",
        "met",
        "dyngen ops",
        "met",
        "Pinocchio-CasADi (issue)",
        "pinocchio instr",
        "pinocchio w/o libm",
    ]
    rows = []

    def met(x, t):
        return "-" if t is None or x is None else ("yes" if x <= t else "NO")

    for f in (
        "mass_matrix",
        "inverse_dynamics",
        "gravity",
        "coriolis_matrix",
        "nle",
        *ISSUE16_FUNCS,
    ):
        ir, lm = p[f]["instr"], p[f]["instr_libm"]
        d = ir.get("dyngen")
        d_own = None if d is None else d - lm.get("dyngen", 0.0)
        pin_own = (
            None if ir.get("pinocchio") is None else ir["pinocchio"] - lm.get("pinocchio", 0.0)
        )
        ops = p[f].get("dyngen_ops")
        t = PANDA_TARGETS.get(f)
        name = "nle (C qd + G, bias_torques)" if f == "nle" else f
        rows.append(
            [
                name,
                "-" if t is None else f"<= {t}",
                fmt(d, ".0f"),
                met(d, t),
                fmt(d_own, ".0f"),
                met(d_own, t),
                fmt(ir.get("dyngen_gnu"), ".0f"),
                met(ir.get("dyngen_gnu"), t),
                fmt(ops, "d"),
                met(ops, t),
                str(CASADI_REFERENCE.get(f, "-")),
                fmt(ir.get("pinocchio"), ".0f"),
                fmt(pin_own, ".0f"),
            ]
        )
    return head, rows


ISSUE16_FUNCS = (
    "inverse_dynamics_derivatives",
    "forward_dynamics_derivatives",
    "mass_matrix_inverse",
    "pose",
    "jacobian",
    "jacobian_local",
    "jacobian_dot_qd",
)


def issue16_rows(res: dict) -> tuple[list[str], list[list[str]]] | None:
    """Issue 16's functions, Panda and PUMA: dyngen against this run's Pinocchio and the
    issue's figures and targets (the targets are the Panda's)."""
    head = [
        "robot",
        "function",
        "target (Panda)",
        "dyngen instr",
        "met",
        "pinocchio instr",
        "ratio",
        "pinocchio (issue 16)",
        "dyngen ns",
        "pinocchio ns",
        "ratio",
    ]
    rows = []
    for robot in ("panda", "puma560"):
        if robot not in res:
            continue
        for f in ISSUE16_FUNCS:
            r = res[robot][f]
            d, pin_ir = r["instr"].get("dyngen"), r["instr"].get("pinocchio")
            t = PANDA_TARGETS.get(f) if robot == "panda" else None
            rows.append(
                [
                    robot,
                    f,
                    "-" if t is None else f"<= {t}",
                    fmt(d, ".0f"),
                    "-" if t is None or d is None else ("yes" if d <= t else "NO"),
                    fmt(pin_ir, ".0f"),
                    fmt(ratio(pin_ir, d), ".1f"),
                    str(ISSUE16_PINOCCHIO[robot].get(f, "-")),
                    fmt(r["ns"].get("dyngen"), ".1f"),
                    fmt(r["ns"].get("pinocchio"), ".1f"),
                    fmt(ratio(r["ns"].get("pinocchio"), r["ns"].get("dyngen")), ".1f"),
                ]
            )
    return (head, rows) if rows else None


def control_terms_rows(res: dict) -> tuple[list[str], list[list[str]]] | None:
    """control_terms (B, h, T and J of the tip in one call) against the sum of the four
    separate calls it replaces, per robot and side: is one call worth having?"""
    head = ["robot", "side", "control_terms instr", "B + h + T + J instr", "ratio", "saving"]
    rows = []
    for robot, funcs in res.items():
        for side in SIDES:
            one = funcs["control_terms"]["instr"].get(side)
            parts = [funcs[f]["instr"].get(side) for f in CONTROL_TERMS_PARTS]
            if one is None or any(p is None for p in parts):
                continue
            total = sum(p for p in parts if p is not None)
            rows.append(
                [
                    robot,
                    SIDE_TITLES[side],
                    fmt(one, ".0f"),
                    fmt(total, ".0f"),
                    fmt(one / total, ".2f"),
                    f"{100 * (1 - one / total):.0f} %",
                ]
            )
    return (head, rows) if rows else None


def urdf_rows(
    res: dict, derive: dict, dh: str = "panda", urdf: str = "panda_urdf"
) -> tuple[list[str], list[list[str]]] | None:
    """Issue 13 section 7: the URDF Panda's instruction counts and derivation time against
    the DH Panda's (targets: within 1.1x and 1.2x)."""
    if dh not in res or urdf not in res:
        return None
    head = ["function", "DH instr", "URDF instr", "URDF / DH", f"<= {URDF_INSTR_RATIO}"]
    rows = []
    for f in FUNCS:
        a, b = res[dh][f]["instr"].get("dyngen"), res[urdf][f]["instr"].get("dyngen")
        q = ratio(b, a)
        rows.append(
            [
                f,
                fmt(a, ".0f"),
                fmt(b, ".0f"),
                fmt(q, ".3f"),
                "-" if q is None else ("yes" if q <= URDF_INSTR_RATIO else "NO"),
            ]
        )
    if derive.get(dh) and derive.get(urdf):
        a, b = derive[dh]["median"], derive[urdf]["median"]
        rows.append(
            [
                "derivation (s, median)",
                f"{a:.2f}",
                f"{b:.2f}",
                f"{b / a:.3f}",
                f"<= {URDF_DERIVE_RATIO}: " + ("yes" if b / a <= URDF_DERIVE_RATIO else "NO"),
            ]
        )
    return head, rows


PANDA_NOTE = (
    "instr: callgrind x86 instructions per call, driver loop (~10) and libm's sin/cos included; "
    "w/o libm: those outside libm (dyngen computes its sines and cosines inline, in one vectorised loop "
    "per call); GNU C: the same dyngen source compiled without -std=c99 (gcc's default gnu17, whose "
    "-ffp-contract=fast also fuses products that the C99 build keeps shared); ops: dyngen's own count "
    "of arithmetic operations and libm calls (bench/derive.py). The issue "
    "does not say how its figures were counted; if they are CasADi's Function.n_instructions() (SX "
    "algorithm steps, one per operation), they compare with 'ops' rather than with machine instructions."
)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "robots",
        nargs="*",
        type=Path,
        default=[
            ROOT / "robots" / "puma560.yaml",
            ROOT / "robots" / "panda.yaml",
            Path(f"{ROOT / 'tests' / 'data' / 'urdf' / 'panda.urdf'}:panda_hand"),
            ROOT / "bench" / "robots" / "panda_rtb.yaml",
        ],
        help="robot YAML files or FILE.urdf[:TIP] "
        "(default: PUMA 560, Panda, URDF Panda, the Robotics Toolbox's Panda)",
    )
    parser.add_argument(
        "--batches", type=int, default=21, help="timed batches per function (default 21)"
    )
    parser.add_argument("--calls", type=int, default=10000, help="calls per batch (default 10000)")
    parser.add_argument(
        "--repeat",
        type=int,
        default=3,
        help="timing rounds, the sides in turn; the best median is kept (default 3)",
    )
    parser.add_argument(
        "--states", type=int, default=1024, help="random states, a power of two (default 1024)"
    )
    parser.add_argument(
        "--check", type=int, default=256, help="states compared for values (default 256)"
    )
    parser.add_argument(
        "--cg-calls",
        type=int,
        nargs=2,
        default=(100, 2100),
        metavar=("N1", "N2"),
        help="calls in the two callgrind runs (default 100 2100)",
    )
    parser.add_argument("--no-callgrind", action="store_true", help="skip the instruction counts")
    parser.add_argument(
        "--derive-runs",
        type=int,
        default=5,
        help="timed runs of 'dyngen generate -v' per robot, median kept (default 5; 0 skips)",
    )
    parser.add_argument(
        "--no-lib", action="store_true", help="skip the libpinocchio_default variant"
    )
    parser.add_argument(
        "--tol",
        type=float,
        default=1e-9,
        help="max abs difference allowed, times max(1, max |value|) (default 1e-9)",
    )
    parser.add_argument(
        "--dyngen-src",
        type=Path,
        help="use the dyngen package in this folder (holding dyngen/) instead of the installed one",
    )
    parser.add_argument("--build", type=Path, default=HERE / "build")
    parser.add_argument("--results", type=Path, default=HERE / "results")
    args = parser.parse_args(argv)
    if args.states & (args.states - 1):
        parser.error("--states must be a power of two")

    start = time.perf_counter()
    load_before = os.getloadavg()[0]
    pm.use_dyngen_src(args.dyngen_src)
    pin = find_pinocchio()
    tools = tool_versions(not args.no_callgrind)
    sides = ("dyngen", "pinocchio") + (() if args.no_lib else ("pinlib",))
    args.build.mkdir(parents=True, exist_ok=True)
    args.results.mkdir(parents=True, exist_ok=True)
    robots = [load_bench_robot(p) for p in args.robots]
    if len({r.name for r in robots}) != len(robots):
        fail("two robots with the same name: " + ", ".join(r.name for r in robots))
    print(f"pinocchio {pin['version']}; {tools['gcc']}; {machine_note()}")

    print("1. Pinocchio model (Python) vs dyngen NumPy, max abs error over 50 random states:")
    py_check = {}
    for robot in robots:
        py_check[robot.name] = python_check(robot, 50)
        print(
            f"   {robot.name:<12}"
            + "  ".join(f"{f} {e:.1e}" for f, e in py_check[robot.name].items())
        )

    t0 = time.perf_counter()
    print("2-3. generating dyngen C and compiling both drivers ...", flush=True)
    exes = build_all(robots, args.build, pin, not args.no_lib)
    build_seconds = time.perf_counter() - t0
    print(f"     built in {build_seconds:.0f} s")

    res: dict[str, dict] = {}
    ok = True
    for robot in robots:
        states = args.build / f"states_{robot.name}.txt"
        write_states(robot, args.states, states, seed=2024)
        vals = {}
        for side in sides:
            out = args.build / f"values_{robot.name}_{side}.txt"
            run([str(exes[side]), robot.name, str(states), "values", str(args.check), str(out)])
            vals[side] = read_values(out)
        res[robot.name] = {}
        ops = operation_counts(
            robot, tip_symbol(args.build / "gen" / f"{robot.name}_dynamics.h", robot.name)
        )
        for f in FUNCS:
            diffs = {
                s: float(np.max(np.abs(vals[s][f] - vals["dyngen"][f])))
                for s in sides
                if s != "dyngen"
            }
            scale = float(np.max(np.abs(vals["dyngen"][f])))
            # absolute for values of order 1, relative for larger ones (B^-1 and the
            # derivatives of forward dynamics reach 1e3 on light wrists)
            ok &= all(d <= args.tol * max(1.0, scale) for d in diffs.values())
            res[robot.name][f] = {
                "max_abs_diff": diffs,
                "max_abs_value": scale,
                "ns": {},
                "instr": {},
                "instr_libm": {},
                "pinocchio_call": PIN_NAMES[f],
            }
            res[robot.name][f]["dyngen_ops"] = ops.get(f)
        print(
            f"4. values {robot.name}: max abs diff vs dyngen C over {args.check} states: "
            + ", ".join(f"{f} {res[robot.name][f]['max_abs_diff']['pinocchio']:.1e}" for f in FUNCS)
        )

        for _ in range(args.repeat):  # the sides in turn, the best median of each kept
            for side in sides:
                for f, ns in timing(
                    exes[side], robot.name, states, args.batches, args.calls
                ).items():
                    old = res[robot.name][f]["ns"].get(side)
                    res[robot.name][f]["ns"][side] = ns if old is None else min(old, ns)
        print(f"5. timed {robot.name}", flush=True)

        if not args.no_callgrind:
            n1, n2 = args.cg_calls
            for side in (*sides, "dyngen_gnu") if robot.name == "panda" else sides:
                for f in FUNCS:
                    total, libm = instructions(
                        exes[side], robot.name, states, f, n1, n2, args.build / "callgrind.out"
                    )
                    res[robot.name][f]["instr"][side] = total
                    res[robot.name][f]["instr_libm"][side] = libm
            print(f"6. callgrind {robot.name}", flush=True)

    derive = {}
    if args.derive_runs > 0:
        print(f"7. derivation time, {args.derive_runs} runs of 'dyngen generate -v' per robot:")
        for robot in robots:
            derive[robot.name] = derive_seconds(robot, args.derive_runs)
            print(
                f"   {robot.name:<12} median {derive[robot.name]['median']:.2f} s  (runs: "
                + ", ".join(f"{t:.2f}" for t in derive[robot.name]["runs"])
                + ")",
                flush=True,
            )

    seconds = time.perf_counter() - start
    head, rows = table_rows(res, sides)
    print()
    print(
        "ns/call: median of",
        args.batches,
        "batches of",
        args.calls,
        "calls; instr/call: callgrind Ir,",
        "(Ir(N2) - Ir(N1)) / (N2 - N1); ratio = pinocchio / dyngen (> 1: dyngen is faster / leaner)",
    )
    print(text_table(head, rows))
    pr = panda_rows(res)
    if pr:
        print()
        print("Panda, instructions per call, against the issue's figures:")
        print(text_table(*pr))
        print(PANDA_NOTE)
    i16 = issue16_rows(res)
    if i16:
        print()
        print("Issue 16: frames and derivatives, instructions per call:")
        print(text_table(*i16))
    ct = control_terms_rows(res)
    if ct:
        print()
        print("control_terms against the separate functions, instructions per call:")
        print(text_table(*ct))
    ur = urdf_rows(res, derive)
    if ur:
        print()
        print("Issue 13 section 7: URDF Panda (--tip panda_hand) against the DH Panda, dyngen:")
        print(text_table(*ur))
    print()
    print(
        f"values agree to {args.tol:g}: {'yes' if ok else 'NO'}; "
        f"whole run {seconds:.0f} s (build {build_seconds:.0f} s)"
    )

    now = dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    meta = {
        "date": now,
        "compiler": tools["gcc"],
        "cxx": tools["g++"],
        "valgrind": tools.get("valgrind"),
        "machine": machine_note(),
        "load_average_1min": [round(load_before, 2), round(os.getloadavg()[0], 2)],
        "pinocchio": pin["version"],
        "dyngen": run([sys.executable, "-m", "dyngen", "--version"]).stdout.strip(),
        "dyngen_source": dyngen_source(args.dyngen_src),
        "flags": {
            "dyngen": "gcc " + " ".join(CFLAGS) + " -std=c99",
            "dyngen_gnu": "gcc " + " ".join(CFLAGS) + " (GNU C: gcc's default gnu17)",
            "pinocchio": "g++ -std=c++17 " + " ".join(CFLAGS) + " -DNDEBUG (header-only)",
            "pinlib": "g++ -std=c++17 -O3 -DNDEBUG, calls into libpinocchio_default.so as shipped",
        },
        "batches": args.batches,
        "calls": args.calls,
        "states": args.states,
        "check_states": args.check,
        "callgrind_calls": list(args.cg_calls),
        "seconds": round(seconds, 1),
        "forward_dynamics_derivatives_tau": "the state's third vector (uniform in [-5, 5])",
        "values_agree": ok,
        "tolerance": args.tol,
    }
    (args.results / "compare.json").write_text(
        json.dumps(
            {
                "meta": meta,
                "python_check": py_check,
                "results": res,
                "derivation_seconds": derive,
                "issue16_pinocchio": ISSUE16_PINOCCHIO,
                "casadi_rnea_jacobian": CASADI_RNEA_JACOBIAN,
                "panda_targets": PANDA_TARGETS,
                "pinocchio_casadi_reference": CASADI_REFERENCE,
            },
            indent=2,
        )
        + "\n"
    )
    md = [
        "# dyngen vs Pinocchio",
        "",
        f"- date: {now}",
        f"- compiler: {tools['gcc']} / {tools['g++']}",
        f"- machine: {meta['machine']}; 1-min load average {load_before:.2f} at the start, "
        f"{os.getloadavg()[0]:.2f} at the end (above ~0.5 the ns are inflated by other work)",
        f"- Pinocchio {pin['version']} (PyPI `pin`); {meta['dyngen']} ({meta['dyngen_source']})",
        "- robots: " + "; ".join(r.label for r in robots),
        "- tip frame: dyngen's default frame, its last link's frame; Pinocchio's frame 'tip' on "
        "the same body, here the last joint's frame in every case (modified-DH Panda: link 7; PUMA: "
        "its last DH row is the identity; URDF Panda --tip panda_hand: dyngen's default frame is "
        "panda_link7, the hand merged into it), so Pinocchio's joint calls",
        "- forward_dynamics_derivatives at tau = the state's third vector (uniform in [-5, 5]); "
        "joint friction (PUMA): Pinocchio gets tau - tau_f(qd) and its ddq_dv has B^-1 diag(F_v) "
        "subtracted, its dtau_dv diag(F_v) added, inside the timed loop",
        f"- flags: dyngen `{meta['flags']['dyngen']}`; pinocchio `{meta['flags']['pinocchio']}`; "
        f"pin. lib `{meta['flags']['pinlib']}`",
        f"- ns/call: median of {args.batches} batches of {args.calls} calls over {args.states} random states; "
        f"instr/call: callgrind, (Ir(N2) - Ir(N1)) / (N2 - N1) with N = {args.cg_calls[0]}, {args.cg_calls[1]} "
        "(includes ~10 instructions of driver loop)",
        "- ratio = pinocchio / dyngen; max abs diff = largest absolute difference between the C++ Pinocchio "
        f"(header-only) and dyngen's C over {args.check} states (crba's upper triangle symmetrised); "
        f"the run fails above {args.tol:g} x max(1, max |value|)",
        "- pinocchio calls: "
        + "; ".join(f"{f} = {PIN_NAMES[f]}" for f in FUNCS)
        + "; dyngen's nle = bias_torques (one call; joint friction added to Pinocchio's nle for robots that have it)",
        "",
        md_table(head, rows),
        "",
    ]
    if pr:
        md += [
            "## Panda against the issue's figures (instructions per call)",
            "",
            md_table(*pr),
            "",
            PANDA_NOTE,
            "",
        ]
    if i16:
        md += [
            "## Issue 16: frames and derivatives (instructions per call, ns)",
            "",
            md_table(*i16),
            "",
            "Targets are the Panda's (issue 16 section 3). 'pinocchio instr' is this run's header-only "
            "build; 'pinocchio (issue 16)' the figure the issue quotes. CasADi's generated Jacobian of "
            "RNEA w.r.t. (q, qd) (issue 16): Panda 12 844 reverse / 15 751 forward, PUMA 7 076 / 7 730.",
            "",
        ]
    if ct:
        md += [
            "## control_terms: B, h, T and J in one call against the four calls",
            "",
            md_table(*ct),
            "",
            "dyngen's control_terms_<tip> is one program: the sines and cosines, the joint "
            "rotations and the frame chain that B, h, the pose and the Jacobian share are "
            "computed once. Pinocchio's side is computeAllTerms, which also computes the centre "
            "of mass, its Jacobian, the centroidal momentum and the energies.",
            "",
        ]
    if ur:
        md += [
            "## Issue 13 section 7: the URDF Panda against the DH Panda (dyngen)",
            "",
            md_table(*ur),
            "",
            "URDF: tests/data/urdf/panda.urdf --tip panda_hand (the hand merged into link 7, the "
            "fingers held at 0 as rigid mass); its frame functions are those of dyngen's default "
            "frame panda_link7 (the URDF link frame), the DH Panda's those of link 7's DH frame. "
            "Derivation: 'total' of `dyngen generate -v` "
            "(c and numpy, default options), median of "
            f"{args.derive_runs} runs on the shared machine.",
            "",
        ]
    md += [
        f"Values agree to {args.tol:g}: {'yes' if ok else 'NO'}. Whole run: {seconds:.0f} s.",
        "",
    ]
    (args.results / "compare.md").write_text("\n".join(md))
    print(f"wrote {args.results / 'compare.md'} and {args.results / 'compare.json'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
