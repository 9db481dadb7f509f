"""``dyngen show``: the geometry against the independent reference, the picture against the geometry."""

from __future__ import annotations

import dataclasses
import math
import struct
import sys

import numpy as np
import pytest
from conftest import ROBOTS, ROOT, require_module

from dyngen.load import load_robot, parse_robot
from dyngen.reference import ReferenceRobot, random_robot_yaml
from dyngen.show import Geometry, chain_geometry, parse_q, render, show

require_module("matplotlib")  # in the test extras: in CI its absence fails

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
PUMA, PANDA, STANFORD = (ROOT / "robots" / f"{n}.yaml" for n in ("puma560", "panda", "stanford"))
MIXED = ["revolute", "prismatic", "revolute", "prismatic", "revolute"]


def random_q(rng: np.random.Generator, dof: int) -> np.ndarray:
    return rng.uniform(-np.pi, np.pi, dof)


def close(actual, expected, tol: float = 1e-12) -> bool:
    return bool(np.max(np.abs(np.asarray(actual) - np.asarray(expected))) <= tol)


def check_against_reference(geometry: Geometry, ref: ReferenceRobot, q: np.ndarray) -> None:
    """Frames, COMs, masses, joint axes and chain vertices from the reference's own numbers."""
    n = ref.dof
    frames = ref.link_frames(q)
    assert geometry.frames.shape == (n, 4, 4)
    for i in range(n):
        assert close(geometry.frames[i], frames[i]), f"T_0{i + 1} at q={q}"
    assert close(geometry.coms, np.array(ref.com_positions(q))), f"COMs at q={q}"
    assert close(geometry.masses, [link.mass for link in ref.links], 0.0)
    assert close(geometry.gravity, ref.g, 0.0)
    assert close(geometry.base, np.eye(4), 0.0)

    # T_0,i−1 and T_0i for every i; joint i turns about z_{i−1} (standard) or z_i (modified)
    before = [np.eye(4), *frames[:-1]]
    for i in range(n):
        axis_frame = before[i] if ref.convention == "standard" else frames[i]
        z, o = axis_frame[:3, 2], axis_frame[:3, 3]
        assert close(geometry.axis_directions[i], z), f"J{i + 1} direction"
        offset = geometry.axis_origins[i] - o  # on the axis: along z
        assert close(np.cross(offset, z), 0.0), f"J{i + 1} origin off its axis"

    # the chain: base, the knee where the common normal meets joint i's axis, frame i
    chain, vertex = geometry.chain, geometry.frame_vertex
    origins = [np.zeros(3)] + [f[:3, 3] for f in frames]
    assert len(vertex) == n + 1 and vertex[0] == 0 and vertex[-1] == len(chain) - 1
    for i in range(n + 1):
        assert close(chain[vertex[i]], origins[i]), f"chain vertex of frame {i}"
    for i, link in enumerate(ref.links):
        inner = chain[vertex[i] + 1 : vertex[i + 1]]  # at most the knee
        assert len(inner) <= 1
        extension = link.d + (q[i] if link.joint == "prismatic" else 0.0)
        if ref.convention == "standard":  # o_{i−1} → + (d_i[+q_i]) z_{i−1} → + a_i x_i
            expected = origins[i] + extension * before[i][:3, 2]
            assert close(origins[i + 1] - expected, link.a * frames[i][:3, 0])
        else:  # o_{i−1} → + a_{i−1} x_{i−1} → + (d_i[+q_i]) z_i
            expected = origins[i] + link.a * before[i][:3, 0]
            assert close(origins[i + 1] - expected, extension * frames[i][:3, 2])
        if len(inner):
            assert close(inner[0], expected), f"knee of link {i + 1}"
        else:  # dropped: it must coincide with a neighbouring vertex
            gap = min(
                np.linalg.norm(expected - origins[i]), np.linalg.norm(expected - origins[i + 1])
            )
            assert gap < 1e-9, f"knee of link {i + 1} missing"


@pytest.mark.parametrize("path", ROBOTS, ids=[p.stem for p in ROBOTS])
def test_geometry_matches_the_independent_reference(path) -> None:
    robot = load_robot(path).robot
    ref = ReferenceRobot.from_file(path)
    rng = np.random.default_rng(sum(path.stem.encode()))
    for q in [np.zeros(robot.dof), *(random_q(rng, robot.dof) for _ in range(4))]:
        check_against_reference(chain_geometry(robot, q), ref, q)


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_geometry_of_random_robots_with_parameters(convention: str) -> None:
    """Mixed joints, runtime parameters (taking their defaults), random gravity."""
    rng = np.random.default_rng(7 if convention == "standard" else 8)
    for _ in range(4):
        text = random_robot_yaml(rng, 5, convention, MIXED, parameters=True)
        robot = parse_robot(text).robot
        assert robot.parameters
        q = random_q(rng, 5)
        check_against_reference(chain_geometry(robot, q), ReferenceRobot.from_yaml(text), q)


def png_size(path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


@pytest.mark.parametrize(
    ("path", "q"),
    [
        (PUMA, "0,-pi/4,pi/4,0,pi/4,0"),
        (PUMA, ""),
        (PANDA, "0,-pi/4,0,-3*pi/4,0,pi/2,pi/4"),
        (STANFORD, "0.3,-0.5,0.8,0,pi/4,0"),
    ],
    ids=["puma-bent", "puma-zero", "panda-ready", "stanford-extended"],
)
def test_png_is_written(tmp_path, path, q: str) -> None:
    out = show(path, q, tmp_path / "robot.png")
    assert out == tmp_path / "robot.png" and out.is_file()
    width, height = png_size(out)
    assert (width, height) == (1020, 960)  # 8.5 x 8 in at 120 dpi
    assert out.stat().st_size > 30_000  # a drawing, not an empty canvas


def lines_by_gid(fig) -> dict[str, object]:
    (ax,) = fig.axes
    return {line.get_gid(): line for line in ax.get_lines() if line.get_gid()}


@pytest.mark.parametrize("path", [PUMA, PANDA, STANFORD], ids=["puma560", "panda", "stanford"])
def test_drawn_artists_match_the_geometry(tmp_path, path) -> None:
    robot = load_robot(path).robot
    ref = ReferenceRobot.from_file(path)
    q = random_q(np.random.default_rng(3), robot.dof)
    fig = render(robot, q, tmp_path / "robot.png")
    (ax,) = fig.axes
    lines = lines_by_gid(fig)

    # the link polyline passes through every frame origin of the reference, in order
    chain = np.array(lines["chain"].get_data_3d()).T
    geometry = chain_geometry(robot, q)
    assert close(chain, geometry.chain, 0.0)
    origins = np.array([np.zeros(3)] + [f[:3, 3] for f in ref.link_frames(q)])
    assert close(chain[list(geometry.frame_vertex)], origins)

    # joint axes: dashed lines along the reference's z_{i−1} / z_i through its origin
    frames = [np.eye(4), *ref.link_frames(q)]
    for i in range(robot.dof):
        ends = np.array(lines[f"axis-{i + 1}"].get_data_3d()).T
        frame = frames[i] if ref.convention == "standard" else frames[i + 1]
        direction = (ends[1] - ends[0]) / np.linalg.norm(ends[1] - ends[0])
        assert close(direction, frame[:3, 2], 1e-9)
        assert close(np.cross(ends[0] - frame[:3, 3], frame[:3, 2]), 0.0, 1e-9)

    # centres of mass: one dot per link, area growing with the mass
    dots = {c.get_gid(): c for c in ax.collections if (c.get_gid() or "").startswith("com-")}
    assert sorted(dots) == sorted(f"com-{i + 1}" for i in range(robot.dof))
    sizes = [float(dots[f"com-{i + 1}"].get_sizes()[0]) for i in range(robot.dof)]
    masses = [link.mass for link in ref.links]
    assert all((a < b) == (ma < mb) for a, ma in zip(sizes, masses) for b, mb in zip(sizes, masses))

    # one x/y/z triad per link frame and for the base, and the gravity arrow
    gids = {c.get_gid() for c in ax.collections}
    for name in ["base", *(f"frame-{i + 1}" for i in range(robot.dof))]:
        assert {f"{name}-x", f"{name}-y", f"{name}-z"} <= gids
    assert "gravity" in gids

    # equal scale on all axes, everything inside the box
    limits = np.array([ax.get_xlim(), ax.get_ylim(), ax.get_zlim()])
    assert close(np.diff(limits, axis=1), np.diff(limits[0]), 1e-9)
    aspect = np.asarray(ax.get_box_aspect(), dtype=float)
    assert close(aspect, aspect[0], 1e-12)  # a cube on screen too (the default is 4:4:3)
    assert np.all(chain >= limits[:, 0]) and np.all(chain <= limits[:, 1])
    assert np.all(geometry.coms >= limits[:, 0]) and np.all(geometry.coms <= limits[:, 1])

    # labels
    texts = {t.get_text() for t in ax.texts}
    assert {
        f"J{i + 1}" for i in range(robot.dof) if robot.links[i].joint.value == "revolute"
    } <= texts
    assert ax.get_title().startswith(f"{robot.name}: {robot.dof} DOF")
    assert robot.convention.value in ax.get_title()


@pytest.mark.slow
def test_labels_of_coincident_frames_merge_and_the_title_shows_q(tmp_path) -> None:
    robot = load_robot(PUMA).robot
    fig = render(robot, parse_q("0,-pi/4,pi/4,0,pi/4,0", 6), tmp_path / "puma.png")
    (ax,) = fig.axes
    texts = [t.get_text() for t in ax.texts]
    assert "4,5,6" in texts  # the spherical wrist: frames 4, 5, 6 share the wrist centre
    assert not {"4", "5", "6"} & set(texts)
    assert "J3" in texts and "J6" in texts
    assert "q = [0, −π/4, π/4, 0, π/4, 0]" in ax.get_title()

    fig = render(robot, np.zeros(6), tmp_path / "custom.png", title="datasheet pose")
    assert fig.axes[0].get_title() == "datasheet pose"

    stanford = load_robot(STANFORD).robot
    ax = render(stanford, [0, 0, 0.5, 0, 0, 0], tmp_path / "s.png").axes[0]
    assert "J3 (P)" in {t.get_text() for t in ax.texts}
    assert "0.5 m" in ax.get_title()


def test_wrong_number_of_joint_values_is_a_clear_error(tmp_path) -> None:
    robot = load_robot(PUMA).robot
    out = tmp_path / "robot.png"
    with pytest.raises(ValueError, match=r"q must have 6 entries.*got 5"):
        render(robot, [0.0] * 5, out)
    with pytest.raises(ValueError, match="q must have 6 entries"):
        chain_geometry(robot, np.zeros((2, 6)))
    with pytest.raises(ValueError, match="finite"):
        chain_geometry(robot, [0, 0, math.nan, 0, 0, 0])
    with pytest.raises(ValueError, match=r"needs 6 comma-separated values.*got 2"):
        show(PUMA, "0, 1", out)
    assert not out.exists()


def test_parse_q() -> None:
    assert parse_q("0, pi/2, -0.5", 3) == (0.0, math.pi / 2, -0.5)
    assert parse_q("0,0.5,pi/2", 3) == (0.0, 0.5, math.pi / 2)
    assert parse_q("-3*pi/4,1e-3", 2) == (-3 * math.pi / 4, 1e-3)
    assert parse_q(None, 4) == (0.0,) * 4
    assert parse_q("", 2) == parse_q("   ", 2) == (0.0, 0.0)
    with pytest.raises(ValueError, match=r"q needs 3 comma-separated values, one per joint; got 2"):
        parse_q("0, 1", 3)
    with pytest.raises(ValueError, match=r"needs 2 .* got 3"):
        parse_q("0,1,2", 2)


@pytest.mark.parametrize(
    "text", ["__import__('os')", "0, __import__('os').system('true')", "1,,2", "0, nan", "0.5x, 1"]
)
def test_parse_q_rejects_anything_but_numbers(text: str) -> None:
    dof = text.count(",") + 1
    with pytest.raises(ValueError, match=r"q value \d"):
        parse_q(text, dof)


def test_geometry_is_immutable() -> None:
    geometry = chain_geometry(load_robot(PANDA).robot, np.zeros(7))
    with pytest.raises(dataclasses.FrozenInstanceError):
        geometry.q = np.ones(7)  # type: ignore[misc]
    with pytest.raises(ValueError, match="read-only"):
        geometry.frames[0, 0, 3] = 1.0
    assert geometry.origins.shape == (8, 3) and geometry.dof == 7


def test_missing_matplotlib_is_a_clear_import_error(tmp_path, monkeypatch) -> None:
    for name in [m for m in sys.modules if m == "matplotlib" or m.startswith("matplotlib.")]:
        monkeypatch.setitem(sys.modules, name, None)
    with pytest.raises(
        ImportError, match=r"dyngen show needs matplotlib, .*: pip install matplotlib"
    ):
        render(load_robot(PUMA).robot, np.zeros(6), tmp_path / "robot.png")
    assert not (tmp_path / "robot.png").exists()


@pytest.mark.slow
def test_output_format_follows_the_suffix(tmp_path):
    from conftest import ROOT

    from dyngen.show import show

    robot = ROOT / "robots" / "planar2r.yaml"
    assert show(robot, "0.3, -0.4", tmp_path / "arm.svg").read_text().lstrip().startswith("<?xml")
    assert show(robot, "0.3, -0.4", tmp_path / "arm.pdf").read_bytes().startswith(b"%PDF")
    assert show(robot, "0.3, -0.4", tmp_path / "arm.png").read_bytes().startswith(b"\x89PNG")
