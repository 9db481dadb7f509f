"""Does an optimised excitation identify better than a random one?  (issue 14, §2)

For a bundled robot with the given limits: one period of the optimised trajectory
(``dyngen.excite.optimise``) and one of a random feasible trajectory of the same shape,
sampled at 100 Hz; torques of the true robot (the reference's, of the nominal file) with
1 % Gaussian noise per joint; ``dyngen identify`` (measured q̇, q̈; default consistency);
then the identified model's torque error on fresh random states, relative to the torque
RMS, per trajectory. Run: python bench/excite_identify.py [puma560] [seeds]
"""

from __future__ import annotations

import dataclasses
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from dyngen import excite
from dyngen.identify import identify
from dyngen.load import load_robot, parse_robot
from dyngen.model import JointType, Limits
from dyngen.pipeline import identification_problem
from dyngen.reference import ReferenceRobot

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    name = sys.argv[1] if len(sys.argv) > 1 else "puma560"
    seeds = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    path = ROOT / "robots" / f"{name}.yaml"
    robot = load_robot(path).robot
    limits = Limits(-2.5, 2.5, 2.0, 8.0)
    links = tuple(
        dataclasses.replace(
            link,
            limits=limits if link.joint is JointType.REVOLUTE else Limits(-0.2, 0.2, 0.5, 2),
        )
        for link in robot.links
    )
    robot = dataclasses.replace(robot, links=links)
    truth = ReferenceRobot.from_file(path)
    model = identification_problem(robot)
    joint_limits = excite.joint_limits(robot)
    start = time.process_time()
    optimised = excite.optimise(model, joint_limits, 5, 0.1, seed=0)
    print(
        f"{name}: optimised cond {optimised.condition:.3g} (random median "
        f"{optimised.random_condition:.3g}) in {time.process_time() - start:.1f} s CPU"
    )
    shape = optimised.shape
    rng = np.random.default_rng(1)
    fresh = rng.uniform(-1.5, 1.5, (200, 3, robot.dof))
    fresh_tau = np.array([truth.inverse_dynamics(*s) for s in fresh])
    scale = np.sqrt(np.mean(fresh_tau**2, axis=0))
    t = np.arange(0, shape.period, 0.01)
    g, h = excite.limit_constraints(shape, joint_limits, t)
    center = 0.5 * (joint_limits.lower + joint_limits.upper)
    errors: dict[str, list[float]] = {"optimised": [], "random": []}
    for seed in range(seeds):
        noise_rng = np.random.default_rng(100 + seed)
        random_x = excite._random_feasible(shape, g, h, center, np.random.default_rng(50 + seed))
        for label, x in (("optimised", optimised.coefficients), ("random", random_x)):
            q, qd, qdd = shape.states(x, t)
            tau = np.array([truth.inverse_dynamics(*s) for s in zip(q, qd, qdd, strict=True)])
            tau += noise_rng.normal(size=tau.shape) * 0.01 * np.sqrt(np.mean(tau**2, axis=0))
            with tempfile.TemporaryDirectory() as folder:
                log = Path(folder) / "log.csv"
                names = [f"{p}{j + 1}" for p in ("q", "qd", "qdd", "tau") for j in range(robot.dof)]
                table = np.hstack([q, qd, qdd, tau])
                log.write_text(
                    ",".join(names)
                    + "\n"
                    + "\n".join(",".join(repr(float(v)) for v in row) for row in table)
                    + "\n"
                )
                result = identify(robot, log, str(Path(folder) / "x.yaml"))
            parse_robot(result.yaml, "x.yaml")  # the file written loads
            identified = ReferenceRobot.from_yaml(result.yaml)
            predicted = np.array([identified.inverse_dynamics(*s) for s in fresh])
            error = np.sqrt(np.mean((predicted - fresh_tau) ** 2, axis=0)) / scale
            errors[label].append(float(np.mean(error)))
    for label, values in errors.items():
        print(
            f"  {label:9s}: torque error on fresh states {100 * np.median(values):.3g} % "
            f"(median over {seeds} noise draws; {', '.join(f'{100 * v:.3g}' for v in values)})"
        )


if __name__ == "__main__":
    main()
