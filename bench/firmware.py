"""Every generated function on a Cortex-M4F: code size, stack, instructions and time per call.

    python bench/firmware.py [robots/*.yaml] [--trig inline|libm|nolibm] [--flags "..."]

Compiles each robot in float and double with the firmware flags (dyngen.check.CORTEX_M4F_FLAGS:
-std=c99 -Os -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard ...) and runs it on QEMU's
mps2-an386 with the harness of the tests (tests/firmware). Per function:

- code: bytes of the function itself (nm -S); a shared static helper (the sincos) has its row;
- stack: the deepest path of the call graph of the generated code (gcc -fstack-usage with
  -fcallgraph-info=su: the function's frame plus every helper it calls, e.g. the sincos frame),
  and the bytes a call touches on the target (painted stack; includes libm and libgcc);
- instructions per call on the target, counted by QEMU -icount with SysTick, calibrated on a
  loop of known length (call instruction and loop excluded);
- cycles and the time at 168 MHz by a stated cycle model applied to the instruction mix that
  QEMU's execution trace (-d in_asm,exec) records for one call (CYCLE_MODEL below);
- the worst case: the same at angles beyond the fast sincos range (q = 2e5 rad), where the
  inline sincos falls back to libm; under --trig nolibm every angle takes the same path (in
  float the same instruction count; in double libgcc's soft-float routines still vary).

Writes bench/results/firmware.md (or the file given by --output).
Needs gcc-arm-none-eabi, libnewlib-arm-none-eabi and qemu-system-arm.
"""

from __future__ import annotations

import argparse
import importlib.util
import re
import subprocess
import sys
import tempfile
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from dyngen.check import CORTEX_M4F_FLAGS

ROOT = Path(__file__).resolve().parent.parent


def _load_harness():
    """The tests' harness (tests/firmware/harness.py): one copy of the driver and its parsing."""
    spec = importlib.util.spec_from_file_location(
        "dyngen_firmware_harness", ROOT / "tests" / "firmware" / "harness.py"
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


harness = _load_harness()

CLOCK_HZ = 168e6
CYCLE_MODEL = (
    "Cortex-M4 cycle model (ARM DDI 0439B, ch. 3 and 7): 1 cycle per instruction; a load or store "
    "2, but 1 right after another load or store (address and data phases pipeline); PUSH, POP, "
    "LDM, STM, VPUSH, VPOP, VLDM, VSTM 1 + registers; VFMA/VFMS/VFNMA/VFNMS/VMLA/VMLS/VNMLA/VNMLS 3; "
    "VDIV, VSQRT 14; UDIV/SDIV 6; a taken branch +2 (pipeline refill). No wait states, no "
    "interrupts. Double precision runs in libgcc's soft-float routines, which the trace counts "
    "like any other code."
)
FUSED = {"vfma", "vfms", "vfnma", "vfnms", "vmla", "vmls", "vnmla", "vnmls"}
HUGE_ANGLE = 2.0e5  # rad: beyond both precisions' fast sincos range (1e4 float, 1e5 double)


@dataclass
class Mix:
    """Executed instructions of one call, and their cycles under CYCLE_MODEL."""

    instructions: int = 0
    cycles: int = 0
    counts: Counter = field(default_factory=Counter)


def _cycles(mnemonic: str, operands: str, previous_memory: bool) -> tuple[int, bool]:
    base = re.sub(r"(\.w|\.n|\.f32|\.f64|\.32|\.64)+$", "", mnemonic)
    if base.split(".")[0] in FUSED:
        return 3, False
    if base.startswith(("vdiv", "vsqrt")):
        return 14, False
    if base.startswith(("udiv", "sdiv")):
        return 6, False
    if base.startswith(("push", "pop", "ldm", "stm", "vpush", "vpop", "vldm", "vstm")):
        registers = operands.count(",") + 1
        if "-" in operands:  # a range, e.g. {d8-d9}, {s16-s21}
            low, high = (int(x) for x in re.findall(r"[sdr](\d+)", operands)[:2])
            registers = high - low + 1
        return 1 + registers, True
    if base.startswith(("ldr", "str", "vldr", "vstr")):
        return (1 if previous_memory else 2), True
    return 1, False


def trace_mix(
    log: Path, ranges: dict[str, tuple[int, int]], main: tuple[int, int]
) -> dict[str, Mix]:
    """Per generated function, the instruction mix of its call in a DYN_TRACE run's log.

    Translation blocks (``IN:``) give each block's instructions; the execution lines
    (``Trace``) their order. A block in a generated function's address range starts that
    function's call; blocks elsewhere (helpers, libm, libgcc) count for the current call; the
    driver's own blocks (main) end it. A block ending where the next one does not start ended
    in a taken branch."""
    blocks: dict[int, list[tuple[int, int, str, str]]] = {}
    executed: list[int] = []
    current: list[tuple[int, int, str, str]] | None = None
    line_re = re.compile(r"^0x([0-9a-f]+):\s+((?:[0-9a-f]{4} ){1,2})\s*(\S+)\s*(.*)$")
    for line in log.read_text(errors="replace").splitlines():
        if line.startswith("IN:"):
            current = []
            continue
        if current is not None:
            m = line_re.match(line)
            if m:
                size = len(m.group(2).split()) * 2
                current.append((int(m.group(1), 16), size, m.group(3), m.group(4)))
                continue
            if current:
                blocks[current[0][0]] = current
            current = None
        if line.startswith("Trace "):
            executed.append(int(line.split("[")[1].split("/")[1], 16))
    if current:
        blocks[current[0][0]] = current
    mixes: dict[str, Mix] = {}
    owner = None
    for k, pc in enumerate(executed):
        name = next((n for n, (lo, hi) in ranges.items() if lo <= pc < hi), None)
        if name is not None and pc == ranges[name][0]:
            owner = name
            mixes[owner] = Mix()
        elif main[0] <= pc < main[1]:
            owner = None
        if owner is None or pc not in blocks:
            continue
        mix, memory = mixes[owner], False
        for _, _, mnemonic, operands in blocks[pc]:
            cycles, memory = _cycles(mnemonic, operands, memory)
            mix.instructions += 1
            mix.cycles += cycles
            mix.counts[mnemonic.split(".")[0]] += 1
        last = blocks[pc][-1]
        if k + 1 < len(executed) and executed[k + 1] != last[0] + last[1]:
            mix.cycles += 2
    return mixes


def symbols(elf: Path) -> dict[str, tuple[int, int]]:
    """name → [start, end) of every function in the ELF (Thumb bit cleared)."""
    found = {}
    out = subprocess.run(
        ["arm-none-eabi-nm", "-S", str(elf)], capture_output=True, text=True, check=True
    ).stdout
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 4 and parts[2] in "Tt":
            start = int(parts[0], 16) & ~1
            found[parts[3]] = (start, start + int(parts[1], 16))
    return found


@dataclass
class Row:
    function: str
    code: int
    stack_graph: int
    external: list[str]
    stack_target: int
    instructions: float
    cycles: int
    worst_instructions: float
    worst_stack: int
    counts: Counter


def measure(
    robot: Path, precision: str, folder: Path, trig: str, flags: tuple[str, ...]
) -> list[Row]:
    from dyngen.load import load_robot

    subprocess.run(
        [
            sys.executable, "-m", "dyngen", "generate", str(robot), "--target", "c", "-o",
            str(folder), "--precision", precision, "--trig", trig, "--quiet",
        ],
        check=True,
    )  # fmt: skip
    model = load_robot(robot).robot
    prefix = model.name
    prototypes = harness.prototypes((folder / f"{prefix}_dynamics.h").read_text(), prefix)
    state = {
        name: harness.round_inputs([0.3 + 0.1 * i for i in range(model.dof)], precision)
        for name in ("q", "qd", "qdd", "tau")
    }
    huge = {
        **state,
        "q": harness.round_inputs([HUGE_ANGLE + i for i in range(model.dof)], precision),
    }
    driver = harness.driver_source(prefix, precision, prototypes, [state, huge], (0, 1))
    elf = harness.build(folder, prefix, driver, flags, ("DYN_TIME",), name="time")
    timing = harness.timings(harness.run(elf))
    elf_trace = harness.build(folder, prefix, driver, flags, ("DYN_TRACE",), name="trace")
    log = folder / "trace.log"
    harness.run(elf_trace, icount=False, log=log)
    table = symbols(elf_trace)
    generated = {f"{prefix}_{f.name}": table[f"{prefix}_{f.name}"] for f in prototypes}
    mixes = trace_mix(log, generated, table["main"])
    stacks = harness.call_graph_stack(folder / "trace_dyn.ci")
    rows = []
    for f in prototypes:
        symbol = f"{prefix}_{f.name}"
        mix = mixes[symbol]
        depth, external = stacks[symbol]
        lo, hi = table[symbol]
        rows.append(
            Row(
                f.name, hi - lo, depth, external, timing[(f.name, 0)].stack,
                timing[(f.name, 0)].instructions, mix.cycles, timing[(f.name, 1)].instructions,
                timing[(f.name, 1)].stack, mix.counts,
            )
        )  # fmt: skip
    for name, (lo, hi) in table.items():  # the static helpers (sincos), shared by the functions
        if name.startswith(f"{prefix}_") and name not in generated:
            rows.append(
                Row(
                    name[len(prefix) + 1 :],
                    hi - lo,
                    stacks.get(name, (0, []))[0],
                    [],
                    0,
                    0,
                    0,
                    0,
                    0,
                    Counter(),
                )
            )
    return rows


def fits(cycles: int) -> str:
    us = cycles / CLOCK_HZ * 1e6
    return f"{us:.1f}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "robots", nargs="*", type=Path, default=sorted((ROOT / "robots").glob("*.yaml"))
    )
    parser.add_argument("--trig", default="inline", help="dyngen generate --trig (default inline)")
    parser.add_argument("--flags", default=None, help="compiler flags instead of the firmware ones")
    parser.add_argument("--precision", action="append", choices=["float", "double"])
    parser.add_argument("--output", type=Path, default=ROOT / "bench" / "results" / "firmware.md")
    args = parser.parse_args(argv)
    missing = harness.missing_tools()
    if missing:
        print(f"bench/firmware.py needs {', '.join(missing)}")
        return 1
    flags = tuple(args.flags.split()) if args.flags else CORTEX_M4F_FLAGS
    version = subprocess.run(
        ["arm-none-eabi-gcc", "--version"], capture_output=True, text=True
    ).stdout.splitlines()[0]
    qemu = subprocess.run(
        ["qemu-system-arm", "--version"], capture_output=True, text=True
    ).stdout.splitlines()[0]
    lines = [
        f"Cortex-M4F, `{' '.join(flags)}`, `dyngen generate --trig {args.trig}`; {version}; run on "
        f"{qemu} `-M mps2-an386 -icount shift=0`. Written by `bench/firmware.py`.",
        "",
        "- code: bytes of the function (nm -S); the shared sincos helper has its own row.",
        "- stack graph: deepest call path in the generated code (gcc -fstack-usage and "
        "-fcallgraph-info=su: the function's frame plus the helpers it calls); stack target: "
        "bytes a call touched on the target (painted), libm and libgcc included.",
        "- instructions: per call on the target (QEMU -icount, calibrated with SysTick on a loop of known "
        "length), q = 0.3 + 0.1 i rad.",
        f"- cycles and µs at {CLOCK_HZ / 1e6:.0f} MHz: {CYCLE_MODEL}",
        f"- worst case: q = {HUGE_ANGLE:.0e} + i rad, beyond the fast sincos range: the inline sincos "
        "takes its libm fallback; under --trig nolibm every angle takes the same path (float: the "
        "same instructions; double: libgcc's soft-float routines vary with the operands).",
        "",
        "| robot | precision | function | code B | stack graph B | stack target B | instructions "
        "| cycles | µs @168 MHz | vdiv | worst instructions | worst stack B |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for robot in args.robots:
        for precision in args.precision or ["float", "double"]:
            with tempfile.TemporaryDirectory() as tmp:
                for r in measure(robot, precision, Path(tmp), args.trig, flags):
                    if r.instructions == 0 and r.cycles == 0:  # a helper's row
                        lines.append(
                            f"| {robot.stem} | {precision} | ({r.function}) | {r.code} | {r.stack_graph} "
                            "| | | | | | | |"
                        )
                        continue
                    external = [e for e in r.external if not e.startswith("__aeabi_")]
                    if len(external) < len(r.external):
                        external.append("libgcc soft-float")
                    ext = f" + {', '.join(external)}" if external else ""
                    lines.append(
                        f"| {robot.stem} | {precision} | {r.function} | {r.code} | {r.stack_graph}{ext} "
                        f"| {r.stack_target} | {r.instructions:.0f} | {r.cycles} | {fits(r.cycles)} "
                        f"| {r.counts['vdiv']} | {r.worst_instructions:.0f} | {r.worst_stack} |"
                    )
            print(f"{robot.stem} {precision} done", file=sys.stderr)
    text = "\n".join(lines) + "\n"
    args.output.parent.mkdir(exist_ok=True)
    args.output.write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
