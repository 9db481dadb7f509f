"""dyngen excite: Fourier excitation trajectories within the joint limits.

The limits are given to the model in the test (``Link.limits``) or on the command line:
the robot-file key ``limits:`` is read by the loader only from the URDF/limits work on.
The CSV written is checked on its own numbers: within the limits, q̇ and q̈ the time
derivatives of q (central differences), periodic; and the optimised trajectory's
column-scaled observation matrix better conditioned than random feasible ones.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from click.testing import CliRunner
from conftest import ROOT

from dyngen import excite
from dyngen.cli import main
from dyngen.load import load_robot
from dyngen.model import JointType, Limits
from dyngen.pipeline import identification_problem

REVOLUTE = Limits(-2.0, 2.5, 1.5, 6.0)
PRISMATIC = Limits(-0.2, 0.3, 0.4, 1.5)


def _with_limits(name: str):
    robot = load_robot(ROOT / "robots" / f"{name}.yaml").robot
    links = tuple(
        dataclasses.replace(
            link, limits=REVOLUTE if link.joint is JointType.REVOLUTE else PRISMATIC
        )
        for link in robot.links
    )
    return dataclasses.replace(robot, links=links)


def _read(text: str) -> tuple[list[str], np.ndarray]:
    lines = text.strip().split("\n")
    return lines[0].split(","), np.array([[float(x) for x in r.split(",")] for r in lines[1:]])


@pytest.mark.parametrize("name", ["planar2r", "cylindrical3"])
def test_optimised_trajectory_within_limits_periodic_and_better_conditioned(name):
    robot = _with_limits(name)
    limits = excite.joint_limits(robot)
    model = identification_problem(robot)
    result = excite.optimise(model, limits, harmonics=4, base_frequency=0.2, seed=1)
    assert result.condition < result.random_condition
    assert result.log_det > result.random_log_det
    assert result.overshoot == 0.0
    rate = 400.0
    header, table = _read(excite.trajectory_csv(result, rate, periods=2))
    n = robot.dof
    assert header == ["t"] + [f"{p}{j + 1}" for p in ("q", "qd", "qdd") for j in range(n)]
    t, q, qd, qdd = (
        table[:, 0],
        table[:, 1 : 1 + n],
        table[:, 1 + n : 1 + 2 * n],
        table[:, 1 + 2 * n :],
    )
    assert table.shape[0] == 2 * 5 * 400  # two periods of 5 s
    for j, i in enumerate(robot.coordinate_links):
        lim = robot.links[i].limits
        assert lim.lower <= q[:, j].min() and q[:, j].max() <= lim.upper
        assert np.max(np.abs(qd[:, j])) <= lim.velocity
        assert np.max(np.abs(qdd[:, j])) <= lim.acceleration
    # q̇ and q̈ are the derivatives of q (central differences, O(h²) error)
    h = 1 / rate
    assert np.allclose((q[2:] - q[:-2]) / (2 * h), qd[1:-1], atol=1e-3 * np.max(np.abs(qd)))
    assert np.allclose((qd[2:] - qd[:-2]) / (2 * h), qdd[1:-1], atol=1e-3 * np.max(np.abs(qdd)))
    # periodic: the second period repeats the first
    period = table.shape[0] // 2
    assert np.allclose(table[period:, 1:], table[:period, 1:], atol=1e-9)
    assert np.allclose(np.diff(t), h)


def test_missing_limits_are_an_error_naming_the_joints(tmp_path):
    out = tmp_path / "traj.csv"
    result = CliRunner().invoke(
        main, ["excite", str(ROOT / "robots" / "planar2r.yaml"), "-o", str(out), "--qd-max", "1"]
    )
    assert result.exit_code == 1
    assert "no position (q: [lower, upper]) limit for joint1, joint2" in result.stderr
    assert "no acceleration (qdd) limit for joint1, joint2" in result.stderr
    assert "speed" not in result.stderr.split("limits:")[1].split(":")[0]
    assert not out.exists()


def test_command_line_limits_write_the_trajectory(tmp_path):
    out = tmp_path / "traj.csv"
    args = ["excite", str(ROOT / "robots" / "planar2r.yaml"), "-o", str(out)]
    args += ["--q-range", "-1", "1", "--qd-max", "2", "--qdd-max", "4", "--harmonics", "3"]
    args += ["--base-frequency", "0.5", "--rate", "50", "--plot", str(tmp_path / "traj.png")]
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 0, result.output
    assert "condition number" in result.stdout and "random feasible trajectories" in result.stdout
    header, table = _read(out.read_text())
    assert header[:3] == ["t", "q1", "q2"] and table.shape == (100, 7)
    assert np.all(np.abs(table[:, 1:3]) <= 1.0)
    assert np.all(np.abs(table[:, 3:5]) <= 2.0) and np.all(np.abs(table[:, 5:7]) <= 4.0)
    assert (tmp_path / "traj.png").read_bytes().startswith(b"\x89PNG\r\n\x1a\n")


def test_limits_from_the_robot_file(tmp_path):
    """The YAML key limits: {q: [lo, hi], qd: v, qdd: a} is all excite needs."""
    text = (ROOT / "robots" / "planar2r.yaml").read_text()
    text = text.replace(
        "  - joint: revolute",
        "  - joint: revolute\n    limits: {q: [-1.0, 1.5], qd: 1.0, qdd: 3.0}",
    )
    robot_file = tmp_path / "arm.yaml"
    robot_file.write_text(text)
    out = tmp_path / "traj.csv"
    args = [
        "excite",
        str(robot_file),
        "-o",
        str(out),
        "--harmonics",
        "3",
        "--base-frequency",
        "0.5",
    ]
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 0, result.output
    _, table = _read(out.read_text())
    assert np.all(table[:, 1:3] >= -1.0) and np.all(table[:, 1:3] <= 1.5)
    assert np.all(np.abs(table[:, 3:5]) <= 1.0) and np.all(np.abs(table[:, 5:7]) <= 3.0)


def test_urdf_limits_need_an_acceleration(tmp_path):
    """URDF <limit> gives position and speed; the acceleration comes from --qdd-max."""
    urdf = ROOT / "tests" / "data" / "urdf" / "ur5.urdf"
    out = tmp_path / "traj.csv"
    result = CliRunner().invoke(main, ["excite", str(urdf), "-o", str(out), "--harmonics", "2"])
    assert result.exit_code == 1
    assert "no acceleration (qdd) limit for " in result.stderr
    assert "position" not in result.stderr and not out.exists()
