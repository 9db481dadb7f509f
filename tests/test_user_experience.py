"""Issue 19: what a new user trips over (singular robots, interrupted writes, unit mistakes,
messages and output). Each test runs the real CLI."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner
from conftest import ROOT

from dyngen.cli import main

TEST_ROBOTS = ROOT / "tests" / "robots"
SINGULAR = [TEST_ROBOTS / "ur3_point_mass.yaml", TEST_ROBOTS / "ur5_point_mass.yaml"]
PLANAR = ROOT / "robots" / "planar2r.yaml"
PUMA = ROOT / "robots" / "puma560.yaml"


def invoke(*args):
    return CliRunner().invoke(main, list(map(str, args)))


# -- bug 1: forward dynamics of a structurally singular B --------------------------------


@pytest.mark.parametrize("method", ["auto", "lagrange", "recursive"])
@pytest.mark.parametrize("robot", SINGULAR, ids=lambda p: p.stem)
def test_singular_robot_has_no_forward_dynamics_on_any_route(tmp_path, robot, method):
    result = invoke("generate", robot, "-o", tmp_path, "--method", method)
    assert result.exit_code == 0, result.output
    assert "forward_dynamics is left out" in result.output
    files = {p.suffix: p.read_text() for p in tmp_path.iterdir()}
    assert set(files) == {".c", ".h", ".py"}
    for text in files.values():
        assert "forward_dynamics(" not in text
    why = "No forward_dynamics: B(q) is structurally singular: joint 6 moves no inertia"
    assert why in files[".h"] and why in files[".py"]


def test_regular_robot_keeps_forward_dynamics(tmp_path):
    assert invoke("generate", PUMA, "-o", tmp_path, "-q").exit_code == 0
    assert "puma560_forward_dynamics(" in (tmp_path / "puma560_dynamics.h").read_text()
    assert "def forward_dynamics(" in (tmp_path / "puma560_dynamics.py").read_text()


@pytest.mark.parametrize("robot", SINGULAR, ids=lambda p: p.stem)
def test_check_passes_on_a_singular_robot(robot):
    result = invoke("check", robot, "--states", "3")
    assert result.exit_code == 0 and "PASS" in result.output, result.output
    assert not any(line.startswith("forward_dynamics") for line in result.output.splitlines())


# -- check: regressors and --json ---------------------------------------------------------


def test_check_compares_the_regressors_and_prints_json():
    result = CliRunner().invoke(
        main, ["check", str(PUMA), "--states", "3", "--seed", "7", "--json"]
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["passed"] is True and data["states"] == 3
    for name in ("regressor", "base_regressor", "forward_dynamics", "mass_matrix"):
        entry = data["functions"][name]
        assert (
            isinstance(entry["worst_error"], float) and entry["worst_error"] <= entry["tolerance"]
        )


def test_check_fails_when_the_regressor_is_wrong(monkeypatch):
    import dyngen.check

    real = dyngen.check.standard_parameters_of

    def off_by_one_percent(reference):
        pi = real(reference)
        pi[20] *= 1.01  # the mass of link 3, which the prismatic joint 3 lifts
        return pi

    monkeypatch.setattr(dyngen.check, "standard_parameters_of", off_by_one_percent)
    result = invoke("check", ROOT / "robots" / "stanford.yaml", "--states", "3")
    assert result.exit_code == 1
    assert [
        line.split()[-1] for line in result.output.splitlines() if line.startswith("regressor")
    ] == ["FAIL"]


# -- bug 2: interrupted while writing ------------------------------------------------------


@pytest.mark.parametrize(("signame", "status"), [("SIGINT", 130), ("SIGTERM", 143)])
def test_interrupt_while_writing_leaves_nothing_behind(tmp_path, signame, status):
    """A real process, stopped by a real signal after its first temporary file is written."""
    import os
    import signal
    import subprocess
    import sys
    import time

    from dyngen.files import PAUSE_HOOK

    out, flag = tmp_path / "out", tmp_path / "writing"
    env = {**os.environ, PAUSE_HOOK: str(flag)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "dyngen", "generate", str(PUMA), "-o", str(out)],
        env=env,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 120
        while not flag.exists():
            assert proc.poll() is None, proc.stderr.read()
            assert time.monotonic() < deadline, "the writer never reached its pause"
            time.sleep(0.05)
        assert [p.name for p in out.iterdir() if p.name.endswith(".tmp")], "no temporary file yet"
        proc.send_signal(getattr(signal, signame))
        _, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == status, stderr
    assert list(out.iterdir()) == [], "a temporary or partial output was left behind"
    assert "Traceback" not in stderr and "Aborted!" not in stderr
    assert "no temporary file was left behind" in stderr


# -- bug 3: the picture's format is the one its name says ----------------------------------


@pytest.mark.parametrize(
    ("name", "magic"),
    [("arm.jpg", b"\xff\xd8\xff"), ("arm.JPEG", b"\xff\xd8\xff"), ("arm.png", b"\x89PNG")],
)
def test_show_writes_the_format_the_suffix_names(tmp_path, name, magic):
    result = invoke("show", PLANAR, "-o", tmp_path / name)
    assert result.exit_code == 0, result.output
    assert (tmp_path / name).read_bytes().startswith(magic)


@pytest.mark.parametrize("name", ["arm.gif", "arm.tiff", "arm"])
def test_show_refuses_unknown_picture_formats(tmp_path, name):
    result = invoke("show", PLANAR, "-o", tmp_path / name)
    assert result.exit_code == 2 and not any(tmp_path.iterdir())
    assert "end the name with .png, .svg, .pdf, .jpg or .jpeg" in result.output


# -- messages ------------------------------------------------------------------------------


@pytest.mark.parametrize("command", ["validate", "generate", "info", "check", "show"])
def test_missing_file_and_folder_get_one_message_and_exit_status(tmp_path, command):
    (tmp_path / "robots").mkdir()
    missing = invoke(command, tmp_path / "nothing.yaml")
    folder = invoke(command, tmp_path / "robots")
    assert missing.exit_code == folder.exit_code == 1, (missing.output, folder.output)
    assert (
        f"{tmp_path / 'nothing.yaml'}: cannot read the robot file: no such file\n" in missing.output
    )
    assert (
        f"{tmp_path / 'robots'}: cannot read the robot file: it is a folder, not a file\n"
        in folder.output
    )
    assert ":1:1" not in missing.output + folder.output


def test_unwritable_output_folder_names_the_file_being_written(tmp_path, monkeypatch):
    """The folder refuses new files (as a read-only folder does for a non-root user)."""
    import tempfile

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied", f"{kwargs['dir']}/.x.c.abc123.tmp")

    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    result = invoke("generate", PLANAR, "-o", tmp_path, "-t", "c")
    assert result.exit_code == 1
    line = result.output.strip().splitlines()[-1]
    assert (
        line
        == f"dyngen: {tmp_path / 'planar2r_dynamics.c'}: cannot write: Permission denied; nothing was written"
    )
    assert ".tmp" not in result.output


def test_show_and_closed_form_are_core_dependencies():
    """The README's tutorial (show, --target markdown) must work after `pip install .`."""
    import tomllib

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    names = {d.split(">")[0].split("<")[0].split("=")[0].strip() for d in project["dependencies"]}
    assert {"matplotlib", "sympy"} <= names
    readme = (ROOT / "README.md").read_text()
    assert "dyngen[show]" not in readme and "dyngen[equations]" not in readme


def test_validate_does_not_say_nothing_was_written(tmp_path):
    robot = tmp_path / "arm.yaml"
    robot.write_text("name: arm\nlinks:\n  - {joint: revolute, mas: 1}\n")
    validate = invoke("validate", robot)
    assert validate.exit_code == 1
    assert validate.output.splitlines()[-1] == "dyngen: 2 errors"
    generate = invoke("generate", robot, "-o", tmp_path / "out")
    assert generate.output.splitlines()[-1] == "dyngen: 2 errors; nothing was written"


def test_verbose_shows_stage_progress_in_a_log(tmp_path):
    """Not a terminal: one line per stage with -v, as it starts; nothing without -v."""
    verbose = invoke("generate", PLANAR, "-o", tmp_path, "-v")
    lines = verbose.output.splitlines()
    assert "dyngen: derive (recursive)..." in lines and "dyngen: emit (c)..." in lines
    assert lines.index("dyngen: derive (recursive)...") < lines.index("dyngen: emit (c)...")
    assert "\r" not in verbose.output
    plain = invoke("generate", PLANAR, "-o", tmp_path / "plain")
    assert "dyngen: derive" not in plain.output


def _stderr_on_a_terminal(*args) -> bytes:
    """Run ``python -m dyngen ARGS`` with stderr on a pseudo-terminal; what it printed there."""
    import os
    import pty
    import subprocess
    import sys

    leader, follower = pty.openpty()
    try:
        proc = subprocess.run(
            [sys.executable, "-m", "dyngen", *map(str, args)],
            stderr=follower,
            stdout=subprocess.DEVNULL,
            timeout=120,
        )
    finally:
        os.close(follower)
    seen = b""
    while True:
        try:
            chunk = os.read(leader, 65536)
        except OSError:  # EIO: the terminal's other side is closed and drained
            break
        if not chunk:
            break
        seen += chunk
    os.close(leader)
    assert proc.returncode == 0, seen
    return seen


def test_a_terminal_gets_a_live_progress_line(tmp_path):
    """stderr on a terminal: the stage line is rewritten in place, then cleared."""
    seen = _stderr_on_a_terminal("generate", PLANAR, "-o", tmp_path)
    assert b"\r\x1b[Kdyngen: derive (recursive)..." in seen
    assert b"\r\x1b[Kdyngen: emit (numpy)...\r\x1b[K" in seen  # the last stage, then cleared
    assert _stderr_on_a_terminal("generate", PLANAR, "-o", tmp_path / "q", "-q") == b""


# -- info --json: numbers as numbers, the full inertia, joint names ------------------------


def test_info_json_gives_numbers_full_inertia_and_names(tmp_path):
    robot = tmp_path / "arm.yaml"
    robot.write_text(
        "name: arm\nparameters: {m_load: 0.5}\nlinks:\n"
        "  - {joint: revolute, a: 0.4318, alpha: pi/2, mass: 2, com: [0.1, 0, 0],"
        " inertia: {ixx: 0.02, iyy: 0.03, izz: 0.04, ixy: 0.001, iyz: -0.002}}\n"
        "  - {joint: prismatic, d: 0.2, mass: m_load}\n"
    )
    result = CliRunner().invoke(main, ["info", str(robot), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["joint_names"] == ["joint1", "joint2"]
    first, second = data["links"]
    assert first["a"] == 0.4318 and first["alpha"] == pytest.approx(1.5707963267948966, abs=0)
    assert first["exact"] == {"alpha": "pi/2"} and first["joint_name"] == "joint1"
    assert first["inertia"] == [[0.02, 0.001, 0.0], [0.001, 0.03, -0.002], [0.0, -0.002, 0.04]]
    assert second["d"] == 0.2 and second["mass"] == 0.5 and second["exact"] == {"mass": "m_load"}
    for link in data["links"]:
        for key in ("a", "alpha", "d", "theta", "mass"):
            assert type(link[key]) is float, (key, link[key])
    text = invoke("info", robot).output  # the table still shows how the file wrote them
    assert " pi/2 " in text and "0.4318" in text


# -- the C header says which libraries to link ---------------------------------------------


def _undefined_libm_symbols(source, tmp_path) -> set[str]:
    """The libm functions an object file needs, by nm: compiled at -O0 -fno-builtin so that
    every call written in the C stays a call."""
    import subprocess

    from conftest import require_tool

    from dyngen.emit.c import _LIBM

    gcc, nm = require_tool("gcc"), require_tool("nm", "binutils")
    obj = tmp_path / "unit.o"
    subprocess.run(
        [gcc, "-std=c99", "-O0", "-fno-builtin", "-c", str(source), "-o", str(obj)], check=True
    )
    nm = subprocess.run([nm, "-u", str(obj)], capture_output=True, text=True, check=True)
    names = {line.split()[-1] for line in nm.stdout.splitlines() if line.strip()}
    return names & {n + s for n in _LIBM for s in ("", "f")}


@pytest.mark.parametrize(
    ("robot_text", "args"),
    [
        (None, ()),  # the PUMA 560
        (None, ("--trig", "libm", "--precision", "float")),
        (
            "name: pris\nlinks:\n  - {joint: prismatic, mass: 1}\n  - {joint: prismatic, alpha: pi/2, mass: 1}\n",
            (),
        ),
    ],
)
def test_header_says_which_libraries_to_link(tmp_path, robot_text, args):
    import re

    robot = PUMA
    if robot_text is not None:
        robot = tmp_path / "robot.yaml"
        robot.write_text(robot_text)
    out = tmp_path / "out"
    assert invoke("generate", robot, "-o", out, "-t", "c", "-q", *args).exit_code == 0
    (header,) = out.glob("*.h")
    (source,) = out.glob("*.c")
    note = re.search(r"Linking: (.*?)\*/", header.read_text(), re.S).group(1)
    needed = _undefined_libm_symbols(source, tmp_path)
    if needed:
        calls = re.match(r"link with -lm \(libm\): the code calls (.*?) from <math.h>", note)
        assert calls and set(calls.group(1).split(", ")) == needed, (note, needed)
        assert note.rstrip().endswith("-lm")
    else:
        assert note.startswith("no library is needed under gcc and clang")
        assert "-lm" not in note.rstrip().splitlines()[-1]


# -- silent unit mistakes: the checks on the model, for every front end ---------------------


def test_unit_checks_work_on_a_joint_frame_model_with_given_locations():
    """What a URDF front end will call: a Robot of joint frames and its own locations."""
    from dyngen.model import Convention, JointFrame, JointType, Link, Robot
    from dyngen.sanity import unit_warnings

    identity = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    frame = JointFrame((0.0, 0.0, 400.0), identity, (0.0, 0.0, 1.0), rpy=(0.0, 90.0, 0.0))
    link = Link(JointType.REVOLUTE, mass=1.0, com=(0.0, 0.0, 0.1), frame=frame, location=(3, 5))
    robot = Robot("arm", Convention.FRAMES, (0.0, 0.0, -9.81), (link,), source="arm.urdf")
    found = unit_warnings(robot, {"links[0].origin.rpy[1]": (7, 20)})
    assert [(d.key, d.line, d.column, d.severity) for d in found] == [
        ("links[0].origin.rpy[1]", 7, 20, "warning"),
        ("links[0].origin.xyz[2]", 3, 5, "warning"),  # no location given: the link's
    ]
    assert "for 90 degrees write pi/2" in found[0].message
    assert "write 0.4" in found[1].message


@pytest.mark.parametrize(
    ("row", "expect"),
    [
        ("alpha: 6.2831853072", None),  # 2*pi to 11 digits: a full turn, fine
        ("theta: -6.3", "write -0.109956"),  # not a multiple of 15 degrees
        ("theta: 360", "for 360 degrees write 2*pi"),
        ("theta: 135", "for 135 degrees write 3*pi/4"),
        ("d: 4.9", None),
        ("d: 5.1", "write 0.0051"),
        ("a: 0.5, com: [0, 0, 0.9]", None),  # beyond 2 L = 1 m? no: 0.9 m
        ("a: 0.5, com: [0, 0, 1.1]", "beyond max(2 x the robot's size 0.5 m, 1 m) = 1 m"),
        ("a: 3, com: [5.9, 0, 0]", None),
        ("a: 3, com: [6.1, 0, 0]", "= 6 m"),
    ],
)
def test_unit_thresholds(tmp_path, row, expect):
    robot = tmp_path / "arm.yaml"
    robot.write_text(f"name: arm\nlinks:\n  - {{joint: revolute, mass: 1, {row}}}\n")
    result = invoke("validate", robot)
    assert result.exit_code == 0, result.output
    warnings = [
        line
        for line in result.output.splitlines()
        if any(m in line for m in ("more than a full turn", "longer than any", "plausible link"))
    ]
    if expect is None:
        assert warnings == []
    else:
        assert len(warnings) == 1 and expect in warnings[0], result.output
        assert invoke("validate", robot, "--strict").exit_code == 1


@pytest.mark.parametrize("method", ["auto", "lagrange"])
def test_panda_with_a_point_mass_hand_on_its_axis_has_no_forward_dynamics(tmp_path, method):
    """Issue 19's third case: modified DH, the last link a point mass on joint 7's axis."""
    text = (ROOT / "robots" / "panda.yaml").read_text()
    last = text.rindex("- joint: revolute")
    tail = text[last:]
    tail = tail.replace("com: [0.010517, -0.004252, 0.061597]", "com: [0, 0, 0.061597]")
    tail = tail.replace(
        "inertia: {ixx: 0.012516, iyy: 0.010027, izz: 0.004815, ixy: -0.000428, "
        "ixz: -0.001196, iyz: -0.000741}",
        "inertia: {ixx: 0, iyy: 0, izz: 0}",
    )
    assert tail != text[last:] and "com: [0, 0, 0.061597]" in tail and "izz: 0}" in tail
    robot = tmp_path / "panda.yaml"
    robot.write_text(text[:last] + tail)
    result = invoke("generate", robot, "-o", tmp_path / "out", "--method", method)
    assert result.exit_code == 0, result.output
    for path in (tmp_path / "out").iterdir():
        assert "forward_dynamics(" not in path.read_text(), path.name
    header = (tmp_path / "out" / "panda_dynamics.h").read_text()
    assert "No forward_dynamics: B(q) is structurally singular: joint 7 moves no inertia" in header


def test_unit_checks_on_the_yaml_joint_frame_form(tmp_path):
    robot = tmp_path / "arm.yaml"
    robot.write_text(
        "name: arm\nlinks:\n"
        "  - name: l1\n    joint: revolute\n    origin: {xyz: [0, 0, 300], rpy: [0, 0, 0]}\n"
        "    axis: [0, 0, 1]\n    mass: 1\n    inertia: {ixx: 0.1, iyy: 0.1, izz: 0.1}\n"
        "  - name: l2\n    joint: revolute\n    origin: {xyz: [0.3, 0, 0], rpy: [90, 0, 0]}\n"
        "    axis: [0, 0, 1]\n    mass: 1\n    inertia: {ixx: 0.1, iyy: 0.1, izz: 0.1}\n"
    )
    result = invoke("validate", robot)
    assert result.exit_code == 0, result.output
    assert "links[0].origin.xyz[2]: 300 m is longer than any robot link" in result.output
    assert "links[1].origin.rpy[0]: 90 rad is more than a full turn" in result.output
    assert "for 90 degrees write pi/2" in result.output
