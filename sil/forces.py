"""Force models of the SIL plant, in the Greenwich (Earth-fixed) frame. Units: km, s.

* Earth gravity: EGM96 spherical harmonics to degree and order 4 (fully normalized,
  tide-free coefficients of Lemoine et al., "The Development of the Joint NASA GSFC and NIMA
  Geopotential Model EGM96", NASA/TP-1998-206861), evaluated with the Cunningham V/W recursion
  (Montenbruck & Gill, Satellite Orbits, 2000, sec. 3.2.4-3.2.5).
* Sun and Moon: the low-precision analytic series of Montenbruck & Gill (sec. 3.3.2; Sun
  ~0.1 deg, Moon ~several arcmin), brought from the J2000 ecliptic to the mean ecliptic and
  equinox of date by the general precession in longitude (1.3972 deg per century; nutation,
  < 20", is neglected), then rotated into the Greenwich frame by the Greenwich angle
  theta(t) = GMST(epoch) + eps t (sil/plant.py's Frame; eps as in fsw/). JPL DE421 is the
  plant's default instead (sil/plant.py). They are third bodies:
  a = mu_b ((r_b - r)/|r_b - r|^3 - r_b/|r_b|^3).
* Solar radiation pressure: cannonball, a = -nu P C_R (A/m) (AU/d)^2 u, u the unit vector from
  the satellite to the Sun, P = 4.56e-6 N/m^2 at 1 AU, nu the visible fraction of the Sun's disc
  behind the Earth (conical shadow with penumbra, Montenbruck & Gill sec. 3.4.2).

These are the reference mode's forces (sil/plant.py); the fast mode's compiled core
(sil/plant/gss_plant.c) implements the same equations and is tested against them.
"""
from __future__ import annotations

import math
from datetime import UTC, datetime

import numpy as np

GM_EGM96_KM3PS2 = 398600.4415  # EGM96
R_EGM96_KM = 6378.1363  # EGM96 reference radius
GM_SUN_KM3PS2 = 1.32712440018e11  # IAU / DE405
GM_MOON_KM3PS2 = 4902.800066  # DE405
AU_KM = 149597870.7  # IAU 2012
R_SUN_KM = 696000.0  # solar radius for the shadow (Montenbruck & Gill, 3.4.2)
P_SUN_NPM2 = 4.56e-6  # solar radiation pressure at 1 AU, N/m^2 (Montenbruck & Gill, 3.4)
OBLIQUITY_DEG = 23.43929111  # of J2000
TT_MINUS_UTC_S = 69.184  # 37 leap seconds + 32.184 s (valid since 2017)

# Fully normalized EGM96 coefficients (n, m): (C, S), degree and order <= 4.
EGM96_NORMALIZED = {
    (2, 0): (-4.84165371736e-04, 0.0),
    (2, 1): (-1.86987635955e-10, 1.19528012031e-09),
    (2, 2): (2.43914352398e-06, -1.40016683654e-06),
    (3, 0): (9.57254173792e-07, 0.0),
    (3, 1): (2.02998882184e-06, 2.48513158716e-07),
    (3, 2): (9.04627768605e-07, -6.19025944205e-07),
    (3, 3): (7.21072657057e-07, 1.41435626958e-06),
    (4, 0): (5.39873863789e-07, 0.0),
    (4, 1): (-5.36321616971e-07, -4.73440265853e-07),
    (4, 2): (3.50694105785e-07, 6.62671572540e-07),
    (4, 3): (9.90771803829e-07, -2.00928369177e-07),
    (4, 4): (-1.88560802735e-07, 3.08853169333e-07),
}


def unnormalized(degree: int, order: int, zonal_only: bool = False):
    """C[n][m], S[n][m] (unnormalized) up to (degree, order), with C00 = 1."""
    c = np.zeros((degree + 2, degree + 2))
    s = np.zeros((degree + 2, degree + 2))
    c[0, 0] = 1.0
    for (n, m), (cn, sn) in EGM96_NORMALIZED.items():
        if n > degree or m > order or (zonal_only and m > 0):
            continue
        k = 1.0 if m == 0 else 2.0
        norm = math.sqrt(k * (2 * n + 1) * math.factorial(n - m) / math.factorial(n + m))
        c[n, m] = cn * norm
        s[n, m] = sn * norm
    return c, s


class Gravity:
    """Earth gravity of degree/order <= 4 in the Earth-fixed frame, including the central term."""

    def __init__(self, degree: int = 4, order: int = 4, zonal_only: bool = False,
                 gm: float = GM_EGM96_KM3PS2, radius: float = R_EGM96_KM):
        if not 0 <= degree <= 4 or not 0 <= order <= degree:
            raise ValueError(f"gravity degree/order must satisfy 0 <= order <= degree <= 4, got {degree}/{order}")
        self.n_max = degree
        self.gm = gm
        self.radius = radius
        self.c, self.s = unnormalized(degree, order, zonal_only)
        # Non-zero terms (n, m, C, S, (n - m + 2)! / (n - m)!) of the acceleration sums.
        self.terms = [(n, m, float(self.c[n, m]), float(self.s[n, m]),
                       math.factorial(n - m + 2) / math.factorial(n - m))
                      for n in range(degree + 1) for m in range(n + 1)
                      if self.c[n, m] != 0.0 or self.s[n, m] != 0.0]

    def accel(self, r) -> np.ndarray:
        # Plain floats and lists: for n <= 5 the recursion is ~200 flops, and numpy's
        # per-element indexing would cost more than the arithmetic.
        x, y, z = float(r[0]), float(r[1]), float(r[2])
        radius = self.radius
        r2 = x * x + y * y + z * z
        rr = radius / r2
        x0, y0, z0 = x * rr, y * rr, z * rr
        r0 = radius * rr
        nmax = self.n_max + 1
        v = [[0.0] * (nmax + 2) for _ in range(nmax + 2)]
        w = [[0.0] * (nmax + 2) for _ in range(nmax + 2)]
        v[0][0] = radius / math.sqrt(r2)
        for m in range(nmax + 1):
            if m > 0:
                vp, wp = v[m - 1][m - 1], w[m - 1][m - 1]
                v[m][m] = (2 * m - 1) * (x0 * vp - y0 * wp)
                w[m][m] = (2 * m - 1) * (x0 * wp + y0 * vp)
            if m + 1 <= nmax:
                v[m + 1][m] = (2 * m + 1) * z0 * v[m][m]
                w[m + 1][m] = (2 * m + 1) * z0 * w[m][m]
            for n in range(m + 2, nmax + 1):
                v[n][m] = ((2 * n - 1) * z0 * v[n - 1][m] - (n + m - 1) * r0 * v[n - 2][m]) / (n - m)
                w[n][m] = ((2 * n - 1) * z0 * w[n - 1][m] - (n + m - 1) * r0 * w[n - 2][m]) / (n - m)
        ax = ay = az = 0.0
        for n, m, cnm, snm, fac in self.terms:
            vn, wn = v[n + 1], w[n + 1]
            if m == 0:
                ax -= cnm * vn[1]
                ay -= cnm * wn[1]
            else:
                ax += 0.5 * (-cnm * vn[m + 1] - snm * wn[m + 1] + fac * (cnm * vn[m - 1] + snm * wn[m - 1]))
                ay += 0.5 * (-cnm * wn[m + 1] + snm * vn[m + 1] + fac * (-cnm * wn[m - 1] + snm * vn[m - 1]))
            az += (n - m + 1) * (-cnm * vn[m] - snm * wn[m])
        k = self.gm / radius**2
        return np.array([k * ax, k * ay, k * az])


def julian_date(t: datetime) -> float:
    t = t.astimezone(UTC)
    return 2440587.5 + t.timestamp() / 86400.0


def gmst_rad(jd_ut1: float) -> float:
    """Greenwich mean sidereal time (IAU 1982, as in the Astronomical Almanac)."""
    d = jd_ut1 - 2451545.0
    tc = d / 36525.0
    deg = 280.46061837 + 360.98564736629 * d + 0.000387933 * tc * tc - tc**3 / 38710000.0
    return math.radians(deg % 360.0)


def _ecliptic_to_equatorial(lon, lat, dist):
    eps = math.radians(OBLIQUITY_DEG)
    xe = dist * math.cos(lon) * math.cos(lat)
    ye = dist * math.sin(lon) * math.cos(lat)
    ze = dist * math.sin(lat)
    return np.array([xe, ye * math.cos(eps) - ze * math.sin(eps), ye * math.sin(eps) + ze * math.cos(eps)])


PRECESSION_DEG_PER_CENTURY = 1.3972  # general precession in longitude


def sun_eci_km(jd_tt: float) -> np.ndarray:
    """Sun, mean equator and equinox of date, km (Montenbruck & Gill eq. 3.38-3.40, plus the
    precession from J2000 to date)."""
    tc = (jd_tt - 2451545.0) / 36525.0
    m = math.radians(357.5256 + 35999.049 * tc)
    lon = (math.radians(282.9400 + PRECESSION_DEG_PER_CENTURY * tc) + m
           + math.radians((6892.0 * math.sin(m) + 72.0 * math.sin(2 * m)) / 3600.0))
    dist = (149.619 - 2.499 * math.cos(m) - 0.021 * math.cos(2 * m)) * 1e6
    return _ecliptic_to_equatorial(lon, 0.0, dist)


def moon_eci_km(jd_tt: float) -> np.ndarray:
    """Moon, mean equator and equinox of date, km (Montenbruck & Gill eq. 3.45-3.47 without
    their -1.3972 T term, which refers the longitude to J2000)."""
    tc = (jd_tt - 2451545.0) / 36525.0
    d2r = math.radians
    l0 = 218.31617 + 481267.88088 * tc
    l = d2r(134.96292 + 477198.86753 * tc)
    lp = d2r(357.52543 + 35999.04944 * tc)
    f = d2r(93.27283 + 483202.01873 * tc)
    d = d2r(297.85027 + 445267.11135 * tc)
    lon_arcsec = (22640 * math.sin(l) + 769 * math.sin(2 * l) - 4586 * math.sin(l - 2 * d)
                  + 2370 * math.sin(2 * d) - 668 * math.sin(lp) - 412 * math.sin(2 * f)
                  - 212 * math.sin(2 * l - 2 * d) - 206 * math.sin(l + lp - 2 * d)
                  + 192 * math.sin(l + 2 * d) - 165 * math.sin(lp - 2 * d) + 148 * math.sin(l - lp)
                  - 125 * math.sin(d) - 110 * math.sin(l + lp) - 55 * math.sin(2 * f - 2 * d))
    lon = d2r(l0 + lon_arcsec / 3600.0)
    lat_arcsec = (18520 * math.sin(f + lon - d2r(l0) + d2r((412 * math.sin(2 * f) + 541 * math.sin(lp)) / 3600.0))
                  - 526 * math.sin(f - 2 * d) + 44 * math.sin(l + f - 2 * d) - 31 * math.sin(-l + f - 2 * d)
                  - 25 * math.sin(-2 * l + f) - 23 * math.sin(lp + f - 2 * d) + 21 * math.sin(-l + f)
                  + 11 * math.sin(-lp + f - 2 * d))
    lat = d2r(lat_arcsec / 3600.0)
    dist = (385000.0 - 20905 * math.cos(l) - 3699 * math.cos(2 * d - l) - 2956 * math.cos(2 * d)
            - 570 * math.cos(2 * l) + 246 * math.cos(2 * l - 2 * d) - 205 * math.cos(lp - 2 * d)
            - 171 * math.cos(l + 2 * d) - 152 * math.cos(l + lp - 2 * d))
    return _ecliptic_to_equatorial(lon, lat, dist)


def eci_to_greenwich(vec: np.ndarray, theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([c * vec[0] + s * vec[1], -s * vec[0] + c * vec[1], vec[2]])


def third_body(r: np.ndarray, r_body: np.ndarray, gm: float) -> np.ndarray:
    d = r_body - r
    return gm * (d / float(d @ d) ** 1.5 - r_body / float(r_body @ r_body) ** 1.5)


def shadow_conical(r: np.ndarray, r_sun: np.ndarray, r_earth: float = R_EGM96_KM) -> float:
    """Visible fraction of the Sun's disc from r (M&G eq. 3.85-3.87): 1 sunlit, 0 umbra."""
    d = r_sun - r
    rn, dn = float(np.linalg.norm(r)), float(np.linalg.norm(d))
    if float(r @ d) >= 0.0:
        return 1.0  # the Earth's centre 90 deg or more from the Sun's: c >= 90 deg > a + b
    if rn <= r_earth:
        return 0.0  # inside the Earth (a diverged trajectory): no sunlight
    a = math.asin(R_SUN_KM / dn)  # apparent radius of the Sun
    b = math.asin(r_earth / rn)  # apparent radius of the Earth
    c = math.acos(max(-1.0, min(1.0, float(-(r @ d)) / (rn * dn))))  # their apparent separation
    if c >= a + b:
        return 1.0
    if c <= b - a:
        return 0.0
    if c <= a - b:
        return 1.0 - (b / a) ** 2
    x = (c * c + a * a - b * b) / (2.0 * c)
    y = math.sqrt(max(a * a - x * x, 0.0))
    area = a * a * math.acos(max(-1.0, min(1.0, x / a))) + b * b * math.acos(max(-1.0, min(1.0, (c - x) / b))) - c * y
    return 1.0 - area / (math.pi * a * a)


def srp(r: np.ndarray, r_sun: np.ndarray, cr: float, area_to_mass_m2pkg: float) -> np.ndarray:
    """Cannonball SRP with the Earth's conical shadow, km/s^2."""
    nu = shadow_conical(r, r_sun)
    if nu == 0.0:
        return np.zeros(3)
    d = r_sun - r
    dist = np.linalg.norm(d)
    accel_mps2 = nu * P_SUN_NPM2 * cr * area_to_mass_m2pkg * (AU_KM / dist) ** 2
    return -accel_mps2 * 1e-3 * d / dist
