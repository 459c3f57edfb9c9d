"""Run directories: every unusable --out and scene name is refused before any work, with one line."""

import os
from pathlib import Path

import pytest

from shearband.rundir import atomic
from shearband.rundir.directory import RunDirectory, RunDirectoryError, check_location, check_name


def make(tmp: Path, case: str) -> str:
    """The --out text of a case, after setting up what it needs under tmp."""
    (tmp / "file.txt").write_text("x")
    (tmp / "full").mkdir()
    (tmp / "full" / "notes.txt").write_text("keep me")
    return {
        "empty string": "",
        "a file": str(tmp / "file.txt"),
        "a path under a file": str(tmp / "file.txt" / "run"),
        "a device": "/dev/null",
        "under /proc": "/proc/x",
        "a broken link": str(tmp / "dangling"),
    }[case]


@pytest.mark.parametrize(
    "case,match",
    [
        ("empty string", "empty"),
        ("a file", "is a file"),
        ("a path under a file", "not a directory"),
        ("a device", "special file"),
        ("under /proc", "cannot create|cannot be created|not writable"),
        ("a broken link", "broken symbolic link"),
    ],
)
def test_unusable_out_is_refused_with_one_line(tmp_path, case, match):
    if case == "a broken link":
        os.symlink(tmp_path / "nowhere", tmp_path / "dangling")
    out = make(tmp_path, case)
    with pytest.raises(RunDirectoryError, match=match) as info:
        RunDirectory(out).acquire()
    assert "\n" not in str(info.value)
    if case != "under /proc":
        with pytest.raises(RunDirectoryError, match=match):
            check_location(out)


@pytest.mark.parametrize("name", ["..", ".", "", "a/b", "/abs", "a b", "x" * 101, "-leading", "nul\x00"])
def test_a_scene_name_must_be_a_plain_file_name(name):
    with pytest.raises(RunDirectoryError, match="plain file name"):
        check_name(name)


@pytest.mark.parametrize("name", ["paper-supercritical", "band_demo.v2", "A1"])
def test_plain_names_pass(name):
    assert check_name(name) == name


def test_a_non_empty_directory_needs_overwrite_and_overwrite_needs_a_run_directory(tmp_path):
    make(tmp_path, "a file")
    with pytest.raises(RunDirectoryError, match="not empty"):
        RunDirectory(tmp_path / "full").acquire()
    with pytest.raises(RunDirectoryError, match="not a run directory"):
        RunDirectory(tmp_path / "full", "overwrite").acquire()
    assert (tmp_path / "full" / "notes.txt").read_text() == "keep me"  # nothing deleted
    (tmp_path / "full" / "run.json").write_text("{}")
    with RunDirectory(tmp_path / "full", "overwrite") as rd:
        assert sorted(p.name for p in rd.path.iterdir()) == [".lock"]


def test_a_second_holder_is_refused_naming_the_first_pid(tmp_path):
    with RunDirectory(tmp_path / "r"):
        other = os.fork()
        if other == 0:  # a second process tries the same directory
            try:
                RunDirectory(tmp_path / "r", "overwrite").acquire()
            except RunDirectoryError as exc:
                os._exit(0 if f"in use by PID {os.getppid()}" in str(exc) else 1)
            os._exit(2)
        _, status = os.waitpid(other, 0)
        assert os.WEXITSTATUS(status) == 0


def test_atomic_replacement_leaves_the_old_file_on_failure_and_no_temporary(tmp_path):
    target = tmp_path / "summary.json"
    atomic.write_text(target, "old")
    with pytest.raises(RuntimeError):
        with atomic.replacing(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("disk full")
    assert target.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["summary.json"]
    assert oct(target.stat().st_mode & 0o777) != oct(0o600)  # the umask's permissions, not mkstemp's
