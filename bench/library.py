"""The NumPy module's compiled library alone: instructions per state of its batch loops.

    python bench/library.py [robots/puma560.yaml robots/panda.yaml] [--functions a,b]

The quick loop for work on the library (``dyngen generate --compile``): its C sources exactly
as ``emit.library.sources`` renders them (double, inline sincos, the structural zeros left
unwritten), compiled with the library's flags, once without and once with the vector flags
(``emit.library.X86_VECTOR_FLAGS``, when this CPU has AVX2 and FMA), and the same two with
"dense" functions: the C target's own, which write every element, as the library had them
before it left the zeros to its callers. Each build's ``<prefix>_batch_<f>`` runs under callgrind on
N1 and N2 states; the difference over N2 - N1 is the count per state (the loop included).
The library's loop is counted with ``zeroed = 1`` (a fresh np.zeros result); with
``zeroed = 0`` (an ``out=`` array) it adds a memset per state, which callgrind counts as
glibc's ``rep stosb``, one instruction per byte, so that column is printed apart and
overstates the work. Needs gcc and valgrind. Wall-clock times are bench/python.py's.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

import compare as cmp  # noqa: E402
import pinocchio_model as pm  # noqa: E402

DEFAULT_FUNCTIONS = ("mass_matrix", "inverse_dynamics", "coriolis_matrix", "gravity", "regressor")

DRIVER = r"""
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <stddef.h>
%(prototypes)s
int main(int argc, char **argv)
{
    size_t n, k;
    int zeroed;
    double *in, *out;
    if (argc != 4) {
        return 2;
    }
    n = (size_t)strtoul(argv[2], NULL, 10);
    zeroed = atoi(argv[3]);
    in = malloc(sizeof(double) * n * %(width)d);
    out = calloc(n * %(size)d, sizeof(double));
    for (k = 0; k < n * %(width)d; ++k) {
        in[k] = 0.37 * (double)(k %% 97) - 1.5;
    }
%(calls)s
    printf("%%g\n", out[n * %(size)d - 1]);
    return 0;
}
"""


def driver(unit, functions) -> str:
    """C calling ``<prefix>_batch_<f>`` on argv's count of states, each input its own stretch
    of one array (step = its length)."""
    p = unit.prefix
    width = max(unit.robot.dof, len(unit.robot.parameters) if unit.robot.parameters else 0)
    prototypes, calls, size = [], [], 1
    for f in functions:
        lengths = [f"{p.upper()}_{'NUM_PARAMS' if a == 'params' else 'DOF'}" for a in f.inputs]
        args = "".join(f", in + {k} * n * {width}, {n}" for k, n in enumerate(lengths))
        prototypes.append(
            f"void {p}_batch_{f.spec.name}(size_t count"
            + "".join(f", const double *{a}, size_t {a}_step" for a in f.inputs)
            + ", double *out, int zeroed);"
        )
        calls.append(
            f'    if (strcmp(argv[1], "{f.spec.name}") == 0) {{\n'
            f"        {p}_batch_{f.spec.name}(n{args}, out, zeroed);\n    }}"
        )
        size = max(size, _elements(unit, f))
    return DRIVER % {
        "prototypes": f'#include "{p}_dynamics.h"\n' + "\n".join(prototypes),
        "width": width * 4,
        "size": size,
        "calls": "\n".join(calls),
    }


def _elements(unit, f) -> int:
    """Elements of one state's outputs (an upper bound is enough: the driver's buffer)."""
    if f.spec.scalar:
        return 1
    n, standard = unit.robot.dof, len(unit.standard)
    base = unit.base.count if unit.base else 0
    return sum(max(n * n, n * standard, n * base, 16, 6 * n) for _ in f.spec.outputs)


def per_state(exe: Path, name: str, zeroed: int, n1: int, n2: int, tmp: Path) -> float:
    counts = []
    for n in (n1, n2):
        out = tmp / "cg.out"
        subprocess.run(
            ["valgrind", "--tool=callgrind", "-q", f"--callgrind-out-file={out}", str(exe), name,
             str(n), str(zeroed)],
            check=True, capture_output=True,
        )  # fmt: skip
        counts.append(cmp.callgrind_costs(out)[0])
        out.unlink()
    return (counts[1] - counts[0]) / (n2 - n1)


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
    parser.add_argument("--functions", default=",".join(DEFAULT_FUNCTIONS))
    parser.add_argument("--cg-calls", type=int, nargs=2, default=(100, 1100), metavar=("N1", "N2"))
    parser.add_argument("--dyngen-src", type=Path, help="use the dyngen package in this folder")
    args = parser.parse_args(argv)
    pm.use_dyngen_src(args.dyngen_src)
    from dyngen import pipeline
    from dyngen.emit import c, library
    from dyngen.frontend import load_robot_file

    wanted = [f.strip() for f in args.functions.split(",") if f.strip()]
    vector = library.vector_flags()
    print(f"library flags: {' '.join(library.FLAGS[:2])}; vector flags here: {' '.join(vector)}")
    columns = ("dense", "dense +vector", "library", "library +vector", "same, out=")
    print(f"{'robot':<10} {'function':<18} " + " ".join(f"{c:>16}" for c in columns))
    for path in args.robots:
        robot = load_robot_file(path).robot
        unit = pipeline.code_unit(robot, pipeline.GenerateConfig())
        functions = [f for f in unit.functions if f.spec.name in wanted]
        missing = sorted(set(wanted) - {f.spec.name for f in functions})
        if missing:
            parser.error(f"{path}: no function {', '.join(missing)}")
        with tempfile.TemporaryDirectory(prefix="dyngen-library-bench-") as tmp:
            folder = Path(tmp)
            for name, text in library.sources(unit).items():
                (folder / name).write_text(text)
            dense = folder / "dense"
            dense.mkdir()
            (dense / f"{unit.prefix}_dynamics.c").write_text(
                c.render(pipeline.Target.C, unit_in_library_precision(unit))[
                    f"{unit.prefix}_dynamics.c"
                ]
            )
            (folder / "driver.c").write_text(driver(unit, functions))
            sources = [f"{unit.prefix}_dynamics_batch.c", "driver.c"]
            library_c = [f"{unit.prefix}_dynamics.c", *sources]
            dense_c = [f"dense/{unit.prefix}_dynamics.c", *sources]
            builds = {  # column: (sources, vector flags)
                "dense": (dense_c, ()),
                "dense +vector": (dense_c, vector),
                "library": (library_c, ()),
                "library +vector": (library_c, vector),
            }
            exes = {}
            for k, (key, (files, flags)) in enumerate(builds.items()):
                exes[key] = folder / f"driver{k}"
                subprocess.run(
                    ["gcc", *library.FLAGS[:2], *flags, "-I.", *files, "-lm", "-o", str(exes[key])],
                    cwd=folder, check=True,
                )  # fmt: skip
            n1, n2 = args.cg_calls
            for f in functions:
                name = f.spec.name
                row = [per_state(exes[k], name, 1, n1, n2, folder) for k in builds]
                row.append(per_state(exes["library +vector"], name, 0, n1, n2, folder))
                print(f"{robot.name:<10} {name:<18} " + " ".join(f"{x:>16.0f}" for x in row))
    return 0


def unit_in_library_precision(unit):
    """The unit as the library renders it (double, inline sincos), for the dense build."""
    import dataclasses

    from dyngen.emit.c import Precision, Trigonometry

    return dataclasses.replace(unit, precision=Precision.DOUBLE, trig=Trigonometry.INLINE)


if __name__ == "__main__":
    raise SystemExit(main())
