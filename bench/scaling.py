"""Derivation time, source size and gcc -O2 compile time against degrees of freedom.

    python bench/scaling.py [--max-dof 20] [--compile-up-to 12]

Random chains (dyngen.testing.random_robot_yaml: mixed revolute and prismatic joints,
general twists) of n = 2, 4, …, max-dof joints in both DH conventions: the whole
derivation and emission of both targets (wall clock, best of 1, a shared machine), the
size of the C source, and gcc -O2 -c time of it. Prints a table, fits the growth exponent
(time ∝ n^k over the larger half), and writes bench/results/scaling.md and scaling.png.
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from dyngen.load import parse_robot
from dyngen.pipeline import GenerateConfig, generate_sources
from dyngen.testing import random_robot_yaml

ROOT = Path(__file__).resolve().parent.parent


def measure(n: int, convention: str, compile_c: bool) -> tuple[float, int, float | None]:
    text = random_robot_yaml(np.random.default_rng(1000 + n), n, convention)
    robot = parse_robot(text).robot
    start = time.perf_counter()
    files = generate_sources(robot, GenerateConfig())
    seconds = time.perf_counter() - start
    source = next(v for k, v in files.items() if k.endswith(".c"))
    compile_seconds = None
    if compile_c:
        with tempfile.TemporaryDirectory() as tmp:
            for name, content in files.items():
                (Path(tmp) / name).write_text(content)
            c_file = next(Path(tmp).glob("*.c"))
            start = time.perf_counter()
            subprocess.run(
                ["gcc", "-std=c99", "-O2", "-c", str(c_file), "-o", str(Path(tmp) / "x.o")],
                check=True,
            )
            compile_seconds = time.perf_counter() - start
    return seconds, len(source.encode()), compile_seconds


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--max-dof", type=int, default=20)
    parser.add_argument("--compile-up-to", type=int, default=12)
    args = parser.parse_args(argv)
    dofs = list(range(2, args.max_dof + 1, 2))
    rows = []
    for convention in ("standard", "modified"):
        for n in dofs:
            seconds, size, compile_seconds = measure(n, convention, n <= args.compile_up_to)
            rows.append((convention, n, seconds, size, compile_seconds))
            c = f"{compile_seconds:.2f}" if compile_seconds is not None else "-"
            line = f"{convention:<9} n={n:>2}  derive+emit {seconds:6.2f} s  C source {size / 1024:8.0f} KiB"
            print(f"{line}  gcc -O2 {c} s", flush=True)
    lines = [
        "| convention | DOF | derive + emit (s) | C source (KiB) | gcc -O2 -c (s) |",
        "|---|---:|---:|---:|---:|",
    ]
    for convention, n, seconds, size, compile_seconds in rows:
        c = f"{compile_seconds:.2f}" if compile_seconds is not None else "-"
        lines.append(f"| {convention} | {n} | {seconds:.2f} | {size / 1024:.0f} | {c} |")
    exponents = []
    for convention in ("standard", "modified"):
        pts = [(n, s) for conv, n, s, _, _ in rows if conv == convention and n >= args.max_dof // 2]
        if len(pts) >= 2:
            k = np.polyfit([math.log(n) for n, _ in pts], [math.log(s) for _, s in pts], 1)[0]
            exponents.append(f"{convention}: time grows as n^{k:.2f}")
    lines += ["", "Growth over the larger half of the range: " + "; ".join(exponents) + "."]
    text = "\n".join(lines) + "\n"
    print("\n" + text)
    out = ROOT / "bench" / "results"
    out.mkdir(exist_ok=True)
    (out / "scaling.md").write_text(text)
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed: no plot")
        return 0
    fig, ax = plt.subplots(figsize=(6, 4), dpi=110)
    for convention, marker in (("standard", "o"), ("modified", "s")):
        pts = [(n, s) for conv, n, s, _, _ in rows if conv == convention]
        ax.loglog([n for n, _ in pts], [s for _, s in pts], marker=marker, label=f"{convention} DH")
    ns = np.array(dofs, dtype=float)
    ref = rows[len(dofs) // 2][2] * (ns / dofs[len(dofs) // 2]) ** 3
    ax.loglog(ns, ref, "k--", linewidth=0.8, label="n³ (for reference)")
    ax.set_xlabel("degrees of freedom n")
    ax.set_ylabel("derivation + emission of both targets (s)")
    ax.set_title("dyngen derivation time, random chains")
    ax.grid(True, which="both", linewidth=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "scaling.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
