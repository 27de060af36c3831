"""Monte Carlo campaigns (sil/campaign.py) on Dask distributed: the local cluster, a real
scheduler and worker started here on 127.0.0.1, resumption and a failing run."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from sil import campaign

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "sil/campaigns/smoke.toml"
# keys that depend on the machine's speed, not on the run
TIMING = {"wall_s", "task_wall_s", "sil_process_s"}


def run_campaign(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "sil.campaign", "--quiet", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=timeout)


def deterministic(df: pd.DataFrame) -> pd.DataFrame:
    return df.drop(columns=[c for c in df.columns if c in TIMING]).sort_values("run_id").reset_index(drop=True)


def test_parameters_come_from_seed_and_run_alone():
    camp, _, _ = campaign.load_campaign(SMOKE)
    a = [campaign.run_parameters(camp, k) for k in range(4)]
    b = [campaign.run_parameters(camp, k) for k in reversed(range(4))][::-1]  # any order, same draws
    assert a == b and a[0] != a[1]
    for p in a:
        assert 0.8 <= p["control.alpha"] <= 1.2 and 0.0 <= p["navigation.pos_err_km"] <= 0.005
        assert len(p["initial.deviation_km"]) == 3
    # an independent draw with numpy's documented seeding of (seed, k)
    rng = np.random.default_rng([camp.seed, 2])
    first = sorted(camp.vary)[0]  # control.alpha (uniform), drawn first
    assert first == "control.alpha" and a[2][first] == pytest.approx(float(rng.uniform([0.8], [1.2])[0]), rel=0)
    # each run's own random streams (navigation noise, message faults) differ between runs
    for key in ("faults.seed", "navigation.seed"):
        assert len({p[key] for p in a}) == 4


def test_a_varied_seed_is_the_campaigns_not_a_per_run_one(tmp_path):
    path = tmp_path / "seeded.toml"
    path.write_text(SMOKE.read_text().replace('base = "../scenarios/', f'base = "{SMOKE.parent.parent}/scenarios/')
                    + '\n[vary."faults.seed"]\ndist = "choice"\nvalues = [11, 12]\n')
    camp, _, _ = campaign.load_campaign(path)
    runs = [campaign.run_parameters(camp, k) for k in range(4)]
    assert {p["faults.seed"] for p in runs} <= {11, 12}
    assert len({p["navigation.seed"] for p in runs}) == 4


@pytest.mark.parametrize("text, needle", [
    ('[vary."control.alpah"]\ndist = "uniform"\nlow = 0.8\nhigh = 1.2\n', "vary.control.alpah: not a scenario field"),
    ('[vary."navigation.pos_err_km"]\ndist = "uniform"\nlow = 0.0\nhigh = 0.1\nunit = "m"\n',
     "unit 'm', but the field is in 'km'"),
    ('[vary."control.alpha"]\ndist = "uniform"\nlow = 1.2\nhigh = 0.8\n', "low <= high"),
    ('[vary."control.alpha"]\ndist = "gauss"\nmean = 1.0\n', "vary.control.alpha"),
    ('bogus = 1\n', "bogus"),
])
def test_bad_campaign_files_exit_2_naming_the_field(tmp_path, text, needle):
    path = tmp_path / "c.toml"
    path.write_text(f'name = "c"\nbase = "{ROOT}/sil/scenarios/paper.toml"\nruns = 2\n' + text)
    proc = run_campaign("--campaign", str(path), "--out", str(tmp_path / "out"))
    assert proc.returncode == 2 and needle in proc.stderr and "Traceback" not in proc.stderr, proc.stderr


@pytest.fixture(scope="module")
def local_smoke(tmp_path_factory):
    out = tmp_path_factory.mktemp("camp") / "local"
    proc = run_campaign("--campaign", str(SMOKE), "--out", str(out), "--workers", "2")
    assert proc.returncode == 0, proc.stderr
    return out, pd.read_parquet(out / "runs.parquet"), json.loads((out / "campaign.json").read_text())


def test_local_smoke_campaign(local_smoke):
    out, df, meta = local_smoke
    assert sorted(df["run_id"]) == [0, 1, 2, 3] and df["error"].isna().all()
    assert meta["engine"] == "dask" and meta["workers"] == 2 and meta["failures"] == 0 and meta["complete"]
    assert meta["scheduler"].startswith("tcp://127.0.0.1:")
    for col in ("in.control.alpha", "in.initial.deviation_km", "delta_v_mps_per_year", "max_ellipsoid_level",
                "outside_onboard_ellipsoid"):
        assert col in df.columns
    assert (df["steps"] == 144).all() and (df["outside_onboard_ellipsoid"] == 0).all()
    camp, _, _ = campaign.load_campaign(SMOKE)
    for _, row in df.iterrows():  # each row's inputs are its run's draws
        assert row["in.control.alpha"] == campaign.run_parameters(camp, int(row["run_id"]))["control.alpha"]
    assert "| dV (m/s per year) | 4 |" in (out / "report.md").read_text()
    assert (out / "campaign.png").stat().st_size > 20000


def test_one_run_alone_is_the_campaigns_run(local_smoke, tmp_path):
    _, df, _ = local_smoke
    proc = run_campaign("--campaign", str(SMOKE), "--out", str(tmp_path / "one"), "--workers", "1", "--only", "2")
    assert proc.returncode == 0, proc.stderr
    one = deterministic(pd.read_parquet(tmp_path / "one" / "runs.parquet"))
    want = deterministic(df[df["run_id"] == 2])
    pd.testing.assert_frame_equal(one, want)


def test_resume_runs_only_what_is_missing(local_smoke, tmp_path):
    import shutil
    src, df, _ = local_smoke
    out = tmp_path / "resume"
    shutil.copytree(src, out)
    (out / "runs" / "00001.json").unlink()  # as if the campaign had stopped before run 1 came back
    (out / "runs.parquet").unlink()
    proc = run_campaign("--campaign", str(SMOKE), "--out", str(out), "--workers", "1")
    assert proc.returncode == 0, proc.stderr
    meta = json.loads((out / "campaign.json").read_text())
    assert (meta["executed"], meta["skipped"], meta["done"]) == (1, 3, 4)
    pd.testing.assert_frame_equal(deterministic(pd.read_parquet(out / "runs.parquet")), deterministic(df))


def test_a_failing_run_is_recorded_and_the_campaign_goes_on(tmp_path):
    path = tmp_path / "fail.toml"
    path.write_text(f'name = "fail"\nbase = "{ROOT}/sil/scenarios/paper.toml"\nruns = 4\nseed = 3\n'
                    'duration_days = 0.02\n[vary."control.alpha"]\ndist = "choice"\nvalues = [1.0, 5.0]\n')
    camp, _, _ = campaign.load_campaign(path)
    bad = [k for k in range(4) if campaign.run_parameters(camp, k)["control.alpha"] == 5.0]
    assert 0 < len(bad) < 4  # this seed draws both
    proc = run_campaign("--campaign", str(path), "--out", str(tmp_path / "out"), "--workers", "2")
    assert proc.returncode == 1, proc.stderr  # some runs failed
    df = pd.read_parquet(tmp_path / "out" / "runs.parquet")
    failed = sorted(df[df["error"].notna()]["run_id"])
    assert failed == bad
    assert all("control.alpha [--alpha]: must be within [0.8, 1.2]" in e for e in df[df["error"].notna()]["error"])
    assert df[df["error"].isna()]["steps"].eq(29).all()


def _wait_file(path: Path, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if path.exists() and path.stat().st_size > 0:
            return True
        time.sleep(0.1)
    return False


def test_distributed_scheduler_and_worker_give_the_local_results(local_smoke, tmp_path):
    """A real `dask scheduler` and `dask worker` on 127.0.0.1, started and stopped here (by their
    own process ids, bounded in time): the per-run results equal the local cluster's."""
    _, df, _ = local_smoke
    sched_file = tmp_path / "scheduler.json"
    dask = str(Path(sys.executable).parent / "dask")
    procs = []
    try:
        procs.append(subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                       "--scheduler-file", str(sched_file)], stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL, cwd=ROOT))
        assert _wait_file(sched_file, 60), "scheduler did not start"
        address = json.loads(sched_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        procs.append(subprocess.Popen([dask, "worker", address, "--nworkers", "1", "--nthreads", "1",
                                       "--host", "127.0.0.1", "--no-dashboard", "--no-nanny"],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT))
        out = tmp_path / "dist"
        proc = run_campaign("--campaign", str(SMOKE), "--out", str(out), "--scheduler", address, timeout=600)
        assert proc.returncode == 0, proc.stderr
        meta = json.loads((out / "campaign.json").read_text())
        assert meta["scheduler"] == address and meta["workers"] == 1
        pd.testing.assert_frame_equal(deterministic(pd.read_parquet(out / "runs.parquet")), deterministic(df))
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
                try:
                    p.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    os.kill(p.pid, signal.SIGKILL)
                    p.wait(timeout=10)


@pytest.mark.verify  # 80 s; the resume alone is test_resume_runs_only_what_is_missing
def test_an_interrupted_campaign_resumes(tmp_path):
    """Ctrl-C (SIGINT to the process group: the client, the local workers and their runs) after
    the first run came back: exit 130, the runs done kept, none half-done recorded; a re-run into
    the same folder does the rest only."""
    out = tmp_path / "cut"
    proc = subprocess.Popen([sys.executable, "-m", "sil.campaign", "--quiet", "--campaign", str(SMOKE), "--out",
                             str(out), "--workers", "1"], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not list((out / "runs").glob("*.json")):
            time.sleep(0.1)
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(10)
    assert proc.returncode == 130, err
    kept = sorted(int(p.stem) for p in (out / "runs").glob("*.json"))
    assert 1 <= len(kept) < 4
    for p in (out / "runs").glob("*.json"):
        assert json.loads(p.read_text())["summary"]["complete"] is True  # no cut-short run kept as done
    again = run_campaign("--campaign", str(SMOKE), "--out", str(out), "--workers", "1")
    assert again.returncode == 0, again.stderr
    meta = json.loads((out / "campaign.json").read_text())
    assert (meta["skipped"], meta["executed"], meta["done"]) == (len(kept), 4 - len(kept), 4)
