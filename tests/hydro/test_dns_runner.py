"""`shearband hydro2d SCENE`: a DNS run a user can trust.  A short scene end to end (files, attributes, figures),
one-line refusals, interrupts that end cleanly, a killed run that resumes to bit-identical fields.  Real
subprocesses where signals are involved.  The scenes are small (24^2, eps = 0.05: box 40 x 40, t = 80 per
0.2 of tau)."""

from __future__ import annotations

import argparse
import json
import signal
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from shearband.hydro import runner
from shearband.hydro.scene import DnsSceneError, load
from tests.conftest import interrupt_mid_run, kill_mid_run

SCENE = """
[scene]
name = "dns-lifecycle"
[physics]
nu0 = 0.2
eps = 0.05
[grid]
nx = 24
ny = 24
[time]
tau_end = {tau_end}
snapshots = {snapshots}
check_every = 0.01
checkpoint_every_tau = 0.02
[initial]
amplitude = 1e-3
seed = 5
modes = 6
max_wavenumber = 1
"""


def scene_file(tmp_path: Path, tau_end: float = 0.2, snapshots: str = "[0.05, 0.1]", extra: str = "") -> Path:
    path = tmp_path / f"dns-{tau_end:g}.toml"
    path.write_text(SCENE.format(tau_end=tau_end, snapshots=snapshots) + extra)
    return path


def start(scene: Path, out: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "shearband.hydro.runner", str(scene), "--out", str(out), *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip


def cli(*argv: str) -> int:
    p = argparse.ArgumentParser()
    runner.add_arguments(p)
    return runner.main(p.parse_args(list(argv)))


def test_a_short_scene_runs_end_to_end(tmp_path):
    out = tmp_path / "run"
    s = runner.run_scene(load(scene_file(tmp_path)), out=out)
    assert s["status"] == "tau-end" and s["not_reached"] == []
    kinds = [e["kind"] for e in s["snapshots"]]
    assert kinds == ["initial", "requested", "requested", "final"]
    assert [e["tau"] for e in s["snapshots"]] == pytest.approx([0.0, 0.05, 0.1, 0.2], abs=1e-12)
    assert {"fig_maps.png", "fig_profiles.png", "fig_xvariance.png"} <= {p.name for p in out.iterdir()}
    assert json.loads((out / "run.json").read_text())["scene"]["nu0"] == 0.2
    with h5py.File(out / s["snapshots"][2]["file"]) as f:
        assert f.attrs["tau"] == pytest.approx(0.1) and f.attrs["nu0"] == 0.2 and f.attrs["eps"] == 0.05
        assert f.attrs["Lx"] == f.attrs["Ly"] == 40.0 and f.attrs["Nx"] == 24 and f.attrs["scene"] == "dns-lifecycle"
        nu = np.array(f["nu"])
        np.testing.assert_allclose(np.array(f["profile"]), nu.mean(axis=1), atol=1e-15)
        np.testing.assert_allclose(np.array(f["x_variance"]), nu.var(axis=1), rtol=1e-9, atol=1e-20)
    ser = runner.read_series(out)
    assert ser["tau"][-1] == pytest.approx(0.2) and len(ser["tau"]) == 21
    assert np.all(ser["mass"] == ser["mass"][0])  # Eq. (1) in conservative form: the mass is exact
    assert ser["xvar_max"][-1] < ser["xvar_max"][0]  # the homogeneous shear state is stable at nu0 = 0.2


@pytest.mark.parametrize(
    "extra,sets,word",
    [
        ("[physics]\n", [], "not valid TOML"),  # a table twice
        ("[extra]\nx = 1\n", [], "unknown table [extra]"),
        ("", ["physics.nu0=0.3"], "not a settable key"),
        ("", ["grid.nx=25"], "grid.nx"),
        ("", ["grid.nx=ten"], "want an integer"),
        ("", ["time.snapshots=0.5"], "time.snapshots"),
        ("", ["time.dt=-1"], "time.dt"),
        ("", ["initial.field=velocity"], "initial.field"),
        ("", ["initial.amplitude=0.5"], "initial.amplitude"),
    ],
)
def test_bad_scenes_are_refused_with_one_line_and_exit_2(tmp_path, capsys, extra, sets, word):
    scene = scene_file(tmp_path, extra=extra)
    code = cli(str(scene), "--out", str(tmp_path / "o"), *[f"--set={s}" for s in sets])
    err = capsys.readouterr().err
    assert code == 2 and word in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not (tmp_path / "o").exists() or not any((tmp_path / "o").iterdir())


@pytest.mark.parametrize(
    "text,word",
    [
        ('name = "../up"', "plain file name"),
        ("nu0 = 0.8", "physics.nu0"),
        ('nu0 = "0.2"', "wrong type"),
        ("colour = 1", "unknown key"),
    ],
)
def test_bad_values_in_the_file_are_refused(tmp_path, text, word):
    key = text.split(" =")[0]
    body = SCENE.format(tau_end=0.2, snapshots="[]")
    lines = [line for line in body.splitlines() if not line.startswith(f"{key} =")]
    at = lines.index("[scene]" if key in ("name", "colour") else "[physics]") + 1
    lines.insert(at, text)
    path = tmp_path / "bad.toml"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(DnsSceneError, match=word.replace("[", r"\[")) as exc:
        load(path)
    assert "\n" not in str(exc.value)


def test_a_finished_run_is_neither_overwritten_silently_nor_resumed(tmp_path, capsys):
    scene = scene_file(tmp_path, tau_end=0.02, snapshots="[]")
    out = tmp_path / "done"
    assert cli(str(scene), "--out", str(out)) == 0
    assert cli(str(scene), "--out", str(out)) == 2 and "not empty" in capsys.readouterr().err
    assert cli(str(scene), "--resume", str(out)) == 2 and "already ended" in capsys.readouterr().err
    (out / "fields" / "stale.h5").write_bytes(b"x")
    assert cli(str(scene), "--out", str(out), "--overwrite") == 0 and not (out / "fields" / "stale.h5").exists()
    other = tmp_path / "plain"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    assert cli(str(scene), "--out", str(other), "--overwrite") == 2 and "not a run directory" in capsys.readouterr().err
    assert (other / "notes.txt").read_text() == "mine"


@pytest.mark.parametrize("sig,code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupt_ends_the_run_cleanly_with_its_state_saved(tmp_path, sig, code):
    out = tmp_path / "run"
    proc = start(scene_file(tmp_path, tau_end=20.0, snapshots="[0.01, 19.0]"), out)
    err = interrupt_mid_run(proc, out, 0.02, sig)
    assert proc.returncode == code
    assert "Traceback" not in err and "interrupted" in err and "--resume" in err
    s = runner.read_summary(out)
    assert s["status"] == "interrupted" and s["exit_status"] == code and s["signal"] == signal.Signals(sig).name
    last = s["snapshots"][-1]
    assert last["kind"] == "interrupted" and last["tau"] >= 0.02 and (out / last["file"]).exists()
    assert s["not_reached"] == [19.0]
    with h5py.File(out / runner.CHECKPOINT) as f:
        assert json.loads(f.attrs["state"])["integrator"]["step"] == last["step"]


def test_a_killed_run_resumes_to_bit_identical_fields(tmp_path):
    scene = scene_file(tmp_path, tau_end=0.3, snapshots="[0.05, 0.25]")
    ref = runner.run_scene(load(scene), out=tmp_path / "ref", figures=False)
    out = tmp_path / "killed"
    proc = start(scene, out)
    kill_mid_run(proc, out, 0.1)
    assert runner.read_summary(out)["status"] == "running"
    with pytest.raises(runner.ResumeError, match="nx: 24 recorded, 32 given"):
        runner.run_scene(load(scene, ["grid.nx=32"]), out=out, mode="resume", figures=False)
    resumed = runner.run_scene(load(scene), out=out, mode="resume", figures=False)
    assert resumed["status"] == ref["status"] == "tau-end" and resumed["resumed"]
    assert resumed["steps"] == ref["steps"]
    keys = ("tau", "t", "step", "kind", "file", "xvar_max", "profile_amp", "dnu_max")
    def strip(summary: dict) -> list[dict]:
        return [{k: e[k] for k in keys} for e in summary["snapshots"]]

    assert strip(resumed) == strip(ref)
    for e in ref["snapshots"]:
        with h5py.File(tmp_path / "ref" / e["file"]) as a, h5py.File(out / e["file"]) as b:
            for name in ("nu", "u", "w", "theta"):
                np.testing.assert_array_equal(np.array(a[name]), np.array(b[name]))
    with h5py.File(tmp_path / "ref" / runner.CHECKPOINT) as a, h5py.File(out / runner.CHECKPOINT) as b:
        np.testing.assert_array_equal(np.array(a["S"]), np.array(b["S"]))
    np.testing.assert_array_equal(runner.read_series(out)["xvar_max"], runner.read_series(tmp_path / "ref")["xvar_max"])
