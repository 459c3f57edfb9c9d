"""Run directories: validated before any work, locked for the whole run, never silently mixed or cleared.

A run directory holds one run. A new run needs a directory that does not exist or is empty; an existing
run is replaced only with ``overwrite`` (its files are cleared first, and only if it is a run directory
of this project), or continued with ``resume``. The lock file ``.lock`` is held (``fcntl.flock``) for the
whole run and names the holder's PID; the kernel drops the lock when the process dies, even by SIGKILL.
"""

from __future__ import annotations

import errno
import fcntl
import os
import re
import shutil
import stat
from pathlib import Path

LOCK = ".lock"
MARKER = "run.json"
"""The file that makes a folder a run directory of this project (the resolved run description)."""
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,99}")


class RunDirectoryError(ValueError):
    """A run directory that cannot be used as asked; the message is one line saying why."""


def check_name(name: str, what: str = "scene.name") -> str:
    """A plain file name: letters, digits, '.', '_', '-', starting with a letter or digit, at most 100 characters."""
    if not isinstance(name, str) or not _NAME.fullmatch(name) or name in (".", ".."):
        raise RunDirectoryError(
            f"{what} = {name!r}: want a plain file name (letters, digits, '.', '_', '-'; no '/', not '.' or '..')"
        )
    return name


def check_location(text: str | os.PathLike) -> Path:
    """A path that is, or can be created as, a directory: refuses '', files, paths under files, special files."""
    if str(text) == "":
        raise RunDirectoryError("--out is empty: give a directory")
    path = Path(text).expanduser().absolute()
    if path.exists() or path.is_symlink():
        st = os.stat(path) if path.exists() else None
        if st is None:
            raise RunDirectoryError(f"--out {str(text)!r} is a broken symbolic link")
        if not stat.S_ISDIR(st.st_mode):
            kind = "a file" if stat.S_ISREG(st.st_mode) else "a special file"
            raise RunDirectoryError(f"--out {str(text)!r} is {kind}, not a directory")
        if not os.access(path, os.W_OK | os.X_OK):
            raise RunDirectoryError(f"--out {str(text)!r} is not writable")
        return path
    parent = path.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise RunDirectoryError(f"--out {str(text)!r} lies under {str(parent)!r}, which is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise RunDirectoryError(f"--out {str(text)!r} cannot be created: {str(parent)!r} is not writable")
    return path


def _older_run(path: Path) -> bool:
    """A run directory written before run.json existed: its summary.json names the run format."""
    try:
        return '"format": "shearband-run/' in (path / "summary.json").read_text()[:100_000]
    except OSError:
        return False


class RunDirectory:
    """One locked run directory. ``mode``: "new" (missing or empty), "overwrite" or "resume"."""

    def __init__(self, path: str | os.PathLike, mode: str = "new") -> None:
        if mode not in ("new", "overwrite", "resume"):
            raise ValueError(f"mode must be new, overwrite or resume, not {mode!r}")
        self.path = check_location(path)
        self.mode = mode
        self._fd: int | None = None

    def __enter__(self) -> RunDirectory:
        self.acquire()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()

    def acquire(self) -> None:
        """Create and lock the directory, then check it suits the mode (clearing it for overwrite)."""
        try:
            self.path.mkdir(parents=True, exist_ok=True)
            fd = os.open(self.path / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise RunDirectoryError(f"cannot create run directory {str(self.path)!r}: {exc.strerror}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            holder = os.pread(fd, 64, 0).decode(errors="replace").strip() or "unknown"
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise RunDirectoryError(
                    f"run directory {str(self.path)!r} is in use by PID {holder}: wait for it or choose another --out"
                ) from None
            raise
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self._fd = fd
        try:
            self._check_contents()
        except BaseException:
            self.release()
            raise

    def _check_contents(self) -> None:
        others = sorted(p.name for p in self.path.iterdir() if p.name != LOCK)
        is_run = (self.path / MARKER).is_file()
        if self.mode == "resume":
            if not is_run:
                raise RunDirectoryError(f"--resume {str(self.path)!r}: not a run directory (no {MARKER})")
            return
        if not others:
            return
        if self.mode == "new":
            raise RunDirectoryError(
                f"run directory {str(self.path)!r} is not empty ({len(others)} entries): use --overwrite to"
                " replace the run there, --resume to continue it, or another --out"
            )
        if not (is_run or _older_run(self.path)):
            raise RunDirectoryError(
                f"--overwrite refused: {str(self.path)!r} is not a run directory (no {MARKER}); clear it yourself"
            )
        for name in others:
            p = self.path / name
            if p.is_dir() and not p.is_symlink():
                shutil.rmtree(p)
            else:
                p.unlink()

    def release(self) -> None:
        """Drop the lock (the lock file stays, so a waiting process never locks a removed inode)."""
        if self._fd is not None:
            fcntl.flock(self._fd, fcntl.LOCK_UN)
            os.close(self._fd)
            self._fd = None
