"""The robot YAML writer (dyngen.robot_file) and ``dyngen convert``: written files read back
to the model they were written from, DH and joint-frame forms, and the YAML frame form
itself (its semantics equal URDF's, its bad input located like the DH path's)."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from dyngen.assemble import Options
from dyngen.cli import main
from dyngen.errors import InputError
from dyngen.load import load_robot, parse_robot
from dyngen.reference import random_robot_yaml
from dyngen.robot_file import write_robot_yaml
from dyngen.urdf import parse_urdf

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
DATA = HERE / "data" / "urdf"
DH_ROBOTS = sorted((ROOT / "robots").glob("*.yaml"))


def unlocated(robot):
    return tuple(dataclasses.replace(link, location=(0, 0)) for link in robot.links)


def assert_same_model(a, b, tol: float) -> None:
    """Same tree, joint types, names, mimic, limits, motors; numbers equal to ``tol``."""
    assert a.name == b.name and a.convention == b.convention
    assert a.parents == b.parents and a.joints == b.joints and a.joint_names == b.joint_names
    assert [x.name for x in a.links] == [x.name for x in b.links]
    for la, lb in zip(a.links, b.links, strict=True):
        assert (la.mimic, la.limits, la.motor, la.friction) == (
            lb.mimic,
            lb.limits,
            lb.motor,
            lb.friction,
        )
        assert float(la.mass) == float(lb.mass)
        np.testing.assert_allclose(
            np.array(la.com, float), np.array(lb.com, float), atol=tol, rtol=0
        )
        np.testing.assert_allclose(
            np.array(la.inertia, float), np.array(lb.inertia, float), atol=tol, rtol=0
        )
        fa, fb = la.frame, lb.frame
        np.testing.assert_allclose(fa.translation, fb.translation, atol=tol, rtol=0)
        np.testing.assert_allclose(fa.rotation, fb.rotation, atol=tol, rtol=0)
        assert fa.axis == fb.axis
    assert [(f.name, f.link) for f in a.frames] == [(f.name, f.link) for f in b.frames]
    for fa, fb in zip(a.frames, b.frames, strict=True):
        np.testing.assert_allclose(fa.translation, fb.translation, atol=tol, rtol=0)
        np.testing.assert_allclose(fa.rotation, fb.rotation, atol=tol, rtol=0)


CASES = [
    ("panda.urdf", {}),
    ("panda.urdf", {"tip": "panda_hand"}),
    (
        "panda.urdf",
        {"tip": "panda_link5", "lock": {"panda_joint6": 0.4, "panda_finger_joint1": 0.02}},
    ),
    ("ur5.urdf", {}),
    ("kinova.urdf", {}),
    ("z1.urdf", {}),
    ("baxter.urdf", {}),
]


@pytest.mark.parametrize("name, options", CASES, ids=[f"{n}-{'-'.join(o)}" for n, o in CASES])
def test_converted_urdf_reads_back_to_the_same_model(name, options):
    robot = parse_urdf((DATA / name).read_bytes(), name, Options(**options)).robot
    text = write_robot_yaml(robot, "test")
    again = parse_robot(text, "converted.yaml").robot
    assert_same_model(robot, again, 1e-15)
    # the joint frames are even bit for bit the same (named frames: to round-off, above)
    assert [link.frame for link in robot.links] == [link.frame for link in again.links]


@pytest.mark.parametrize("path", DH_ROBOTS, ids=[p.stem for p in DH_ROBOTS])
def test_dh_robot_reads_back_exactly(path):
    robot = load_robot(path).robot
    again = parse_robot(write_robot_yaml(robot), str(path)).robot
    assert unlocated(again) == unlocated(robot)
    assert dataclasses.replace(again, links=(), source="") == dataclasses.replace(
        robot, links=(), source=""
    )


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_random_dh_robot_with_parameters_reads_back_exactly(convention):
    text = random_robot_yaml(
        np.random.default_rng(5), 4, convention, motors=True, friction=True, parameters=True
    )
    robot = parse_robot(text).robot
    assert robot.parameters
    again = parse_robot(write_robot_yaml(robot)).robot
    assert unlocated(again) == unlocated(robot)
    assert again.parameters == robot.parameters and again.gravity == robot.gravity


def test_cli_convert(tmp_path):
    out = tmp_path / "panda.yaml"
    result = CliRunner().invoke(
        main, ["convert", str(DATA / "panda.urdf"), "-o", str(out), "--tip", "panda_hand"]
    )
    assert result.exit_code == 0, result.output
    text = out.read_text()
    assert text.startswith("# written by dyngen convert from panda.urdf (--tip panda_hand)")
    assert "panda_finger_joint1 = 0" in text  # the held joints are named in the header
    assert parse_robot(text).robot.dof == 7
    result = CliRunner().invoke(
        main, ["convert", str(DATA / "panda.urdf"), "-o", str(tmp_path / "x.yaml"), "--tip", "nope"]
    )
    assert result.exit_code == 1 and not (tmp_path / "x.yaml").exists()


# -- the YAML frame form ------------------------------------------------------------------------
FRAME_YAML = """\
name: two_arms
gravity: [0, 0, -9.81]
links:
  - name: left1
    joint_name: lj1
    parent: base
    joint: revolute
    origin: {xyz: [0, 0.2, 0.3], rpy: [pi/2, 0, 0]}
    axis: [0, 0, 1]
    mass: 2.0
    com: [0, 0, 0.1]
    inertia: {ixx: 0.01, iyy: 0.01, izz: 0.005}
    limits: {q: [-2.9, 2.9], qd: 2.1, qdd: 10}
    motor: {inertia: 1.0e-4, gear_ratio: 100}
    friction: {viscous: 0.5, coulomb: 1.0}
  - name: left2
    joint_name: lj2
    joint: prismatic
    axis: [1, 0, 0]
    origin: {xyz: [0.1, 0, 0]}
    mass: 1.0
  - name: flange
    joint_name: lflange
    joint: fixed
    origin: {xyz: [0, 0, 0.05]}
    mass: 0.5
    com: [0, 0, 0.02]
  - name: right1
    joint_name: rj1
    parent: base
    joint: continuous
    origin: {xyz: [0, -0.2, 0.3]}
    axis: [0, -1, 0]
    mass: 2.0
  - name: right2
    joint_name: rj2
    joint: revolute
    mimic: {joint: rj1, multiplier: -1.0, offset: 0.1}
    mass: 1.0
"""

FRAME_URDF = """\
<robot name="two_arms">
  <link name="base"/>
  <link name="left1"><inertial><origin xyz="0 0 0.1"/><mass value="2.0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/></inertial></link>
  <link name="left2"><inertial><mass value="1.0"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="flange"><inertial><origin xyz="0 0 0.02"/><mass value="0.5"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="right1"><inertial><mass value="2.0"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="right2"><inertial><mass value="1.0"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="lj1" type="revolute"><parent link="base"/><child link="left1"/>
    <origin xyz="0 0.2 0.3" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="2.1" effort="1"/></joint>
  <joint name="lj2" type="prismatic"><parent link="left1"/><child link="left2"/>
    <origin xyz="0.1 0 0"/><axis xyz="1 0 0"/></joint>
  <joint name="lflange" type="fixed"><parent link="left2"/><child link="flange"/>
    <origin xyz="0 0 0.05"/></joint>
  <joint name="rj1" type="continuous"><parent link="base"/><child link="right1"/>
    <origin xyz="0 -0.2 0.3"/><axis xyz="0 -1 0"/></joint>
  <joint name="rj2" type="revolute"><parent link="right1"/><child link="right2"/>
    <axis xyz="0 0 1"/><mimic joint="rj1" multiplier="-1.0" offset="0.1"/></joint>
</robot>
"""


def test_frame_form_equals_urdf():
    from_yaml = parse_robot(FRAME_YAML, "t.yaml").robot
    from_urdf = parse_urdf(FRAME_URDF, "t.urdf").robot
    assert from_yaml.parents == (-1, 0, -1, 2)
    assert from_yaml.joint_names == ("lj1", "lj2", "rj1")
    # the YAML adds what URDF does not carry (motor, friction, qdd); strip them to compare
    stripped = tuple(
        dataclasses.replace(link, location=(0, 0), motor=None, friction=None, limits=None)
        for link in from_yaml.links
    )
    assert stripped == tuple(
        dataclasses.replace(link, location=(0, 0), limits=None) for link in from_urdf.links
    )
    assert from_yaml.frames == from_urdf.frames
    assert from_yaml.links[0].limits.acceleration == 10.0
    assert from_yaml.links[0].motor.gear_ratio == 100.0
    # the flange's 0.5 kg at z = 0.07 merged into left2 (1 kg at its origin)
    assert float(from_yaml.links[1].mass) == 1.5
    assert from_yaml.links[1].com == pytest.approx((0.0, 0.0, 0.5 * 0.07 / 1.5), abs=1e-17)


def test_frame_form_tip_lock_and_frames_keys():
    text = FRAME_YAML.replace(
        "links:\n",
        "tip: left2\nlock: {rj1: 0.3}\nframes:\n  tool: {parent: flange, xyz: [0, 0, 0.1]}\nlinks:\n",
    )
    robot = parse_robot(text, "t.yaml").robot
    assert robot.joint_names == ("lj1", "lj2")
    tool = {f.name: f for f in robot.frames}["tool"]
    assert tool.link == 1 and tool.translation == (0.0, 0.0, pytest.approx(0.15))
    # the command line's --tip overrides the file's
    assert parse_robot(text, "t.yaml", tip="left1").robot.joint_names == ("lj1",)


def bad(text: str) -> list[str]:
    with pytest.raises(InputError) as exc:
        parse_robot(text, "t.yaml")
    return [str(d) for d in exc.value.diagnostics]


def test_frame_form_errors_are_located():
    mixed = FRAME_YAML.replace("  - name: left2\n", "  - name: left2\n    a: 0.3\n")
    messages = bad(mixed)
    assert any(m.startswith("t.yaml:17:8: links[1].a: 'a' is a DH parameter") for m in messages), (
        messages
    )
    mixed = FRAME_YAML.replace(
        "links:\n", "links:\n  - {joint: revolute, a: 0.1, d: 0.2, mass: 1}\n"
    )
    messages = bad(mixed)
    assert any(m.startswith("t.yaml:4:5: links[0]: this entry is a DH row") for m in messages), (
        messages
    )
    messages = bad(FRAME_YAML.replace("name: two_arms\n", "name: two_arms\nconvention: standard\n"))
    assert any(
        m.startswith("t.yaml:2:13: convention: convention 'standard' is a DH convention")
        for m in messages
    )
    messages = bad(FRAME_YAML.replace("axis: [1, 0, 0]", "axis: [0, 0, 0]"))
    assert any(
        m.startswith("t.yaml:19:11: links[1].axis: joint 'lj2': the axis is zero") for m in messages
    ), messages
    messages = bad(
        FRAME_YAML.replace(
            "parent: base\n    joint: continuous", "parent: bsae\n    joint: continuous"
        )
    )
    assert any(
        "t.yaml:30:13: links[3].parent: joint 'rj1': parent link 'bsae' is not defined; did you mean 'base'?"
        in m
        for m in messages
    ), messages
    messages = bad(
        FRAME_YAML.replace("joint: prismatic", "joint: prismatc").replace(
            "mass: 1.0\n  - name: flange", "mass: -1.0\n  - name: flange"
        )
    )
    assert any(
        "t.yaml:18:12: links[1].joint: unknown joint type 'prismatc'; did you mean 'prismatic'?"
        in m
        for m in messages
    ), messages
    assert any("links[1].mass: mass is -1 kg" in m for m in messages), messages
    messages = bad(FRAME_YAML.replace("mimic: {joint: rj1", "mimic: {joint: rj0"))
    assert any(
        "links[4].mimic.joint: joint 'rj2' mimics 'rj0', which is not a joint; did you mean 'rj1'?"
        in m
        for m in messages
    ), messages
    messages = bad(FRAME_YAML.replace("name: right2", "name: left1"))
    assert any(
        "links[4]: duplicate link name 'left1' (first defined on line 4)" in m for m in messages
    ), messages


def test_tip_on_a_dh_table_is_an_error():
    text = (ROOT / "robots" / "puma560.yaml").read_text()
    with pytest.raises(InputError) as exc:
        parse_robot(text, "puma.yaml", tip="link3")
    assert "--tip and --lock apply to robots given by joint frames" in str(exc.value)


@pytest.mark.parametrize(
    "name, args", [("ur5.urdf", ()), ("kinova.urdf", ()), ("panda.urdf", ("--tip", "panda_hand"))]
)
def test_converted_yaml_generates_the_same_code(name, args, tmp_path):
    """The vendor's URDF and the YAML that ``convert`` writes from it give the same files,
    apart from the source file named in the header."""
    from conftest import run_generate

    converted = tmp_path / "robot.yaml"
    result = CliRunner().invoke(main, ["convert", str(DATA / name), "-o", str(converted), *args])
    assert result.exit_code == 0, result.output
    a = run_generate(DATA / name, tmp_path / "a", *args)
    b = run_generate(converted, tmp_path / "b")
    files = sorted(p.name for p in a.iterdir())
    assert files == sorted(p.name for p in b.iterdir()) and len(files) == 3
    for f in files:
        # the module's library id hashes its text, source name included: left out with it
        ids = re.compile(r'_LIBRARY_ID = "[0-9a-f]+"')
        text_a = ids.sub("ID", (a / f).read_text().replace(f"from {name};", "from SOURCE;"))
        text_b = ids.sub("ID", (b / f).read_text().replace("from robot.yaml;", "from SOURCE;"))
        assert "from SOURCE;" in text_a
        assert text_a == text_b, f


def test_frame_form_tip_and_lock_errors_are_located():
    text = FRAME_YAML.replace("links:\n", "tip: left3\nlock: {rj9: 0.1, lj1: 5.0}\nlinks:\n")
    messages = bad(text)
    assert any(m.startswith("t.yaml:3:6: tip: no link named 'left3'") for m in messages), messages
    assert any(
        m.startswith("t.yaml:4:8: lock.rj9: no joint named 'rj9'; did you mean") for m in messages
    ), messages
    # lj1's limits are [-2.9, 2.9]: 5.0 is outside, a warning (here among errors)
    assert any(
        "t.yaml:4:18: warning: lock.lj1: lock value 5.0 of joint 'lj1' is outside its limits" in m
        for m in messages
    ), messages


def test_identify_on_a_urdf_writes_the_joint_frame_form(tmp_path):
    """A log of the Z1's own generated torques: the identified file is in the joint-frame
    form, loads, keeps every joint frame of the URDF model and predicts the log's torques.
    (The dynamics themselves are checked elsewhere; this is about the file.)"""
    import importlib.util

    from conftest import run_generate

    urdf = DATA / "z1.urdf"
    out = run_generate(urdf, tmp_path / "gen", "-t", "numpy")
    spec = importlib.util.spec_from_file_location("z1_gen", out / "z1_description_dynamics.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    rng = np.random.default_rng(3)
    n, count = gen.DOF, 600
    q, qd, qdd = (rng.uniform(-lim, lim, (count, n)) for lim in (np.pi, 2.0, 3.0))
    tau = np.array([gen.inverse_dynamics(*s) for s in zip(q, qd, qdd, strict=True)])
    names = [f"{p}{j + 1}" for p in ("q", "qd", "qdd", "tau") for j in range(n)]
    table = np.column_stack([q, qd, qdd, tau])
    log = tmp_path / "log.csv"
    log.write_text(
        ",".join(names)
        + "\n"
        + "\n".join(",".join(repr(float(x)) for x in row) for row in table)
        + "\n"
    )
    identified = tmp_path / "z1_identified.yaml"
    result = CliRunner().invoke(
        main, ["identify", str(urdf), str(log), "-o", str(identified), "-q"]
    )
    assert result.exit_code == 0, result.output
    text = identified.read_text()
    assert text.startswith("# identified by dyngen from log.csv") and "convention: frames" in text
    nominal = parse_urdf(urdf.read_bytes(), "z1.urdf").robot
    again = parse_robot(text, "z1_identified.yaml").robot
    assert [link.frame for link in again.links] == [link.frame for link in nominal.links]
    assert again.joint_names == nominal.joint_names
    out2 = run_generate(identified, tmp_path / "gen2", "-t", "numpy")
    spec = importlib.util.spec_from_file_location("z1_id", out2 / "z1_description_dynamics.py")
    fitted = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(fitted)
    predicted = np.array([fitted.inverse_dynamics(*s) for s in zip(q, qd, qdd, strict=True)])
    np.testing.assert_allclose(predicted, tau, atol=1e-6 * np.max(np.abs(tau)))


def test_runtime_parameters_with_merged_mass_are_refused_clearly():
    text = FRAME_YAML.replace(
        "name: two_arms\n", "name: two_arms\nparameters: {m2: 1.0}\n"
    ).replace(
        "    origin: {xyz: [0.1, 0, 0]}\n    mass: 1.0",
        "    origin: {xyz: [0.1, 0, 0]}\n    mass: m2",
    )
    messages = bad(text)
    assert any(
        "links[1]: link 'left2' has runtime parameters in its inertial data, and mass is merged into it"
        in m
        and "'flange'" in m
        for m in messages
    ), messages
    # without the flange's mass the parameter is fine
    robot = parse_robot(text.replace("    mass: 0.5\n    com: [0, 0, 0.02]\n", ""), "t.yaml").robot
    assert robot.links[1].mass.name == "m2"


def test_check_on_a_urdf_with_tip(tmp_path):
    """``dyngen check`` hands the reference the model as robot_file writes it (URDF, --tip)."""
    result = CliRunner().invoke(
        main, ["check", str(DATA / "panda.urdf"), "--tip", "panda_link4", "--states", "3"]
    )
    assert result.exit_code == 0, result.output
    assert "PASS: 3 random states" in result.output
