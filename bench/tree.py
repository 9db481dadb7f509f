"""Trees: derivation time of whole robots, and what forward dynamics costs on a tree.

Issue 13 §7: a tree of about 17 degrees of freedom (two 7-joint arms, a head, gripper
fingers) derives in ≤ 10 s, and its forward dynamics costs less than a chain's of the same
number of joints (the Lᵀ D L factorisation has no fill-in across branches).

Robots: Baxter's public URDF (tests/data/urdf/baxter.urdf: head pan, two 7-joint arms, a
mimic gripper on each: 17 coordinates), and the same tree's joints chained one after the
other (every joint's parent the previous one) as the chain it is compared with. Times are
the median of ``--runs`` CLI-equivalent runs of the pipeline (derivation, base parameters,
scheduling and C and NumPy text), wall-clock on a shared machine: read them as rough.

    python bench/tree.py [--runs 3]   →  bench/results/tree.md
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import replace
from pathlib import Path

from dyngen.frontend import load_robot_file
from dyngen.model import Robot
from dyngen.pipeline import GenerateConfig, code_unit, generate_sources

ROOT = Path(__file__).resolve().parent.parent


def chained(robot: Robot) -> Robot:
    """The same links with each joint's parent the previous link: a chain of equal length."""
    links = tuple(replace(link, parent=i - 1, mimic=None) for i, link in enumerate(robot.links))
    return replace(robot, links=links)


def forward_operations(robot: Robot) -> int:
    unit = code_unit(robot, GenerateConfig(targets=()))
    return next(f.program.operations for f in unit.functions if f.spec.name == "forward_dynamics")


def median_time(robot: Robot, runs: int) -> float:
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        generate_sources(robot, GenerateConfig())
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    baxter = load_robot_file(ROOT / "tests/data/urdf/baxter.urdf").robot
    chain = chained(baxter)
    rows = [
        (
            "Baxter (tree)",
            baxter.dof,
            len(baxter.links),
            forward_operations(baxter),
            median_time(baxter, args.runs),
        ),
        (
            "Baxter's joints as one chain",
            chain.dof,
            len(chain.links),
            forward_operations(chain),
            median_time(chain, args.runs),
        ),
    ]
    lines = [
        "# Trees: derivation time and forward dynamics (bench/tree.py)",
        "",
        f"Median of {args.runs} runs of the whole pipeline (C and NumPy), wall-clock, this machine.",
        "",
        "| robot | DOF | links | forward dynamics, operations | derive + emit, s |",
        "|---|---:|---:|---:|---:|",
    ]
    lines += [
        f"| {name} | {dof} | {links} | {ops} | {t:.1f} |" for name, dof, links, ops, t in rows
    ]
    out = ROOT / "bench" / "results" / "tree.md"
    out.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
