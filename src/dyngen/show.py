"""``dyngen show``: a 3-D picture of the chain at one configuration, to hold against the datasheet.

:func:`chain_geometry` evaluates dyngen's own symbolic kinematics (the frames every
generated function is derived from) at a configuration q, runtime parameters taking their
defaults, and returns plain NumPy arrays; :func:`render` draws them with matplotlib's Agg
canvas (no display, no pyplot state) and writes a PNG.

The chain is drawn along the DH construction, so every non-zero ``a`` and ``d`` is a
visible leg. Between link frames i−1 and i it passes through the *knee* k_i, the point
where the common normal meets joint i's axis:

    standard  o_{i−1} → k_i = o_{i−1} + (d_i [+ q_i]) z_{i−1} → o_i = k_i + a_i x_i
    modified  o_{i−1} → k_i = o_{i−1} + a_{i−1} x_{i−1}     → o_i = k_i + (d_i [+ q_i]) z_i

(the bracket for a prismatic joint). A knee that coincides with a frame origin is dropped.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from .expr import ExprGraph, evaluate
from .kinematics import Symbols, joint_chain, joint_frames, link_frames
from .linalg import matvec, vadd
from .model import Convention, JointType, Robot, default_value
from .quantity import QuantityError, parse_quantity

MATPLOTLIB_MISSING = (
    "dyngen show needs matplotlib, one of dyngen's dependencies, which is not installed here: "
    "pip install matplotlib (or reinstall dyngen with pip install .)"
)

#: Picture formats by file suffix (JPEG through Pillow, which matplotlib depends on).
FORMATS = {"png": "png", "svg": "svg", "pdf": "pdf", "jpg": "jpeg", "jpeg": "jpeg"}


def output_format(path: str | Path) -> str:
    """The format the suffix of ``path`` names, or ValueError listing the supported ones
    (a picture is never written in another format than its name says)."""
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in FORMATS:
        *others, last = (f".{s}" for s in FORMATS)
        supported = f"{', '.join(others)} or {last}"
        problem = f"'.{suffix}' is not a picture format dyngen writes" if suffix else "no suffix"
        raise ValueError(f"{Path(path).name}: {problem}; end the name with {supported}")
    return FORMATS[suffix]


#: Two chain vertices closer than this (m) are one point.
_SAME_POINT = 1e-9
#: Colours of the x, y, z axes of a frame triad.
_AXIS_COLOURS = ("tab:red", "tab:green", "tab:blue")
#: A faint white box behind every label, so that it stays readable over lines.
_LABEL_BOX = {"boxstyle": "round,pad=0.1", "facecolor": "white", "alpha": 0.7, "linewidth": 0}


def _frozen(values: ArrayLike) -> np.ndarray:
    a = np.array(values, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Geometry:
    """The chain at one configuration, in the base frame (m), as read-only NumPy arrays.

    ``frames[i]`` is T_0,i+1 (link frame i+1, the frame the robot file's com and inertia are
    given in; joints and links are numbered from 1 in the picture, from 0 in the arrays).
    ``axis_origins[i]``/``axis_directions[i]`` are a point and the unit direction of joint
    i+1's axis (z_i for standard DH, z_{i+1} for modified), ``coms[i]`` and ``masses[i]``
    link i+1's centre of mass and mass. ``chain`` holds the vertices of the drawn polyline
    (base origin, knees, frame origins) and ``frame_vertex[i]`` the index in ``chain`` of
    the origin of frame i (0 is the base).
    """

    name: str
    convention: Convention
    joints: tuple[JointType, ...]
    q: np.ndarray  # (n,)
    base: np.ndarray  # (4, 4), the identity
    frames: np.ndarray  # (n, 4, 4)
    axis_origins: np.ndarray  # (n, 3)
    axis_directions: np.ndarray  # (n, 3), unit
    coms: np.ndarray  # (n, 3)
    masses: np.ndarray  # (n,)
    gravity: np.ndarray  # (3,), m/s²
    chain: np.ndarray  # (k, 3); a row of NaN separates the branches of a tree
    frame_vertex: tuple[int, ...]  # n + 1 indices into chain
    coordinates: int = 0  # degrees of freedom (n counts links, mimic joints included)

    @property
    def dof(self) -> int:
        """Number of links drawn (the degrees of freedom, plus any mimic joints)."""
        return len(self.joints)

    @property
    def origins(self) -> np.ndarray:
        """(n + 1, 3): the base origin, then the origin of every link frame."""
        return np.vstack([self.base[None, :3, 3], self.frames[:, :3, 3]])


def _check_q(robot: Robot, q: Sequence[float] | np.ndarray) -> np.ndarray:
    arr = np.asarray(q, dtype=float)
    if arr.ndim != 1 or arr.shape[0] != robot.dof:
        given = arr.shape[0] if arr.ndim == 1 else f"an array of shape {arr.shape}"
        raise ValueError(
            f"q must have {robot.dof} entries, one per joint of {robot.name}; got {given}"
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"q must be finite; got {arr.tolist()}")
    return arr


def chain_geometry(robot: Robot, q: Sequence[float] | np.ndarray) -> Geometry:
    """Evaluate dyngen's symbolic link frames, joint axes and centres of mass at ``q``.

    ``q`` has one entry per degree of freedom; the arrays have one per link (a mimic joint's
    link at its mimicked position). A tree is drawn as one polyline per branch.
    """
    q = _check_q(robot, q)
    n = len(robot.links)
    graph = ExprGraph()
    sym = Symbols.create(graph, robot)
    links = link_frames(robot, sym)
    joints = joint_frames(graph, joint_chain(robot, sym), sym.link_q)
    coms = [
        vadd(matvec(rot, sym.vector(link.com)), pos)
        for (rot, pos), link in zip(links, robot.links, strict=True)
    ]

    def flat(rot, pos) -> list:
        return [x for row in rot for x in row] + list(pos)

    exprs = [x for rot, pos in links + joints for x in flat(rot, pos)]
    exprs += [x for c in coms for x in c]
    exprs += list(sym.link_q)
    values = {f"q{i}": float(v) for i, v in enumerate(q)}
    values.update({f"param{p.index}": p.default for p in robot.parameters})
    out = np.array(evaluate([graph.lift(x) for x in exprs], values)).reshape(-1)
    transforms = out[: 24 * n].reshape(2 * n, 12)
    homogeneous = np.tile(np.eye(4), (2 * n, 1, 1))
    homogeneous[:, :3, :3] = transforms[:, :9].reshape(-1, 3, 3)
    homogeneous[:, :3, 3] = transforms[:, 9:]
    frames, joint = homogeneous[:n], homogeneous[n:]

    base = np.eye(4)
    parents = robot.parents
    chain = [base[:3, 3]]
    frame_vertex = [0]
    for i, link in enumerate(robot.links):
        parent = base if parents[i] < 0 else frames[parents[i]]
        start = chain[frame_vertex[parents[i] + 1]]
        if np.linalg.norm(start - chain[-1]) > _SAME_POINT:  # a new branch: break the line
            chain += [np.full(3, np.nan), start]
        if robot.convention is Convention.STANDARD:  # knee = o_i − a_i x_i
            points = [frames[i, :3, 3] - default_value(link.a) * frames[i, :3, 0]]
        elif robot.convention is Convention.MODIFIED:  # knee = o_{i−1} + a_{i−1} x_{i−1}
            points = [parent[:3, 3] + default_value(link.a) * parent[:3, 0]]
        else:  # joint frames: straight from the parent's origin
            points = []
        for point in (*points, frames[i, :3, 3]):
            if np.linalg.norm(point - chain[-1]) > _SAME_POINT:
                chain.append(point)
        frame_vertex.append(len(chain) - 1)

    return Geometry(
        name=robot.name,
        convention=robot.convention,
        joints=tuple(link.joint for link in robot.links),
        q=_frozen(out[27 * n :]),
        base=_frozen(base),
        frames=_frozen(frames),
        axis_origins=_frozen(joint[:, :3, 3]),
        axis_directions=_frozen(joint[:, :3, 2]),
        coms=_frozen(out[24 * n : 27 * n].reshape(n, 3)),
        masses=_frozen([default_value(link.mass) for link in robot.links]),
        gravity=_frozen([default_value(g) for g in robot.gravity]),
        chain=_frozen(np.array(chain)),
        frame_vertex=tuple(frame_vertex),
        coordinates=robot.dof,
    )


def parse_q(text: str | None, dof: int) -> tuple[float, ...]:
    """``"0, 0.5, pi/2"`` → (0.0, 0.5, 1.5707…): one number or π-expression per joint.

    Each entry is read by dyngen's number grammar (never ``eval``); no text means zeros.
    """
    if text is None or not text.strip():
        return (0.0,) * dof
    items = text.split(",")
    if len(items) != dof:
        raise ValueError(
            f"q needs {dof} comma-separated values, one per joint; got {len(items)}: {text!r}"
        )
    values = []
    for i, item in enumerate(items, start=1):
        try:
            values.append(parse_quantity(item.strip()).value)
        except QuantityError as exc:
            raise ValueError(f"q value {i} ({item.strip()!r}): {exc}") from exc
    return tuple(values)


def _format_q(geometry: Geometry) -> str:
    def one(value: float, joint: JointType) -> str:
        if joint is JointType.PRISMATIC:
            return f"{value:.4g} m"
        quarters = value / (math.pi / 4)
        k = round(quarters)
        if k == 0 or abs(quarters - k) > 1e-9:
            return f"{value:.4g}"
        f = Fraction(k, 4)
        sign = "−" if f < 0 else ""
        numerator = "" if abs(f.numerator) == 1 else str(abs(f.numerator))
        denominator = "" if f.denominator == 1 else f"/{f.denominator}"
        return f"{sign}{numerator}π{denominator}"

    return (
        "q = ["
        + ", ".join(one(v, j) for v, j in zip(geometry.q, geometry.joints, strict=True))
        + "]"
    )


def default_title(geometry: Geometry) -> str:
    joints = "".join("R" if j is JointType.REVOLUTE else "P" for j in geometry.joints)
    form = (
        "joint frames"
        if geometry.convention is Convention.FRAMES
        else f"{geometry.convention.value} DH"
    )
    return (
        f"{geometry.name}: {geometry.coordinates or geometry.dof} DOF ({joints}), {form}\n"
        f"{_format_q(geometry)}   (rad, m)"
    )


def _axis_segment(g: Geometry, i: int, half: float) -> np.ndarray:
    """Ends of the dashed line of joint i's axis: ``half`` either side of the joint origin,
    and for a prismatic joint of its whole stroke from q_i = 0 to the present q_i."""
    o, z = g.axis_origins[i], g.axis_directions[i]
    stroke = 0.0 if g.joints[i] is JointType.REVOLUTE else -float(g.q[i])
    return np.array([o + (min(0.0, stroke) - half) * z, o + (max(0.0, stroke) + half) * z])


def draw(geometry: Geometry, title: str | None = None):
    """The picture as a matplotlib Figure on an Agg canvas (see :func:`render`).

    Artists carry a ``gid``: ``"chain"`` (the polyline), ``"frame-{i}-{x|y|z}"``,
    ``"axis-{i}"``, ``"com-{i}"``, ``"base-{x|y|z}"`` and ``"gravity"``.
    """
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib.lines import Line2D
    except ImportError as exc:
        raise ImportError(MATPLOTLIB_MISSING) from exc

    g = geometry
    n = g.dof
    points = np.vstack([g.chain, g.coms, g.axis_origins])
    low, high = np.nanmin(points, axis=0), np.nanmax(points, axis=0)
    size = max(float(np.max(high - low)), 0.2)  # the scale of every marker
    arrow = 0.09 * size
    axis_half = 0.2 * size

    fig = Figure(figsize=(8.5, 8.0), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(projection="3d")
    ax.set_title(title if title is not None else default_title(g), fontsize=11)

    def triad(transform: np.ndarray, length: float, gid: str, width: float) -> None:
        origin = transform[:3, 3]
        for k, colour in enumerate(_AXIS_COLOURS):
            tip = origin + length * transform[:3, k]
            ax.quiver(
                *origin,
                *(tip - origin),
                color=colour,
                linewidth=width,
                arrow_length_ratio=0.3,
                gid=f"{gid}-{'xyz'[k]}",
            )

    # the chain, knees as small dots, frame origins as larger ones
    (chain,) = ax.plot(*g.chain.T, color="0.35", linewidth=3.0, solid_capstyle="round", zorder=1)
    chain.set_gid("chain")
    origins = g.chain[list(g.frame_vertex)]
    ax.scatter(*origins.T, color="0.1", s=18, depthshade=False)

    # base frame: a bigger triad on a ground plate
    triad(g.base, 1.3 * arrow, "base", 2.5)
    t = np.linspace(0, 2 * np.pi, 60)
    r = 0.12 * size
    ax.plot(r * np.cos(t), r * np.sin(t), 0 * t, color="0.5", linewidth=1.0)

    # link frames; frames sharing an origin get one label ("4,5,6"), the base is 0
    labels: list[tuple[np.ndarray, list[int]]] = [(g.base[:3, 3], [0])]
    for i in range(n):
        triad(g.frames[i], arrow, f"frame-{i + 1}", 1.6)
        origin = g.frames[i, :3, 3]
        for point, numbers in labels:
            if np.linalg.norm(point - origin) < 1e-3 * size:
                numbers.append(i + 1)
                break
        else:
            labels.append((origin, [i + 1]))
    for point, numbers in labels:
        offset = np.array([0.02, 0.02, 0.03]) * size
        ax.text(
            *(point + offset),
            ",".join(map(str, numbers)),
            fontsize=9,
            fontweight="bold",
            zorder=100,
            color="0.1",
            bbox=_LABEL_BOX,
        )

    # joint axes, dashed, labelled at the positive end (a prismatic one at the negative end)
    for i in range(n):
        ends = _axis_segment(g, i, axis_half)
        (line,) = ax.plot(*ends.T, linestyle=(0, (5, 3)), color="tab:purple", linewidth=1.2)
        line.set_gid(f"axis-{i + 1}")
        z = g.axis_directions[i]
        if g.joints[i] is JointType.REVOLUTE:
            label, where = f"J{i + 1}", ends[1] + 0.03 * size * z
        else:
            label, where = f"J{i + 1} (P)", ends[0] - 0.03 * size * z
        ax.text(
            *where, label, color="tab:purple", fontsize=8, ha="center", zorder=100, bbox=_LABEL_BOX
        )

    # centres of mass, area proportional to mass; labels merged like the frames'
    heaviest = max(float(g.masses.max()), 1e-12)
    com_labels: list[tuple[np.ndarray, list[int]]] = []
    for i in range(n):
        dot = ax.scatter(
            *g.coms[i],
            s=20 + 250 * float(g.masses[i]) / heaviest,
            color="tab:orange",
            edgecolor="black",
            linewidth=0.6,
            alpha=0.85,
            depthshade=False,
        )
        dot.set_gid(f"com-{i + 1}")
        for point, numbers in com_labels:
            if np.linalg.norm(point - g.coms[i]) < 0.03 * size:
                numbers.append(i + 1)
                break
        else:
            com_labels.append((g.coms[i], [i + 1]))
    for point, numbers in com_labels:
        ax.text(
            *(point + np.array([0, 0, -0.05]) * size),
            "c" + ",".join(map(str, numbers)),
            color="tab:brown",
            fontsize=8,
            ha="center",
            zorder=100,
            bbox=_LABEL_BOX,
        )
    masses = "\n".join(f"c{i + 1}  {float(m):.4g} kg" for i, m in enumerate(g.masses))
    ax.text2D(
        0.0,
        1.0,
        f"link masses\n{masses}",
        transform=ax.transAxes,
        fontsize=8,
        family="monospace",
        va="top",
        bbox={"boxstyle": "round", "facecolor": "white", "alpha": 0.85, "edgecolor": "0.7"},
    )

    # limits: a cube around the drawn data, equal scale on all three axes
    drawn = [points, g.base[None, :3, 3] + 1.3 * arrow * g.base[:3, :3].T]
    for i in range(n):
        drawn.append(_axis_segment(g, i, axis_half))
        drawn.append(g.frames[i, :3, 3] + arrow * g.frames[i, :3, :3].T)
    drawn_points = np.vstack(drawn)
    low, high = np.nanmin(drawn_points, axis=0), np.nanmax(drawn_points, axis=0)
    centre, half = (low + high) / 2, 0.55 * float(np.max(high - low))

    # gravity: an arrow in a top corner of the box
    g_norm = float(np.linalg.norm(g.gravity))
    corner = centre + half * np.array([-0.8, -0.8, 0.8])
    if g_norm > 0:
        direction = g.gravity / g_norm
        start = corner - 0.15 * size * direction
        ax.quiver(
            *start,
            *(0.3 * size * direction),
            color="black",
            linewidth=2.0,
            arrow_length_ratio=0.25,
            gid="gravity",
        )
        ax.text(*(start - 0.05 * size * direction), f"g {g_norm:.3g} m/s²", fontsize=8, ha="center")
    else:
        ax.text(*corner, "g = 0", fontsize=8)

    # the chain's shadow on the floor of the box, a depth cue
    floor = centre[2] - half
    shadow = np.column_stack([g.chain[:, :2], np.full(len(g.chain), floor)])
    (line,) = ax.plot(*shadow.T, color="0.8", linewidth=2.5, zorder=0)
    line.set_gid("chain-shadow")

    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre, strict=True):
        setter(c - half, c + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_proj_type("ortho")  # parallel lines stay parallel, as in a datasheet drawing
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.view_init(elev=22, azim=-55)

    legend = [
        Line2D([], [], color="0.25", linewidth=3.5, label="links (along a, d)"),
        Line2D([], [], color="tab:purple", linestyle=(0, (5, 3)), label="joint axes J1…"),
        Line2D([], [], color="tab:red", label="x_i"),
        Line2D([], [], color="tab:green", label="y_i"),
        Line2D([], [], color="tab:blue", label="z_i"),
        Line2D(
            [], [], marker="o", linestyle="", color="tab:orange", markeredgecolor="black",
            label="centre of mass (area ∝ mass)",
        ),
    ]  # fmt: skip
    ax.legend(handles=legend, loc="upper right", fontsize=8, framealpha=0.9)
    return fig


def render(robot: Robot, q: Sequence[float] | np.ndarray, path: str | Path, title=None):
    """Draw the chain at ``q`` and save it at ``path`` in the format its suffix names (PNG,
    SVG, PDF or JPEG; see :data:`FORMATS`); returns the Figure.

    Links are drawn base → frame 1 → … → frame n through the knees (see the module
    docstring), each link frame as a labelled red/green/blue x/y/z triad (frames sharing an
    origin share a label), joint axes as dashed lines labelled J1…, centres of mass as
    dots whose area is proportional to the mass, the base frame on a grey plate and the
    gravity direction as a black arrow, on equal axes.
    """
    fig = draw(chain_geometry(robot, q), title)
    fmt = output_format(path)
    # no software versions or dates in the file: the same robot and q give the same bytes
    metadata = {
        "png": {"Software": None},
        "svg": {"Creator": None},
        "pdf": {"Creator": None, "Producer": None, "CreationDate": None},
        "jpeg": None,  # Pillow writes no version or date into a JPEG
    }[fmt]
    import io

    from .files import write_outputs

    picture = io.BytesIO()
    fig.savefig(picture, dpi=120, format=fmt, metadata=metadata)
    path = Path(path)  # written all at once: an interruption leaves no half picture
    write_outputs(path.parent if str(path.parent) else Path("."), {path.name: picture.getvalue()})
    return fig


def show(robot_path: str | Path, q_text: str | None, output: str | Path, robot=None) -> Path:
    """``dyngen show``: load the robot file, read q, write the picture; returns its path.

    Raises :class:`dyngen.errors.InputError` for an invalid robot file and ``ValueError``
    for an invalid q.
    """
    from .load import load_robot

    if robot is None:
        robot = load_robot(robot_path).robot
    q = parse_q(q_text, robot.dof)
    output = Path(output)
    render(robot, q, output)
    return output
