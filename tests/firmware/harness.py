"""Run generated C on an emulated Cortex-M4F (QEMU mps2-an386) — shared by the tests and bench.

A driver written here calls every function of a generated ``<prefix>_dynamics.c`` at given
states and prints its outputs as IEEE bit patterns over semihosting (exact, no float printf);
optionally it also times K calls per function with SysTick under ``-icount shift=0`` (one
instruction per virtual nanosecond, so SysTick at 25 MHz ticks every 40 instructions; the ratio
is calibrated on a loop of known length, not assumed), and measures each call's stack by
painting it. ``tests/test_qemu.py`` compares the outputs with the host double build;
``bench/firmware.py`` reports sizes, stack, instructions and cycles.
"""

from __future__ import annotations

import math
import re
import shutil
import struct
import subprocess
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
ARM_GCC = "arm-none-eabi-gcc"
QEMU = "qemu-system-arm"
QEMU_ARGS = ("-M", "mps2-an386", "-nographic", "-semihosting", "-monitor", "none")
TIMED_CALLS = 100  # calls per timing, so that a 40-instruction tick resolves 0.4 instructions
NOP_LOOP = 200_000  # iterations of a two-instruction loop (subs; bne) for the calibration
STACK_PAINT = 16384  # bytes below the caller's stack pointer painted before each measured call


@dataclass(frozen=True)
class Prototype:
    """One generated function as the header declares it: name, input arrays, output arrays."""

    name: str  # without the prefix, e.g. "mass_matrix"
    inputs: tuple[tuple[str, int], ...]  # (array, length): the const arrays
    outputs: tuple[tuple[str, int], ...]  # (array, length): the others; () for a scalar

    @property
    def output_length(self) -> int | None:
        """The outputs' elements, one after the other; None for a scalar (returned)."""
        return sum(n for _, n in self.outputs) if self.outputs else None


def missing_tools() -> list[str]:
    """The tools this harness needs that are not on PATH, each with the package providing it."""
    needed = {
        ARM_GCC: "gcc-arm-none-eabi and libnewlib-arm-none-eabi",
        QEMU: "qemu-system-arm",
    }
    return [
        f"{tool} (Debian package {pkg})" for tool, pkg in needed.items() if not shutil.which(tool)
    ]


def prototypes(header: str, prefix: str) -> list[Prototype]:
    """The functions declared in a generated header, with array lengths from its #defines."""
    defines = {
        name: int(value)
        for name, value in re.findall(r"^#define (\w+) (\d+)\s*$", header, flags=re.MULTILINE)
    }

    def length(expr: str) -> int:
        value = 1
        for factor in expr.split("*"):
            factor = factor.strip()
            value *= int(factor) if factor.isdigit() else defines[factor]
        return value

    found = []
    pattern = rf"^(void|float|double) {prefix}_(\w+)\((.*)\);$"
    for returns, name, args in re.findall(pattern, header, flags=re.MULTILINE):
        arrays = [re.fullmatch(r"(const )?\w+ (\w+)\[(.+)\]", a.strip()) for a in args.split(",")]
        inputs = tuple((m.group(2), length(m.group(3))) for m in arrays if m.group(1))
        outputs = tuple((m.group(2), length(m.group(3))) for m in arrays if not m.group(1))
        assert (returns == "void") == bool(outputs), name
        found.append(Prototype(name, inputs, outputs))
    return found


def _literal(value: float, real: str) -> str:
    """A C constant with exactly the value (hexadecimal); C99's INFINITY and NAN for the others."""
    if math.isnan(value):
        return "NAN" if real == "float" else "(double)NAN"
    if math.isinf(value):
        return ("" if value > 0 else "-") + ("INFINITY" if real == "float" else "(double)INFINITY")
    if real == "float":
        return float(struct.unpack("<f", struct.pack("<f", value))[0]).hex() + "f"
    return float(value).hex()


def round_inputs(values, real: str) -> list[float]:
    """The values as the target stores them (float32-rounded in float), as Python floats."""
    if real == "float":
        return [struct.unpack("<f", struct.pack("<f", v))[0] for v in values]
    return [float(v) for v in values]


def driver_source(
    prefix: str,
    real: str,
    functions: list[Prototype],
    states: list[dict[str, list[float]]],
    timed_states: tuple[int, ...] = (),
    calls: int = TIMED_CALLS,
) -> str:
    """C source of the target program.

    ``states``: per state, array name → values (q, qd, qdd, tau). Defines select the parts:
    DYN_RESULTS prints ``R <function> <state> <bits>...``; DYN_TIME prints the calibration
    ``C <ticks of NOP_LOOP iterations>``, ``E <state> <ticks of K empty calls>`` and per function
    and timed state ``T <function> <state> <ticks of K calls> <stack bytes>``; DYN_TRACE calls
    each function once at state 0 (for an execution trace). ``calls``: K, printed first as
    ``K <calls>`` for :func:`timings` (more calls resolve finer: ±2 ticks of 40 instructions
    per timing, the empty calls' subtracted, are ±80/K instructions per call).
    """
    arrays = sorted({name for f in functions for name, _ in f.inputs})
    out_len = max([f.output_length or 1 for f in functions] + [1])
    word = "uint32_t" if real == "float" else "uint64_t"
    lines = [
        "#include <math.h>",
        "#include <stdint.h>",
        "#include <stdio.h>",
        "#include <string.h>",
        f'#include "{prefix}_dynamics.h"',
        "",
        f"#define NSTATES {len(states)}",
        f"#define K {calls}",
        f"static {real} out[{out_len}];",
        f"static volatile {real} sink;",
    ]
    for name in arrays:
        size = len(states[0][name])
        rows = ", ".join("{" + ", ".join(_literal(v, real) for v in s[name]) + "}" for s in states)
        lines.append(f"static const {real} in_{name}[NSTATES][{size}] = {{{rows}}};")
    lines += [
        "",
        f"static void print_bits(const {real} *v, int n)",
        "{",
        "    int i;",
        "    for (i = 0; i < n; ++i) {",
        f"        {word} u;",
        "        memcpy(&u, &v[i], sizeof u);",
    ]
    if real == "float":
        lines.append('        printf(" %08lx", (unsigned long)u);')
    else:
        lines.append(
            '        printf(" %08lx%08lx", (unsigned long)(u >> 32), (unsigned long)(u & 0xffffffffu));'
        )
    lines += [
        "    }",
        '    printf("\\n");',
        "}",
        "",
        "#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)",
        "#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)",
        "#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)",
        "__attribute__((noinline)) static void empty(const void *a, const void *b, const void *c, void *d)",
        "{",
        '    __asm__ volatile("" : : "r"(a), "r"(b), "r"(c), "r"(d) : "memory");',
        "}",
        "static uintptr_t stack_pointer(void)",
        "{",
        "    uintptr_t sp;",
        '    __asm__ volatile("mov %0, sp" : "=r"(sp));',
        "    return sp;",
        "}",
        "",
        "int main(void)",
        "{",
        "    int s, t;",
        "    uint32_t t0, t1, k;",
        "    (void)s; (void)t; (void)t0; (void)t1; (void)k; (void)empty;",
        "    (void)stack_pointer; (void)print_bits;",
        "#ifdef DYN_TIME",
        "    SYST_RVR = 0xFFFFFFu; SYST_CVR = 0u; SYST_CSR = 5u; /* processor clock, no interrupt */",
        f"    k = {NOP_LOOP}u;",
        "    t0 = SYST_CVR;",
        '    __asm__ volatile("1: subs %0, %0, #1\\n\\tbne 1b" : "+r"(k));',
        "    t1 = SYST_CVR;",
        '    printf("K %d\\n", K);',
        '    printf("C %lu\\n", (unsigned long)((t0 - t1) & 0xFFFFFFu));',
        "#endif",
    ]

    def call(f: Prototype, state: str) -> str:
        args = [f"in_{name}[{state}]" for name, _ in f.inputs]
        if f.outputs:  # one after the other in out
            starts = [sum(n for _, n in f.outputs[:k]) for k in range(len(f.outputs))]
            args += [f"out + {start}" if start else "out" for start in starts]
            return f"{prefix}_{f.name}({', '.join(args)});"
        return f"sink = {prefix}_{f.name}({', '.join(args)});"

    lines.append("#ifdef DYN_RESULTS")
    lines.append("    for (s = 0; s < NSTATES; ++s) {")
    for f in functions:
        lines.append(f"        {call(f, 's')}")
        if f.outputs:
            lines.append(f'        printf("R {f.name} %d", s); print_bits(out, {f.output_length});')
        else:
            lines.append(f'        out[0] = sink; printf("R {f.name} %d", s); print_bits(out, 1);')
    lines += ["    }", "#endif", "#ifdef DYN_TIME"]
    # one loop over the timed states, read at run time: each function's timed loop is then
    # one piece of code for every state (unrolled per state, gcc compiled some loops one
    # instruction longer than others, which read as the function's own time)
    if timed_states:
        listed = ", ".join(str(s) for s in timed_states)
        lines += [
            f"    for (t = 0; t < {len(timed_states)}; ++t) {{",
            f"        static const int timed[{len(timed_states)}] = {{ {listed} }};",
            "        s = timed[t];",
            "        t0 = SYST_CVR;",
            "        for (k = 0; k < K; ++k) empty(in_q[s], in_q[s], in_q[s], out);",
            "        t1 = SYST_CVR;",
            '        printf("E %d %lu\\n", s, (unsigned long)((t0 - t1) & 0xFFFFFFu));',
        ]
        for f in functions:
            lines += [
                "        {",
                "            const uintptr_t sp = stack_pointer() & ~(uintptr_t)7u;",
                f"            uint32_t *const low = (uint32_t *)(sp - {STACK_PAINT}u);",
                "            uint32_t used, *p;",
                "            for (p = low; p < (uint32_t *)sp; ++p) *p = 0xdeadbeefu; /* in main: no frame */",
                f"            {call(f, 's')}",
                "            for (p = low; p < (uint32_t *)sp && *p == 0xdeadbeefu; ++p) {}",
                "            used = (uint32_t)(sp - (uintptr_t)p);",
                "            t0 = SYST_CVR;",
                f"            for (k = 0; k < K; ++k) {call(f, 's')}",
                "            t1 = SYST_CVR;",
                f'            printf("T {f.name} %d %lu %lu\\n", s, '
                "(unsigned long)((t0 - t1) & 0xFFFFFFu), (unsigned long)used);",
                "        }",
            ]
        lines.append("    }")
    lines += ["#endif", "#ifdef DYN_TRACE"]
    lines += [f"    {call(f, '0')}" for f in functions]
    lines += ["#endif", "    return 0;", "}", ""]
    return "\n".join(lines)


def build(
    folder: Path,
    prefix: str,
    driver: str,
    flags: tuple[str, ...],
    defines: tuple[str, ...],
    name: str = "app",
) -> Path:
    """Compile the generated C (its object kept as dyn.o, with .su/.ci files) and the driver, link
    with the startup, the linker script and newlib's semihosting; returns the ELF file."""
    (folder / f"{name}_driver.c").write_text(driver)
    source = folder / f"{prefix}_dynamics.c"
    obj = folder / f"{name}_dyn.o"
    subprocess.run(
        [
            ARM_GCC,
            *flags,
            "-fstack-usage",
            "-fcallgraph-info=su",
            "-c",
            str(source),
            "-o",
            str(obj),
        ],
        check=True,
        cwd=folder,
        capture_output=True,
        text=True,
    )
    elf = folder / f"{name}.elf"
    driver_flags = [f for f in flags if f not in ("-Werror",)]
    cmd = [
        ARM_GCC,
        *driver_flags,
        *(f"-D{d}" for d in defines),
        "-nostartfiles",
        "-T",
        str(HERE / "mps2.ld"),
        "--specs=rdimon.specs",
        f"-I{folder}",
        str(HERE / "startup.c"),
        str(folder / f"{name}_driver.c"),
        str(obj),
        "-lm",
        "-o",
        str(elf),
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}\n{proc.stderr}")
    return elf


def run(elf: Path, timeout: float = 300, icount: bool = True, log: Path | None = None) -> str:
    """Run the ELF under QEMU; returns its stdout (the exit status must be 0)."""
    cmd = [QEMU, *QEMU_ARGS, "-kernel", str(elf)]
    if icount:
        cmd += ["-icount", "shift=0"]
    if log is not None:
        cmd += ["-d", "in_asm,exec,nochain", "-D", str(log)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: exit status {proc.returncode}\n{proc.stderr}")
    return proc.stdout


def results(stdout: str, real: str) -> dict[tuple[str, int], list[float]]:
    """(function, state) → the outputs, decoded from their printed bit patterns."""
    fmt, size = ("<f", "<I") if real == "float" else ("<d", "<Q")
    decoded = {}
    for line in stdout.splitlines():
        if line.startswith("R "):
            _, name, state, *bits = line.split()
            decoded[(name, int(state))] = [
                struct.unpack(fmt, struct.pack(size, int(b, 16)))[0] for b in bits
            ]
    return decoded


@dataclass(frozen=True)
class Timing:
    instructions: float  # per call, the call instruction and the loop excluded
    stack: int  # bytes touched below the caller's stack pointer (frame and every callee)


def timings(stdout: str) -> dict[tuple[str, int], Timing]:
    """(function, state) → instructions per call and stack, from a DYN_TIME run.

    Ticks per instruction come from the calibration loop (2 instructions an iteration); the
    K empty calls' ticks (loop, argument set-up, call and return) are subtracted."""
    nop, empty, found, calls = None, {}, {}, TIMED_CALLS
    for line in stdout.splitlines():
        parts = line.split()
        if parts[:1] == ["K"]:
            calls = int(parts[1])
        elif parts[:1] == ["C"]:
            nop = int(parts[1])
        elif parts[:1] == ["E"]:
            empty[int(parts[1])] = int(parts[2])
        elif parts[:1] == ["T"]:
            assert nop, "no calibration line"
            per_tick = 2 * NOP_LOOP / nop
            name, state, ticks, stack = parts[1], int(parts[2]), int(parts[3]), int(parts[4])
            found[(name, state)] = Timing((ticks - empty[state]) * per_tick / calls, stack)
    return found


def call_graph_stack(ci_file: Path) -> dict[str, tuple[int, list[str]]]:
    """function → (bytes of its deepest call path in the generated code, external callees).

    From gcc's -fcallgraph-info=su file: a node's label ends with its frame size; nodes
    without one are external (libm), listed instead of counted."""
    text = ci_file.read_text()
    frames, edges = {}, {}
    for title, label in re.findall(r'node: \{ title: "([^"]+)" label: "([^"]+)"', text):
        size = re.search(r"(\d+) bytes", label)
        frames[title] = int(size.group(1)) if size else None
    for source, target in re.findall(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"', text):
        edges.setdefault(source, []).append(target)

    def deepest(node: str, seen: tuple[str, ...] = ()) -> tuple[int, list[str]]:
        if frames.get(node) is None:
            return 0, [node]
        best, external = 0, []
        for callee in edges.get(node, []):
            if callee not in seen:
                depth, ext = deepest(callee, (*seen, node))
                best, external = max(best, depth), external + ext
        return frames[node] + best, sorted(set(external))

    return {t.rsplit(":", 1)[-1]: deepest(t) for t, size in frames.items() if size is not None}
