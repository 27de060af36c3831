"""End-to-end SIL runs, each in its own private network namespace made by the runner
(bounded: a fraction of a simulated day each; the reply timeout bounds every wait)."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT


def run_sil(tmp_path, name, *args, timeout=600):
    out = tmp_path / name
    proc = subprocess.run([sys.executable, "-m", "sil.run", "--quiet", "--out", str(out), *args],
                          cwd=ROOT, capture_output=True, text=True, timeout=timeout)
    summary = json.loads((out / "summary.json").read_text()) if (out / "summary.json").exists() else None
    return proc, out, summary


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("sil")
    return run_sil(tmp, "paper", "--scenario", "sil/scenarios/paper.toml")


def test_paper_end_to_end(paper_run):
    proc, out, s = paper_run
    assert proc.returncode == 0, proc.stderr
    assert s["steps"] == 1440 and s["errors"] == []
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    for col in "t_s,x_km,y_km,z_km,vx_kmps,vy_kmps,vz_kmps,ux_kmps2,uy_kmps2,uz_kmps2".split(","):
        assert col in header
    for f in ("transient.png", "geographic_bounds.png", "delta_v.png", "linear_residual.png", "report.md",
              "sil.lcmlog"):
        assert (out / f).exists(), f
    # The transient decays to the paper's closed loop: from 374 km to metres in a day.
    assert s["max_position_error_km"] == pytest.approx(np.linalg.norm([100, 200, 300]), rel=1e-9)
    assert s["final_position_error_km"] < 0.01
    assert s["outside_onboard_ellipsoid"] == 0
    assert s["node_counters"]["malformed"] == 0 and s["node_counters"]["duplicates"] == 0


def test_paper_matches_linear_prediction(paper_run):
    _, _, s = paper_run
    lp = s["linear_prediction"]
    # The linearization error of a 374 km deviation is ~3 mu |X|^2 / r^4 ~ 5e-8 km/s^2 at the
    # start; over the ~2 h transient it displaces the trajectory by a few hundred metres.
    assert lp["max_residual_km"] < 0.5
    # Driving the linear loop with the recorded linearization error explains it to < 1 %:
    # what is left is the error of holding f constant over each 60 s period.
    assert lp["max_residual_after_linearization_error_km"] < 0.01 * lp["max_residual_km"]


def test_lcm_log_is_readable(paper_run):
    import lcm
    from gss import command_t, state_t

    _, out, s = paper_run
    counts = {}
    steps = []
    for ev in lcm.EventLog(str(out / "sil.lcmlog"), "r"):
        counts[ev.channel] = counts.get(ev.channel, 0) + 1
        if ev.channel == "GSS_STATE":
            steps.append(state_t.decode(ev.data).step)
        elif ev.channel == "GSS_COMMAND":
            assert np.all(np.isfinite(command_t.decode(ev.data).accel_kmps2))
    assert counts["GSS_STATE"] == s["steps"] and counts["GSS_COMMAND"] == s["steps"]
    assert counts["GSS_TELEMETRY"] == s["steps"]
    assert steps == list(range(s["steps"]))


def test_same_scenario_same_trajectory(tmp_path):
    a = run_sil(tmp_path, "a", "--scenario", "sil/scenarios/perturbed_30d.toml", "--duration-days", "0.05")
    b = run_sil(tmp_path, "b", "--scenario", "sil/scenarios/perturbed_30d.toml", "--duration-days", "0.05")
    assert a[0].returncode == 0 and b[0].returncode == 0, a[0].stderr + b[0].stderr
    assert (a[1] / "trajectory.csv").read_bytes() == (b[1] / "trajectory.csv").read_bytes()


def test_killed_node_is_a_clean_timeout_fault(tmp_path):
    proc, out, s = run_sil(tmp_path, "kill", "--scenario", "sil/scenarios/paper.toml", "--duration-days", "0.05",
                           "--kill-node-at-step", "30", "--reply-timeout-s", "3", timeout=120)
    # 3 s: far above a normal reply (~1 ms) even on a loaded machine, so only the kill times out
    assert proc.returncode == 1
    assert s["steps"] == 30
    assert len(s["errors"]) == 1 and "timeout" in s["errors"][0] and "step 30" in s["errors"][0]
    assert (out / "trajectory.csv").exists()


def test_malformed_packets_are_counted_and_survived(tmp_path):
    proc, _, s = run_sil(tmp_path, "malformed", "--scenario", "sil/scenarios/paper.toml", "--duration-days", "0.02",
                         "--inject-malformed", "7")
    assert proc.returncode == 0, proc.stderr
    assert s["node_counters"]["malformed"] == 7
    assert s["steps"] == 29 and s["errors"] == []


def test_bad_scenario_is_rejected_naming_the_field(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "bad"\n[control]\ntau_s = -3\n')
    proc, _, _ = run_sil(tmp_path, "bad", "--scenario", str(bad))
    assert proc.returncode == 2 and "control.tau_s" in proc.stderr


def test_faults_1d_survives_every_fault(tmp_path):
    """The faults_1d scenario: one day, every force on, every kind of message fault and a node
    restart. No crash, no hang, no non-finite command; each fault counted and handled."""
    proc, out, s = run_sil(tmp_path, "faults", "--scenario", "sil/scenarios/faults_1d.toml", timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert (out / "modes.png").stat().st_size > 10000
    assert s["steps"] == 1440 and s["errors"] == []
    assert s["crashes"] == 0 and s["nonfinite_commands"] == 0
    f = s["faults"]
    for kind in ("drop", "duplicate", "corrupt", "delay", "reorder", "invalid"):
        assert f[kind]["injected"] > 0, kind  # the scenario's seed exercises every kind
    assert f["corrupt"]["accepted_by_node"] == 0  # the CRC caught every corrupted message
    assert f["restart"]["injected"] == 1 and f["restart"]["node_starts"] == 2
    # Steps without a reply are exactly the drops, corruptions and reorders.
    assert s["modes"]["no_reply"] == f["drop"]["injected"] + f["corrupt"]["injected"] + f["reorder"]["injected"]
    # Each node start spends safe_exit_cycles - 1 = 2 steps in SAFE (zero thrust) before NOMINAL.
    assert s["modes"]["safe"] == 4
    assert s["degraded_flags"]["propagated"] == f["invalid"]["injected"]
    # The mode-aware bound: never violated where the node says it is guaranteed.
    assert s["bound"]["true_state_outside_guaranteed_bound"] == 0
    assert s["bound"]["guaranteed_steps"] > 1300
    # The recorded disturbance the linear model does not know: at the station J2 alone pulls
    # 8.3e-9 km/s^2 (1.5 J2 mu R^2 / r^4), lunisolar terms add up to ~1e-8; all below q_eff.
    assert 8e-9 < s["max_f_kmps2"] < s["q_effective_kmps2"]
    assert s["steps_with_f_above_bound"] == 0
    assert 2e-8 < s["q_effective_kmps2"] < 3e-8  # q = 2e-8 plus the navigation, linearization terms
    assert s["plant_mode"] == "fast" and s["forces"]["ephemeris"] == "de421" and s["transport"] == "tcpq"
    assert "Plant: compiled, EGM96 4x4, Sun and Moon (JPL DE421), SRP" in (out / "report.md").read_text()


def test_paper_modes(paper_run):
    _, _, s = paper_run
    # 374 km is outside the 50 km validity region: DEGRADED (outside) until the deviation is
    # inside it, NOMINAL afterwards; the bound is guaranteed only from then on.
    assert s["modes"]["safe"] == 0 and s["modes"]["no_reply"] == 0
    assert s["degraded_flags"]["outside"] == s["modes"]["degraded"] > 0
    assert s["guaranteed_steps"] == s["modes"]["nominal"]


@pytest.mark.parametrize("text,needle", [
    ("[faults]\ndrop = 0.7\n", "faults.drop: Input should be less than or equal to 0.5"),
    ("[faults]\nrestart_node_at_steps = [-3]\n", "faults.restart_node_at_steps"),
    ("[faults]\nbogus = 1\n", "faults.bogus: unknown field"),
    # the flight software judges the range (its declaration, gss_params.h); the message names the field
    ("[flight]\nsafe_exit_cycles = 0\n", "flight.safe_exit_cycles [--safe-exit-cycles]: must be a whole number >= 1"),
    ("[flight]\nmax_dev_pos_km = -1\n", "flight.max_dev_pos_km [--max-dev-pos-km]: must be > 0 km, got -1"),
    ('[forces]\nephemeris = "de440"\n', "forces.ephemeris"),
    ("[forces]\nsrpp = true\n", "forces.srpp: unknown field"),
    ('[integrator]\nmode = "rk4"\n', "integrator.mode"),
    ("[integrator]\nrtol = 0.5\n", "integrator.rtol"),
    ("[integrator]\nrtoll = 1e-9\n", "integrator.rtoll: unknown field"),
    ("duration_days = inf\n", "scenario.duration_days: must be finite"),  # every number is checked
    ("[control]\nlambda_deg = nan\n", "control.lambda_deg: must be finite"),
    ("[initial]\ndeviation_km = [nan, 0.0, 0.0]\n", "initial.deviation_km: must be finite"),
    ("[control]\nmethod = [1]\n", "control.method: Input should be a valid string"),
    ("[forces]\ngravity_degree = 2.7\n", "forces.gravity_degree: Input should be a valid integer"),
    ('[control]\nmethod = "nope"\n', "control.method: expected one of"),
    ("[control]\nperod_s = 60\n", "control.perod_s: unknown field"),   # the typos
    ("[initial]\ndeviaton_km = [1.0, 0.0, 0.0]\n", "initial.deviaton_km: unknown field"),
    ("[navigation]\npos_err = 0.1\n", "navigation.pos_err: unknown field"),
    ("[initial]\ndeviation_km = [1.0, 0.0]\n", "initial.deviation_km: List should have at least 3 items"),
    ("[control]\nzero_thrust = 1\n", "control.zero_thrust: Input should be a valid boolean"),
    ("[control]\ntau_s = true\n", "control.tau_s: Input should be a valid number"),
    ("[control]\nalpha = 1.0\nalphas = [1.0]\n", "control: give alpha or alphas, not both"),
    ("[forces]\ngravity_degree = 2\ngravity_order = 3\n", "forces: gravity_order 3 above gravity_degree 2"),
    ("control = 3\n", "control: Input should be a valid dictionary"),
    ('epoch = "yesterday"\n', "scenario.epoch: not an ISO 8601 time"),
    ('name = "../../escape"\n', "scenario.name: letters, digits"),  # it names the output folder
])
def test_bad_fault_and_flight_sections(tmp_path, text, needle):
    path = tmp_path / "bad.toml"
    path.write_text(text if text.startswith("name") else 'name = "bad"\n' + text)
    proc = subprocess.run([sys.executable, "-m", "sil.run", "--scenario", str(path), "--quiet"], cwd=ROOT,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert needle in proc.stderr


def test_names_come_from_the_c_side():
    """gss-design --names (what Python reads) agrees with the C headers, parsed independently."""
    import re

    from gsscommon import names

    n = names.names()
    types_h = (ROOT / "fsw/include/gss_types.h").read_text()
    flight_h = (ROOT / "fsw/include/gss_flight.h").read_text()
    design_h = (ROOT / "fsw/include/gss_design_types.h").read_text()
    count = int(re.search(r"GSS_STATUS_COUNT (\d+)U", types_h).group(1))
    # One name per status value 0 .. GSS_STATUS_COUNT - 1, as gss_status_name() spells them.
    assert len(n["statuses"]) == count
    assert n["statuses"][0] == "ok" and n["statuses"][7] == "time_not_increasing"
    assert n["statuses"][9] == "outside_validity_region" and n["statuses"][16] == "bad_umax"
    assert names.status_name(count) == "unknown"
    deg = {k.lower(): int(v) for k, v in re.findall(r"#define GSS_DEG_(\w+) (\d+)U", flight_h)}
    assert n["degraded_flags"] == deg
    modes = re.findall(r"GSS_MODE_(\w+) = (\d+)", flight_h)
    assert n["modes"] == [m.lower() for m, _ in sorted(modes, key=lambda x: int(x[1]))]
    assert n["defaults"]["period-s"] == float(re.search(r"GSS_DEFAULT_PERIOD_S ([\d.e+-]+)", design_h).group(1))
    assert n["defaults"]["q-kmps2"] == float(re.search(r"GSS_DEFAULT_Q_KMPS2 ([\d.e+-]+)", design_h).group(1))
    assert n["version"] == re.search(r'GSS_VERSION_STRING "([^"]+)"',
                                     (ROOT / "fsw/include/gss_version.h").read_text()).group(1)


def test_navigation_latency_is_guaranteed(tmp_path):
    """Fixes half a period old (latency_1d): the flight software brings each to the cycle time and
    its bound holds for the true state and the true geography on every guaranteed step."""
    proc, _, s = run_sil(tmp_path, "latency", "--scenario", "sil/scenarios/latency_1d.toml",
                         "--duration-days", "0.15")
    assert proc.returncode == 0, proc.stderr
    b = s["bound"]
    assert b["guaranteed_steps"] >= 0.95 * s["steps"]
    assert b["true_state_outside_guaranteed_bound"] == 0
    assert b["true_state_outside_guaranteed_intervals"] == {"single": 0, "tight": 0}
    assert s["node_counters"]["stale_fixes"] == 0  # every fix was accepted at its age
    assert s["modes"]["nominal"] >= 0.9 * s["steps"]  # an aged fix is normal operation, not DEGRADED


def test_free_drift_claims_no_guarantee(tmp_path):
    """Thrusters inhibited (free_drift): no step may be reported as guaranteed."""
    proc, _, s = run_sil(tmp_path, "drift", "--scenario", "sil/scenarios/free_drift.toml", "--duration-days", "0.2")
    assert proc.returncode == 0, proc.stderr
    assert s["guaranteed_steps"] == 0
    assert s["modes"]["safe"] == s["steps"]


def test_node_refuses_host_multicast():
    """gss-node started directly with a udpm:// URL outside a private network namespace refuses
    before it opens LCM (no multicast from the host namespace)."""
    from sil.netns import in_private_netns

    if in_private_netns():
        pytest.skip("this namespace has only lo: the refusal does not apply")
    proc = subprocess.run([str(ROOT / "build" / "bin" / "gss-node"), "--lcm-url", "udpm://239.255.76.67:7667?ttl=0"],
                          capture_output=True, text=True, timeout=30)
    assert proc.returncode == 2
    assert "refusing UDP multicast outside a private network namespace" in proc.stderr


def test_node_refuses_a_tcpq_hub_off_the_loopback():
    proc = subprocess.run([str(ROOT / "build" / "bin" / "gss-node"), "--lcm-url", "tcpq://10.1.2.3:7700"],
                          capture_output=True, text=True, timeout=30)
    assert proc.returncode == 2
    assert "must be on the loopback" in proc.stderr


def test_packed_state_equals_the_generated_encoder():
    """encode_state packs state_t in one struct call; the LCM-generated encoder is the reference."""
    import zlib

    from gss import state_t

    from sil.links import encode_state

    rng = np.random.default_rng(11)
    for k in (0, 1, 2**40 + 3):
        r, v = rng.normal(size=3) * 4e4, rng.normal(size=3)
        for valid in (True, False):
            msg = state_t()
            msg.step, msg.t_s, msg.fix_t_s = k, 60.0 * k, 60.0 * k - 1.5
            msg.r_km, msg.v_kmps, msg.valid, msg.crc = list(r), list(v), valid, 0
            head = msg.encode()[:-4]
            crc = zlib.crc32(head)
            msg.crc = crc - (1 << 32) if crc >= (1 << 31) else crc  # int32 field
            assert encode_state(state_t, k, 60.0 * k, 60.0 * k - 1.5, r, v, valid) == msg.encode()
            back = state_t.decode(encode_state(state_t, k, 60.0 * k, 60.0 * k - 1.5, r, v, valid))
            assert back.step == k and back.valid == valid and list(back.r_km) == list(r)


def test_both_lcm_transports_fly_the_same_trajectory(tmp_path):
    """The lockstep over LCM's tcpq (this runner as the hub, the default) and over udpm multicast
    on the private namespace's lo: the same messages, so byte-identical trajectories and logs with
    the same events, byte for byte (their order around a fault is timing, e.g. a duplicate's second
    reply)."""
    from collections import Counter

    import lcm

    runs = {}
    for transport in ("tcpq", "udpm"):
        proc, out, s = run_sil(tmp_path, transport, "--scenario", "sil/scenarios/faults_1d.toml",
                               "--duration-days", "0.1", "--transport", transport)
        assert proc.returncode == 0, proc.stderr
        events = [(ev.channel, ev.data) for ev in lcm.EventLog(str(out / "sil.lcmlog"), "r")]
        runs[transport] = ((out / "trajectory.csv").read_bytes(), events, s)
    assert runs["tcpq"][0] == runs["udpm"][0]
    assert Counter(runs["tcpq"][1]) == Counter(runs["udpm"][1])
    assert runs["tcpq"][2]["node_counters"] == runs["udpm"][2]["node_counters"]
    assert sum(f["injected"] for f in runs["tcpq"][2]["faults"].values() if "injected" in f) > 0


@pytest.mark.parametrize("type_name", ["command_t", "telemetry_t", "state_t"])
def test_message_layouts_decode_like_the_generated_decoders(type_name):
    """sil/lcm_layout.py reads the layout from the .lcm file; lcm-gen's decoder is the reference,
    on random messages (every field random, booleans 0/1)."""
    import importlib

    from sil.lcm_layout import layout

    typ = getattr(importlib.import_module(f"gss.{type_name}"), type_name)
    lay = layout(type_name)
    rng = np.random.default_rng(5)
    for _ in range(20):
        msg = typ()
        for name, kind, count in lay.fields:
            def draw(kind=kind):
                if kind == "double":
                    return float(rng.normal() * 10.0 ** rng.integers(-12, 6))
                if kind == "boolean":
                    return bool(rng.integers(0, 2))
                bits = {"int8_t": 7, "int32_t": 31, "int64_t": 62}[kind]
                return int(rng.integers(-(2**bits), 2**bits))
            setattr(msg, name, [draw() for _ in range(count)] if count else draw())
        data = msg.encode()
        assert len(data) == lay.size
        ref = typ.decode(data)
        one = lay.unpack(data)
        many = np.frombuffer(data * 3, dtype=lay.dtype)
        for name, _, count in lay.fields:
            want = list(getattr(ref, name)) if count else getattr(ref, name)
            got = list(one[name]) if count else one[name]
            assert got == want, name
            col = many[name][2]
            assert (list(col) if count else col) == want, name


def test_polling_before_sleeping_flies_the_same_trajectory(tmp_path):
    """--spin-us changes how the two processes wait, never what they exchange."""
    a = run_sil(tmp_path, "plain", "--scenario", "sil/scenarios/faults_1d.toml", "--duration-days", "0.05",
                "--spin-us", "0")
    b = run_sil(tmp_path, "spin", "--scenario", "sil/scenarios/faults_1d.toml", "--duration-days", "0.05",
                "--spin-us", "1000")
    assert a[0].returncode == 0 and b[0].returncode == 0, a[0].stderr + b[0].stderr
    assert (a[1] / "trajectory.csv").read_bytes() == (b[1] / "trajectory.csv").read_bytes()
    for bad in (["--spin-us", "5", "--transport", "udpm"], ["--spin-us", "-1"]):
        c = run_sil(tmp_path, "bad", "--scenario", "sil/scenarios/faults_1d.toml", *bad)
        assert c[0].returncode == 2 and "--spin-us" in c[0].stderr
    proc = subprocess.run([str(ROOT / "build" / "bin" / "gss-node"), "--spin-us", "1.5"], capture_output=True,
                          text=True, timeout=30)
    assert proc.returncode == 2 and "--spin-us" in proc.stderr


def test_a_run_past_the_ephemeris_is_refused_before_it_starts(tmp_path):
    """DE421 ends on 2053-10-09: a run that would cross it is refused up front (exit 2, the
    fields named), where it used to run until the period that crossed it."""
    sc = tmp_path / "late.toml"
    sc.write_text('name = "late"\nepoch = "2053-10-08T23:00:00Z"\nduration_days = 0.2\n'
                  '[control]\nzero_thrust = true\nperiod_s = 600.0\n[forces]\nsun = true\n')
    proc, out, s = run_sil(tmp_path, "late", "--scenario", str(sc))
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
    assert "epoch / duration_days: the time is outside the ephemeris" in proc.stderr
    assert s is None and not out.exists()


@pytest.mark.parametrize("args, needle", [
    (["--duration-days", "inf"], "--duration-days"),
    (["--reply-timeout-s", "nan"], "--reply-timeout-s"),
    (["--period-s", "inf"], "--period-s"),
])
def test_non_finite_run_flags_are_rejected(tmp_path, args, needle):
    proc, _, _ = run_sil(tmp_path, "bad", "--scenario", "sil/scenarios/paper.toml", *args)
    assert proc.returncode == 2 and needle in proc.stderr and "Traceback" not in proc.stderr


def test_a_run_that_ends_before_its_first_step_reports_it(tmp_path):
    proc, _, s = run_sil(tmp_path, "k0", "--scenario", "sil/scenarios/paper.toml", "--kill-node-at-step", "0",
                         "--reply-timeout-s", "2", timeout=120)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert s["steps"] == 0 and len(s["errors"]) == 1 and "step 0" in s["errors"][0]
