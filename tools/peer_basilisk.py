"""An independent peer for the SIL plant: the same free drift in Basilisk (bsk 2.12.1, PyPI).

    make plant-peer            (a virtual environment of its own: build/peer-venv, requirements-peer.txt)
    PYTHONPATH=. build/peer-venv/bin/python -m tools.peer_basilisk --spk de421.bsp [--days 30] [--out file.csv]

Forces: EGM96 4x4 (Basilisk's SphericalHarmonicsGravityModel; the coefficients of sil/forces.py
written to a file in Basilisk's format), Sun and Moon point masses from JPL DE421 through
Basilisk's SpiceInterface (geocentric, no aberration), cannonball SRP (RadiationPressure) with
Basilisk's conical Eclipse, its area scaled so that the pressure is the plant's 4.56e-6 N/m^2.
The Earth's orientation is the plant's Greenwich convention, R3(theta0 + eps t) P0 (docs/sil.md,
"The plant"), written every step into the Earth's planet message by a small Python module.
Integrator: RKF78 at a 5 s step (step halving moves the 30-day end point by 9 mm).

Basilisk refreshes messages once per task step and extrapolates the Earth's rotation matrix
linearly within it (not orthogonal: 11.7 m of along-track error after a day at 5 s, --mode
basilisk); the default --mode midpoint holds the exactly orthogonal matrix of the step's
midpoint and gives the eclipse and SRP modules the states predicted to it.

No network: Basilisk's support-data fetcher (imported by simIncludeGravBody, which contacts
GitHub) is never imported; SpiceInterface gets local kernels only (the DE421 file, and a
leap-second kernel written here from the IERS leap-second table).
Output: CSV, t_s, ICRF position and velocity, and the Greenwich-frame position (x_g_km, y_g_km,
z_g_km), the format tools/plant_accuracy.py --peer reads.
"""
import argparse
import math
import os
import sys
import time

import numpy as np
from Basilisk.architecture import astroConstants, messaging, sysModel
from Basilisk.simulation import eclipse, gravityEffector, radiationPressure, spacecraft, spiceInterface, svIntegrators
from Basilisk.simulation.pointMassGravityModel import PointMassGravityModel
from Basilisk.utilities import SimulationBaseClass, macros

from sil.forces import EGM96_NORMALIZED  # the model's data, not its code (scripts/peer.sh: PYTHONPATH)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# TAI - UTC (IERS Bulletin C) and the TDB - TT constants of the SPICE leap-second kernel format.
LEAP_SECONDS = ["1972-JAN-1", "1972-JUL-1", "1973-JAN-1", "1974-JAN-1", "1975-JAN-1", "1976-JAN-1", "1977-JAN-1",
                "1978-JAN-1", "1979-JAN-1", "1980-JAN-1", "1981-JUL-1", "1982-JUL-1", "1983-JUL-1", "1985-JUL-1",
                "1988-JAN-1", "1990-JAN-1", "1991-JAN-1", "1992-JUL-1", "1993-JUL-1", "1994-JUL-1", "1996-JAN-1",
                "1997-JUL-1", "1999-JAN-1", "2006-JAN-1", "2009-JAN-1", "2012-JUL-1", "2015-JUL-1", "2017-JAN-1"]



def write_lsk(path):
    rows = "\n".join(f"                           {10 + i},   @{d}" for i, d in enumerate(LEAP_SECONDS))
    text = ("KPL/LSK\n\nLeap seconds (TAI - UTC = 37 s since 2017-JAN-1), written by tools/peer_basilisk.py.\n\n"
            "\\begindata\n\nDELTET/DELTA_T_A       =   32.184\nDELTET/K               =    1.657D-3\n"
            "DELTET/EB              =    1.671D-2\nDELTET/M               = (  6.239996D0   1.99096871D-7 )\n\n"
            f"DELTET/DELTA_AT        = ( {rows.strip()} )\n\n\\begintext\n")
    with open(path, "w") as f:
        f.write(text)


# ----------------------------------------------------------------------------- constants (spec)
GM_EARTH = 398600.4415          # km^3/s^2 (EGM96)
R_EARTH = 6378.1363             # km (EGM96 reference radius)
GM_SUN = 1.32712440018e11       # km^3/s^2
GM_MOON = 4902.800066           # km^3/s^2
EPS = 7.292115e-5               # rad/s, Earth rotation rate of the G convention
GM_RS = 398600.4418             # km^3/s^2, used only for the initial radius R_s
P_SRP = 4.56e-6                 # N/m^2 at 1 AU
AU_KM = 149597870.7             # km
C_R = 1.3
A_OVER_M = 0.02                 # m^2/kg
MASS = 1000.0                   # kg (any value; area is chosen so A/m = 0.02)
EPOCH_UTC = "2026 MAR 20 00:00:00.000 (UTC)"
JD_UTC_EPOCH = 2461119.5        # 2026-03-20T00:00:00 UTC, UT1 = UTC
TT_MINUS_UTC = 69.184           # s

ARCSEC = math.pi / (180.0 * 3600.0)


# ----------------------------------------------------------------------------- frame convention
def R2(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def R3(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


def dR3(a):
    """d R3(a) / da."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[-s, c, 0.0], [-c, -s, 0.0], [0.0, 0.0, 0.0]])


# The frame convention written again here on purpose (not imported from sil/plant.py): the peer's
# conversion of the initial state and of its output is an independent check of the plant's.
def precession_iau1976(jd_tt):
    """IAU 1976 precession matrix (Lieske 1977), J2000 -> mean of date."""
    T = (jd_tt - 2451545.0) / 36525.0
    zeta = (2306.2181 * T + 0.30188 * T ** 2 + 0.017998 * T ** 3) * ARCSEC
    z = (2306.2181 * T + 1.09468 * T ** 2 + 0.018203 * T ** 3) * ARCSEC
    theta = (2004.3109 * T - 0.42665 * T ** 2 - 0.041833 * T ** 3) * ARCSEC
    return R3(-z) @ R2(theta) @ R3(-zeta)


def gmst_iau1982(jd_ut1):
    d = jd_ut1 - 2451545.0
    Tc = d / 36525.0
    g = 280.46061837 + 360.98564736629 * d + 0.000387933 * Tc ** 2 - Tc ** 3 / 38710000.0
    return math.radians(g % 360.0)


P0 = precession_iau1976(JD_UTC_EPOCH + TT_MINUS_UTC / 86400.0)
THETA0 = gmst_iau1982(JD_UTC_EPOCH)


def icrf_to_g(t):
    """Matrix G <- ICRF at t seconds since the epoch."""
    return R3(THETA0 + EPS * t) @ P0


def icrf_to_g_dot(t):
    return EPS * dR3(THETA0 + EPS * t) @ P0


def initial_state():
    Rs = (GM_RS / EPS ** 2) ** (1.0 / 3.0)
    c45 = math.cos(math.radians(45.0))
    s45 = math.sin(math.radians(45.0))
    r_g = np.array([Rs * c45, Rs * s45, 0.0])
    v_g = np.zeros(3)
    w = np.array([0.0, 0.0, EPS])
    M = (R3(THETA0) @ P0).T
    r_i = M @ r_g
    v_i = M @ (v_g + np.cross(w, r_g))
    return r_i, v_i


# ----------------------------------------------------------------------------- gravity file
def write_grav_file(path, degree=4):
    """Basilisk/JPL-format coefficient file (SI units: m, m^3/s^2), fully normalized."""
    lines = ["%.16E, %.16E, %.10E, %d, %d, 1, 0.0, 0.0" % (R_EARTH * 1e3, GM_EARTH * 1e9, EPS, degree, degree)]
    for n in range(0, degree + 1):
        for m in range(0, n + 1):
            if n == 0:
                c, s = 1.0, 0.0
            elif n == 1:
                c, s = 0.0, 0.0
            else:
                c, s = EGM96_NORMALIZED[(n, m)]
            lines.append("%5d, %5d, %.17E, %.17E, 0.0, 0.0" % (n, m, c, s))
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


# ----------------------------------------------------------------------------- python modules
class EarthFrameAndMidpointFeeder(sysModel.SysModel):
    """Writes, every task step t (after the spacecraft has integrated up to t):

    * earthOutMsg: the Earth's SpicePlanetStateMsg (geocentric ephemeris, so position = velocity = 0)
      carrying the G-convention orientation. It is read by the gravity effector for the step [t, t+h].
        mode 'midpoint': J20002Pfix = R3(theta(t+h/2)) P0, J20002Pfix_dot = 0   (default)
        mode 'basilisk': J20002Pfix = R3(theta(t)) P0,     J20002Pfix_dot = d/dt (Basilisk's usual
                         linear extrapolation dcm + dcm_dot*dt inside the step)
    * scMidMsg / sunMidMsg: spacecraft and Sun states predicted to t+h/2 (mode 'midpoint') or
      copied at t (mode 'basilisk'); these feed the Eclipse and RadiationPressure modules, which
      Basilisk evaluates only once per task step.
    """

    def __init__(self, step_s, mode):
        super().__init__()
        self.h = step_s
        self.mode = mode
        self.scInMsg = messaging.SCStatesMsgReader()
        self.sunInMsg = messaging.SpicePlanetStateMsgReader()
        self.earthOutMsg = messaging.SpicePlanetStateMsg()
        self.scMidMsg = messaging.SCStatesMsg()
        self.sunMidMsg = messaging.SpicePlanetStateMsg()
        self.earthPl = messaging.SpicePlanetStateMsgPayload()
        self.earthPl.PlanetName = "earth"
        self.earthPl.PositionVector = [0.0, 0.0, 0.0]
        self.earthPl.VelocityVector = [0.0, 0.0, 0.0]
        self.earthPl.computeOrient = 1
        self.scPl = messaging.SCStatesMsgPayload()
        self.sunPl = messaging.SpicePlanetStateMsgPayload()
        self.sunPl.PlanetName = "sun"
        self.mu_m = GM_EARTH * 1e9

    def _write(self, t_ns):
        t = t_ns * 1e-9
        if self.mode == "midpoint":
            tau = 0.5 * self.h
            D = icrf_to_g(t + tau)
            Ddot = np.zeros((3, 3))
        else:
            tau = 0.0
            D = icrf_to_g(t)
            Ddot = icrf_to_g_dot(t)
        self.earthPl.J20002Pfix = D.tolist()
        self.earthPl.J20002Pfix_dot = Ddot.tolist()
        self.earthOutMsg.write(self.earthPl, t_ns, self.moduleID)

        sc = self.scInMsg()
        r = np.array(sc.r_BN_N)
        v = np.array(sc.v_BN_N)
        if tau > 0.0:
            a = -self.mu_m * r / np.linalg.norm(r) ** 3
            r = r + v * tau + 0.5 * a * tau * tau
            v = v + a * tau
        self.scPl.r_BN_N = r.tolist()
        self.scPl.v_BN_N = v.tolist()
        self.scMidMsg.write(self.scPl, t_ns, self.moduleID)

        sun = self.sunInMsg()
        rs = np.array(sun.PositionVector) + tau * np.array(sun.VelocityVector)
        self.sunPl.PositionVector = rs.tolist()
        self.sunPl.VelocityVector = list(sun.VelocityVector)
        self.sunPl.J20002Pfix = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
        self.sunPl.J2000Current = sun.J2000Current
        self.sunMidMsg.write(self.sunPl, t_ns, self.moduleID)

    def Reset(self, CurrentSimNanos):
        self._write(CurrentSimNanos)

    def UpdateState(self, CurrentSimNanos):
        self._write(CurrentSimNanos)


# ----------------------------------------------------------------------------- simulation
def srp_area_basilisk():
    """Area (m^2) to give Basilisk's cannonball model the spec's P = 4.56e-6 N/m^2 at 1 AU.

    Basilisk: F = C_R * A * (SOLAR_FLUX_EARTH / SPEED_LIGHT) * (AU_bsk*1000 / d)^2, with
    SOLAR_FLUX_EARTH = 1361 W/m^2, SPEED_LIGHT = 299792458 m/s, AU_bsk = 149597870.693 km.
    Spec:     a = C_R * (A/m) * P * (AU / d)^2 with P = 4.56e-6, AU = 149597870.7 km.
    """
    p_bsk = astroConstants.SOLAR_FLUX_EARTH / astroConstants.SPEED_LIGHT
    au_bsk = astroConstants.AU
    a_nom = A_OVER_M * MASS
    return a_nom * (P_SRP / p_bsk) * (AU_KM / au_bsk) ** 2


def point_mass(name, gm_km3ps2, radius_m, msg):
    body = gravityEffector.GravBodyData()
    body.planetName = name
    body.mu = gm_km3ps2 * 1e9
    body.radEquator = radius_m
    body.isCentralBody = False
    body.gravityModel = PointMassGravityModel()
    body.planetBodyInMsg.subscribeTo(msg)
    return body


def make_spacecraft(r0_km, v0_kmps, integrator: str):
    """The spacecraft hub (translation only) at the initial state, with its integrator."""
    sc = spacecraft.Spacecraft()
    sc.ModelTag = "geoSat"
    sc.pointMassTranslationalOnly = True
    sc.hub.mHub = MASS
    sc.hub.r_CN_NInit = (r0_km * 1e3).tolist()
    sc.hub.v_CN_NInit = (v0_kmps * 1e3).tolist()
    if integrator == "rkf78":
        integ = svIntegrators.svIntegratorRKF78(sc)
        integ.relTol = 1e-14
        integ.absTol = 1e-7   # m
    elif integrator == "rk4":
        integ = svIntegrators.svIntegratorRK4(sc)
    else:
        raise ValueError(integrator)
    sc.setIntegrator(integ)
    return sc


def make_spice(lsk: str, spk: str):
    """SPICE (Sun, Moon; geocentric, J2000 = ICRF, no aberration)."""
    spice = spiceInterface.SpiceInterface(auto_configure_kernels=False)
    spice.ModelTag = "spice"
    spice.clearKernelPaths()
    spice.addKernelPaths([lsk, spk])
    spice.UTCCalInit = EPOCH_UTC
    spice.zeroBase = "earth"
    spice.referenceBase = "j2000"
    spice.addPlanetNames(["sun", "moon"])
    # Orientation of Sun/Moon is irrelevant (point masses); map them to J2000 so no PCK is needed.
    spice.planetFrames = spiceInterface.StringVector(["J2000", "J2000"])
    return spice


def add_gravity(sc, feeder, grav_file: str, sun_msg, moon_msg) -> None:
    """EGM96 4x4 about the Earth (its frame from the feeder), the Sun and the Moon as point masses."""
    earth = gravityEffector.GravBodyData()
    earth.planetName = "earth"
    earth.mu = GM_EARTH * 1e9
    earth.radEquator = R_EARTH * 1e3
    earth.isCentralBody = True
    earth.useSphericalHarmonicsGravityModel(grav_file, 4)
    earth.planetBodyInMsg.subscribeTo(feeder.earthOutMsg)
    sun = point_mass("sun", GM_SUN, 695000e3, sun_msg)
    moon = point_mass("moon", GM_MOON, 1737.4e3, moon_msg)
    sc.gravField.gravBodies = spacecraft.GravBodyVector([earth, sun, moon])


def add_srp(sc, feeder):
    """The conical eclipse (Basilisk's) and cannonball SRP; returns both."""
    ecl = eclipse.Eclipse()
    ecl.ModelTag = "eclipse"
    ecl.sunInMsg.subscribeTo(feeder.sunMidMsg)
    ecl.addPlanetToModel(feeder.earthOutMsg)
    ecl.addSpacecraftToModel(feeder.scMidMsg)
    srp = radiationPressure.RadiationPressure()
    srp.ModelTag = "srp"
    srp.setUseCannonballModel()
    srp.area = srp_area_basilisk()
    srp.coefficientReflection = C_R
    srp.sunEphmInMsg.subscribeTo(feeder.sunMidMsg)
    srp.sunEclipseInMsg.subscribeTo(ecl.eclipseOutMsgs[0])
    sc.addDynamicEffector(srp)
    return ecl, srp


def eclipse_stats(ecl_rec, step_s: float) -> dict:
    et = np.array(ecl_rec.times(), dtype=np.int64) * 1e-9
    il = np.array(ecl_rec.illuminationFactor)
    shadow = il < 1.0
    entries = np.flatnonzero(shadow[1:] & ~shadow[:-1]) + 1
    return dict(n_entries=len(entries), first_entry_s=(et[entries[0]] if len(entries) else None),
                shadow_time_s=float(np.sum(1.0 - il[:-1]) * step_s) if len(il) > 1 else 0.0,
                min_illum=float(il.min()) if len(il) else None)


def recorded(rec):
    """The sampled states: t (s), ICRF r, v (km, km/s) and Greenwich r (km), unique times."""
    t_ns = np.array(rec.times(), dtype=np.int64)
    r = np.array(rec.r_BN_N) / 1e3
    v = np.array(rec.v_BN_N) / 1e3
    # keep unique sample times (the recorder may log t=0 twice: Reset + first update)
    _, idx = np.unique(t_ns, return_index=True)
    t_ns, r, v = t_ns[idx], r[idx], v[idx]
    t_s = t_ns * 1e-9
    rg = np.array([icrf_to_g(t) @ ri for t, ri in zip(t_s, r, strict=True)])
    return t_s, r, v, rg


def write_csv(out: str, t_s, r, v, rg) -> None:
    with open(out, "w") as f:
        f.write("t_s,x_icrf_km,y_icrf_km,z_icrf_km,vx_icrf_kmps,vy_icrf_kmps,vz_icrf_kmps,x_g_km,y_g_km,z_g_km\n")
        for k in range(len(t_s)):
            vals = [t_s[k], *r[k], *v[k], *rg[k]]
            f.write(",".join("%.17g" % x for x in vals) + "\n")


def print_run(info: dict, integrator: str, step_s: float, mode: str, out) -> None:
    print("epoch %s  theta0 = %.17g rad  P0 =\n%s" % (EPOCH_UTC, THETA0, np.array2string(P0, precision=17)))
    print("initial ICRF r [km] = %.17g %.17g %.17g" % tuple(info["r0"]))
    print("initial ICRF v [km/s] = %.17g %.17g %.17g" % tuple(info["v0"]))
    print("SRP area given to Basilisk = %.17g m^2 (mass %g kg)" % (info["srp_area"], MASS))
    print("integrator %s, task step %g s, mode %s" % (integrator, step_s, mode))
    print("wall time %.2f s, %.1f simulated s per wall s, %d samples" % (info["wall_s"], info["throughput"], info["n"]))
    print("eclipse (Basilisk illumination factor, sampled each task step): %s" % info["eclipse"])
    if out:
        print("wrote", out)


def run(days, step_s, sample_s, spk, kernel_dir, mode="midpoint", integrator="rkf78", out=None, quiet=False):
    os.makedirs(kernel_dir, exist_ok=True)
    lsk = os.path.join(kernel_dir, "leapseconds.tls")
    grav_file = os.path.join(kernel_dir, "EGM96_4x4_normalized_basilisk.csv")
    write_lsk(lsk)
    write_grav_file(grav_file)
    r0_km, v0_kmps = initial_state()

    sim = SimulationBaseClass.SimBaseClass()
    sim.SetProgressBar(False)
    proc = sim.CreateNewProcess("dynProc")
    step_ns = macros.sec2nano(step_s)
    if abs(step_ns * 1e-9 - step_s) > 0:
        step_ns = int(round(step_s * 1e9))
    proc.addTask(sim.CreateNewTask("dynTask", step_ns))

    sc = make_spacecraft(r0_km, v0_kmps, integrator)
    spice = make_spice(lsk, spk)
    sun_msg = spice.planetStateOutMsgs[0]
    moon_msg = spice.planetStateOutMsgs[1]
    # --- frame/midpoint feeder
    feeder = EarthFrameAndMidpointFeeder(step_s, mode)
    feeder.ModelTag = "earthFrameFeeder"
    feeder.scInMsg.subscribeTo(sc.scStateOutMsg)
    feeder.sunInMsg.subscribeTo(sun_msg)
    add_gravity(sc, feeder, grav_file, sun_msg, moon_msg)
    ecl, srp = add_srp(sc, feeder)

    # Execution order inside one task call at time t (higher priority first):
    #   spacecraft integrates [t-h, t] with messages written at t-h, writes state(t);
    #   spice writes Sun/Moon(t); feeder writes Earth frame + midpoint states; eclipse; SRP reads.
    sim.AddModelToTask("dynTask", sc, 100)
    sim.AddModelToTask("dynTask", spice, 90)
    sim.AddModelToTask("dynTask", feeder, 80)
    sim.AddModelToTask("dynTask", ecl, 70)
    sim.AddModelToTask("dynTask", srp, 60)

    sample_ns = int(round(sample_s * 1e9))
    rec = sc.scStateOutMsg.recorder(sample_ns)
    sim.AddModelToTask("dynTask", rec, 10)
    ecl_rec = ecl.eclipseOutMsgs[0].recorder()   # every task step (eclipse statistics)
    sim.AddModelToTask("dynTask", ecl_rec, 5)

    sim.InitializeSimulation()
    t_end_ns = int(round(days * 86400.0 * 1e9))
    sim.ConfigureStopTime(t_end_ns)
    w0 = time.perf_counter()
    sim.ExecuteSimulation()
    wall = time.perf_counter() - w0

    t_s, r, v, rg = recorded(rec)
    info = dict(wall_s=wall, sim_s=days * 86400.0, throughput=days * 86400.0 / wall,
                r0=r0_km, v0=v0_kmps, srp_area=srp.area, n=len(t_s), eclipse=eclipse_stats(ecl_rec, step_s))
    if out:
        write_csv(out, t_s, r, v, rg)
    if not quiet:
        print_run(info, integrator, step_s, mode, out)
    return t_s, r, v, rg, info


def main():
    ap = argparse.ArgumentParser(prog="tools/peer_basilisk.py", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--spk", required=True, help="JPL DE421 file (the one skyfield-data bundles)")
    ap.add_argument("--kernels", default=os.path.join(ROOT, "build", "peer", "kernels"),
                    help="directory for the generated leap-second and gravity files [build/peer/kernels]")
    ap.add_argument("--days", type=float, default=30.0)
    ap.add_argument("--out", default=None)
    ap.add_argument("--sample", type=float, default=3600.0, help="output sampling [s]")
    ap.add_argument("--step", type=float, default=5.0, help="Basilisk task (= integrator) step [s]")
    ap.add_argument("--integrator", choices=["rkf78", "rk4"], default="rkf78")
    ap.add_argument("--mode", choices=["midpoint", "basilisk"], default="midpoint",
                    help="how the once-per-step quantities (Earth dcm, eclipse, SRP sun vector) are sampled")
    a = ap.parse_args()
    if not os.path.isfile(a.spk):
        print(f"peer_basilisk: --spk: no such file {a.spk}", file=sys.stderr)
        return 2
    if not 0 < a.days <= 366 or not a.step > 0 or not a.sample >= a.step:
        print("peer_basilisk: --days in (0, 366], --step > 0, --sample >= --step", file=sys.stderr)
        return 2
    run(a.days, a.step, a.sample, a.spk, a.kernels, a.mode, a.integrator, a.out)
    return 0


if __name__ == "__main__":
    from gsscommon.cli import guarded

    sys.exit(guarded("python -m tools.peer_basilisk", main))
