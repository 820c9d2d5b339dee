"""One run per atlas folder: an operating-system lock on ``OUT/.atlas.lock``.

The lock is ``fcntl.flock`` (POSIX) or ``msvcrt.locking`` (Windows) on an open
file: the operating system releases it when the process ends, however it ends
(a ``SIGKILL`` included), so a killed run never leaves a stale lock. The file
itself stays (removing a locked file would let a third run lock a new file
while the second still holds the old one); it records who holds the lock, for
the message of the run that is refused.

The lock is re-entrant within one thread (``selfmotion atlas`` holds it around
:func:`~selfmotion.atlases.atlas` and the map it draws afterwards); another thread
or process gets :class:`FolderInUseError` at once, it does not wait.
"""


from __future__ import annotations

import contextlib
import os
import threading
import time
from pathlib import Path
from typing import IO, Iterator

from ..errors import FolderInUseError  # noqa: F401 - re-exported: raised here
from ..io import OutputError

LOCK_NAME = ".atlas.lock"


_HELD: dict[str, tuple[int, int, IO[str]]] = {}  # folder -> (thread id, depth, open lock file)
_GUARD = threading.Lock()


def _try_lock(stream: IO[str]) -> bool:
    try:
        import fcntl
    except ImportError:  # Windows
        import msvcrt

        try:
            stream.seek(0)
            msvcrt.locking(stream.fileno(), msvcrt.LK_NBLCK, 1)  # type: ignore[attr-defined]
        except OSError:
            return False
        return True
    try:
        fcntl.flock(stream.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:  # BlockingIOError: held by another open file
        return False
    return True


def _holder(path: Path) -> str:
    try:
        text = path.read_text(encoding="utf-8").strip()
    except OSError:
        return ""
    return f" ({text})" if text else ""


@contextlib.contextmanager
def locked_folder(folder: str | os.PathLike[str]) -> Iterator[Path]:
    """Hold the lock of the atlas folder ``folder`` (which must exist) for the ``with`` block.

    Raises:
        FolderInUseError: another process, or another thread of this one, holds it.
        OutputError: the lock file cannot be created.
    """
    path = Path(folder) / LOCK_NAME
    key = os.path.realpath(path)
    me = threading.get_ident()
    with _GUARD:
        held = _HELD.get(key)
        if held is not None and held[0] == me:
            _HELD[key] = (me, held[1] + 1, held[2])
            stream = None
        elif held is not None:
            raise FolderInUseError(f"{folder} is in use by another atlas run in this process; "
                                   "wait for it to finish or choose another output folder")
        else:
            try:
                stream = open(path, "a+", encoding="utf-8")
            except OSError as exc:
                raise OutputError(f"cannot lock the atlas folder {folder}: {exc.strerror or exc}") from exc
            if not _try_lock(stream):
                stream.close()
                raise FolderInUseError(f"{folder} is in use by another atlas run{_holder(path)}; wait for it to "
                                       "finish or choose another output folder (the lock ends with that process)")
            stream.seek(0)
            stream.truncate()
            stream.write(f"pid {os.getpid()}, since {time.strftime('%Y-%m-%d %H:%M:%S')}\n")
            stream.flush()
            _HELD[key] = (me, 1, stream)
    try:
        yield path
    finally:
        with _GUARD:
            owner, depth, opened = _HELD[key]
            if depth > 1:
                _HELD[key] = (owner, depth - 1, opened)
            else:
                del _HELD[key]
                opened.close()  # closing the file releases the lock
