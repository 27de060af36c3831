"""gss-design against independent numpy/scipy computations of seed 000 eqs. (7), (17)-(23)
and the zero-order-hold sampled loop."""
from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
from conftest import ROOT, design_json, gain_eq22, geo_model, run_design

from gsscommon.model import sampled_loop

PAPER_POLES = np.array([-5e-4, -2e-4, -1.5e-4, -2e-4, -2e-4, -2e-4])


def test_defaults_reproduce_paper_closed_loop():
    d = design_json()
    assert d["status"] == "ok"
    cfg = d["config"]
    assert cfg["lambda_deg"] == 45.0 and cfg["tau_s"] == 2500.0 and cfg["alpha"] == 1.0
    assert cfg["s_per_s"] == [5e-4, 2e-4, 1.5e-4]
    eig = np.array(d["closed_loop"]["eigenvalues"])
    assert eig.shape == (6, 2)
    # Real poles; the defective double pole of axis 2 is perturbed by ~sqrt(eps)*|lambda|
    # ~ 3e-12, so 1e-10 absolute (5e-7 relative) is the tolerance.
    assert np.all(np.abs(eig[:, 1]) < 1e-10)
    np.testing.assert_allclose(np.sort(eig[:, 0]), np.sort(PAPER_POLES), rtol=0, atol=1e-10)


def test_gain_and_closed_loop_match_equations():
    d = design_json()
    k = np.array(d["gains"]["K"])
    k_ref = gain_eq22(45.0, [5e-4, 2e-4, 1.5e-4], 2500.0, 1.0)
    # Same formula, different rounding order: entries agree to a few ulp of their size.
    np.testing.assert_allclose(k, k_ref, rtol=1e-13, atol=1e-22)
    _, _, a = geo_model(45.0)
    a_c = np.array(d["closed_loop"]["A_C"])
    b = np.vstack([np.zeros((3, 3)), np.eye(3)])
    np.testing.assert_allclose(a_c, a + b @ k_ref, rtol=1e-12, atol=1e-21)
    np.testing.assert_allclose(np.array(d["model"]["A"]), a, rtol=1e-13, atol=1e-24)


@pytest.mark.parametrize("lam,alpha,period", [(-100.0, 0.8, 30.0), (170.0, 1.2, 300.0), (0.0, 0.95, 120.0)])
def test_sampled_loop_matches_scipy(lam, alpha, period):
    s = [3e-4, 4e-4, 2.5e-4]
    tau = 2000.0
    d = design_json(f"--lambda-deg={lam}", "--alpha", str(alpha), "--period-s", str(period),
                    "--s", ",".join(map(str, s)), "--tau-s", str(tau))
    _, _, a = geo_model(lam)
    k = gain_eq22(lam, s, tau, alpha)
    np.testing.assert_allclose(np.array(d["gains"]["K"]), k, rtol=1e-13, atol=1e-22)
    eat = scipy.linalg.expm(a * period)
    integral, _ = scipy.integrate.quad_vec(lambda t: scipy.linalg.expm(a * t), 0.0, period, epsrel=1e-13)
    phi_ref = eat + integral[:, 3:] @ k
    phi = np.array(d["discrete"]["Phi"])
    # expm and quadrature agree to ~1e-14 relative to max|Phi|
    assert np.max(np.abs(phi - phi_ref)) <= 1e-12 * np.max(np.abs(phi_ref))
    rho_ref = np.max(np.abs(np.linalg.eigvals(phi_ref)))
    assert d["discrete"]["spectral_radius"] == pytest.approx(rho_ref, rel=1e-9)
    assert d["discrete"]["spectral_radius"] < 1.0
    # Continuous loop is Hurwitz across alpha (eq. 23)
    eig = np.array(d["closed_loop"]["eigenvalues"])
    assert np.all(eig[:, 0] < 0.0)


def test_paper_transient_stays_below_default_thrust_limit():
    # The default umax is documented as leaving the paper's transient unsaturated.
    d = design_json()
    k = np.array(d["gains"]["K"])
    a_c = np.array(d["closed_loop"]["A_C"])
    z0 = np.array([100.0, 200.0, 300.0, 0.0, 0.0, 0.0])
    peak = max(np.linalg.norm(k @ scipy.linalg.expm(a_c * t) @ z0) for t in np.linspace(0, 4e4, 801))
    assert peak == pytest.approx(1.78e-5, rel=5e-3)
    assert peak < d["config"]["umax_kmps2"]


def test_unstable_period_is_rejected():
    proc = run_design("--json", "--period-s", "6000", check=False)
    assert proc.returncode == 1
    assert json.loads(proc.stdout)["status"] == "unstable"
    assert "shorten --period-s" in proc.stderr


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--tau-s", "-1"], "--tau-s"),
        (["--tau-s", "nan"], "--tau-s"),
        (["--s", "1e-4,2e-4"], "--s"),
        (["--s", "1e-4,0,2e-4"], "--s"),
        (["--alpha", "1.5"], "--alpha"),
        (["--period-s", "abc"], "--period-s"),
        (["--period-s", "0"], "--period-s"),
        (["--lambda-deg", "200"], "--lambda-deg"),
        (["--q-kmps2", "-1e-9"], "--q-kmps2"),
        (["--q-kmps2", "0"], "--q-kmps2"),  # --help says > 0: a zero bound has no ellipsoid
        (["--umax-kmps2", "0"], "--umax-kmps2"),
        (["--umax-kmps2"], "--umax-kmps2"),
        (["--frobnicate"], "--frobnicate"),
        (["--json=1"], "--json"),
        # flight-configuration fields: each names its flag (per-field status codes)
        (["--max-fix-age-s", "120"], "--max-fix-age-s"),
        (["--nav-pos-err-km", "0"], "--nav-pos-err-km"),
        (["--max-dev-pos-km", "30000"], "--max-dev-pos-km"),
        (["--max-propagated-cycles", "0"], "--max-propagated-cycles"),
        (["--max-propagated-cycles", "2.5"], "--max-propagated-cycles"),
    ],
)
def test_bad_flags_exit_2_naming_the_flag(args, needle):
    proc = run_design(*args, check=False)
    assert proc.returncode == 2
    assert needle in proc.stderr
    assert proc.stdout == ""


def test_help_documents_every_flag_with_units():
    out = run_design("--help").stdout
    for flag, unit in [("--lambda-deg", "deg"), ("--s", "1/s"), ("--tau-s", "s"), ("--alpha", ""),
                       ("--period-s", "s"), ("--q-kmps2", "km/s^2"), ("--umax-kmps2", "km/s^2"),
                       ("--json", ""), ("--help", "")]:
        line = next((ln for ln in out.splitlines() if ln.strip().startswith(flag + " ")), None)
        assert line is not None, flag
        assert unit in line


def test_help_describes_every_flag():
    """Every flag line of --help (gss-design and gss-node share them) has a description and a default."""
    for prog in ("gss-design", "gss-node"):
        out = subprocess.run([str(ROOT / "build" / "bin" / prog), "--help"], capture_output=True, text=True,
                             timeout=30, check=True).stdout
        assert "(null)" not in out, prog
        flags = [ln for ln in out.splitlines() if ln.startswith("  --") and "[" in ln]
        assert len(flags) >= 15, prog
        for ln in flags:
            desc = ln.split(None, 2)[2] if len(ln.split(None, 2)) > 2 else ""
            assert desc.strip() and not desc.startswith("["), (prog, ln)


def test_unstable_period_reports_the_spectral_radius():
    proc = run_design("--period-s", "6000", check=False)
    assert proc.returncode == 1
    # rho(Phi) at T = 6000 s for the paper's gains, computed independently in numpy/scipy below.
    _, phi = sampled_loop(45.0, [5e-4, 2e-4, 1.5e-4], 2500.0, 1.0, 6000.0)
    rho = max(abs(np.linalg.eigvals(phi)))
    got = float(proc.stderr.split("rho(Phi) = ")[1].split(")")[0])
    assert got == pytest.approx(rho, rel=1e-5)  # printed with 6 significant digits


def test_text_output_lists_poles():
    out = run_design().stdout
    assert "spectral radius" in out
    assert out.count("e-04") >= 6


@pytest.mark.parametrize("flags", [[], ["--period-s", "10", "--max-fix-age-s", "0", "--nav-pos-err-km", "0.01"],
                                   ["--method", "paper", "--alpha", "0.8", "--max-dev-pos-km", "40", "--q-adapt-max", "1"]])
def test_onboard_numbers_are_the_flights(flags):
    """gss-design's onboard box and q_eff are what the flight software itself computes at init:
    gss-node --pipe (gss_flight_init in the node) prints its q_eff and gss_flight_box first."""
    d = json.loads(run_design("--json", *flags).stdout)
    node = subprocess.run([str(ROOT / "build" / "bin" / "gss-node"), "--pipe", *flags], input="",
                          capture_output=True, text=True, timeout=120, check=True)
    head = node.stdout.splitlines()[0].split()
    assert head[:2] == ["gss-node-pipe", "1"]
    vals = [float(x) for x in head[2:]]
    q_eff, box, box_tight = vals[0], vals[-18:-9], vals[-9:]
    assert d["disturbance"]["q_eff_kmps2"] == q_eff  # both %.17g of the same double
    keys = ("position_km", "velocity_kmps")
    for family, node_box in (("box", box), ("box_tight", box_tight)):
        mine = d["onboard"][family]
        flat = mine[keys[0]] + mine[keys[1]] + [mine["longitude_deg"], mine["latitude_deg"], mine["radius_km"]]
        assert flat == node_box, family


# ---- the box law's design mode (docs/tools.md, docs/economy.md) ----

def _box_args(*extra: str) -> list[str]:
    from sil.scenario import load
    sc = load(ROOT / "sil/scenarios/station_keeping_1y.toml")
    flags = sc.control.law_flags(sc.epoch, sc.forces)
    return [*flags, "--umax-kmps2", "1e-7", "--q-kmps2", repr(sc.control.q_kmps2), "--max-fix-age-s", "0",
            "--max-dev-pos-km", "1", "--max-dev-vel-kmps", "1e-3", *extra]


def test_box_design_reports_the_guaranteed_box_and_margins():
    """The box: the predicted reference excursion plus the error loop's steady residual box (the
    flight's own gss_flight_box), the margins against the allocated box, and a dV prediction."""
    d = design_json(*_box_args("--predict-days", "5"))
    b = d["box_law"]
    for k in ("longitude", "latitude"):
        assert b["guaranteed_box_deg"][k] == pytest.approx(
            b["predicted"]["reference_excursion_deg"][k] + b["residual_half_width_deg"][k], rel=1e-15)
        assert b["margin_deg"][k] == pytest.approx(b["allocated_deg"][k] - b["guaranteed_box_deg"][k], rel=1e-12)
    # the residual's box is the onboard steady box of the flight (the same number)
    assert b["residual_half_width_deg"]["longitude"] == d["onboard"]["box"]["longitude_deg"]
    assert b["inside"] is True
    pred = b["predicted"]
    assert pred["days"] == 5.0
    assert pred["delta_v_mps_per_year"] == pytest.approx(
        sum(pred["delta_v_axes_mps"].values()) * 365.25 / 5.0, rel=1e-12)
    assert 0.45 < b["station_radius_km"] - 42164.17 < 0.6


def test_box_design_rejects_a_box_it_cannot_keep():
    """A box smaller than the plan's footprint is a configuration error (exit 2, the flags
    named); one that fits the footprint but not the predicted excursion is rejected (exit 1)."""
    proc = run_design(*_box_args("--predict-days", "3", "--box-lon-deg", "0.03"), check=False)
    assert proc.returncode == 2 and "--box-lon-deg" in proc.stderr
    # the footprint fits, but a residual of 1e-6 km/s^2 has a steady bound of ~0.05 deg in latitude
    args = _box_args("--predict-days", "3")
    args[args.index("--q-kmps2") + 1] = "1e-6"
    proc = run_design(*args, check=False)
    assert proc.returncode == 1 and "OUTSIDE THE ALLOCATED BOX" in proc.stdout


def test_box_design_choose_picks_a_fitting_grid_point():
    d = design_json(*_box_args("--predict-days", "3", "--choose"))
    b = d["box_law"]
    assert b["inside"] is True
    assert b["plan"]["ecc_radius"] in (2.0e-4, 2.2e-4, 2.4e-4, 2.6e-4, 2.8e-4, 3.0e-4, 3.2e-4, 3.4e-4)
    assert b["plan"]["lon_window_deg"] in (0.004, 0.006, 0.008, 0.010)


@pytest.mark.parametrize("value", ["0", "nan", "5000"])
def test_box_design_bad_prediction_span(value):
    proc = run_design(*_box_args("--predict-days", value), check=False)
    assert proc.returncode == 2 and "--predict-days" in proc.stderr


def _u_needed_numpy(d: dict) -> float:
    """max |K x| over the onboard ellipsoid {x: x' P^-1 x <= 1}: sqrt(lambda_max(K P K')),
    by numpy's symmetric eigensolver (independent of the tool's power iteration)."""
    k = np.array(d["gains"]["K"])
    rule = d["bounds"]["onboard_method"]
    p = np.array(d["bounds"]["methods"][f"discrete_{rule}"]["shape"])
    return float(np.sqrt(np.linalg.eigvalsh(k @ p @ k.T).max()))


def test_thrust_check_against_numpy_and_its_threshold():
    """A thrust limit below the command the law flies on its own bound is a meaningless design:
    status thrust_below_bound, exit 1; just above it the design is ok."""
    d = design_json()
    need = _u_needed_numpy(d)
    # power iteration vs eigvalsh on a 3x3 SPD matrix: 1e-9 relative is far above both's rounding
    assert d["checks"]["u_needed_kmps2"] == pytest.approx(need, rel=1e-9)
    assert d["checks"]["thrust_covers_bound"] is True and d["status"] == "ok"
    for factor, status, code in ((1.01, "ok", 0), (0.99, "thrust_below_bound", 1), (1e-5, "thrust_below_bound", 1)):
        proc = run_design("--json", "--umax-kmps2", repr(need * factor), check=False)
        got = json.loads(proc.stdout)
        assert (proc.returncode, got["status"]) == (code, status), factor
        assert got["checks"]["thrust_covers_bound"] is (code == 0)
    assert "NOT MEANINGFUL: the thrust limit" in run_design("--umax-kmps2", "1e-12", check=False).stdout


@pytest.mark.parametrize("q", ["1e-4", "2e-4", "1e-3"])
def test_a_bound_outside_the_validity_region_is_rejected(q):
    """--q-kmps2 1e-4 gave exit 0 and a 'guaranteed' box of ~3700 km (the region is 50 km);
    2e-4 failed as non_finite with nothing on stdout under --json."""
    proc = run_design("--json", "--q-kmps2", q, check=False)
    assert proc.returncode == 1
    got = json.loads(proc.stdout)
    assert got["status"] == "outside_validity_region"
    if "checks" in got:
        assert got["checks"]["bound_pos_km"] > got["checks"]["region_pos_km"] == 50


def test_region_check_agrees_with_the_reported_box():
    """Across validity regions around the bound (the region also shapes the design: its
    linearization term), the status is the flight's per-cycle test on the steady set: ok exactly
    when its position extent sqrt(tr H_XX) fits the region at q and at the self-check's ceiling.
    Independently: the extent is the norm of the reported box's x, y, z half-widths (each is
    sqrt(H_ii) of the same limit), and the ceiling's is it scaled by q_used / q_eff."""
    seen = set()
    for region in (0.9, 1.0, 1.1, 1.5, 2.0, 6.0, 12.0, 20.0):
        proc = run_design("--json", "--max-dev-pos-km", repr(region), check=False)
        got = json.loads(proc.stdout)
        if "onboard" in got:
            c = got["checks"]
            box = got["onboard"]["box"]["position_km"]
            assert c["set_pos_km"] == pytest.approx(float(np.linalg.norm(box)), rel=1e-9)
            dist = got["disturbance"]
            q, q_eff = dist["q_kmps2"], dist["q_eff_kmps2"]
            q_ceiling = q_eff + (got["config"]["q_adapt_max"] - 1.0) * (q + dist["q_age_kmps2"])
            assert c["ceiling_set_pos_km"] == pytest.approx(c["set_pos_km"] * q_ceiling / q_eff, rel=1e-9)
            want = ("ok" if c["ceiling_set_pos_km"] <= region else "ceiling_outside_validity_region") \
                if c["set_pos_km"] <= region else "outside_validity_region"
            assert (got["status"], proc.returncode) == (want, 0 if want == "ok" else 1)
        else:  # the flight's own init refused it (its bound cannot fit at all)
            assert (got["status"], proc.returncode) == ("outside_validity_region", 1)
        seen.add(got["status"])
    assert seen == {"ok", "outside_validity_region", "ceiling_outside_validity_region"}


@pytest.mark.parametrize("args, status, code", [
    (["--period-s", "1e-9"], "no_convergence", 1),
    (["--alpha", "3"], "bad_alpha", 2),
    (["--bogus"], "bad_command_line", 2),
    (["--period-s", "6000"], "unstable", 1),
])
def test_every_failure_prints_json(args, status, code):
    proc = run_design(*args, "--json", check=False)
    assert proc.returncode == code and json.loads(proc.stdout)["status"] == status, proc.stderr


def test_no_convergence_says_why():
    proc = run_design("--s", "1e-9,1e-9,1e-9", check=False)
    assert proc.returncode == 1 and "contracts by rho(Phi) = 0.99999994" in proc.stderr  # 1 - 6e-8 at T 10 s
    assert "lengthen --period-s" in proc.stderr
