"""dyngen's generated C alone: instructions per call (callgrind), per robot and function.

    python bench/instructions.py [robots/panda.yaml FILE.urdf:TIP ...] [--functions a,b] [--dyngen-src DIR]

The quick loop for work on the generated code: the same build (gcc -O3 -march=native
-mno-avx512f -std=c99, bench/harness/dyngen_driver.c), states and callgrind difference
(Ir(N2) - Ir(N1)) / (N2 - N1) as bench/compare.py, without Pinocchio's side, so it takes
seconds instead of minutes. The verdicts against Pinocchio are compare.py's: this script prints
dyngen's counts next to the Panda targets compare.py checks (issue 16's and the performance
issue's), for orientation only. Needs gcc and valgrind.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import compare as cmp  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "robots",
        nargs="*",
        type=Path,
        default=[cmp.ROOT / "robots" / "puma560.yaml", cmp.ROOT / "robots" / "panda.yaml"],
        help="robot YAML files or FILE.urdf[:TIP] (default: PUMA 560 and Panda)",
    )
    parser.add_argument(
        "--functions",
        default=",".join(cmp.FUNCS),
        help="comma-separated, among: " + ", ".join(cmp.FUNCS),
    )
    parser.add_argument("--cg-calls", type=int, nargs=2, default=(100, 2100), metavar=("N1", "N2"))
    parser.add_argument(
        "--dyngen-src",
        type=Path,
        help="use the dyngen package in this folder (holding dyngen/) instead of the installed one",
    )
    args = parser.parse_args(argv)
    funcs = [f.strip() for f in args.functions.split(",") if f.strip()]
    unknown = sorted(set(funcs) - set(cmp.FUNCS))
    if unknown:
        parser.error(
            f"unknown function(s) {', '.join(unknown)}; choose among {', '.join(cmp.FUNCS)}"
        )
    if args.dyngen_src:
        cmp.os.environ["PYTHONPATH"] = str(args.dyngen_src.resolve())
    robots = [cmp.load_bench_robot(spec) for spec in args.robots]
    names = [r.name for r in robots]
    if len(set(names)) != len(names):
        parser.error(f"two robots with the same name: {names}")
    with tempfile.TemporaryDirectory(prefix="dyngen-instr-") as tmp:
        build = Path(tmp)
        gen = build / "gen"
        gen.mkdir()
        objs = []
        for r in robots:
            cmp.run(
                [sys.executable, "-m", "dyngen", "generate", *r.generate_args, "--derivatives",
                 "--target", "c", "-o", str(gen), "--quiet"]
            )  # fmt: skip
            n = r.name
            obj = build / f"{n}_dynamics.o"
            cmp.run(
                ["gcc", *cmp.CFLAGS, "-std=c99", "-c", str(gen / f"{n}_dynamics.c"), "-o", str(obj)]
            )
            objs.append(str(obj))
        (build / "dyngen_robots.inc").write_text(cmp.dyngen_robots_inc(robots, gen))
        exe = build / "dyngen_driver"
        cmp.run(
            ["gcc", *cmp.CFLAGS, "-std=c99", f"-I{build}", f"-I{gen}", f"-I{HERE / 'harness'}",
             str(HERE / "harness" / "dyngen_driver.c"), *objs, "-lm", "-o", str(exe)]
        )  # fmt: skip
        n1, n2 = args.cg_calls
        print(f"{'robot':<14} {'function':<30} {'instr/call':>10} {'Panda target':>12}")
        for r in robots:
            states = build / f"{r.name}.states"
            cmp.write_states(r, 1024, states, seed=1)
            counts: dict[str, float] = {}
            for f in funcs:
                total, _libm = cmp.instructions(exe, r.name, states, f, n1, n2, build / "cg.out")
                counts[f] = total
                target = cmp.PANDA_TARGETS.get(f) if "panda" in r.name else None
                mark = (
                    ""
                    if target is None
                    else f"{target:>12}" + (" ok" if total <= target else " over")
                )
                parts = cmp.CONTROL_TERMS_PARTS
                if f == "control_terms" and all(p in counts for p in parts):
                    separate = sum(counts[p] for p in parts)  # the calls it replaces
                    mark = f"{'':>12} {total / separate:.2f} x {' + '.join(parts)} {separate:.0f}"
                print(f"{r.name:<14} {f:<30} {total:>10.0f} {mark}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
