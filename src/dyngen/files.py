"""Writing outputs safely: all or nothing, and untouched when the content is unchanged."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def write_outputs(
    directory: Path, files: dict[str, str], extra: dict[Path, str | bytes] | None = None
) -> list[Path]:
    """Write ``files`` into ``directory`` (and ``extra`` at their own paths); return the
    paths whose content changed.

    Every changed file is first written to a temporary file beside its destination, and
    only when all are written are they renamed into place, so a failure part-way leaves no
    half-written output. A file whose content is already right is not rewritten (its mtime
    stays, so make does not rebuild). New files get the usual permissions (0666 less the
    umask), existing ones keep theirs.
    """
    targets: dict[Path, str | bytes] = {
        directory / name: content for name, content in files.items()
    }
    targets.update(extra or {})
    pending: list[tuple[Path, Path]] = []
    try:
        for path, content in sorted(targets.items()):
            data = content if isinstance(content, bytes) else content.encode("utf-8")
            if path.is_file() and path.read_bytes() == data:
                continue
            path.parent.mkdir(parents=True, exist_ok=True)
            mode = path.stat().st_mode & 0o7777 if path.is_file() else 0o666 & ~_umask()
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
            with os.fdopen(fd, "wb") as handle:
                handle.write(data)
            os.chmod(tmp, mode)
            pending.append((Path(tmp), path))
        for tmp, path in pending:
            os.replace(tmp, path)
    finally:
        for tmp, _ in pending:
            if tmp.exists():
                tmp.unlink()
    return [path for _, path in pending]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def stale_outputs(directory: Path, files: dict[str, str]) -> list[Path]:
    """The paths that writing ``files`` would create or change (for ``--check``)."""
    stale = []
    for name, content in sorted(files.items()):
        path = directory / name
        if not path.is_file() or path.read_bytes() != content.encode("utf-8"):
            stale.append(path)
    return stale


def _make_escape(path: str) -> str:
    return path.replace("\\", "\\\\").replace(" ", "\\ ").replace("#", "\\#").replace("$", "$$")


def depfile(targets: list[Path], dependencies: list[Path]) -> str:
    """A Make-format dependency rule: every target depends on every dependency."""
    left = " ".join(_make_escape(str(t)) for t in targets)
    right = " ".join(_make_escape(str(d)) for d in dependencies)
    lines = [f"{left}: {right}", *(f"{_make_escape(str(d))}:" for d in dependencies)]
    return "\n".join(lines) + "\n"


def read_input(path: Path, name: str, what: str) -> bytes:
    """The bytes of an input file, or an :class:`InputError` naming it (``what``: "the file")."""
    from .errors import Diagnostic, InputError

    try:
        return Path(path).read_bytes()
    except OSError as exc:
        raise InputError(
            [Diagnostic(name, 1, 1, "", f"cannot read {what}: {exc.strerror}")]
        ) from exc
