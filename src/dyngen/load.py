"""Stage 1, load: a robot YAML file → a validated :class:`~dyngen.model.Robot`.

Three steps, each its own module: :mod:`dyngen.yaml_source` composes the text into a node
tree with line and column marks (never constructing it, so no tag can run code) and reads
located values; :mod:`dyngen.robot_yaml` is the robot schema, DH rows or joint frames;
:mod:`dyngen.validation` checks the loaded model, as it does for the URDF front end. Every
problem is collected with its location; the caller gets either a model and its warnings
or an :class:`InputError` listing all of them.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from .errors import Collector, Diagnostic, InputError
from .model import Robot
from .robot_yaml import MAX_FILE_BYTES, RobotReader, is_c_identifier
from .validation import validate
from .yaml_source import compose

__all__ = ["LoadResult", "is_c_identifier", "load_robot", "parse_robot"]


@dataclass(frozen=True)
class LoadResult:
    robot: Robot
    warnings: list[Diagnostic]


def load_robot(path: str | Path, display_name: str | None = None) -> LoadResult:
    """Read and validate a robot file; raise :class:`InputError` listing every problem."""
    from .files import read_input

    name = display_name or str(path)
    return parse_robot(read_input(Path(path), name, "the robot file"), name)


def parse_robot(
    data: bytes | str,
    file: str = "<robot>",
    tip: str | None = None,
    lock: Mapping[str, float] | None = None,
) -> LoadResult:
    """Validate a robot description given as text (see :func:`load_robot`).

    ``tip`` and ``lock`` (the command line's) override the file's ``tip:`` and ``lock:``.
    """
    diag = Collector(file)
    root = compose(data, diag, MAX_FILE_BYTES, "robot files")
    reader = RobotReader(diag, tip, lock)
    robot = reader.robot(root, file)
    if diag.errors or robot is None:
        raise InputError(sorted(diag.errors) + sorted(diag.warnings))
    diag.items.extend(validate(robot, reader.model_locations(robot), reader.joint_records))
    return LoadResult(robot, sorted(diag.warnings))
