"""Time ``dyngen identify`` on a long log (issue 14, §5: 100 000 Panda samples in ≤ 10 s).

Writes a log of S samples at 1 kHz with columns t, q1..qN, tau1..tauN (a 5-harmonic
multi-sine, torques Y_b β of the nominal robot plus 1 % noise), then runs the command
(consistency included) in a fresh interpreter and prints its wall-clock and CPU time, and
each stage's CPU time in this process. Run: python bench/identify_speed.py [panda] [100000]
"""

from __future__ import annotations

import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def write_log(robot_file: Path, samples: int, path: Path) -> None:
    from dyngen.load import load_robot
    from dyngen.pipeline import identification_problem

    robot = load_robot(robot_file).robot
    model = identification_problem(robot)
    n = robot.dof
    t = np.arange(samples) / 1000.0
    rng = np.random.default_rng(1)
    k = np.arange(1, 6)
    w = 2 * np.pi * 0.1 * k
    a, b = rng.normal(size=(2, n, 5)) * 0.5 / k
    s, c = np.sin(w * t[:, None, None]), np.cos(w * t[:, None, None])
    q = np.sum(a * s + b * c, -1)
    qd = np.sum(w * (a * c - b * s), -1)
    qdd = np.sum(-(w**2) * (a * s + b * c), -1)
    tau = model.base_regressor(q, qd, qdd) @ np.asarray(model.base.values)
    tau += rng.normal(size=tau.shape) * 0.01 * np.sqrt(np.mean(tau**2, 0))
    names = ["t"] + [f"q{j + 1}" for j in range(n)] + [f"tau{j + 1}" for j in range(n)]
    np.savetxt(path, np.column_stack([t, q, tau]), delimiter=",", header=",".join(names),
               comments="", fmt="%.17g")  # fmt: skip


def stages(robot_file: Path, log: Path) -> None:
    from threadpoolctl import threadpool_limits

    from dyngen import identify as ident
    from dyngen.identify.estimation import compress
    from dyngen.load import load_robot
    from dyngen.pipeline import identification_problem

    clock = [time.process_time()]

    def lap(name: str) -> None:
        now = time.process_time()
        print(f"  {name:28s} {now - clock[0]:6.2f} s CPU")
        clock[0] = now

    robot = load_robot(robot_file).robot
    log_data = ident.read_log(log, robot)
    lap("read the log")
    model = identification_problem(robot)
    lap("derive the regressor")
    q, qd, qdd, tau = ident.derivatives(log_data, 10.0, model.base.count)
    lap("filter and differentiate")
    with threadpool_limits(limits=1):
        y = ident.base_regressor_stack(model, q, qd, qdd)
        lap("evaluate the regressor")
        low_pass = ident.LowPass(log_data.rate, 10.0)
        for j in range(y.shape[0]):
            y[j] = low_pass(y[j], axis=-1)
        lap("filter the regressor")
        compress(y, tau)
        lap("QR per joint")


def main() -> None:
    name = sys.argv[1] if len(sys.argv) > 1 else "panda"
    samples = int(sys.argv[2]) if len(sys.argv) > 2 else 100_000
    robot_file = ROOT / "robots" / f"{name}.yaml"
    with tempfile.TemporaryDirectory() as folder:
        log = Path(folder) / "log.csv"
        write_log(robot_file, samples, log)
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        command = [sys.executable, "-m", "dyngen", "identify", str(robot_file), str(log)]
        subprocess.run([*command, "-o", str(Path(folder) / "x.yaml"), "-q"], check=True)
        wall = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        print(f"{name}, {samples} samples (t, q, tau): {wall:.2f} s wall, {cpu:.2f} s CPU")
        stages(robot_file, log)


if __name__ == "__main__":
    main()
