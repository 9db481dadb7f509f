"""dyngen's generated NumPy module side by side with Pinocchio's Python bindings.

    pip install pin                  # Pinocchio (PyPI "pin")
    python bench/python.py [robots/puma560.yaml robots/panda.yaml] [--states 10000] [--repeat 7]

For every robot, in one run: the Pinocchio model of bench/pinocchio_model.py (the same
joint placements and inertias as the YAML, checked there against dyngen), and dyngen's
NumPy module generated from the same file. Per function:

- Pinocchio: one Python call (µs), cycling over pre-generated random states: what a
  Python user pays per state, since its functions take one state at a time;
- dyngen, one state (µs): a 1-D call;
- dyngen, a batch: one call on ``--states`` states, in µs per state;
- each of the two dyngen columns twice: the module computing with NumPy (no library), and
  the module running the library ``dyngen generate --compile`` built beside it (the
  default flags: -O2, with AVX2 and FMA where the CPU has them, no -march: what a user gets);
- ratios: dyngen's time over Pinocchio's per-call time (below 1: dyngen is faster).

Times are CPU time of the measuring thread (``time.thread_time``: NumPy's ufuncs and
Pinocchio's calls run in it), not wall time: on this shared 2-core machine, wall time
mostly measures how long the process waited for a core. Each timing is the median of
``--repeat`` repetitions, interleaved (dyngen batch, Pinocchio, dyngen single) so that
the cache and memory contention from other work affects all three alike.

Values are checked first: dyngen's and Pinocchio's results agree; the regressor only as
Y π = τ against dyngen's own τ, since Pinocchio orders its parameters differently and has
no motor or friction columns.

Where the batch time goes: NumPy's floor. The batch kernel is one ufunc call per operation
on rows of states (plus one np.sin and one np.cos call over all angles), so per state it
costs at least ``ufunc calls × t_op + 2 angles × t_trig``: the columns "floor" and "trig"
give that bound, with t_op (a two-row np.multiply into a third) and t_trig (np.sin on the
angle block) measured in the same run on rows as long as the batch. What the kernel adds
on top is Python's cost per ufunc call, copies and the output's first touch.

Functions, dyngen / Pinocchio:
  mass_matrix        crba (upper triangle; not symmetrised when timed)
  inverse_dynamics   rnea (+ joint friction, added after it, for robots that have it: not timed)
  bias_torques       nonLinearEffects (C q̇ + G; + friction likewise)
  coriolis_matrix    computeCoriolisMatrix
  gravity            computeGeneralizedGravity
  regressor          computeJointTorqueRegressor

Writes bench/results/python.md.
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

import pinocchio_model as pm  # noqa: E402

FUNCTIONS = {  # dyngen name -> (Pinocchio name, dyngen inputs)
    "mass_matrix": ("crba", ("q",)),
    "inverse_dynamics": ("rnea", ("q", "qd", "qdd")),
    "bias_torques": ("nonLinearEffects", ("q", "qd")),
    "coriolis_matrix": ("computeCoriolisMatrix", ("q", "qd")),
    "gravity": ("computeGeneralizedGravity", ("q",)),
    "regressor": ("computeJointTorqueRegressor", ("q", "qd", "qdd")),
}
TARGET = 0.2  # issue 15: per state in a batch of 10 000, at most 0.2x Pinocchio's per-call time


def pinocchio_calls(pin, model, data):
    return {
        "mass_matrix": lambda q: pin.crba(model, data, q),
        "inverse_dynamics": lambda q, qd, qdd: pin.rnea(model, data, q, qd, qdd),
        "bias_torques": lambda q, qd: pin.nonLinearEffects(model, data, q, qd),
        "coriolis_matrix": lambda q, qd: pin.computeCoriolisMatrix(model, data, q, qd),
        "gravity": lambda q: pin.computeGeneralizedGravity(model, data, q),
        "regressor": lambda q, qd, qdd: pin.computeJointTorqueRegressor(model, data, q, qd, qdd),
    }


def per_call(function, states: list[tuple], calls: int) -> float:
    """µs per call of ``function`` over ``calls`` calls cycling through ``states``."""
    count = len(states)
    start = time.thread_time()
    for k in range(calls):
        function(*states[k % count])
    return (time.thread_time() - start) / calls * 1e6


def element_costs(q: np.ndarray, repeat: int) -> tuple[float, float]:
    """(t_op, t_trig) in µs per element: np.multiply of two rows of len(q) states into a
    third, and np.sin of the (joints, states) block of angles, as the kernel calls them."""
    rows = np.ascontiguousarray(q.T)
    a, b = rows[0].copy(), rows[1].copy()
    c = np.empty_like(a)
    trig = np.empty_like(rows)
    op, sine = [], []
    for _ in range(repeat):
        start = time.thread_time()
        for _ in range(200):
            np.multiply(a, b, c)
        op.append((time.thread_time() - start) / (200 * a.size) * 1e6)
        start = time.thread_time()
        for _ in range(5):
            np.sin(rows, trig)
        sine.append((time.thread_time() - start) / (5 * rows.size) * 1e6)
    return statistics.median(op), statistics.median(sine)


def kernel_calls(source: str, name: str) -> int:
    """Elementwise ufunc calls in the generated ``_<name>_kernel`` (arithmetic, sign and
    copies; the one sine-and-cosine call apart): read from the module's source."""
    body = source.split(f"\ndef _{name}_kernel(", 1)[1].split("\n\n\n", 1)[0]
    calls = ("add(", "sub(", "mul(", "div(", "neg(", "copyto(")
    return sum(line.strip().startswith(calls) for line in body.splitlines())


def check_values(robot, dg, pin_calls, states) -> float:
    """Largest difference between dyngen and Pinocchio over the states, relative to scale."""
    worst = 0.0
    for state in states:
        q, qd, qdd = state
        friction = pm.friction_torques(robot, qd)
        pairs = [
            (
                dg.mass_matrix(q),
                np.triu(pin_calls["mass_matrix"](q)) + np.triu(pin_calls["mass_matrix"](q), 1).T,
            ),
            (dg.inverse_dynamics(q, qd, qdd), pin_calls["inverse_dynamics"](q, qd, qdd) + friction),
            (dg.bias_torques(q, qd), pin_calls["bias_torques"](q, qd) + friction),
            (dg.coriolis_matrix(q, qd), pin_calls["coriolis_matrix"](q, qd)),
            (dg.gravity(q), pin_calls["gravity"](q)),
            (dg.regressor(q, qd, qdd) @ dg.PARAMETERS, dg.inverse_dynamics(q, qd, qdd)),
        ]
        for a, b in pairs:
            worst = max(worst, float(np.max(np.abs(a - b))) / max(1.0, float(np.max(np.abs(b)))))
    return worst


def measure(path: Path, states: int, repeat: int, seed: int = 1) -> dict:
    pin = pm.import_pinocchio()
    robot = pm.load_dh(path)
    model = pm.build_model(robot)
    data = model.createData()
    calls = pinocchio_calls(pin, model, data)
    with tempfile.TemporaryDirectory() as tmp:
        dg = pm.load_numpy_module(path, Path(tmp), robot.name, compile_library=True)
        source = Path(dg.__file__).read_text()
    if dg.LIBRARY is None:
        raise SystemExit(f"{path}: the module did not load the library dyngen --compile built")
    q, qd, qdd = pm.random_states(robot.dof, states, seed)
    arrays = {"q": q, "qd": qd, "qdd": qdd}
    singles = [tuple(a[k] for a in (q, qd, qdd)) for k in range(256)]
    error = check_values(robot, dg, calls, singles[:32])  # the library
    dg.use_library(False)
    error = max(error, check_values(robot, dg, calls, singles[:32]))  # NumPy
    t_op, t_trig = element_costs(q, repeat)
    rows = {}
    for name, (pin_name, inputs) in FUNCTIONS.items():
        function = getattr(dg, name)
        batch_args = [arrays[i] for i in inputs]
        one = [tuple(s[("q", "qd", "qdd").index(i)] for i in inputs) for s in singles]
        single_calls = max(50, min(2000, int(2e5 / max(1, len(function.__doc__)))))
        function(*batch_args)  # warm up
        batch, pinocchio, single, batch_c, single_c, batch_out = [], [], [], [], [], []
        write_fresh, write_reused = [], []
        reused = np.empty(np.shape(function(*batch_args)))  # out=: one array for all repetitions
        for _ in range(repeat):
            start = time.thread_time()  # the memory floor: only writing the batch's result,
            np.empty(reused.shape).fill(1.0)  # into fresh pages (the kernel zeroes them first)
            write_fresh.append((time.thread_time() - start) / states * 1e6)
            start = time.thread_time()
            reused.fill(1.0)  # and into the reused array
            write_reused.append((time.thread_time() - start) / states * 1e6)
            dg.use_library(False)
            start = time.thread_time()
            function(*batch_args)
            batch.append((time.thread_time() - start) / states * 1e6)
            pinocchio.append(per_call(calls[name], one, 5000))
            single.append(per_call(function, one, single_calls))
            dg.use_library(True)
            start = time.thread_time()
            function(*batch_args)
            batch_c.append((time.thread_time() - start) / states * 1e6)
            start = time.thread_time()
            function(*batch_args, out=reused)
            batch_out.append((time.thread_time() - start) / states * 1e6)
            single_c.append(per_call(function, one, 2000))
        ops, angles = kernel_calls(source, name), getattr(dg, "_" + name.upper()).angles
        rows[name] = {
            "operations": ops,
            "trig_us": 2 * angles * t_trig,
            "floor_us": ops * t_op + 2 * angles * t_trig,
            "pinocchio": pin_name,
            "pin_us": statistics.median(pinocchio),
            "single_us": statistics.median(single),
            "batch_us": statistics.median(batch),
            "single_c_us": statistics.median(single_c),
            "batch_c_us": statistics.median(batch_c),
            "batch_out_us": statistics.median(batch_out),
            "write_fresh_us": statistics.median(write_fresh),
            "write_reused_us": statistics.median(write_reused),
        }
    return {
        "robot": robot.name,
        "dof": robot.dof,
        "error": error,
        "rows": rows,
        "t_op_ns": t_op * 1e3,
        "t_trig_ns": t_trig * 1e3,
        "pin_version": pin.__version__,
    }


def library_flags() -> tuple[str, ...]:
    """The flags ``dyngen generate --compile`` builds the library with on this machine."""
    from dyngen.emit import library

    return (*library.FLAGS, *library.vector_flags())


def markdown(results: list[dict], states: int, repeat: int, load: tuple[float, float]) -> str:
    now = dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    cpu = platform.processor() or platform.machine()
    lines = [
        "# dyngen's NumPy module vs Pinocchio's Python bindings",
        "",
        f"- date: {now}; machine: {cpu}, {os.cpu_count()} cores, shared with other work "
        f"(1-min load average {load[0]:.2f} at the start, {load[1]:.2f} at the end)",
        f"- Pinocchio {results[0]['pin_version']} (PyPI `pin`), NumPy {np.__version__}, "
        f"Python {platform.python_version()}",
        f"- batch: one call on {states} random states (|q| ≤ π, |q̇| ≤ 2, |q̈| ≤ 5), µs per state; "
        "single and Pinocchio: µs per call over 256 states; CPU time of the thread "
        f"(time.thread_time), each the median of {repeat} interleaved repetitions",
        "- ratio = dyngen / Pinocchio per call (below 1: dyngen is faster); issue 15's target for "
        f"the batch: ≤ {TARGET}",
        "- largest difference from Pinocchio over 32 states, relative to scale: "
        + ", ".join(f"{r['robot']} {r['error']:.1e}" for r in results),
        "- floor = NumPy's lower bound for the batch, µs per state: ufunc calls × t_op + "
        "2 angles × t_trig, both measured in this run on rows of the batch's length "
        "(t_op, t_trig: "
        + ", ".join(f"{r['robot']} {r['t_op_ns']:.2f} ns, {r['t_trig_ns']:.1f} ns" for r in results)
        + "); trig = its sine and cosine part",
        "",
        "- library = the module running lib<name>_dynamics.so from `dyngen generate --compile` "
        f"(cc {' '.join(library_flags())}); NumPy = the same module without it; into out= = the "
        "library's batch written into one preallocated array reused by every repetition",
        "- writing = the memory floor, µs per state: only filling an array of the batch's result "
        "shape (ndarray.fill), fresh from np.empty (the kernel zeroes its pages on first touch) "
        "or the reused one; a batch cannot cost less than writing its result",
        "",
        "## The module with its library (`--compile`)",
        "",
        "| robot | function | Pinocchio | µs Pinocchio | µs single | ratio | "
        f"µs/state batch | ratio | ≤ {TARGET} | writing | µs/state into out= | ratio | ≤ {TARGET} | "
        "writing |",
        "|---|---|---|---:|---:|---:|---:|---:|:-:|---:|---:|---:|:-:|---:|",
    ]
    for r in results:
        for name, row in r["rows"].items():
            ratio_single = row["single_c_us"] / row["pin_us"]
            ratio_batch = row["batch_c_us"] / row["pin_us"]
            ratio_out = row["batch_out_us"] / row["pin_us"]
            lines.append(
                f"| {r['robot']} | {name} | {row['pinocchio']} | {row['pin_us']:.2f} | "
                f"{row['single_c_us']:.2f} | {ratio_single:.2f} | {row['batch_c_us']:.3f} | "
                f"{ratio_batch:.3f} | {'yes' if ratio_batch <= TARGET else 'no'} | "
                f"{row['write_fresh_us']:.3f} | "
                f"{row['batch_out_us']:.3f} | {ratio_out:.3f} | "
                f"{'yes' if ratio_out <= TARGET else 'no'} | {row['write_reused_us']:.3f} |"
            )
    lines += [
        "",
        "## The module computing with NumPy (no library)",
        "",
        "| robot | function | µs Pinocchio | µs single | ratio | µs/state batch | ratio | "
        "ufunc calls | floor | trig |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in results:
        for name, row in r["rows"].items():
            ratio_single = row["single_us"] / row["pin_us"]
            ratio_batch = row["batch_us"] / row["pin_us"]
            lines.append(
                f"| {r['robot']} | {name} | {row['pin_us']:.2f} | "
                f"{row['single_us']:.2f} | {ratio_single:.1f} | {row['batch_us']:.3f} | "
                f"{ratio_batch:.2f} | {row['operations']} | {row['floor_us']:.3f} | "
                f"{row['trig_us']:.3f} |"
            )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "robots",
        nargs="*",
        type=Path,
        default=[ROOT / "robots" / "puma560.yaml", ROOT / "robots" / "panda.yaml"],
    )
    parser.add_argument(
        "--states", type=int, default=10000, help="states per batch (default 10000)"
    )
    parser.add_argument(
        "--repeat", type=int, default=7, help="repetitions, median taken (default 7)"
    )
    parser.add_argument("--output", type=Path, default=HERE / "results" / "python.md")
    parser.add_argument(
        "--dyngen-src", type=Path, help="use the dyngen package in this folder (holding dyngen/)"
    )
    args = parser.parse_args(argv)
    pm.use_dyngen_src(args.dyngen_src)
    load_start = os.getloadavg()[0]
    results = [measure(path, args.states, args.repeat) for path in args.robots]
    text = markdown(results, args.states, args.repeat, (load_start, os.getloadavg()[0]))
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
