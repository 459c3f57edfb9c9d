"""Sweeps: validated sweep files, tasks on Dask, a content-addressed cache, one table and one figure."""

import argparse
import io
import logging
import math
import shutil
from pathlib import Path

import pandas as pd
import pytest

from shearband.studies import sweep, tasks

COEFFS = """
[sweep]
name = "tiny"
command = "coefficients"
[fixed]
theta0 = 1
[axes]
nu0 = {nu0}
[plot]
x = "nu0"
y = ["sigma_c", "D"]
"""
POINTS = "[0.1, 0.2, 0.3, 0.8]"


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=logging.ERROR
        ) as cluster,
        Client(cluster) as c,
    ):
        yield c


def write(folder: Path, text: str, name: str = "sweep.toml") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(text)
    return path


def quiet() -> io.StringIO:
    return io.StringIO()


@pytest.fixture(scope="module")
def first(client, tmp_path_factory):
    """The tiny coefficients sweep (one invalid density), run once on the two-process cluster."""
    folder = tmp_path_factory.mktemp("tiny")
    s = sweep.load(write(folder, COEFFS.format(nu0=POINTS)))
    rep = sweep.run_sweep(s, out=folder / "out", client=client, stream=quiet())
    return s, folder / "out", rep


def copy_of(out: Path, tmp_path: Path) -> Path:
    return Path(shutil.copytree(out, tmp_path / "out"))


def test_an_invalid_point_is_recorded_as_failed_with_its_one_line_error_and_the_others_succeed(first):
    _, _, rep = first
    t = rep.table.set_index("nu0")
    assert rep.executed == 4 and rep.cached == 0 and (rep.ok, rep.failed) == (3, 1)
    assert list(t["status"]) == ["ok", "ok", "ok", "failed"]
    err = t.loc[0.8, "error"]
    assert err.startswith("ParameterError: nu0 = 0.8 is outside the valid range") and "\n" not in err
    assert t.loc[[0.1, 0.2, 0.3], "error"].isna().all()
    assert t.loc[[0.1, 0.2, 0.3], "sigma_c"].notna().all() and math.isnan(t.loc[0.8, "sigma_c"])


def test_a_rerun_executes_no_task_needs_no_cluster_and_returns_the_same_table(first):
    s, out, rep = first
    again = sweep.run_sweep(s, out=out, scheduler="tcp://127.0.0.1:9", stream=quiet())  # nothing listens there
    assert (again.executed, again.cached) == (0, 4)
    pd.testing.assert_frame_equal(again.table, rep.table)
    pd.testing.assert_frame_equal(sweep.read_table(out), rep.table)


def test_a_changed_axis_executes_only_the_new_points(first, tmp_path):
    _, out, rep = first
    out = copy_of(out, tmp_path)
    s = sweep.load(write(tmp_path, COEFFS.format(nu0="[0.1, 0.2, 0.25, 0.3, 0.4]")))
    new = sweep.run_sweep(s, out=out, workers=0, stream=quiet())
    assert (new.executed, new.cached) == (2, 3)
    assert list(new.table["nu0"]) == [0.1, 0.2, 0.25, 0.3, 0.4]
    old = rep.table.set_index("nu0").loc[[0.1, 0.2, 0.3]]
    pd.testing.assert_frame_equal(new.table.set_index("nu0").loc[[0.1, 0.2, 0.3], old.columns], old)


def test_failed_tasks_are_rerun_only_with_retry_failed(first, tmp_path):
    s, out, _ = first
    out = copy_of(out, tmp_path)
    assert sweep.run_sweep(s, out=out, workers=0, stream=quiet()).executed == 0
    retried = sweep.run_sweep(s, out=out, workers=0, retry_failed=True, stream=quiet())
    assert (retried.executed, retried.failed) == (1, 1)


def test_the_table_has_every_parameter_the_bookkeeping_and_the_result_fields_with_stable_dtypes(first):
    _, out, _ = first
    t = pd.read_parquet(out / "results.parquet")
    assert list(t.columns[:6]) == ["nu0", "theta0", "status", "error", "wall_s", "key"]
    assert {"q_c", "sigma_c", "dsigma_dq", "D", "beta_bar", "gamma_bar", "gap_ok"} <= set(t.columns)
    assert "result_nu0" not in t.columns  # the echoed parameters equal the inputs: not repeated
    assert t["nu0"].dtype == "float64" and t["theta0"].dtype == "float64" and list(t["theta0"]) == [1.0] * 4
    assert t["wall_s"].dtype == "float64" and t["sigma_c"].dtype == "float64"
    for col in ("status", "error", "key"):
        assert pd.api.types.is_string_dtype(t[col])
    assert t["gap_ok"].dtype == "boolean" and t["gap_ok"].isna().sum() == 1
    assert t["key"].str.fullmatch("[0-9a-f]{16}").all() and t["key"].is_unique
    assert sorted(p.stem for p in (out / "cache").glob("*.json")) == sorted(t["key"])


def test_the_figure_is_written(first):
    import matplotlib.image

    _, _, rep = first
    assert rep.figure_path == rep.out / "tiny.png"
    img = matplotlib.image.imread(rep.figure_path)
    assert img.shape[0] > 400 and img.shape[1] > 600
    assert not list(rep.out.glob(".*.tmp"))


def test_axes_expand_to_a_product_with_zipped_axes_and_spaced_values():
    doc = {
        "sweep": {"name": "s", "command": "hydro1d", "zip": [["nu0", "eps"]]},
        "fixed": {"N": 16},
        "axes": {
            "nu0": {"linspace": [0.1, 0.3, 3]},
            "t_end": [1, 2],
            "eps": {"logspace": [1e-3, 1e-1, 3]},
        },
    }
    s = sweep.from_dict(doc)
    assert s.axes["nu0"] == (0.1, 0.2, 0.3) and s.axes["eps"] == (0.001, 0.01, 0.1) and s.axes["t_end"] == (1.0, 2.0)
    got = [(p["nu0"], p["eps"], p["t_end"], p["N"]) for p in s.tasks()]
    assert got == [(nu, ep, t, 16) for nu, ep in [(0.1, 0.001), (0.2, 0.01), (0.3, 0.1)] for t in (1.0, 2.0)]
    assert s.plot.x == "nu0" and s.plot.y == ("abs_A_final",)


H = "[sweep]\nname='x'\ncommand='hydro1d'\n"  # the head of a hydro1d sweep
C = "[sweep]\nname='x'\ncommand='coefficients'\n"  # the head of a coefficients sweep
BAD = [
    (C + "foo=1\n[axes]\nnu0=[0.1]", "unknown key sweep.foo"),
    (C + "[axis]\nnu0=[0.1]", "unknown table [axis]"),
    ("[sweep]\nname='x'\ncommand='solve'\n[axes]\nnu0=[0.1]", "sweep.command = 'solve': want one of"),
    ("[sweep]\ncommand='coefficients'\n[axes]\nnu0=[0.1]", "missing sweep.name"),
    ("[sweep]\nname='a/b'\ncommand='coefficients'\n[axes]\nnu0=[0.1]", "without '/'"),
    (C + "[axes]\nnu00=[0.1]", "unknown parameter axes.nu00 for command"),
    (C + "[axes]\nnu0=['a']", "axes.nu0[0] = 'a': want a finite number"),
    (C + "[axes]\nnu0=[]", "axes.nu0 is empty"),
    (C + "[axes]\nnu0=[0.1, 0.1]", "repeats the value 0.1"),
    (C + "[axes]\nnu0={linspace=[0.1, 0.2]}", "want [start, stop, num]"),
    (C + "[axes]\nnu0={linspce=[0.1, 0.2, 3]}", "axes.nu0: want a list"),
    (C + "[axes]\nnu0={logspace=[0, 1, 3]}", "must be > 0"),
    (H + "[axes]\nN={linspace=[8, 16, 2]}", "wants int values"),
    (H + "[axes]\nnu0=[0.1]\nN=[16.5]", "axes.N[0] = 16.5: want an integer"),
    (C + "[fixed]\ntheta0=1\n[axes]\ntheta0=[1]", "both in [fixed]"),
    (C + "[axes]\ntheta0=[1]", "missing parameter nu0"),
    (C + "[fixed]\nnu0=0.2", "[axes] is empty"),
    (C + "zip=[['nu0','eps']]\n[axes]\nnu0=[0.1,0.2]\neps=[0.1]", "equal lengths"),
    (C + "[axes]\nnu0=[0.1]\n[plot]\nx='eps'", "plot.x = 'eps': want an axis"),
    (C + "[axes]\nnu0=[0.1]\n[plot]\nlogy=1", "plot.logy = 1 has the wrong"),
    ("[sweep]\nname='x'\ncommand='run'\n[axes]\n'grid.n'=[16]", "missing parameter scene"),
    ("[sweep\nname='x'", "not valid TOML"),
]


@pytest.mark.parametrize("text, message", BAD, ids=[m for _, m in BAD])
def test_a_bad_sweep_file_is_a_one_line_error(tmp_path, text, message):
    with pytest.raises(sweep.SweepError) as exc:
        sweep.load(write(tmp_path, text))
    assert message in str(exc.value) and "\n" not in str(exc.value)


def parse(*argv: str) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="shearband sweep")
    sweep.add_arguments(p)
    return p.parse_args(argv)


def test_the_command_line_refuses_a_bad_sweep_file_in_one_line_with_status_2(tmp_path, capsys):
    path = write(tmp_path, "[sweep]\nname='x'\ncommand='coefficients'\n[axes]\nnu0=[0.1]\nbogus=[1]")
    assert sweep.main(parse(str(path), "--workers", "0")) == 2
    err = capsys.readouterr().err
    assert err.startswith("shearband sweep: error: unknown parameter axes.bogus") and err.count("\n") == 1


def test_the_command_line_runs_on_an_existing_scheduler(client, tmp_path, capsys):
    path = write(tmp_path, COEFFS.format(nu0="[0.15, 0.35]"))
    out = tmp_path / "out"
    assert sweep.main(parse(str(path), "--scheduler", client.scheduler.address, "--out", str(out))) == 0
    assert capsys.readouterr().out.split() == ["table", str(out / "results.parquet"), "figure", str(out / "tiny.png")]
    assert list(sweep.read_table(out)["status"]) == ["ok", "ok"]


def test_a_tiny_hydro1d_sweep_in_process_measures_the_slow_linear_rate(tmp_path):
    text = """
    [sweep]
    name = "h"
    command = "hydro1d"
    [fixed]
    nu0 = 0.2
    t_end = 5.0
    [axes]
    N = [15, 16]
    """
    rep = sweep.run_sweep(sweep.load(write(tmp_path, text)), out=tmp_path / "out", workers=0, stream=quiet())
    assert rep.table["N"].dtype == "int64"
    t = rep.table.set_index("N")
    assert t.loc[15, "status"] == "failed" and "N=15: must be even" in t.loc[15, "error"]
    assert t.loc[16, "status"] == "ok"
    row = t.loc[16]
    assert row["abs_A_final"] < row["abs_A_initial"]
    assert row["growth_rate_final"] == pytest.approx(row["slow_eigenvalue_re"], rel=1e-4)
    assert row["result_status"] == "ok" and rep.figure_path.is_file()


SCENE = """
[scene]
name = "tiny-band"
model = "cubic"
[physics]
nu0 = 0.2
eps = 0.01
[grid]
n = 32
[time]
dtau = 1e-4
tau_end = 0.01
[initial]
kind = "random-sines"
amplitude = 0.01
seed = 20120516
max_wavenumber = 4
[coefficients]
source = "explicit"
sigma_c = 5.0
D = 0.05
beta_bar = -1.0
gamma_bar = 0.0
D1 = 0.6
D2 = 0.1
"""


def test_a_run_sweep_of_a_scene_reruns_when_the_scene_file_changes(tmp_path):
    scene = write(tmp_path, SCENE, "scene.toml")
    text = f"""
    [sweep]
    name = "r"
    command = "run"
    [fixed]
    scene = "{scene}"
    "grid.n" = 16
    [axes.time]
    tau_end = [0.002, 0.004]
    """
    s = sweep.load(write(tmp_path, text))
    rep = sweep.run_sweep(s, out=tmp_path / "out", workers=0, stream=quiet())
    assert list(rep.table["status"]) == ["ok", "ok"], list(rep.table["error"])
    assert list(rep.table["tau_final"]) == pytest.approx([0.002, 0.004]) and rep.table["final_max_abs"].gt(0).all()
    assert sweep.run_sweep(s, out=tmp_path / "out", workers=0, stream=quiet()).executed == 0
    scene.write_text(scene.read_text().replace("seed = 20120516", "seed = 7"))
    assert sweep.run_sweep(s, out=tmp_path / "out", workers=0, stream=quiet()).executed == 2


def test_the_code_version_covers_the_modules_a_command_imports():
    assert {"solver/landau.py", "generated/layering.py", "studies/tasks.py"} <= set(
        tasks.get("coefficients").source_files())
    assert "hydro/hydro1d.py" in tasks.get("hydro1d").source_files()
    own = set(tasks._closure(("shearband.studies.sweep",)))  # follows `from . import` and absolute imports
    assert {"studies/sweep.py", "studies/tasks.py", "rundir/errors.py"} <= own
    params = {"nu0": 0.2}
    assert sweep.task_key("coefficients", params, "a") != sweep.task_key("coefficients", params, "b")
    assert sweep.task_key("coefficients", {"nu0": 0.2}, "a") == sweep.task_key("coefficients", params, "a")


def test_progress_off_a_terminal_stays_short(tmp_path):
    text = COEFFS.format(nu0="{linspace = [0.05, 0.65, 40]}")
    stream = quiet()
    sweep.run_sweep(sweep.load(write(tmp_path, text)), out=tmp_path / "out", workers=0, stream=stream, tty=False)
    lines = stream.getvalue().splitlines()
    assert len(lines) == 12 and lines[-1].startswith("sweep tiny: 40 tasks (40 run, 0 cached): 40 ok, 0 failed")
