"""Writing outputs safely: all or nothing, and untouched when the content is unchanged."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path

PAUSE_HOOK = "DYNGEN_TEST_PAUSE_WHILE_WRITING"  # tests only: see write_outputs


def write_outputs(
    directory: Path,
    files: Mapping[str, str | bytes],
    extra: dict[Path, str | bytes] | None = None,
) -> list[Path]:
    """Write ``files`` into ``directory`` (and ``extra`` at their own paths); return the
    paths whose content changed. Text is written as UTF-8, bytes as they are.

    Every changed file is first written to a temporary file beside its destination, and
    only when all are written are they renamed into place, so a failure part-way leaves no
    half-written output. A temporary file is recorded for removal the moment it exists, so
    an exception at any point (a full disk, Ctrl-C, SIGTERM turned into an exception by the
    CLI) removes every one. The renames run with SIGINT and SIGTERM blocked, so an
    interruption comes either before all of them or after all of them: the outputs are
    all old or all new. A file whose content is already right is not rewritten (its mtime
    stays, so make does not rebuild). New files get the usual permissions (0666 less the
    umask), existing ones keep theirs.

    A test hook: when the environment variable ``DYNGEN_TEST_PAUSE_WHILE_WRITING`` names a
    file, the writer creates it after the first temporary file is written and then sleeps,
    so a test can interrupt it exactly there.
    """
    targets: dict[Path, str | bytes] = {
        directory / name: content for name, content in files.items()
    }
    targets.update(extra or {})
    temporaries: list[Path] = []
    pending: list[tuple[Path, Path]] = []
    try:
        for path, content in sorted(targets.items()):
            data = content if isinstance(content, bytes) else content.encode("utf-8")
            if path.is_file() and path.read_bytes() == data:
                continue
            path.parent.mkdir(parents=True, exist_ok=True)
            mode = path.stat().st_mode & 0o7777 if path.is_file() else 0o666 & ~_umask()
            fd, name = _temporary(path)
            tmp = Path(name)
            temporaries.append(tmp)
            with os.fdopen(fd, "wb") as handle:
                handle.write(data)
            os.chmod(tmp, mode)
            pending.append((tmp, path))
            _pause_for_tests()
        with _signals_deferred():
            for tmp, path in pending:
                os.replace(tmp, path)
    finally:
        for tmp in temporaries:
            if tmp.exists():
                tmp.unlink()
    return [path for _, path in pending]


def _temporary(path: Path) -> tuple[int, str]:
    """A new temporary file beside ``path``; an error names ``path``, the file being written."""
    try:
        return tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise OSError(exc.errno, f"cannot write: {exc.strerror}", str(path)) from exc


def _pause_for_tests() -> None:
    flag = os.environ.get(PAUSE_HOOK)
    if flag and not Path(flag).exists():
        import time

        Path(flag).write_text("writing\n")
        # short naps, not one long sleep: a signal the kernel delivers to another thread
        # (numpy's BLAS threads) interrupts no sleep of this one, and Python acts on it only
        # when this thread runs again (seen: a 30 s sleep, then SIGINT inside the renames)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            time.sleep(0.05)


@contextmanager
def _signals_deferred() -> Iterator[None]:
    """Block SIGINT and SIGTERM (where the platform can) for the duration; a signal that
    arrives meanwhile is delivered when the block ends."""
    import signal
    import threading

    block = {signal.SIGINT, signal.SIGTERM}
    if (
        not hasattr(signal, "pthread_sigmask")
        or threading.current_thread() is not threading.main_thread()
    ):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, block)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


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
    """The bytes of an input file, or an :class:`InputError` naming it (``what``: "the file").

    A missing file, a folder and an unreadable file all get one message of the same form,
    ``NAME: cannot read WHAT: reason`` (no line or column: there is no content to point
    into), and so the same exit status as any other invalid input.
    """
    from .errors import Diagnostic, InputError

    path = Path(path)
    if path.is_dir():
        reason = "it is a folder, not a file"
    else:
        try:
            return path.read_bytes()
        except OSError as exc:
            reason = exc.strerror or str(exc)
            if isinstance(exc, FileNotFoundError):
                reason = "no such file"
    raise InputError([Diagnostic(name, 0, 0, "", f"cannot read {what}: {reason}")])
