"""sil.run's inputs, output folders and interrupts (issue: inputs, outputs and reports a user can
trust): every bad input exits 2 before anything runs, naming the field or flag, with no
traceback; a run replaces its output folder whole; two runs never share one; SIGINT / SIGTERM
end a run at a step with its outputs marked incomplete."""
from __future__ import annotations

import fcntl
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import BOX_FORCES

ROOT = Path(__file__).resolve().parents[2]


def sil(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "sil.run", "--quiet", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=timeout)


def scenario(tmp_path, text, name="inputs"):
    path = tmp_path / f"{name}.toml"
    path.write_text(f'name = "{name}"\n' + text)
    return str(path)


# Values only the flight software can judge (its design) are asked of it before the run: the
# message names the scenario field, not only the node's flag. Each of these crashed the runner or
# ran into a node that exited at start.
@pytest.mark.parametrize("text, needle", [
    ("[control]\nalpha = 2.0\n", "control.alpha [--alpha]: must be within [0.8, 1.2]"),
    ("[control]\nlambda_deg = 500.0\n", "control.lambda_deg [--lambda-deg]: must be within [-180, 180]"),
    ("[control]\nperiod_s = 6000.0\n", "shorten control.period_s"),
    ("[control]\nperiod_s = inf\n", "control.period_s: must be finite"),
    ("[control]\nperiod_s = 1e-9\n", "at most 5e+06"),   # 8.6e13 steps: a 31 TiB recorder before
    ("duration_days = inf\n", "scenario.duration_days: must be finite"),
    ("duration_days = 1e-9\n", "no step to run"),
    ('[control]\nlaw = "box"\nbox_lon_deg = 2.0\n' + BOX_FORCES, "control.box_lon_deg [--box-lon-deg]"),
    ("[initial]\ndeviation_km = [nan, 0.0, 0.0]\n", "initial.deviation_km: must be finite"),
    # found by the red team: each was an exit 3 (a traceback), a run that failed later, or a
    # refusal that blamed another field
    ("duration_days = 1e308\n", "scenario.duration_days: Input should be less than or equal to 36525"),
    ("[control]\nperiod_s = 1e-320\n", "at most 5e+06"),
    ("[forces]\ncr = 1e308\n", "forces.cr: Input should be less than or equal to 2"),
    ("[faults]\nseed = -1\n", "faults.seed: Input should be greater than or equal to 0"),
    ("[control]\nalphas = [1.0, 1.0000001]\n", "control.alphas: two values share a folder"),
    ('[control]\nlaw = "box"\n[navigation]\nlatency_s = 2.0\n' + BOX_FORCES, "default: navigation.latency_s) [--max-fix-age-s]: must be within [0, T] (one control period), and 0 under the box law"),
    ("[navigation]\npos_err_km = 1e308\n", "navigation.pos_err_km: Input should be less than or equal to 100"),
    ("[initial]\ndeviation_km = [-42164.0, 0.0, 0.0]\n", "initial.deviation_km: Input should be greater than"),
    ('epoch = "2100-01-01T00:00:00Z"\n[forces]\nsun = true\n', "outside the ephemeris (DE421"),
    ('epoch = "2053-10-01T00:00:00Z"\nduration_days = 30.0\n[forces]\nmoon = true\n',
     "at t = 2592000 s (the run spans 2053-10-01 + 30 days)"),
])
def test_bad_scenario_values_exit_2_naming_the_field(tmp_path, text, needle):
    out = tmp_path / "new" / "a" / "out"
    proc = sil("--scenario", scenario(tmp_path, text), "--out", str(out))
    assert proc.returncode == 2, proc.stderr
    assert needle in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "new").exists()  # nothing ran, nothing written, no folder made


@pytest.mark.parametrize("args, needle", [
    (["--period-s", "6000"], "shorten control.period_s (or --period-s)"),
    (["--duration-days", "1e-9"], "--duration-days: 1e-09 days is less than one control period"),
    (["--reply-timeout-s", "0"], "--reply-timeout-s"),
    (["--kill-node-at-step", "-1"], "--kill-node-at-step: a step >= 0"),
    (["--inject-malformed", "-2"], "--inject-malformed: a count in 0..100000"),
    (["--period-s", "1e-9"], "at most 5e+06"),
    (["--period-s", "1e-320"], "at most 5e+06"),       # overflowed the step count (exit 3)
    (["--duration-days", "1e308"], "at most 5e+06"),
    (["--duration-days", "0.0004"], "less than one control period"),  # 35 s: rounded to one step
    (["--reply-timeout-s", "1e-320"], "--reply-timeout-s: in [0.01, 3600] s"),
    (["--spin-us", "5", "--transport", "udpm"], "--spin-us: only with --transport tcpq"),
])
def test_bad_run_flags_exit_2_naming_the_flag(tmp_path, args, needle):
    proc = sil("--scenario", "sil/scenarios/paper.toml", "--out", str(tmp_path / "out"), *args)
    assert proc.returncode == 2 and needle in proc.stderr and "Traceback" not in proc.stderr, proc.stderr
    assert not (tmp_path / "out").exists()


def test_output_paths_are_checked_before_the_run(tmp_path):
    a_file = tmp_path / "a_file"
    a_file.write_text("x")
    other = tmp_path / "someone_elses"
    other.mkdir()
    (other / "thesis.tex").write_text("keep me")
    legacy = tmp_path / "legacy"  # a summary.json beside a user's files: not a run's folder
    (legacy / "data").mkdir(parents=True)
    (legacy / "summary.json").write_text("{}")
    (legacy / "thesis.tex").write_text("keep me")
    (tmp_path / "dangling").symlink_to(tmp_path / "nowhere")
    cases = [
        (str(legacy), "a folder with other files in it"),
        (str(tmp_path / "dangling"), "is a symbolic link"),
        (str(tmp_path / ("c" * 300)), "a folder name of at most"),
        (str(a_file), "is a file, not a folder"),
        (str(a_file / "below"), "which is a file"),
        ("/proc/gss_sil_out", "cannot write in /proc"),   # unwritable even as root
        ("", "--out: an empty path"),                      # it meant out/paper and overwrote it
        (str(other), "a folder with other files in it"),   # never replace a folder we did not write
    ]
    for out, needle in cases:
        proc = sil("--scenario", "sil/scenarios/paper.toml", "--out", out, "--duration-days", "0.01")
        assert proc.returncode == 2 and needle in proc.stderr and "Traceback" not in proc.stderr, (out, proc.stderr)
    assert (other / "thesis.tex").read_text() == "keep me" and sorted(p.name for p in other.iterdir()) == ["thesis.tex"]
    assert sorted(p.name for p in legacy.iterdir()) == ["data", "summary.json", "thesis.tex"]


def test_a_run_folder_never_holds_another_run_or_the_scenario(tmp_path):
    run = tmp_path / "R"
    assert sil("--scenario", "sil/scenarios/paper.toml", "--out", str(run), "--duration-days", "0.01").returncode == 0
    nested = sil("--scenario", "sil/scenarios/paper.toml", "--out", str(run / "sub"), "--duration-days", "0.01")
    assert nested.returncode == 2 and "inside the run folder" in nested.stderr
    mine = run / "my.toml"
    mine.write_text((ROOT / "sil/scenarios/paper.toml").read_text())
    proc = sil("--scenario", str(mine), "--out", str(run), "--duration-days", "0.01")
    assert proc.returncode == 2 and "holds the scenario file" in proc.stderr and mine.exists()


def test_a_run_replaces_its_folder_whole(tmp_path):
    """A re-run of another scenario into the same folder leaves none of the first run's files
    (paper writes linear_residual.png, perturbed_30d does not)."""
    out = tmp_path / "same"
    first = sil("--scenario", "sil/scenarios/paper.toml", "--out", str(out), "--duration-days", "0.02")
    assert first.returncode == 0, first.stderr
    assert (out / "linear_residual.png").exists()
    second = sil("--scenario", "sil/scenarios/perturbed_30d.toml", "--out", str(out), "--duration-days", "0.02")
    assert second.returncode == 0, second.stderr
    assert not (out / "linear_residual.png").exists()
    s = json.loads((out / "summary.json").read_text())
    assert s["scenario"] == "perturbed_30d" and s["complete"] is True and s["out"] == str(out)
    # nothing left beside it but the lock: no staging or old folder
    assert sorted(p.name for p in tmp_path.iterdir()) == [".same.lock", "same"]
    assert "LCM error" not in (out / "node.log").read_text()  # a clean stop says nothing of the kind


def test_a_second_run_into_a_locked_folder_is_refused(tmp_path):
    out = tmp_path / "busy"
    fd = os.open(tmp_path / ".busy.lock", os.O_RDWR | os.O_CREAT)
    fcntl.flock(fd, fcntl.LOCK_EX)  # as a run in progress holds it
    try:
        proc = sil("--scenario", "sil/scenarios/paper.toml", "--out", str(out), "--duration-days", "0.01")
    finally:
        os.close(fd)
    assert proc.returncode == 2 and "another run is writing into it" in proc.stderr
    assert not out.exists()


@pytest.mark.parametrize("sig, status, transport", [(signal.SIGINT, 130, "tcpq"), (signal.SIGTERM, 143, "tcpq"),
                                                    (signal.SIGINT, 130, "udpm")])  # udpm's wait crashed on it
def test_an_interrupted_run_ends_at_a_step_and_says_so(tmp_path, sig, status, transport):
    """Ctrl-C (SIGINT to the terminal's process group) or SIGTERM to the runner: the run stops at a
    step, writes the steps done, marks them incomplete, replaces the earlier run's folder and
    exits 128 + the signal; no traceback."""
    out = tmp_path / "cut"
    earlier = sil("--scenario", "sil/scenarios/paper.toml", "--out", str(out), "--duration-days", "0.02")
    assert earlier.returncode == 0 and (out / "linear_residual.png").exists()
    # 300 days of the box law: minutes of work, so the signal comes mid-run
    proc = subprocess.Popen([sys.executable, "-m", "sil.run", "--scenario", "sil/scenarios/station_keeping_1y.toml",
                             "--duration-days", "300", "--out", str(out), "--transport", transport], cwd=ROOT,
                            stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not list(tmp_path.glob(".cut.partial.*/sil.lcmlog")):
            time.sleep(0.1)
        time.sleep(2.0)
        sent = time.monotonic()
        if sig == signal.SIGINT:
            os.killpg(proc.pid, sig)  # what the terminal does on Ctrl-C
        else:
            proc.send_signal(sig)
        _, err = proc.communicate(timeout=60)
        took = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(10)
    assert proc.returncode == status, err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err
    s = json.loads((out / "summary.json").read_text())
    assert s["complete"] is False and s["interrupted"] == sig.name
    assert 0 < s["steps"] < s["steps_planned"] == 432000
    assert s["errors"] in ([f"interrupted by {sig.name} before step {s['steps']}"],
                           [f"interrupted by {sig.name} at step {s['steps']}"])
    rows = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1, ndmin=2)
    assert rows.shape[0] == s["steps"] and np.all(np.isfinite(rows[:, :10]))
    assert "**INCOMPLETE**" in (out / "report.md").read_text()
    assert not (out / "linear_residual.png").exists()  # the earlier run's files are gone
    assert took < 30  # bounded (the outputs of ~30 days take a few seconds to write)


def test_event_log_is_stamped_with_simulated_time(tmp_path):
    """sil.lcmlog's event times are the epoch plus the simulated time: lcm-logplayer replays a
    run at simulated speed."""
    import lcm

    from sil.scenario import load

    out = tmp_path / "log"
    proc = sil("--scenario", "sil/scenarios/paper.toml", "--out", str(out), "--duration-days", "0.01")
    assert proc.returncode == 0, proc.stderr
    epoch_us = int(round(load(ROOT / "sil/scenarios/paper.toml").epoch.timestamp() * 1e6))
    stamps = {}
    for ev in lcm.EventLog(str(out / "sil.lcmlog"), "r"):
        if ev.channel == "GSS_STATE":
            stamps.setdefault(len(stamps), ev.timestamp)
    assert len(stamps) == 14  # 0.01 day at 60 s
    assert [stamps[k] - epoch_us for k in range(14)] == [k * 60_000_000 for k in range(14)]
    # the documented decoding example reads the same log with the generated types
    ex = subprocess.run([sys.executable, "examples/read_lcmlog.py", str(out / "sil.lcmlog"), "--every", "7"],
                        cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert ex.returncode == 0, ex.stderr
    lines = ex.stdout.splitlines()
    assert lines[-1] == "messages: GSS_STATE 14, GSS_COMMAND 14, GSS_TELEMETRY 14"
    assert [ln.split()[:2] for ln in lines[1:-1]] == [["0", "2026-03-20T00:00:00+00:00"],
                                                      ["7", "2026-03-20T00:07:00+00:00"]]


def test_node_accepts_allow_host_multicast():
    """--allow-host-multicast is a flag gss-node knows (its help names it); checked in --pipe mode,
    which opens no LCM at all."""
    proc = subprocess.run([str(ROOT / "build/bin/gss-node"), "--allow-host-multicast", "--pipe"],
                          stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=30)
    assert proc.returncode == 0 and proc.stdout.startswith("gss-node-pipe 1 "), proc.stderr


def _interrupt(args, sig, wait_glob=None, after_s=0.0):
    proc = subprocess.Popen([sys.executable, "-m", "sil.run", "--quiet", *args], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while wait_glob is not None and time.monotonic() < deadline and not list(Path("/").glob(wait_glob[1:])):
            time.sleep(0.02)
        time.sleep(after_s)
        os.killpg(proc.pid, sig)
        _, err = proc.communicate(timeout=90)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(10)
    return proc.returncode, err


def test_an_interrupted_sweep_exits_130(tmp_path):
    """A signal while the first alpha's outputs are written stops the sweep: exit 130, not 0."""
    out = tmp_path / "PA"
    rc, err = _interrupt(["--scenario", "sil/scenarios/paper_alpha.toml", "--duration-days", "1", "--out", str(out)],
                         signal.SIGINT, wait_glob=str(tmp_path / ".PA.partial.*" / "alpha_0.8" / "trajectory.csv"))
    assert rc == 130 and "Traceback" not in err, err
    s = json.loads((out / "summary.json").read_text())
    assert s["complete"] is False and s["interrupted"] == "SIGINT" and len(s["runs"]) < s["runs_planned"] == 3
    assert "**INCOMPLETE**" in (out / "report.md").read_text()


@pytest.mark.parametrize("after_s", [0.2, 1.2])
def test_a_signal_during_start_up_exits_quietly(tmp_path, after_s):
    """During the imports and the checks (before the run's own handler): 143, no traceback, no
    output folder (it exited 241 or 254 with a traceback)."""
    rc, err = _interrupt(["--scenario", "sil/scenarios/paper.toml", "--out", str(tmp_path / "E")], signal.SIGTERM,
                         after_s=after_s)
    assert rc == 143 and "Traceback" not in err, err


def test_the_navigation_noise_follows_its_seed(tmp_path):
    """navigation.seed picks the navigation errors' random stream (a campaign sets it per run):
    the same seed gives the same trajectory, another seed another one."""
    def traj(seed, name):
        path = scenario(tmp_path, f"duration_days = 0.01\n[navigation]\npos_err_km = 0.01\nseed = {seed}\n", name)
        proc = sil("--scenario", path, "--out", str(tmp_path / name))
        assert proc.returncode == 0, proc.stderr
        return np.genfromtxt(tmp_path / name / "trajectory.csv", delimiter=",", names=True)
    a, b, c = traj(3, "a"), traj(3, "b"), traj(4, "c")
    assert np.array_equal(a["x_km"], b["x_km"])
    assert not np.array_equal(a["x_km"], c["x_km"])
