"""URDF input and tree assembly (issue 13, sections 2–5).

The structural checks read the same files independently with ``xml.etree`` and numpy
(rotations from rpy, parallel axis theorem written out here), never through dyngen's
parser or assembler. Bad files live in tests/bad_urdf/, one problem each; line 2 of each
holds ``<!-- expect: L:C KEY FRAGMENT | ... -->``, ``<!-- warn: ... -->`` or ``<!-- valid ... -->``
(``-`` as KEY: a diagnostic without a key).
"""

from __future__ import annotations

import dataclasses
import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dyngen.assemble import Options
from dyngen.cli import main
from dyngen.errors import InputError
from dyngen.frontend import load_robot_file
from dyngen.urdf import parse_urdf

HERE = Path(__file__).resolve().parent
DATA = HERE / "data" / "urdf"
BAD = HERE / "bad_urdf"
BAD_FILES = sorted(BAD.glob("*.urdf"))


# -- an independent reading of a URDF ---------------------------------------------------------
def rpy_to_matrix(rpy) -> np.ndarray:
    r, p, y = rpy
    rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    return rz @ ry @ rx


def origin_of(el) -> np.ndarray:
    """4x4 transform of an element's <origin> (identity when absent)."""
    t = np.eye(4)
    o = el.find("origin")
    if o is not None:
        t[:3, :3] = rpy_to_matrix([float(x) for x in o.get("rpy", "0 0 0").split()])
        t[:3, 3] = [float(x) for x in o.get("xyz", "0 0 0").split()]
    return t


class Urdf:
    """Links (mass, com, inertia in the link frame) and joints of a file, read by ElementTree."""

    def __init__(self, path: Path):
        root = ET.parse(path).getroot()
        self.links = {}
        for link in root.findall("link"):
            inertial = link.find("inertial")
            if inertial is None:
                self.links[link.get("name")] = (0.0, np.zeros(3), np.zeros((3, 3)))
                continue
            t = origin_of(inertial)
            i = inertial.find("inertia")
            v = {k: float(i.get(k)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
            m = np.array(
                [
                    [v["ixx"], v["ixy"], v["ixz"]],
                    [v["ixy"], v["iyy"], v["iyz"]],
                    [v["ixz"], v["iyz"], v["izz"]],
                ]
            )
            r = t[:3, :3]
            mass = float(inertial.find("mass").get("value"))
            self.links[link.get("name")] = (mass, t[:3, 3], r @ m @ r.T)
        self.joints = []
        for j in root.findall("joint"):
            axis = j.find("axis")
            mimic = j.find("mimic")
            self.joints.append(
                dict(
                    name=j.get("name"),
                    type=j.get("type"),
                    parent=j.find("parent").get("link"),
                    child=j.find("child").get("link"),
                    origin=origin_of(j),
                    axis=np.array(
                        [
                            float(x)
                            for x in (axis.get("xyz") if axis is not None else "1 0 0").split()
                        ]
                    ),
                    mimic=None if mimic is None else mimic.get("joint"),
                )
            )
        children = {j["child"] for j in self.joints}
        (self.root,) = [n for n in self.links if n not in children]

    def depth_first_joints(self) -> list[dict]:
        out = []

        def visit(link):
            for j in self.joints:
                if j["parent"] == link:
                    out.append(j)
                    visit(j["child"])

        visit(self.root)
        return out

    def subtree_links(self, link: str) -> list[str]:
        out = [link]
        for j in self.joints:
            if j["parent"] == link:
                out += self.subtree_links(j["child"])
        return out

    def transform(self, ancestor: str, link: str) -> np.ndarray:
        """ancestor frame → link frame with every joint on the way at q = 0."""
        t = np.eye(4)
        while link != ancestor:
            (j,) = [j for j in self.joints if j["child"] == link]
            t = j["origin"] @ t
            link = j["parent"]
        return t

    def merged(self, host: str, links: list[str]):
        """Mass, com and inertia about it of ``links`` rigidly attached to ``host`` (q = 0)."""
        total, first = 0.0, np.zeros(3)
        parts = []
        for name in links:
            mass, com, inertia = self.links[name]
            t = self.transform(host, name)
            c = t[:3, :3] @ com + t[:3, 3]
            parts.append((mass, c, t[:3, :3] @ inertia @ t[:3, :3].T))
            total += mass
            first += mass * c
        c = first / total
        inertia = sum(
            i + m * (np.dot(ck - c, ck - c) * np.eye(3) - np.outer(ck - c, ck - c))
            for m, ck, i in parts
        )
        return total, c, inertia


def load(name: str, **options):
    return parse_urdf((DATA / name).read_bytes(), name, Options(**options)).robot


# -- real robots ----------------------------------------------------------------------------
def test_panda_whole_tree_numbering_mimic_and_mass():
    robot = load("panda.urdf")
    urdf = Urdf(DATA / "panda.urdf")
    movable = [j for j in urdf.depth_first_joints() if j["type"] != "fixed"]
    assert [robot.joint_name(i) for i in range(len(robot.links))] == [j["name"] for j in movable]
    assert robot.dof == 8  # seven arm joints and finger 1; finger 2 mimics it
    finger2 = robot.joint_names.index("panda_finger_joint1")
    mimic = robot.links[-1].mimic
    assert robot.links[-1].joint_name == "panda_finger_joint2" and mimic is not None
    assert robot.links[mimic.master].joint_name == "panda_finger_joint1"
    assert (mimic.multiplier, mimic.offset) == (1.0, 0.0)
    assert robot.coordinates[-1][0] == finger2
    # the fingers hang from link 7 (the hand merged into it): parent index of both fingers
    link7 = [robot.link_name(i) for i in range(len(robot.links))].index("panda_link7")
    assert robot.parents[-1] == robot.parents[-2] == link7
    # total mass is every link but the fixed base's
    expected = sum(m for name, (m, _, _) in urdf.links.items() if name != urdf.root)
    assert robot.total_mass == pytest.approx(expected, rel=1e-14)
    assert robot.base_name == "panda_link0"
    assert any("fixed base" in n for n in robot.notes)


def test_panda_tip_hand_merges_hand_and_holds_fingers():
    robot = load("panda.urdf", tip="panda_hand")
    urdf = Urdf(DATA / "panda.urdf")
    assert robot.dof == 7 and not robot.has_mimic and robot.is_chain
    assert robot.joint_names == tuple(f"panda_joint{k}" for k in range(1, 8))
    # link 7 carries the hand and both (held) fingers: hand computation with numpy
    carried = [n for n in urdf.subtree_links("panda_link7")]
    mass, com, inertia = urdf.merged("panda_link7", carried)
    link7 = robot.links[6]
    assert float(link7.mass) == pytest.approx(mass, rel=1e-14)
    np.testing.assert_allclose(np.array(link7.com, float), com, rtol=0, atol=1e-14)
    np.testing.assert_allclose(np.array(link7.inertia, float), inertia, rtol=0, atol=1e-14)
    assert any("held joints" in n and "panda_finger_joint1 = 0" in n for n in robot.notes)
    # the hand frame survives as a named frame on link 7
    hand = {f.name: f for f in robot.frames}["panda_hand"]
    expected = urdf.transform("panda_link7", "panda_hand")
    assert hand.link == 6
    np.testing.assert_allclose(np.array(hand.rotation), expected[:3, :3], atol=1e-15)
    np.testing.assert_allclose(np.array(hand.translation), expected[:3, 3], atol=1e-15)


def test_panda_joint_frames_compose_fixed_origins():
    """Each link's frame, composed from the model's joint frames at q = 0, is the file's."""
    robot = load("panda.urdf")
    urdf = Urdf(DATA / "panda.urdf")
    frames = []
    for i, link in enumerate(robot.links):
        t = np.eye(4)
        t[:3, :3] = np.array(link.frame.rotation)
        t[:3, 3] = link.frame.translation
        parent = robot.parents[i]
        frames.append(t if parent < 0 else frames[parent] @ t)
        expected = urdf.transform(urdf.root, robot.link_name(i))
        np.testing.assert_allclose(frames[-1], expected, atol=1e-15, err_msg=robot.link_name(i))
        axis = next(j["axis"] for j in urdf.joints if j["name"] == link.joint_name)
        np.testing.assert_allclose(link.frame.axis, axis / np.linalg.norm(axis), atol=0)


def test_quarter_turns_are_exact():
    robot = load("panda.urdf")
    # panda_joint2 has rpy="-1.57079632679 0 0": within 1e-12 of -pi/2, so exactly a quarter turn
    r = robot.links[1].frame.rotation
    assert r == ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, -1.0, 0.0))


def test_joints_listed_tip_first_give_the_same_model():
    forward = load("ur5.urdf")
    reordered = load("ur5_tip_first.urdf")

    def unlocated(robot):
        return [dataclasses.replace(link, location=(0, 0)) for link in robot.links]

    assert unlocated(forward) == unlocated(reordered)
    assert set(forward.frames) == set(reordered.frames)  # siblings come in file order
    assert forward.joint_names == (
        "shoulder_pan_joint",
        "shoulder_lift_joint",
        "elbow_joint",
        "wrist_1_joint",
        "wrist_2_joint",
        "wrist_3_joint",
    )


def test_continuous_joints_have_no_position_limits():
    robot = load("kinova.urdf")
    urdf_types = {j["name"]: j["type"] for j in Urdf(DATA / "kinova.urdf").joints}
    continuous = [
        i for i, link in enumerate(robot.links) if urdf_types[link.joint_name] == "continuous"
    ]
    assert continuous  # the file does have continuous joints
    for i in continuous:
        limits = robot.links[i].limits
        assert limits is None or (limits.lower is None and limits.upper is None)
    revolute = [i for i in range(robot.dof) if i not in continuous]
    assert any(robot.links[i].limits.upper is not None for i in revolute)


def test_baxter_tree():
    robot = load("baxter.urdf")
    urdf = Urdf(DATA / "baxter.urdf")
    movable = [j["name"] for j in urdf.depth_first_joints() if j["type"] != "fixed"]
    assert len(movable) == 19
    assert [link.joint_name for link in robot.links] == movable
    assert robot.dof == 17  # two finger joints mimic their partners
    assert not robot.is_chain
    # everything hanging from the base through fixed joints plays no part: moving mass only
    fixed_to_base = []
    todo = [urdf.root]
    while todo:
        link = todo.pop()
        fixed_to_base.append(link)
        todo += [j["child"] for j in urdf.joints if j["parent"] == link and j["type"] == "fixed"]
    expected = sum(m for name, (m, _, _) in urdf.links.items() if name not in fixed_to_base)
    assert robot.total_mass == pytest.approx(expected, rel=1e-13)


def test_baxter_tip_left_arm():
    robot = load("baxter.urdf", tip="left_gripper")
    assert robot.joint_names == tuple(
        f"left_{j}" for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")
    )
    assert robot.is_chain


# -- held joints, locks, mimic chains, axes: small files -------------------------------------
LINK = """  <link name="{n}"><inertial><origin xyz="{c}" rpy="0 0 0"/><mass value="{m}"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial></link>
"""


def chain(joints: list[tuple[str, str]], masses=(1.0, 2.0, 3.0)) -> str:
    """base → l1 → l2 → l3; ``joints``: (type, inner XML such as origin, axis, mimic, limit)."""
    links = "".join(
        LINK.format(n=f"l{k + 1}", c=f"0.1 0 {0.05 * (k + 1)}", m=m) for k, m in enumerate(masses)
    )
    parents = ["base", "l1", "l2"]
    body = "".join(
        f'  <joint name="j{k + 1}" type="{kind}"><parent link="{parents[k]}"/>'
        f'<child link="l{k + 1}"/>{inner}</joint>\n'
        for k, (kind, inner) in enumerate(joints)
    )
    return f'<robot name="arm">\n  <link name="base"/>\n{links}{body}</robot>\n'


def parse(text: str, **options):
    return parse_urdf(text, "t.urdf", Options(**options))


def test_held_joint_merged_at_its_lock_value():
    text = chain(
        [
            ("revolute", '<axis xyz="0 0 1"/><origin xyz="0 0 0.3"/>'),
            ("revolute", '<axis xyz="0 1 0"/><origin xyz="0.4 0 0"/>'),
            ("revolute", '<axis xyz="1 0 0"/><origin xyz="0.2 0 0"/>'),
        ]
    )
    q2 = 0.7
    result = parse(text, tip="l1", lock={"j2": q2})
    robot = result.robot
    assert robot.dof == 1
    # independent: l2 and l3 hang from l1 through j2 (rotated by q2 about y) and j3 (at 0)
    c2, s2 = math.cos(q2), math.sin(q2)
    ry = np.array([[c2, 0, s2], [0, 1, 0], [-s2, 0, c2]])
    t12 = np.eye(4)
    t12[:3, :3] = ry
    t12[:3, 3] = [0.4, 0, 0]
    t13 = t12.copy()
    t13[:3, 3] = t12[:3, :3] @ [0.2, 0, 0] + t12[:3, 3]
    inertia = np.diag([0.1, 0.2, 0.3])
    parts = [
        (1.0, np.array([0.1, 0, 0.05]), inertia),
        (2.0, ry @ [0.1, 0, 0.1] + [0.4, 0, 0], ry @ inertia @ ry.T),
        (3.0, ry @ [0.1, 0, 0.15] + t13[:3, 3], ry @ inertia @ ry.T),
    ]
    mass = sum(p[0] for p in parts)
    com = sum(p[0] * p[1] for p in parts) / mass
    expected = sum(
        i + m * (np.dot(c - com, c - com) * np.eye(3) - np.outer(c - com, c - com))
        for m, c, i in parts
    )
    link = robot.links[0]
    assert float(link.mass) == mass
    np.testing.assert_allclose(np.array(link.com, float), com, atol=1e-15)
    np.testing.assert_allclose(np.array(link.inertia, float), expected, atol=1e-14)


def test_lock_outside_limits_warns_and_unknown_lock_suggests():
    limit = '<limit lower="-1" upper="1" velocity="2" effort="1"/>'
    text = chain([("revolute", limit), ("revolute", ""), ("revolute", "")])
    result = parse(text, lock={"j2": 1.5})
    assert not [w for w in result.warnings if "outside its limits" in w.message]  # j2 has no limits
    result = parse(text, lock={"j1": 1.5})
    assert [w for w in result.warnings if "outside its limits" in w.message]
    assert result.robot.dof == 2
    with pytest.raises(InputError) as exc:
        parse(text, lock={"jj2": 0.1}, tip="l33")
    messages = [str(d) for d in exc.value.diagnostics]
    assert any("no joint named 'jj2'; did you mean 'j2'?" in m for m in messages)
    assert any("no link named 'l33'; did you mean 'l3'?" in m for m in messages)


def test_mimic_of_mimic_composes_and_mimic_of_held_is_held():
    text = chain(
        [
            ("revolute", ""),
            ("revolute", '<mimic joint="j1" multiplier="2" offset="0.1"/>'),
            ("revolute", '<mimic joint="j2" multiplier="-3" offset="0.5"/>'),
        ]
    )
    robot = parse(text).robot
    assert robot.dof == 1
    # q3 = -3 (2 q1 + 0.1) + 0.5 = -6 q1 + 0.2
    m = robot.links[2].mimic
    assert m.master == 0 and m.multiplier == -6.0 and m.offset == pytest.approx(0.2, abs=1e-15)
    with pytest.raises(InputError) as exc:  # j1 held → j2 and j3 held too: nothing moves
        parse(text, lock={"j1": 0.25})
    assert "no movable joint" in str(exc.value)
    text = text.replace('<mimic joint="j1" multiplier="2" offset="0.1"/>', "")
    robot = parse(text, lock={"j2": 0.25}).robot  # j3 follows the held j2: held at -3*0.25+0.5
    assert robot.dof == 1
    assert any("j3 = -0.25" in n for n in robot.notes)


def test_mimic_on_fixed_joint_is_ignored():
    text = chain([("revolute", ""), ("fixed", '<mimic joint="j1"/>'), ("revolute", "")])
    robot = parse(text).robot
    assert robot.dof == 2 and not robot.has_mimic


def test_axes_normalised_exactly_where_possible():
    text = chain(
        [
            ("revolute", '<axis xyz="0 0 -2"/>'),
            ("prismatic", '<axis xyz="1 1 0"/>'),
            ("revolute", '<axis xyz="-1 0 0"/>'),
        ]
    )
    robot = parse(text).robot
    assert robot.links[0].frame.axis == (0.0, 0.0, -1.0)
    assert robot.links[1].frame.axis == pytest.approx(
        (math.sqrt(0.5), math.sqrt(0.5), 0.0), abs=2e-16
    )
    assert robot.links[2].frame.axis == (-1.0, 0.0, 0.0)
    assert robot.joints[1].value == "prismatic"


def test_default_axis_is_x():
    robot = parse(chain([("revolute", "")] * 3)).robot
    assert all(link.frame.axis == (1.0, 0.0, 0.0) for link in robot.links)


def test_inertial_origin_rotates_inertia_into_link_frame():
    text = chain([("revolute", "")] * 3).replace(
        '<origin xyz="0.1 0 0.05" rpy="0 0 0"/>', '<origin xyz="0.1 0 0.05" rpy="0.3 -0.2 1.1"/>'
    )
    robot = parse(text).robot
    r = rpy_to_matrix([0.3, -0.2, 1.1])
    expected = r @ np.diag([0.1, 0.2, 0.3]) @ r.T
    np.testing.assert_allclose(np.array(robot.links[0].inertia, float), expected, atol=1e-15)
    assert robot.links[0].com == (0.1, 0.0, 0.05)


def test_bad_name_accepted_with_prefix(tmp_path):
    path = BAD / "bad_name.urdf"
    with pytest.raises(InputError):
        load_robot_file(path)
    assert load_robot_file(path, fallback_name="arm2").robot.name == "arm2"
    result = CliRunner().invoke(main, ["validate", str(path), "--prefix", "arm2"])
    assert result.exit_code == 0, result.output
    assert "arm2: 1 DOF (R), joint frames" in result.output


def test_dispatch_by_content(tmp_path):
    path = tmp_path / "robot.xml"
    path.write_bytes((DATA / "ur5.urdf").read_bytes())
    assert load_robot_file(path).robot.dof == 6


def test_cli_validate_and_info_on_a_urdf():
    runner = CliRunner()
    result = runner.invoke(main, ["validate", str(DATA / "ur5.urdf")])
    assert result.exit_code == 0, result.output
    assert re.search(r"ur5: 6 DOF \(RRRRRR\), joint frames, total mass 16.99\d* kg", result.output)
    result = runner.invoke(main, ["info", str(DATA / "z1.urdf"), "--tip", "link04"])
    assert result.exit_code == 0, result.output
    assert "degrees of freedom: q1 joint1, q2 joint2, q3 joint3, q4 joint4" in result.output
    assert "fixed base" in result.output


def test_cli_tip_and_lock_errors():
    result = CliRunner().invoke(
        main,
        ["validate", str(DATA / "panda.urdf"), "--tip", "panda_hnd", "--lock", "panda_joint9=1"],
    )
    assert result.exit_code == 1
    assert "--tip: no link named 'panda_hnd'; did you mean 'panda_hand'?" in result.output
    assert "--lock: no joint named 'panda_joint9'; did you mean" in result.output
    result = CliRunner().invoke(main, ["validate", str(DATA / "ur5.urdf"), "--lock", "elbow_joint"])
    assert result.exit_code == 1 and "expected JOINT=VALUE" in result.output


# -- bad files --------------------------------------------------------------------------------
def expectations(path: Path):
    head = path.read_text().split("\n")[1]
    m = re.match(r"<!-- (expect|warn|valid):? ?(.*?) -->", head)
    assert m, f"{path.name}: line 2 must say what dyngen reports"
    kind, body = m.groups()
    if kind == "valid":
        return kind, []
    items = []
    for part in body.split(" | "):
        loc, key, fragment = part.split(" ", 2)
        line, col = (int(x) for x in loc.split(":"))
        items.append((line, col, key, fragment))
    return kind, items


@pytest.mark.parametrize("path", BAD_FILES, ids=[p.stem for p in BAD_FILES])
def test_bad_urdf(path, tmp_path):
    kind, items = expectations(path)
    out = tmp_path / "out"
    runner = CliRunner()
    command = (
        ["validate", str(path)] if kind != "expect" else ["generate", str(path), "-o", str(out)]
    )
    result = runner.invoke(main, command)
    lines = result.output.strip().split("\n")
    if kind == "expect":
        assert result.exit_code == 1, result.output
        assert not out.exists() or not any(out.iterdir())
        reported = [ln for ln in lines if ln.startswith(str(path) + ":")]
        assert len(reported) == len(items), result.output
    else:
        assert result.exit_code == 0, result.output
        reported = [ln for ln in lines if "warning:" in ln]
        assert len(reported) == len(items), result.output
    assert "Traceback" not in result.output
    for line, col, key, fragment in items:
        prefix = f"{path}:{line}:{col}: " + ("warning: " if kind == "warn" else "")
        prefix += "" if key == "-" else f"{key}: "
        assert any(r.startswith(prefix) and fragment in r for r in reported), (
            f"missing {prefix}...{fragment}\ngot:\n{result.output}"
        )


def test_locked_middle_joint_reparents_its_child_with_composed_origin():
    """No tip: locking j2 of base-j1-l1-j2-l2-j3-l3 folds l2 into l1; j3 stays a DOF and
    its origin in l1 is T(j2 origin) · Rz(q2) · T(j3 origin) (numpy, independently)."""
    text = chain(
        [
            ("revolute", '<axis xyz="0 0 1"/><origin xyz="0 0 0.3"/>'),
            ("revolute", '<axis xyz="0 0 1"/><origin xyz="0.4 0 0" rpy="0.2 0 0"/>'),
            ("prismatic", '<axis xyz="1 0 0"/><origin xyz="0.2 0.1 0" rpy="0 0.5 0"/>'),
        ]
    )
    robot = parse(text, lock={"j2": -0.6}).robot
    assert robot.joint_names == ("j1", "j3") and robot.parents == (-1, 0)

    def transform(xyz, rpy, q=0.0):
        t = np.eye(4)
        t[:3, :3] = rpy_to_matrix(rpy)
        t[:3, 3] = xyz
        m = np.eye(4)
        m[:3, :3] = rpy_to_matrix([0, 0, q])
        return t @ m

    expected = transform([0.4, 0, 0], [0.2, 0, 0], -0.6) @ transform([0.2, 0.1, 0], [0, 0.5, 0])
    frame = robot.links[1].frame
    np.testing.assert_allclose(np.array(frame.rotation), expected[:3, :3], atol=1e-15)
    np.testing.assert_allclose(np.array(frame.translation), expected[:3, 3], atol=1e-15)
    np.testing.assert_allclose(rpy_to_matrix(frame.rpy), expected[:3, :3], atol=1e-15)
    assert robot.links[1].joint.value == "prismatic"
    assert float(robot.links[0].mass) == 3.0  # l1 and l2


def test_mimic_on_the_path_whose_master_is_held():
    """base → l1 (j1) and base → l2 (j2 mimics j1) → l3 (j3): tip l3 holds j1, so j2 is held
    at its offset map 2·0.1 + 0.3 and only j3 is a degree of freedom."""
    links = "".join(LINK.format(n=f"l{k}", c="0 0 0", m=1.0) for k in (1, 2, 3))
    text = (
        '<robot name="arm"><link name="base"/>'
        + links
        + '<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/></joint>'
        + '<joint name="j2" type="revolute"><parent link="base"/><child link="l2"/>'
        + '<mimic joint="j1" multiplier="2" offset="0.3"/></joint>'
        + '<joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/></joint></robot>'
    )
    robot = parse(text, tip="l3", lock={"j1": 0.1}).robot
    assert robot.joint_names == ("j3",) and not robot.has_mimic
    assert any("j2 = 0.5" in n for n in robot.notes)
    # l3's joint frame now carries j2's rotation by 0.5 about x (URDF's default axis)
    r = np.array(robot.links[0].frame.rotation)
    np.testing.assert_allclose(
        r,
        [[1, 0, 0], [0, math.cos(0.5), -math.sin(0.5)], [0, math.sin(0.5), math.cos(0.5)]],
        atol=1e-15,
    )


def test_huge_limits_mean_none():
    text = chain(
        [
            ("revolute", '<limit lower="-1e16" upper="1e16" velocity="3" effort="1"/>'),
            ("revolute", ""),
            ("revolute", ""),
        ]
    )
    limits = parse(text).robot.links[0].limits
    assert (limits.lower, limits.upper, limits.velocity) == (None, None, 3.0)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_mutated_urdf_never_crashes(data):
    """Deleting lines or changing one attribute value of a real URDF gives a model or located
    diagnostics, never another exception."""
    lines = (DATA / "panda.urdf").read_text().split("\n")
    kind = data.draw(st.sampled_from(["delete", "value"]))
    if kind == "delete":
        start = data.draw(st.integers(0, len(lines) - 1))
        del lines[start : start + data.draw(st.integers(1, 3))]
    else:
        candidates = [i for i, ln in enumerate(lines) if '="' in ln]
        i = data.draw(st.sampled_from(candidates))
        value = data.draw(
            st.sampled_from(["", "nan", "1 2", "-1", "0 0 0", "x", "1e400", "fixed", "panda_link3"])
        )
        lines[i] = re.sub(r'="[^"]*"', f'="{value}"', lines[i], count=1)
    try:
        parse_urdf("\n".join(lines).encode(), "m.urdf")
    except InputError as exc:
        assert exc.diagnostics and all(d.line >= 1 and d.column >= 1 for d in exc.diagnostics)


def test_show_geometry_of_a_tree_with_mimic_joints():
    """show draws every branch from its parent's origin (NaN rows lift the pen), and the
    mimic fingers' axes use q = multiplier·q_master + offset."""
    from dyngen.show import chain_geometry, draw  # draw imports matplotlib only when called

    robot = load("baxter.urdf")
    q = np.linspace(-0.5, 0.5, robot.dof)
    g = chain_geometry(robot, q)
    assert g.coordinates == 17 and len(g.frames) == 19
    assert np.isnan(g.chain).any()
    origins = g.chain[list(g.frame_vertex)]
    np.testing.assert_allclose(origins[1:], g.frames[:, :3, 3], atol=1e-15)
    for i, (k, m, o) in enumerate(robot.coordinates):
        assert g.q[i] == pytest.approx(m * q[k] + o, abs=1e-15)
    draw(g)  # the picture itself can be drawn
