"""What made an output: code version, command line, inputs' sha256, the software and the machine."""

from __future__ import annotations

import datetime as _dt
import hashlib
import platform
import socket
import subprocess
import sys
import sysconfig
from functools import cache
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

SOURCE_ROOT = Path(__file__).resolve().parent.parent


def now() -> str:
    """UTC time, ISO 8601, seconds."""
    return _dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat()


def sha256_file(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def package_version(name: str = "shearband") -> str | None:
    try:
        return version(name)
    except PackageNotFoundError:
        return None


def git_commit(root: Path = SOURCE_ROOT) -> str | None:
    """HEAD of the source tree, '-dirty' appended when tracked files differ; None outside git."""
    try:
        head = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=10, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return head + ("-dirty" if dirty else "")


@cache
def _compiler() -> str:
    cc = (sysconfig.get_config_var("CC") or "cc").split()[0]
    try:
        out = subprocess.run([cc, "--version"], capture_output=True, text=True, timeout=10).stdout
    except (OSError, subprocess.SubprocessError):
        return cc
    return out.splitlines()[0] if out else cc


@cache
def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def software() -> dict[str, str | None]:
    """Versions of the interpreter and of every library a run's numbers depend on."""
    return {
        "shearband": package_version(),
        "python": sys.version.split()[0],
        **{name: package_version(name) for name in ("numpy", "scipy", "h5py", "Cython", "matplotlib")},
        "compiler": _compiler(),
    }


def record(argv: list[str] | None = None, inputs: dict[str, Path] | None = None) -> dict[str, object]:
    """The provenance block of an output: command line, git commit, inputs' sha256, software, machine."""
    return {
        "command_line": list(sys.argv if argv is None else argv),
        "git_commit": git_commit(),
        "inputs_sha256": {k: sha256_file(p) for k, p in (inputs or {}).items()},
        "software": software(),
        "machine": {"hostname": socket.gethostname(), "cpu": cpu_model(), "platform": platform.platform()},
        "written": now(),
    }
