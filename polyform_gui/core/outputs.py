"""Writing outputs without ever clobbering one: check first, then write all or nothing.

The rules, shared by the command line and the app's Save and Export:

- Every output path is checked (`check`) before any work starts: an empty path, a folder,
  a missing or unwritable folder, a read-only file and the same file named twice are
  refused with one line naming the path.
- A regular file (or a new one) is written to a temporary name in the target's own folder,
  then renamed over it; a symlink is followed, so the link stays and its file is replaced.
- A target that is not a regular file (``-``, ``/dev/stdout``, a character device such as
  ``/dev/null`` or ``/dev/full``, a FIFO) is written in place and never replaced.
- `write_all` writes every temporary file and every in-place target before it renames any
  temporary file, so one failed write (a full disk, an I/O error) leaves every existing
  file as it was and no temporary file behind; the error is one `OutputError` line.
  An interruption (Ctrl+C, SIGTERM) removes the temporary files too.
- Standard output that cannot be written (closed, a full device, a broken pipe) is a
  `StdoutError`: the command line says ``polyform: write error: REASON`` once and exits 1,
  as coreutils do.
"""

from __future__ import annotations

import errno
import io
import os
import stat
import sys
import tempfile
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

STDOUT = "-"


class OutputError(OSError):
    """An output that cannot be written; the message is one line naming the path."""


class StdoutError(OutputError):
    """Standard output cannot be written; ``strerror`` is the reason."""

    def __init__(self, code: int, reason: str) -> None:
        super().__init__(code, reason)


def stdout_closed() -> bool:
    """Whether the process has no standard output (started with it closed: ``>&-``)."""
    stream = sys.stdout
    if stream is None:
        return True
    try:
        fd = stream.fileno()
    except (io.UnsupportedOperation, AttributeError):  # a stand-in without one (tests)
        return False
    except (OSError, ValueError):  # none, or closed
        return True
    try:
        os.fstat(fd)
    except OSError:
        return True
    return False


def _closed() -> StdoutError:
    return StdoutError(errno.EBADF, os.strerror(errno.EBADF))


@dataclass(frozen=True)
class Target:
    """A checked output: ``name`` as the user gave it, the file to write, and how."""

    name: str
    path: Path | None  # the resolved file; None for standard output
    in_place: bool  # standard output, a device or a FIFO: written where it is
    label: str = ""  # the option that named it, for messages ("--json")

    @property
    def to_stdout(self) -> bool:
        """True when the output goes to standard output (``path`` is None)."""
        return self.path is None

    def describe(self) -> str:
        """The output as messages name it: the option, then the name (``--json out.json``)."""
        return f"{self.label} {self.name}" if self.label else self.name


def _fail(name: str, label: str, why: str) -> OutputError:
    where = f"{label} {name}" if label else name
    return OutputError(f"cannot write {where}: {why}")


def _same_as_stdout(st: os.stat_result) -> bool:
    try:
        return os.path.samestat(st, os.fstat(sys.stdout.fileno()))
    except (OSError, ValueError, AttributeError):  # stdout replaced (tests) or closed
        return False


def check(name: str | os.PathLike[str], *, label: str = "") -> Target:
    """The target ``name`` names, if it can be written; `OutputError` otherwise.

    Nothing is written except a probe file in the target's folder, removed at once (it
    proves the folder is writable, also for root on a read-only file system).
    """
    text = os.fspath(name)
    if text == "":
        raise OutputError(f"{label + ': ' if label else ''}the output path is empty")
    if text == STDOUT:
        if stdout_closed():
            raise _closed()
        return Target(text, None, True, label)
    try:
        st: os.stat_result | None = os.stat(text)
    except FileNotFoundError:
        st = None
    except OSError as exc:
        raise _fail(text, label, exc.strerror or str(exc)) from None
    if st is not None and stat.S_ISDIR(st.st_mode):
        raise _fail(text, label, "it is a folder")
    if st is not None and _same_as_stdout(st):
        return Target(text, None, True, label)  # written through sys.stdout, in order
    if st is not None and not stat.S_ISREG(st.st_mode):
        if stat.S_ISSOCK(st.st_mode):
            raise _fail(text, label, "it is a socket")
        if not os.access(text, os.W_OK):
            raise _fail(text, label, "permission denied")
        return Target(text, Path(text), True, label)
    real = Path(os.path.realpath(text))
    folder = real.parent
    if not folder.is_dir():
        raise _fail(text, label, f"folder {folder} does not exist")
    if st is not None and not os.access(real, os.W_OK):
        raise _fail(text, label, "the file is read-only")
    try:
        fd, probe = tempfile.mkstemp(prefix=f".{real.name}.", suffix=".probe", dir=folder)
    except OSError as exc:
        raise _fail(text, label, exc.strerror or str(exc)) from None
    os.close(fd)
    os.unlink(probe)
    return Target(text, real, False, label)


def check_all(named: Sequence[tuple[str, str | os.PathLike[str] | None]]) -> list[Target]:
    """Check ``(label, path)`` pairs (None paths are skipped); the same file twice is refused."""
    out: list[Target] = []
    for label, name in named:
        if name is None:
            continue
        target = check(name, label=label)
        for other in out:
            if _same_file(other, target):
                raise OutputError(f"{target.describe()}: the same file is also {other.describe()}")
        out.append(target)
    return out


def _same_file(a: Target, b: Target) -> bool:
    if a.to_stdout or b.to_stdout:
        return a.to_stdout and b.to_stdout
    if a.path is None or b.path is None or a.path == b.path:
        return a.path == b.path
    try:
        return os.path.samefile(a.path, b.path)
    except OSError:
        return False


def _file(target: Target) -> Path:
    if target.path is None:  # pragma: no cover - standard output has no file
        raise OutputError(f"cannot write {target.describe()}: it is standard output")
    return target.path


def publish(tmp: str | os.PathLike[str], target: str | os.PathLike[str]) -> None:
    """Rename a finished temporary file over ``target``, with the usual permissions
    (``mkstemp`` makes owner-only files; the result should honour the umask)."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    os.replace(tmp, target)


def _temp_for(target: Target, suffix: str = ".tmp") -> str:
    folder = target.path.parent if target.path is not None and not target.in_place else None
    name = target.path.name if target.path is not None else "stdout"
    fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=suffix, dir=folder)
    os.close(fd)
    return tmp


def _write_in_place(target: Target, data: bytes) -> None:
    if target.to_stdout:
        write_stdout(data)
        return
    # No O_TRUNC games: a device or FIFO is opened for writing as it is.
    with open(_file(target), "wb", buffering=0) as fh:
        view = memoryview(data)
        while view:
            n = fh.write(view)
            view = view[n:]


def write_stdout(data: bytes) -> None:
    """Write ``data`` to standard output and flush it; `StdoutError` when it cannot be."""
    out = sys.stdout
    if out is None:
        raise _closed()
    try:
        out.flush()
        stream = getattr(out, "buffer", None)
        if stream is None:  # a text-only stand-in (tests)
            out.write(data.decode("utf-8"))
            out.flush()
        else:
            stream.write(data)
            stream.flush()
    except OSError as exc:
        code = exc.errno or errno.EIO
        raise StdoutError(code, exc.strerror or os.strerror(code)) from None


def write_all(items: Sequence[tuple[Target, str | bytes]]) -> None:
    """Write every ``(target, data)`` (text is UTF-8), all or nothing for regular files.

    Temporary files first, then in-place targets, then the renames; any failure removes
    the temporary files, leaves every regular target as it was and raises `OutputError`.
    """
    temps: list[tuple[str, Target]] = []
    current: Target | None = None
    try:
        for target, data in items:
            if target.in_place:
                continue
            current = target
            tmp = _temp_for(target)
            temps.append((tmp, target))
            with open(tmp, "wb") as fh:
                fh.write(data.encode("utf-8") if isinstance(data, str) else data)
        for target, data in items:
            if target.in_place:
                current = target
                _write_in_place(target, data.encode("utf-8") if isinstance(data, str) else data)
        while temps:
            tmp, target = temps[0]
            current = target
            publish(tmp, _file(target))
            temps.pop(0)
    except OSError as exc:
        if isinstance(exc, OutputError):
            raise
        assert current is not None
        raise _fail(current.name, current.label, exc.strerror or str(exc)) from None
    finally:  # also on an interruption: no temporary file stays behind
        for tmp, _ in temps:
            Path(tmp).unlink(missing_ok=True)


def write_text(path: str | os.PathLike[str], text: str, *, label: str = "") -> None:
    """Check ``path`` and write ``text`` to it by the rules above."""
    write_all([(check(path, label=label), text)])


def write_with(
    path: str | os.PathLike[str],
    produce: Callable[[str], None],
    *,
    suffix: str = ".tmp",
    label: str = "",
) -> None:
    """Write a file that a library must write itself (a picture): ``produce(tmp_name)``
    writes a temporary file, which is then renamed over the target (or, for an in-place
    target, copied into it). An empty result counts as a failed write."""
    with writing(path, suffix=suffix, label=label) as tmp:
        produce(tmp)


@contextmanager
def writing(
    path: str | os.PathLike[str], *, suffix: str = ".tmp", label: str = ""
) -> Iterator[str]:
    """`write_with` as a context manager: the block writes the temporary file it is
    given; when the block succeeds that file becomes ``path`` by the rules above."""
    target = check(path, label=label)
    try:
        tmp = _temp_for(target, suffix)
    except OSError as exc:
        raise _fail(target.name, label, exc.strerror or str(exc)) from None
    try:
        yield tmp
        if os.path.getsize(tmp) == 0:
            raise _fail(target.name, label, "nothing was written")
        if target.in_place:
            write_all([(target, Path(tmp).read_bytes())])
        else:
            try:
                publish(tmp, _file(target))
            except OSError as exc:
                raise _fail(target.name, label, exc.strerror or str(exc)) from None
    finally:
        Path(tmp).unlink(missing_ok=True)
