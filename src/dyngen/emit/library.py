"""The NumPy module's compiled library: the generated C, built for the module to call.

``dyngen generate --compile`` renders the C target once more in double precision with
inline trigonometry, adds ``<prefix>_dynamics_batch.c`` (one ``<name>_batch`` loop per
function: count states per call, inputs with a step of 0 or their length, the outputs of
state k at ``out + k * size``), and compiles both with this machine's C compiler into
``lib<prefix>_dynamics.so`` (``.dylib``, ``.dll``) beside the module. The module loads it
at import and then runs every NumPy call through it: one foreign call per batch instead of
one ufunc call per operation, which is what a batch needs to cost a fraction of a
Pinocchio call per state (issue 15). Nothing of it is needed: without the library the
module computes the same functions in NumPy.

The library and the module must come from the same program. The module carries an id,
the SHA-256 of its own text and of the library's C sources, each with the id left out (so
the id follows from everything either computes, and nothing else), and the library returns
the id it was built for (``<prefix>_library_id()``); the module refuses a library with
another id, with a warning saying how to rebuild it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import os
import shlex
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, cast

from .c import Precision, Trigonometry, output_size

if TYPE_CHECKING:
    from ..functions import GeneratedFunction
    from . import CodeUnit

#: what the module's and the batch loops' templates get where the id goes (see :func:`library_id`)
ID_PLACEHOLDER = "@@DYNGEN_LIBRARY_ID@@"
ID_LINE = '_LIBRARY_ID = "{}"'
ID_LENGTH = 16  # hex digits: 64 bits, against mixing up two builds, not against an adversary

#: the flags the library is built with; $CFLAGS comes after them (a later -O wins)
FLAGS = ("-std=c99", "-O2", "-fPIC", "-shared")

#: added on an x86-64 Linux machine whose CPU has AVX2 and FMA (nearly every one since 2013):
#: three-operand VEX instructions (no register copies) and the generated code's fma() as one
#: instruction. The Panda's regressor's batch loop goes from 5034 to 3104 instructions per
#: state (bench/library.py), from 1.4 to 1.1 us per state. Without -march=native: the library stays portable
#: across such CPUs, and it checks at load that the one running it has them
#: (``<prefix>_library_cpu()`` in the batch file; the module falls back to NumPy with a
#: warning otherwise). ``CFLAGS='-mno-avx2 -mno-fma'`` builds without them.
X86_VECTOR_FLAGS = ("-mavx2", "-mfma")


#: the shared library's file name suffix per ``sys.platform`` (the module has the same table)
SUFFIXES = {"darwin": ".dylib", "win32": ".dll", "cygwin": ".dll"}
DEFAULT_SUFFIX = ".so"


def vector_flags(machine: str | None = None, cpuinfo: str | None = None) -> tuple[str, ...]:
    """:data:`X86_VECTOR_FLAGS` if this machine (``platform.machine()``, the flags of
    /proc/cpuinfo) is an x86-64 whose CPU has AVX2 and FMA, else none: the library is built
    for the machine that builds it, which is where the module runs."""
    import platform

    machine = platform.machine() if machine is None else machine
    if machine.lower() not in ("x86_64", "amd64"):
        return ()
    if cpuinfo is None:
        try:
            cpuinfo = Path("/proc/cpuinfo").read_text(encoding="ascii", errors="replace")
        except OSError:  # not Linux: no way to ask here, so the portable build
            return ()
    for line in cpuinfo.splitlines():
        key, _, value = line.partition(":")
        if key.strip() == "flags":
            return X86_VECTOR_FLAGS if {"avx2", "fma"} <= set(value.split()) else ()
    return ()


def library_stem(prefix: str) -> str:
    return f"lib{prefix}_dynamics"


def library_name(prefix: str, platform: str = sys.platform) -> str:
    """The shared library's file name, as the module looks for it on ``platform``."""
    return library_stem(prefix) + SUFFIXES.get(platform, DEFAULT_SUFFIX)


def library_id(module_text: str, library_sources: dict[str, str]) -> str:
    """The id of a module and the library built for it: SHA-256 of the module's text and
    of the library's C sources, each with the placeholder where the id goes. So the id
    changes with anything either computes, a change to the C printer or the batch loops
    alone included (the NumPy text would not show it)."""
    digest = hashlib.sha256(module_text.encode("utf-8"))
    for name, text in sorted(library_sources.items()):
        digest.update(b"\0" + name.encode("utf-8") + b"\0" + text.encode("utf-8"))
    return digest.hexdigest()[:ID_LENGTH]


def read_id(module_text: str) -> str:
    """The id written in a generated module (its ``_LIBRARY_ID`` line)."""
    start = module_text.index(ID_LINE.format("")[:-1]) + len(ID_LINE.format("")) - 1
    return module_text[start : module_text.index('"', start)]


def output_sizes(prefix: str, f: GeneratedFunction) -> list[str]:
    """The C length of each output array of ``f``, in the order the C function takes them."""
    return [output_size(prefix, o.kind) for o in f.spec.outputs]


def skips_zeros(f: GeneratedFunction) -> bool:
    """Whether the library's ``f`` leaves elements of its output arrays unwritten (its
    structural zeros), so that they must be zeroed before it is called. A scalar function
    returns its value, zero or not: never."""
    return not f.spec.scalar and any(s.zero for s in f.program.stores)


def sources(unit: CodeUnit, identifier: str = ID_PLACEHOLDER) -> dict[str, str]:
    """File name → text of the C the library is built from: the C target in double
    precision with inline trigonometry (whatever the C target's own options), and the batch
    loops, which return ``identifier`` (the module's id; the placeholder while the id is
    computed, see :func:`library_id`). Rendered once per unit (the module's id and the
    build both need it; the Panda's takes 0.26 s), the id put in afterwards."""
    key = "library sources"
    if key not in unit.memo:
        unit.memo[key] = _render_sources(unit)
    texts = cast("dict[str, str]", unit.memo[key])
    return {name: text.replace(ID_PLACEHOLDER, identifier) for name, text in texts.items()}


def _render_sources(unit: CodeUnit) -> dict[str, str]:
    from . import Target, c, environment

    unit = dataclasses.replace(unit, precision=Precision.DOUBLE, trig=Trigonometry.INLINE)
    files = c.render(Target.C, unit, zero_stores=False)
    env = environment()
    variables = c.context(unit)
    names = {**variables["files"], "batch": f"{unit.prefix}_dynamics_batch.c"}
    batch = env.get_template("c/batch.c.j2").render(
        {
            **variables,
            "files": names,
            "library": library_name(unit.prefix),
            "library_id": ID_PLACEHOLDER,
            "output_sizes": lambda f: output_sizes(unit.prefix, f),
            "skips_zeros": skips_zeros,
            "input_lengths": lambda f: [
                f"{unit.prefix.upper()}_{'NUM_PARAMS' if a == 'params' else 'DOF'}"
                for a in f.inputs
            ],
        }
    )
    return {**files, names["batch"]: batch}


class BuildError(RuntimeError):
    """The C compiler could not build the library: the command and what it printed."""


def build(unit: CodeUnit, module_text: str, compiler: str | None = None) -> tuple[str, bytes]:
    """(file name, content) of the library for the NumPy module ``module_text``, compiled in
    a temporary folder that is removed afterwards (nothing is left behind on failure).

    ``compiler``: default ``$CC``, else cc, gcc or clang; the flags are :data:`FLAGS`, then
    :func:`vector_flags`, then ``$CFLAGS`` (e.g. ``CFLAGS='-O3 -march=native'``, code for
    this CPU only: the library's CPU check covers AVX, AVX2, FMA and AVX-512F, not every
    extension -march may enable).
    """
    from ..check import CompileError, find_compiler

    try:
        compiler = compiler or find_compiler()
    except CompileError as exc:
        raise BuildError(str(exc)) from None
    name = library_name(unit.prefix)
    with tempfile.TemporaryDirectory(prefix="dyngen-library-") as tmp:
        folder = Path(tmp)
        texts = sources(unit, read_id(module_text))
        for file, text in texts.items():
            (folder / file).write_text(text, encoding="utf-8")
        command = [
            compiler,
            *FLAGS,
            *vector_flags(),
            *shlex.split(os.environ.get("CFLAGS", "")),
            *sorted(f for f in texts if f.endswith(".c")),
            "-o",
            name,
            "-lm",
        ]
        try:
            proc = subprocess.run(command, cwd=folder, capture_output=True, text=True)
        except OSError as exc:
            raise BuildError(f"{' '.join(command)}: {exc.strerror}") from None
        if proc.returncode != 0:
            output = (proc.stderr or proc.stdout).strip()
            raise BuildError(
                f"{' '.join(command)} failed (exit status {proc.returncode})"
                + (f":\n{output}" if output else "")
            )
        return name, (folder / name).read_bytes()
