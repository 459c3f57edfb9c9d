"""Runs a user can trust: interrupts end cleanly, a killed run resumes to identical fields, a run directory is
never shared, a write failure is reported, initial data can come from a saved field. Real subprocesses."""

import os
import resource
import signal
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from shearband.solver import output, runner
from shearband.solver.runner import ResumeError
from shearband.solver.scene import load
from tests.conftest import interrupt_mid_run, kill_mid_run

SCENE = """
[scene]
name = "lifecycle"
model = "cubic"
[physics]
nu0 = 0.2
eps = 0.01
[grid]
n = {n}
[time]
method = "{method}"
dtau = {dtau}
tau_end = {tau_end}
snapshots = {snapshots}
steady_tol = 1e-15
check_every = 0.01
checkpoint_every_tau = 0.25
[initial]
kind = "random-sines"
amplitude = 0.01
seed = 7
max_wavenumber = 3
[coefficients]
source = "explicit"
sigma_c = 2.0
D = 0.1
beta_bar = -1.0
D1 = 0.1
D2 = 0.02
"""


def scene_file(tmp_path: Path, method: str = "paper", n: int = 48, tau_end: float = 6.0) -> Path:
    dtau = 1e-4 if method == "paper" else 5e-3
    path = tmp_path / f"lifecycle-{method}.toml"
    snapshots = [t for t in (0.5, 1.0, 2.0, 3.0) if t <= tau_end]
    path.write_text(SCENE.format(n=n, method=method, dtau=dtau, tau_end=tau_end, snapshots=snapshots))
    return path


def start(scene: Path, out: Path, *extra: str, **kw) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "shearband.cli.main", "run", str(scene), "--out", str(out), *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)  # fmt: skip


@pytest.mark.parametrize("sig,code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupt_ends_the_run_cleanly_with_its_state_saved(tmp_path, sig, code):
    out = tmp_path / "run"
    proc = start(scene_file(tmp_path), out)
    err = interrupt_mid_run(proc, out, 0.5, sig)
    assert proc.returncode == code
    assert "Traceback" not in err and "interrupted" in err and "--resume" in err
    s = output.read_summary(out)
    assert s["status"] == "interrupted" and s["exit_status"] == code and s["signal"] == signal.Signals(sig).name
    last = s["snapshots"][-1]
    assert last["kind"] == "interrupted" and last["tau"] > 0.5 and (out / last["file"]).exists()
    _, state = output.read_checkpoint(out / output.CHECKPOINT)
    assert state["method"]["step"] == last["step"]
    assert 0.5 in s["snapshots"][1].values() and 3.0 in s["not_reached"]


@pytest.mark.parametrize("method", ["paper", "spectral"])
def test_a_killed_run_resumes_to_bit_identical_fields_and_statistics(tmp_path, method):
    scene = scene_file(tmp_path, method)
    ref = runner.run_scene(load(scene), out=tmp_path / "ref", figures=False)
    out = tmp_path / "killed"
    proc = start(scene, out)
    kill_mid_run(proc, out, 1.2)
    assert output.read_summary(out)["status"] == "running"
    resumed = runner.run_scene(load(scene), out=out, mode="resume", figures=False)
    assert resumed["status"] == ref["status"] == "tau-end" and resumed["resumed"]
    strip = [{k: e[k] for k in ("tau", "mean_abs", "max_abs", "step", "kind", "file")} for e in ref["snapshots"]]
    assert [{k: e[k] for k in strip[0]} for e in resumed["snapshots"]] == strip
    for e in ref["snapshots"]:
        ref_field = output.read_field(tmp_path / "ref" / e["file"])
        np.testing.assert_array_equal(output.read_field(out / e["file"]), ref_field)
    assert resumed["steps"] == ref["steps"]


def test_two_runs_into_one_directory_give_one_refusal_and_one_complete_run(tmp_path):
    scene = scene_file(tmp_path, tau_end=1.5)
    out = tmp_path / "shared"
    a, b = start(scene, out), start(scene, out)
    (ra, ea), (rb, eb) = (p.communicate(timeout=120) for p in (a, b))
    codes = sorted([a.returncode, b.returncode])
    assert codes == [0, 2], (ea, eb)
    refusal = ea if a.returncode == 2 else eb
    assert "in use by PID" in refusal or "not empty" in refusal
    assert len(refusal.strip().splitlines()) == 1
    s = output.read_summary(out)
    assert s["status"] == "tau-end"
    assert [Path(e["file"]).name for e in s["snapshots"]] == sorted(p.name for p in (out / "fields").iterdir())


def test_a_write_failure_ends_as_failed_with_the_partial_file_removed(tmp_path):
    scene = scene_file(tmp_path, n=128, tau_end=0.5)
    out = tmp_path / "full"

    def small_files() -> None:  # a 100 kB file-size limit: the summary fits, a 128 x 128 field does not
        resource.setrlimit(resource.RLIMIT_FSIZE, (100_000, 100_000))

    proc = start(scene, out, preexec_fn=small_files)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 1 and "Traceback" not in err and "write failed" in err
    s = output.read_summary(out)
    assert s["status"] == "failed" and "too large" in s["failure"].lower()
    assert not list(out.rglob("*.tmp")) and not list((out / "fields").glob("*"))


def test_resume_accepts_the_same_scene_and_refuses_a_different_one_naming_it(tmp_path):
    scene = scene_file(tmp_path)
    out = tmp_path / "r"
    proc = start(scene, out)
    kill_mid_run(proc, out, 0.5)
    with pytest.raises(ResumeError, match=r"n: 48 recorded, 32 given"):
        runner.run_scene(load(scene, ["grid.n=32"]), out=out, mode="resume", figures=False)
    other = tmp_path / "empty"
    other.mkdir()
    with pytest.raises(Exception, match="not a run directory"):
        runner.run_scene(load(scene), out=other, mode="resume", figures=False)


def test_a_finished_run_is_not_resumed_and_a_second_run_is_refused_without_overwrite(tmp_path):
    scene = scene_file(tmp_path, tau_end=0.3)
    out = tmp_path / "done"
    runner.run_scene(load(scene, ["time.snapshots="]), out=out, figures=False)
    with pytest.raises(ResumeError, match="already ended"):
        runner.run_scene(load(scene, ["time.snapshots="]), out=out, mode="resume", figures=False)
    with pytest.raises(Exception, match="not empty"):
        runner.run_scene(load(scene, ["time.snapshots="]), out=out, figures=False)
    (out / "fields" / "stale.h5").write_bytes(b"x")
    s = runner.run_scene(load(scene, ["time.snapshots="]), out=out, figures=False, mode="overwrite")
    assert s["status"] == "tau-end" and not (out / "fields" / "stale.h5").exists()


def test_initial_data_from_a_saved_field(tmp_path):
    scene = scene_file(tmp_path, tau_end=0.3)
    first = runner.run_scene(load(scene, ["time.snapshots="]), out=tmp_path / "a", figures=False)
    saved = tmp_path / "a" / first["snapshots"][-1]["file"]
    same = runner.run_scene(load(scene, ["time.snapshots=", "initial.kind=file", f"initial.path={saved}"]),
                            out=tmp_path / "b", figures=False)  # fmt: skip
    np.testing.assert_array_equal(output.read_field(tmp_path / "b" / same["snapshots"][0]["file"]),
                                  output.read_field(saved))  # fmt: skip
    finer = runner.run_scene(load(scene, ["time.snapshots=", "initial.kind=file", f"initial.path={saved}",
                                          "grid.n=96"]), out=tmp_path / "c", figures=False)  # fmt: skip
    A96 = output.read_field(tmp_path / "c" / finer["snapshots"][0]["file"])
    assert A96.shape == (96, 96)
    assert np.max(np.abs(A96[::2, ::2] - output.read_field(saved))) < 1e-12
    with h5py.File(saved) as f:
        assert f.attrs["kind"] == "final"
    with pytest.raises(Exception, match="not a readable field file"):
        runner.run_scene(load(scene, ["initial.kind=file", f"initial.path={tmp_path / 'missing.h5'}",
                                      "time.snapshots="]), out=tmp_path / "d", figures=False)  # fmt: skip


def test_the_lock_file_names_the_holder_and_is_released_at_exit(tmp_path):
    scene = scene_file(tmp_path, tau_end=0.2)
    out = tmp_path / "lk"
    runner.run_scene(load(scene, ["time.snapshots="]), out=out, figures=False)
    assert (out / ".lock").read_text().strip() == str(os.getpid())
    runner.run_scene(load(scene, ["time.snapshots="]), out=out, figures=False, mode="overwrite")  # lock was released
