"""The model validation (dyngen.validation) is one check for every front end.

Bad files in tests/bad/ and tests/bad_urdf/ pin the messages and locations; here: the same
robot read from a URDF and from robot YAML gets the same warnings, and a degree of freedom
is reported as having no dynamics exactly when the links it moves (its subtree, its mimic
joints' subtrees) carry nothing, which is checked against B(q) evaluated numerically.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dyngen.load import parse_robot
from dyngen.robot_file import write_robot_yaml
from dyngen.urdf import parse_urdf

BAD_URDF = Path(__file__).resolve().parent / "bad_urdf"
DATA = Path(__file__).resolve().parent / "data" / "urdf"


def _messages(diagnostics) -> list[str]:
    """The warnings' texts without the front end's subject ("joint 'j2': ", "link 'l2': ")."""
    out = []
    for d in diagnostics:
        text = d.message
        for subject in ("joint '", "link '"):
            if text.startswith(subject):
                text = text.split("': ", 1)[1]
        out.append(text)
    return sorted(out)


@pytest.mark.parametrize(
    "name", ["warn_rpy_degrees", "warn_length_millimetres", "warn_com_far_beyond_robot"]
)
def test_urdf_and_its_robot_yaml_get_the_same_unit_warnings(name):
    """The URDF's model written as robot YAML (joint-frame form) reads back with the same
    warnings: the checks see the model, not the file format."""
    from_urdf = parse_urdf((BAD_URDF / f"{name}.urdf").read_bytes(), f"{name}.urdf")
    assert from_urdf.warnings, "the bad URDF must warn"
    text = write_robot_yaml(from_urdf.robot)
    from_yaml = parse_robot(text, f"{name}.yaml")
    assert _messages(from_yaml.warnings) == _messages(from_urdf.warnings), text
    assert all(d.key.startswith(("joint/", "link/")) for d in from_urdf.warnings)
    assert all(d.key.startswith("links[") for d in from_yaml.warnings)


def test_real_urdfs_load_without_validation_warnings():
    """UR5 (wrist tensors of a 0.6 m radius of gyration: odd but a body's), the Panda, a
    19-joint tree, …: nothing implausible enough to warn about, and nothing refused."""
    for path in sorted(DATA.glob("*.urdf")):
        loaded = parse_urdf(path.read_bytes(), path.name)
        assert loaded.warnings == [], (path.name, [str(w) for w in loaded.warnings])


TREE = """name: tree
links:
  - {{name: l1, joint: revolute, origin: {{xyz: [0, 0, 0.3]}}, mass: 2, com: [0, 0, 0.1],
     inertia: {{ixx: 0.1, iyy: 0.1, izz: 0.1}}}}
  - {{name: a1, parent: l1, joint: revolute, axis: [0, 1, 0], origin: {{xyz: [0.2, 0, 0]}},
     mass: 1, com: [0.1, 0, 0], inertia: {{ixx: 0.01, iyy: 0.01, izz: 0.01}}}}
  - {{name: b1, parent: l1, joint: revolute, axis: [0, 1, 0], origin: {{xyz: [-0.2, 0, 0]}}{b1}}}
  - {{name: b2, parent: b1, joint: prismatic, axis: [1, 0, 0], origin: {{xyz: [-0.2, 0, 0]}}{b2}}}
  - {{name: c1, parent: l1, joint: revolute, axis: [1, 0, 0], origin: {{xyz: [0, 0.2, 0]}},
     {mimic}mass: 0.5, com: [0, 0.1, 0], inertia: {{ixx: 0.01, iyy: 0.01, izz: 0.01}}}}
"""
BODY = ", mass: 0.5, com: [0.05, 0.02, 0], inertia: {ixx: 0.01, iyy: 0.02, izz: 0.03}"


def _zero_columns(text: str, names: tuple[str, ...]) -> set[str]:
    """Joints whose column of B(q) vanishes at random configurations, by the independent
    reference (its own reading of the file; coordinates depth-first, like dyngen's)."""
    from dyngen.reference import ReferenceRobot

    reference = ReferenceRobot.from_yaml(text)
    rng = np.random.default_rng(7)
    zero: set[int] | None = None
    for _ in range(3):
        b = np.asarray(reference.mass_matrix(rng.uniform(-2, 2, reference.dof)), float)
        here = {k for k in range(reference.dof) if np.max(np.abs(b[:, k])) < 1e-12}
        zero = here if zero is None else zero & here
    return {names[k] for k in sorted(zero or ())}


@pytest.mark.parametrize(
    ("b1", "b2", "mimic", "expect"),
    [
        (BODY, BODY, "", set()),
        ("", BODY, "", set()),  # b1 is empty, but moves b2
        (BODY, "", "", {"joint4"}),
        ("", "", "", {"joint3", "joint4"}),  # one warning, at b1, the branch's innermost
        # joint3 also drives c1, which has mass; joint4 still moves nothing
        ("", "", "mimic: {joint: joint3}, ", {"joint4"}),
    ],
)
def test_massless_branches_of_a_tree(b1, b2, mimic, expect):
    text = TREE.format(b1=b1, b2=b2, mimic=mimic)
    loaded = parse_robot(text, "tree.yaml")
    warned = [w for w in loaded.warnings if "has no dynamics" in w.message]
    assert _zero_columns(text, loaded.robot.joint_names) == expect
    assert len(warned) == (1 if expect else 0), [str(w) for w in loaded.warnings]
    if expect:
        innermost = min(expect, key=loaded.robot.joint_names.index)
        assert f"joint '{innermost}' has no dynamics" in warned[0].message
        entry = {"joint3": "links[2]", "joint4": "links[3]"}[innermost]
        assert warned[0].key == entry
