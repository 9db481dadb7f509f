"""Bad robot files: located diagnostics, exit status 1, no traceback, nothing written.

Every ``tests/bad/*.yaml`` starts with comment lines that state what dyngen must say:

``# expect: 7:12 links[0].joint unknown joint type 'helical'``
    an error at line:column, with that key path and a fragment of the message; ``-`` as
    the key means a whole-file diagnostic without a key, ``*`` any key; an empty fragment
    checks only the location and the key.
``# warn: 9:14 links[0].inertia triangle inequality``
    a warning (exit 0); with ``--strict`` the same line is an error (exit 1).
``# valid``
    no errors and no warnings.
``# allow-other-errors``
    errors beyond the listed ones are fine (by default the listed ones are all there is).
``# expect-any-location``
    the ``expect`` lines (``0:0 *``) only require some located error.
``# max-cpu-seconds: 3``
    run through ``python -m dyngen`` in a subprocess that may use that much CPU time
    (interpreter start-up included; the kernel stops it beyond, RLIMIT_CPU). CPU time, not
    wall-clock time: a loaded runner stretches the second, not the first. These files take
    about 0.2 s of CPU here; a regression (expanding the aliases, computing the exponent)
    takes minutes.
``# xfail: why`` / ``# xfail-generate: why``
    a known dyngen bug: the file's tests (or only the generate runs that should write code)
    are strict xfails.

All listed diagnostics must come from one run.
"""

from __future__ import annotations

import math
import os
import re
import resource
import signal
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from dyngen.cli import main

ROOT = Path(__file__).resolve().parent.parent
BAD = Path(__file__).resolve().parent / "bad"
BAD_FILES = sorted(BAD.glob("*.yaml"))
SEED_ROBOTS = [ROOT / "robots" / n for n in ("planar2r.yaml", "puma560.yaml", "cylindrical3.yaml")]

SENTINEL = "sentinel.txt"
SENTINEL_TEXT = b"a file that no dyngen run may touch\n"
OLD_C_TEXT = b"/* an older generated file that an invalid run must not overwrite */\n"
OLD_MTIME_NS = 1_000_000_000 * 1_000_000_000  # 2001-09-09, so any rewrite shows
FUNCTIONS = ("mass_matrix", "coriolis_matrix", "coriolis_vector", "gravity", "inverse_dynamics")

_DIAGNOSTIC = re.compile(r"(?P<file>.+?):(?P<line>\d+):(?P<col>\d+): (?P<rest>.*)\Z")
# commands that write say so; validate, which never writes, only counts (issue 19)
_SUMMARY = re.compile(r"dyngen: (?P<n>\d+) errors?(; nothing was written)?\Z")
_PROGRESS = re.compile(r"(wrote|unchanged) .+\Z")


# -- the expectation headers ----------------------------------------------------------------


@dataclass(frozen=True)
class Expect:
    line: int
    col: int
    key: str  # "" no key, "*" any key
    fragment: str
    warning: bool = False


@dataclass
class Case:
    path: Path
    errors: list[Expect] = field(default_factory=list)
    warnings: list[Expect] = field(default_factory=list)
    valid: bool = False
    allow_other_errors: bool = False
    any_location: bool = False
    max_cpu_seconds: float | None = None
    xfail: str | None = None
    xfail_generate: str | None = None  # only where generate has to write code

    @property
    def name(self) -> str:
        m = re.search(rb"^name:[ \t]*([A-Za-z_]\w*)[ \t]*$", self.path.read_bytes(), re.M)
        return m.group(1).decode() if m else "arm"


def parse_case(path: Path) -> Case:
    case = Case(path)
    for raw in path.read_bytes().splitlines():
        line = raw.decode("utf-8", "replace")
        if not line.startswith("#"):
            break
        text = line[1:].strip()
        kind, _, rest = text.partition(":")
        if kind in ("expect", "warn"):
            m = re.fullmatch(r"\s*(\d+):(\d+) (\S+) ?(.*)", rest)
            assert m, f"{path.name}: malformed header {line!r}"
            key = {"-": ""}.get(m.group(3), m.group(3))
            e = Expect(int(m.group(1)), int(m.group(2)), key, m.group(4), kind == "warn")
            (case.warnings if e.warning else case.errors).append(e)
        elif kind == "max-cpu-seconds":
            case.max_cpu_seconds = float(rest)
        elif kind == "max-seconds":
            raise AssertionError(f"{path.name}: 'max-seconds' is now 'max-cpu-seconds'")
        elif kind == "xfail":
            case.xfail = rest.strip()
        elif kind == "xfail-generate":
            case.xfail_generate = rest.strip()
        elif text == "valid":
            case.valid = True
        elif text == "allow-other-errors":
            case.allow_other_errors = True
        elif text == "expect-any-location":
            case.any_location = True
    assert case.valid or case.errors or case.warnings, f"{path.name}: no expectation header"
    return case


def case_params(cases: list[Case], generate: bool = False):
    """(case, strict) for every file; --strict again where it matters (warnings, valid files)
    and for one file with errors only (where it must change nothing)."""
    params = []
    for c in cases:
        for strict in (False, True):
            if strict and not (c.warnings or c.valid or c.path.stem == "several_errors"):
                continue
            reason = c.xfail
            if generate and c.xfail_generate and expected_exit(c, strict) == 0:
                reason = c.xfail_generate
            marks = [pytest.mark.xfail(strict=True, reason=reason)] if reason else []
            params.append(
                pytest.param(c, strict, id=c.path.stem + ("-strict" if strict else ""), marks=marks)
            )
    return params


# -- running dyngen -------------------------------------------------------------------------


@dataclass
class Run:
    code: int
    stdout: str
    stderr: str

    @property
    def output(self) -> str:
        return self.stdout + self.stderr


def _runner() -> CliRunner:
    try:  # Click 8.1 mixes stderr into stdout unless told not to; 8.2 removed the flag
        return CliRunner(mix_stderr=False)  # type: ignore[call-arg]
    except TypeError:
        return CliRunner()


def run_cli(*args: str | Path) -> Run:
    result = _runner().invoke(main, [str(a) for a in args])
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise AssertionError(f"dyngen raised {result.exception!r}\n{result.stderr}")
    return Run(result.exit_code, result.stdout, result.stderr)


# Wall-clock seconds after which a subprocess counts as hung. Only a child that waits (and so
# uses no CPU time) gets near it: each run here takes under a second of CPU, and CPU-bound
# runaways are stopped by their CPU-time limit long before.
HANG_SECONDS = 300


def children_cpu_seconds() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run_subprocess(*args: str | Path, cwd: Path = ROOT, cpu_seconds: float | None = None) -> Run:
    """``python -m dyngen ARGS`` in a subprocess (see ``run_python``)."""
    return run_python("-m", "dyngen", *args, cwd=cwd, cpu_seconds=cpu_seconds)


def run_python(*args: str | Path, cwd: Path = ROOT, cpu_seconds: float | None = None) -> Run:
    """``python ARGS`` in a subprocess; with ``cpu_seconds``, the CPU time it may use (the
    kernel sends SIGXCPU at the limit rounded up to whole seconds, SIGKILL a second later)."""

    def limit_cpu() -> None:
        if cpu_seconds is not None:
            soft = math.ceil(cpu_seconds)
            resource.setrlimit(resource.RLIMIT_CPU, (soft, soft + 1))

    command = f"python {' '.join(map(str, args))}"
    before = children_cpu_seconds()
    try:
        proc = subprocess.run(
            [sys.executable, *map(str, args)],
            capture_output=True,
            text=True,
            cwd=cwd,
            timeout=HANG_SECONDS,
            preexec_fn=limit_cpu,
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"{command} hung: no exit after {HANG_SECONDS} s")
    used = children_cpu_seconds() - before
    if cpu_seconds is not None:
        stopped = proc.returncode in (-signal.SIGXCPU, -signal.SIGKILL)
        assert not stopped and used <= cpu_seconds, (
            f"{command} used {used:.1f} s of CPU time, more than its {cpu_seconds} s"
        )
    return Run(proc.returncode, proc.stdout, proc.stderr)


def run_case(case: Case, *args: str | Path) -> Run:
    """Run dyngen on a case's file: in-process, or CPU-time-limited in a subprocess."""
    if case.max_cpu_seconds is None:
        return run_cli(*args)
    return run_subprocess(*args, cpu_seconds=case.max_cpu_seconds)


# -- the output folder ----------------------------------------------------------------------


def prefill(folder: Path, name: str = "arm") -> dict:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / SENTINEL).write_bytes(SENTINEL_TEXT)
    (folder / f"{name}_dynamics.c").write_bytes(OLD_C_TEXT)
    for p in folder.iterdir():
        os.utime(p, ns=(OLD_MTIME_NS, OLD_MTIME_NS))
    os.utime(folder, ns=(OLD_MTIME_NS, OLD_MTIME_NS))
    return snapshot(folder)


def snapshot(folder: Path) -> dict:
    """Every entry (hidden ones too) with its bytes and mtime, and the folder's own mtime."""
    entries = {
        str(p.relative_to(folder)): (p.read_bytes() if p.is_file() else None, p.stat().st_mtime_ns)
        for p in sorted(folder.rglob("*"))
    }
    return {".": folder.stat().st_mtime_ns, **entries}


def assert_complete_outputs(folder: Path, prefix: str) -> None:
    c_file, h_file, py_file = (folder / f"{prefix}_dynamics.{ext}" for ext in ("c", "h", "py"))
    for path in (c_file, h_file, py_file):
        assert path.is_file(), f"{path.name} missing"
        assert path.read_bytes().endswith(b"\n"), f"{path.name} is truncated"
    c_text, h_text, py_text = c_file.read_text(), h_file.read_text(), py_file.read_text()
    assert c_file.read_bytes() != OLD_C_TEXT
    for function in FUNCTIONS:
        assert f"void {prefix}_{function}(" in c_text
        assert f"void {prefix}_{function}(" in h_text
        assert f"def {function}(" in py_text


# -- checking what dyngen said --------------------------------------------------------------


def diagnostics(run: Run, display: str, exit_code: int) -> list[re.Match]:
    """The stderr lines as diagnostics; anything else (a traceback, a wrapped line) fails."""
    assert "Traceback" not in run.output, run.output
    found, summaries = [], []
    for line in run.stderr.splitlines():
        m = _DIAGNOSTIC.match(line)
        if m and m.group("file") == display:
            found.append(m)
        elif _SUMMARY.match(line):
            summaries.append(int(_SUMMARY.match(line).group("n")))
        elif exit_code == 0 and _PROGRESS.match(line):
            continue
        else:
            raise AssertionError(f"stderr line is not a located diagnostic: {line!r}\n{run.stderr}")
    n_errors = sum(not m.group("rest").startswith("warning: ") for m in found)
    if exit_code == 1:
        assert summaries == [n_errors], run.stderr
    else:
        assert summaries == [], run.stderr
    return found


def matches(m: re.Match, e: Expect, as_error: bool, any_location: bool = False) -> bool:
    if not any_location and (int(m.group("line")), int(m.group("col"))) != (e.line, e.col):
        return False
    rest = m.group("rest")
    if rest.startswith("warning: ") == as_error:
        return False
    rest = rest.removeprefix("warning: ")
    if e.key == "*":
        return e.fragment in rest
    if e.key:
        return rest.startswith(f"{e.key}: ") and e.fragment in rest[len(e.key) + 2 :]
    return e.fragment in rest


def assert_reported(found: list[re.Match], case: Case, strict: bool) -> None:
    """Every expected diagnostic is there; no unexpected errors (unless allowed)."""
    errors = [m for m in found if not m.group("rest").startswith("warning: ")]
    listing = "\n".join(m.group(0) for m in found)
    for e in case.errors:
        assert any(matches(m, e, True, case.any_location) for m in errors), (
            f"missing {e}\ngot:\n{listing}"
        )
    for e in case.warnings:
        if strict:
            hit = [m for m in errors if matches(m, e, True)]
            assert hit and all(m.group("rest").endswith(" [--strict]") for m in hit), listing
        else:
            assert any(matches(m, e, False) for m in found), f"missing {e}\ngot:\n{listing}"
    if case.valid:
        assert found == [], listing
    expected_errors = len(case.errors) + (len(case.warnings) if strict else 0)
    if not case.allow_other_errors and not case.any_location:
        assert len(errors) == expected_errors, f"unexpected errors:\n{listing}"


def expected_exit(case: Case, strict: bool) -> int:
    return 1 if case.errors or (strict and case.warnings) else 0


CASES = [parse_case(p) for p in BAD_FILES]


# -- every bad file, through generate and validate -----------------------------------------


@pytest.mark.parametrize("case, strict", case_params(CASES, generate=True))
def test_generate(case: Case, strict: bool, tmp_path):
    out = tmp_path / "out"
    before = prefill(out, case.name)
    args = ["generate", case.path, "-o", out, *(["--strict"] if strict else [])]
    run = run_case(case, *args)
    code = expected_exit(case, strict)
    assert run.code == code, run.output
    found = diagnostics(run, str(case.path), code)
    assert_reported(found, case, strict)
    if code == 1:
        assert snapshot(out) == before, "the output folder changed on invalid input"
        assert run.stdout == ""
    else:
        assert_complete_outputs(out, case.name)
        assert (out / SENTINEL).read_bytes() == SENTINEL_TEXT


@pytest.mark.parametrize("case, strict", case_params(CASES))
def test_validate(case: Case, strict: bool):
    run = run_case(case, "validate", case.path, *(["--strict"] if strict else []))
    code = expected_exit(case, strict)
    assert run.code == code, run.output
    found = diagnostics(run, str(case.path), code)
    assert_reported(found, case, strict)
    if code == 1:
        assert run.stdout == ""
    else:
        assert run.stdout.startswith(f"{case.path}: {case.name}: "), run.stdout
        assert " DOF (" in run.stdout


def test_invalid_input_creates_no_output_folder(tmp_path):
    out = tmp_path / "not" / "there"
    run = run_cli("generate", BAD / "several_errors.yaml", "-o", out)
    assert run.code == 1
    assert not (tmp_path / "not").exists()


def test_good_numbers_are_numbers():
    """1e-3, 2.5E+2, .5, 1., ints and floats: read as numbers (PyYAML alone reads some as strings)."""
    run = run_cli("validate", BAD / "good_numbers.yaml")
    assert run.code == 0 and run.stderr == "", run.output
    # masses 2.5E+2 and 7: total 257 kg
    assert "numbers: 2 DOF (RP), modified DH, total mass 257 kg" in run.stdout


# -- the real entry point -------------------------------------------------------------------


def test_entry_point_reports_one_line_per_problem(tmp_path):
    out = tmp_path / "out"
    before = prefill(out)
    run = run_subprocess("generate", "tests/bad/unknown_joint_type.yaml", "-o", out)
    assert run.code == 1
    assert run.stderr.splitlines() == [
        "tests/bad/unknown_joint_type.yaml:5:12: links[0].joint: "
        "unknown joint type 'helical' (expected revolute or prismatic)",
        "dyngen: 1 error; nothing was written",
    ]
    assert run.stdout == ""
    assert snapshot(out) == before


def test_cpu_limit_stops_a_runaway():
    """The CPU-time limit of the max-cpu-seconds cases can fail: an endless loop is stopped
    by the kernel after its second of CPU time (and the test reports it)."""
    with pytest.raises(AssertionError, match=r"more than its 0\.5 s"):
        run_python("-c", "while True: pass", cpu_seconds=0.5)
    run_python("-c", "pass", cpu_seconds=2)  # start-up alone stays well inside


@pytest.mark.parametrize("name", ["python_injection", "python_tag", "python_tag_document"])
def test_python_in_the_file_is_never_run(name, tmp_path):
    """os.system('echo hi') would print 'hi' on the inherited stdout."""
    out = tmp_path / "out"
    before = prefill(out)
    for command in (["validate"], ["generate", "-o", str(out)]):
        run = run_subprocess(command[0], f"tests/bad/{name}.yaml", *command[1:])
        assert run.code == 1, run.output
        assert run.stdout == "", run.stdout
        assert "hi" not in run.output.split()
    assert snapshot(out) == before


# -- usage errors and files that cannot be read ---------------------------------------------


@pytest.mark.parametrize(
    "args",
    [
        ["generate", "robots/planar2r.yaml", "--no-such-option"],
        ["validate", "robots/planar2r.yaml", "--no-such-option"],
        ["generate", "robots/planar2r.yaml", "--target", "fortran"],
        ["generate", "robots/planar2r.yaml", "--method", "magic"],
        ["generate"],
        ["frobnicate", "robots/planar2r.yaml"],
    ],
    ids=["generate-option", "validate-option", "target", "method", "no-file", "command"],
)
def test_usage_errors_exit_2(args, tmp_path):
    out = tmp_path / "out"
    before = prefill(out)
    result = _runner().invoke(main, [*args, "-o", str(out)] if args[0] == "generate" else args)
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    assert "Usage:" in result.stderr
    assert snapshot(out) == before


def test_usage_error_from_the_entry_point(tmp_path):
    run = run_subprocess("generate", "robots/planar2r.yaml", "--no-such-option", "-o", tmp_path)
    assert run.code == 2
    assert "Usage:" in run.stderr and "--no-such-option" in run.stderr
    assert not any(tmp_path.iterdir())


def test_missing_file_is_an_input_error(tmp_path):
    missing = tmp_path / "nowhere.yaml"
    run = run_cli("validate", missing)
    assert run.code == 1
    # no line or column: there is no content to point into (issue 19)
    assert run.stderr.splitlines() == [
        f"{missing}: cannot read the robot file: no such file",
        "dyngen: 1 error",  # validate never writes, so it does not say that nothing was
    ]


def test_zero_byte_file(tmp_path):
    empty = tmp_path / "empty.yaml"
    empty.write_bytes(b"")
    out = tmp_path / "out"
    before = prefill(out)
    run = run_cli("generate", empty, "-o", out)
    assert run.code == 1
    (m,) = diagnostics(run, str(empty), 1)
    assert m.group(0) == f"{empty}:1:1: the file is empty (expected a robot description mapping)"
    assert snapshot(out) == before


def test_oversized_file_is_refused_quickly(tmp_path):
    big = tmp_path / "big.yaml"
    big.write_text("name: arm\nlinks:\n  - joint: revolute\n    mass: 1\n" + "#" * (2 << 20) + "\n")
    run = run_cli("validate", big)  # valid but for its size: only the size limit refuses it
    assert run.code == 1
    (m,) = diagnostics(run, str(big), 1)
    assert "limited to" in m.group("rest"), m.group(0)


def test_too_many_links(tmp_path):
    many = tmp_path / "many.yaml"
    many.write_text("name: arm\nlinks:\n" + "  - {joint: revolute, mass: 1}\n" * 101)
    run = run_cli("validate", many)
    assert run.code == 1
    (m,) = diagnostics(run, str(many), 1)
    assert (m.group("line"), m.group("col")) == ("3", "3")
    assert m.group("rest").startswith("links: 101 links; at most 100"), m.group(0)


# -- property-based: mutants of the bundled robots -----------------------------------------

_garbage = st.one_of(
    st.text(max_size=12),
    st.lists(st.integers(-3, 3), max_size=4),
    st.dictionaries(st.sampled_from(["ixx", "x", "mass", "joint"]), st.integers(0, 3), max_size=3),
    st.none(),  # an empty value
    st.booleans(),
    st.floats(1e6, 1e12) | st.integers(10**6, 10**12),  # large, but far from overflowing
    st.sampled_from(["pi/", "2 pi", "sqrt(2)", ".nan", "-.inf", "heavy", "-1", "0", "1e-3"]),
)


def _paths(data, prefix=()):
    """Paths (tuples of keys and indices) to every node below the root."""
    items = data.items() if isinstance(data, dict) else enumerate(data)
    for k, v in items:
        yield (*prefix, k)
        if isinstance(v, (dict, list)) and v:
            yield from _paths(v, (*prefix, k))


def _at(data, path):
    for k in path:
        data = data[k]
    return data


@st.composite
def mutants(draw) -> bytes:
    text = draw(st.sampled_from(SEED_ROBOTS)).read_bytes()
    kind = draw(st.sampled_from(["delete", "replace", "duplicate", "truncate", "inject"]))
    event(f"mutation: {kind}")
    if kind in ("delete", "replace"):
        data = yaml.safe_load(text)
        paths = list(_paths(data))
        if kind == "delete":
            path = draw(st.sampled_from([p for p in paths if isinstance(p[-1], str)]))
            del _at(data, path[:-1])[path[-1]]
        else:
            path = draw(st.sampled_from(paths))
            _at(data, path[:-1])[path[-1]] = draw(_garbage)
        return yaml.safe_dump(data, sort_keys=False, allow_unicode=True).encode()
    if kind == "duplicate":  # a key line given twice: a duplicate key (or an extra list item)
        lines = text.splitlines(keepends=True)
        candidates = [i for i, line in enumerate(lines) if re.match(rb"\s*(- )?\w+:", line)]
        i = draw(st.sampled_from(candidates))
        return b"".join([*lines[: i + 1], lines[i], *lines[i + 1 :]])
    if kind == "truncate":
        return text[: draw(st.integers(0, len(text) - 1))]
    position = draw(st.integers(0, len(text)))
    junk = draw(st.text(min_size=1, max_size=6)).encode("utf-8", "surrogatepass")
    return text[:position] + junk + text[position:]


def check_mutant(data: bytes) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        robot, out = Path(tmp) / "robot.yaml", Path(tmp) / "out"
        robot.write_bytes(data)
        out.mkdir()
        (out / SENTINEL).write_bytes(SENTINEL_TEXT)
        before = snapshot(out)
        run = run_cli("generate", robot, "-o", out)
        event(f"exit status {run.code}")
        assert run.code in (0, 1), run.output
        assert "Traceback" not in run.output
        if run.code == 1:
            assert snapshot(out) == before, "the output folder changed on invalid input"
            assert re.search(rf"^{re.escape(str(robot))}:\d+:\d+: ", run.stderr, re.M), run.stderr
        else:
            (c_file,) = out.glob("*_dynamics.c")
            assert_complete_outputs(out, c_file.name.removesuffix("_dynamics.c"))
            assert (out / SENTINEL).read_bytes() == SENTINEL_TEXT
            assert len(list(out.iterdir())) == 4


@pytest.mark.slow
@settings(
    max_examples=60,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
@given(mutants())
def test_mutated_robot_files(data):
    check_mutant(data)


_HUGE = ["1e400", "-1e400", "1e99999", "9" * 5000, "1e300*1e300"]


@st.composite
def huge_number_mutants(draw) -> bytes:
    text = draw(st.sampled_from(SEED_ROBOTS)).read_bytes()
    data = yaml.safe_load(text)
    numeric = [p for p in _paths(data) if isinstance(_at(data, p), (int, float))]
    path = draw(st.sampled_from(numeric))
    _at(data, path[:-1])[path[-1]] = draw(st.sampled_from(_HUGE))
    return yaml.safe_dump(data, sort_keys=False, width=10**6).encode()


def test_huge_numbers_in_robot_files():
    # @given inside the test: Hypothesis's pytest plugin then writes no patch file of
    # "failing examples to add" for this expected failure
    @settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(huge_number_mutants())
    def check(data):
        check_mutant(data)

    check()
