#!/usr/bin/env python3
"""Generate the reference test vectors of the fsw/ math core with numpy/scipy.

This script is the provenance of tests/unit/ref_vectors.h: every reference value there is
computed here by an independent implementation (LAPACK through numpy/scipy, adaptive
quadrature, 50-digit mpmath), never by the C code under test. Seeds are fixed, so a rerun reproduces the file
up to the last bits of the BLAS in use; tests/python/test_ref_vectors.py checks that.

Usage: python tests/ref/gen_vectors.py [--out FILE]   (default tests/unit/ref_vectors.h)
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import mpmath
import numpy as np
import scipy.integrate
import scipy.linalg

from gsscommon.model import geo_model  # the model written from eq. 7 in numpy


def geo_a(lambda_deg: float) -> np.ndarray:
    return geo_model(lambda_deg)[2]


def paper_closed_loop(alpha: float, lambda_deg: float = 45.0) -> np.ndarray:
    """A_C(alpha) = A + B K(alpha), eqs. (22)-(23), paper gains."""
    a = geo_a(lambda_deg)
    s = np.diag([5e-4, 2e-4, 1.5e-4])
    tau = 2500.0
    k = -np.hstack([alpha * a[3:, :3] + s / (2 * tau), alpha * a[3:, 3:] + s + np.eye(3) / (2 * tau)])
    ac = a.copy()
    ac[3:, :] += k
    return ac


def fmt(x: float) -> str:
    return repr(float(x))


def c_matrix(m: np.ndarray, size: int) -> str:
    rows = []
    for i in range(m.shape[0]):
        vals = ", ".join(fmt(v) for v in m[i])
        pad = "" if m.shape[1] == size else ""
        rows.append("{" + vals + pad + "}")
    return "{" + ",\n      ".join(rows) + "}"


def c_vector(v) -> str:
    return "{" + ", ".join(fmt(x) for x in v) + "}"


def expm_cases(rng):
    cases = []
    cases.append(("random6", rng.normal(size=(6, 6)) * 0.5))
    cases.append(("random6_norm40", rng.normal(size=(6, 6)) * 8.0))  # many squarings
    cases.append(("random12", rng.normal(size=(12, 12)) * 0.3))
    cases.append(("geo_A_T600", geo_a(45.0) * 600.0))
    cases.append(("geo_AC_T3600", paper_closed_loop(1.0) * 3600.0))
    d = np.logspace(-4, 4, 6)  # similarity D R D^-1: entries spread 1e-8 .. 1e8
    r = rng.normal(size=(6, 6)) * 0.4
    cases.append(("graded6", np.diag(d) @ r @ np.diag(1.0 / d)))
    # 50-digit mpmath (Taylor with scaling and squaring at high precision) rather than
    # scipy: for the norm-40 case scipy.linalg.expm itself is off by 1.4e-12 relative.
    mpmath.mp.dps = 50
    return [(name, a, np.array(mpmath.expm(mpmath.matrix(a.tolist())).tolist(), dtype=float))
            for name, a in cases]


def quad_matrix(fun, t):
    val, _err = scipy.integrate.quad_vec(fun, 0.0, t, epsabs=0.0, epsrel=1e-13, limit=400)
    return val


def discretize_cases(rng):
    out = []
    for name, a, t in [
        ("geo_T60", geo_a(45.0), 60.0),
        ("geo_T600", geo_a(-120.0), 600.0),
        ("stable_random_T2", rng.normal(size=(6, 6)) * 0.3 - np.eye(6), 2.0),
    ]:
        eat = scipy.linalg.expm(a * t)
        integral = quad_matrix(lambda s: scipy.linalg.expm(a * s), t)
        q = np.zeros((6, 6))
        q[3:, 3:] = np.eye(3)  # B B^T
        gram = quad_matrix(lambda s: scipy.linalg.expm(a * s) @ q @ scipy.linalg.expm(a.T * s), t)
        out.append((name, a, t, eat, integral, q, gram))
    return out


def lyap_cases(rng):
    out = []
    m = rng.normal(size=(6, 6))
    a = m - (np.max(np.linalg.eigvals(m).real) + 0.5) * np.eye(6)
    c = rng.normal(size=(6, 6))
    out.append(("random_hurwitz", a, c @ c.T + 0.1 * np.eye(6)))
    out.append(("paper_AC_alpha1_C_I", paper_closed_loop(1.0), np.eye(6)))  # defective
    out.append(("paper_AC_alpha0.8_C_I", paper_closed_loop(0.8), np.eye(6)))
    d = np.diag([1.0, 1.0, 1.0, 1e4, 1e4, 1e4])  # km vs km/s weighting
    out.append(("paper_AC_alpha1.2_C_scaled", paper_closed_loop(1.2), d @ d))
    res = []
    for name, a, c in out:
        res.append((name, a, c, lyap_reference(a, c)))
    return res


def lyap_reference(a: np.ndarray, c: np.ndarray) -> np.ndarray:
    """a^T p + p a = -c solved as the 36x36 Kronecker system in 40-digit mpmath.

    scipy.linalg.solve_continuous_lyapunov (Bartels-Stewart in double) agrees with this to
    1e-15 on well-conditioned cases but is off by 2e-12 on the alpha = 0.8 loop, so the
    high-precision solve is the reference."""
    mpmath.mp.dps = 40
    eye = np.eye(6)
    kron = np.kron(eye, a.T) + np.kron(a.T, eye)  # vec(a^T p + p a), column-major vec
    x = mpmath.lu_solve(mpmath.matrix(kron.tolist()), mpmath.matrix((-c.flatten(order="F")).tolist()))
    p = np.array([float(x[i]) for i in range(36)]).reshape(6, 6, order="F")
    check = scipy.linalg.solve_continuous_lyapunov(a.T, -c)
    assert np.max(np.abs(check - p)) <= 1e-10 * np.max(np.abs(p)), "scipy and mpmath disagree"
    return 0.5 * (p + p.T)


def eig_cases(rng):
    out = [
        ("random6", rng.normal(size=(6, 6))),
        ("random12", rng.normal(size=(12, 12))),
        ("paper_AC_alpha1.2", paper_closed_loop(1.2)),
        ("paper_Phi_T60", None),
    ]
    res = []
    for name, a in out:
        if a is None:
            ga = geo_a(45.0)
            t = 60.0
            eat = scipy.linalg.expm(ga * t)
            integral = quad_matrix(lambda s: scipy.linalg.expm(ga * s), t)
            ac = paper_closed_loop(1.0)
            k = ac[3:, :] - ga[3:, :]
            a = eat + integral[:, 3:] @ k
        w = np.linalg.eigvals(a)
        # LAPACK's order depends on the build and the CPU (conjugates and near-equal real parts
        # come out either way): sort by real part (to 1e-9 of the spectral radius) then imaginary
        # part, so the committed file does not depend on the machine (the C test matches sets).
        scale = float(np.max(np.abs(w)))
        w = w[np.lexsort((w.imag, np.round(w.real / scale, 9)))]
        res.append((name, a, w))
    return res


def sym_cases(rng):
    q, _ = np.linalg.qr(rng.normal(size=(6, 6)))
    spd = q @ np.diag([0.5, 1.0, 2.0, 3.0, 5.0, 8.0]) @ q.T
    ind = q @ np.diag([-3.0, -1.0, 0.0, 1e-3, 2.0, 7.0]) @ q.T
    d = np.diag(np.logspace(-4, 4, 6))
    g = rng.normal(size=(6, 6))
    graded = d @ (g @ g.T + 6.0 * np.eye(6)) @ d  # entries and eigenvalues 1e-8 .. 1e8
    res = []
    for name, a in [("spd", spd), ("indefinite", ind), ("graded_1e-8_1e8", graded)]:
        a = 0.5 * (a + a.T)
        w = np.linalg.eigvalsh(a)
        # log det from LAPACK's Cholesky: relatively accurate for graded D M D matrices,
        # unlike the small eigenvalues of a dense solver (0 marks "not PD").
        logdet = 2.0 * np.sum(np.log(np.diag(scipy.linalg.cholesky(a, lower=True)))) if w[0] > 0 else 0.0
        res.append((name, a, w, logdet))
    return res


def phi_cases():
    """Sampled closed loop of the paper's gains at alpha = 1 for several periods."""
    ga = geo_a(45.0)
    k = paper_closed_loop(1.0)[3:, :] - ga[3:, :]
    res = []
    for t in [60.0, 600.0, 3000.0, 6000.0, 12000.0, 20000.0]:
        eat = scipy.linalg.expm(ga * t)
        integral = quad_matrix(lambda s: scipy.linalg.expm(ga * s), t)
        phi = eat + integral[:, 3:] @ k
        res.append((t, phi, float(np.max(np.abs(np.linalg.eigvals(phi))))))
    return res


def render() -> str:
    rng = np.random.default_rng(20261214)
    lines = [
        "/* Generated by tests/ref/gen_vectors.py (numpy %s, scipy %s). Do not edit: rerun the"
        % (np.__version__, scipy.__version__),
        " * script. Reference values are from numpy/scipy (LAPACK, adaptive quadrature), never",
        " * from the code under test. */",
        "#ifndef REF_VECTORS_H",
        "#define REF_VECTORS_H",
        "#include <stddef.h>",
        "",
        "typedef struct { const char *name; size_t n; double a[12][12]; double expa[12][12]; } ref_expm_t;",
        "typedef struct { const char *name; double a[6][6]; double period_s; double e_at[6][6];",
        "                 double int_e_as[6][6]; double q[6][6]; double gramian[6][6]; } ref_disc_t;",
        "typedef struct { const char *name; double a[6][6]; double c[6][6]; double p[6][6]; } ref_lyap_t;",
        "typedef struct { const char *name; size_t n; double a[12][12]; double re[12]; double im[12]; } ref_eig_t;",
        "typedef struct { const char *name; double a[6][6]; double eig[6]; double logdet; } ref_sym_t;",
        "typedef struct { double period_s; double phi[6][6]; double spectral_radius; } ref_phi_t;",
        "",
    ]

    def pad12(m):
        z = np.zeros((12, 12))
        z[: m.shape[0], : m.shape[1]] = m
        return z

    lines.append("static const ref_expm_t REF_EXPM[] = {")
    for name, a, e in expm_cases(rng):
        lines.append('  {"%s", %d,\n     %s,\n     %s},' % (name, a.shape[0], c_matrix(pad12(a), 12), c_matrix(pad12(e), 12)))
    lines.append("};")
    lines.append("static const ref_disc_t REF_DISC[] = {")
    for name, a, t, eat, integral, q, gram in discretize_cases(rng):
        lines.append(
            '  {"%s", %s, %s,\n     %s,\n     %s,\n     %s,\n     %s},'
            % (name, c_matrix(a, 6), fmt(t), c_matrix(eat, 6), c_matrix(integral, 6), c_matrix(q, 6), c_matrix(gram, 6))
        )
    lines.append("};")
    lines.append("static const ref_lyap_t REF_LYAP[] = {")
    for name, a, c, p in lyap_cases(rng):
        lines.append('  {"%s", %s,\n     %s,\n     %s},' % (name, c_matrix(a, 6), c_matrix(c, 6), c_matrix(p, 6)))
    lines.append("};")
    lines.append("static const ref_eig_t REF_EIG[] = {")
    for name, a, w in eig_cases(rng):
        re = np.zeros(12)
        im = np.zeros(12)
        re[: len(w)] = w.real
        im[: len(w)] = w.imag
        lines.append('  {"%s", %d,\n     %s,\n     %s,\n     %s},' % (name, a.shape[0], c_matrix(pad12(a), 12), c_vector(re), c_vector(im)))
    lines.append("};")
    lines.append("static const ref_sym_t REF_SYM[] = {")
    for name, a, w, logdet in sym_cases(rng):
        lines.append('  {"%s", %s,\n     %s, %s},' % (name, c_matrix(a, 6), c_vector(w), fmt(logdet)))
    lines.append("};")
    lines.append("static const ref_phi_t REF_PHI[] = {")
    for t, phi, rho in phi_cases():
        lines.append("  {%s, %s, %s}," % (fmt(t), c_matrix(phi, 6), fmt(rho)))
    lines.append("};")
    lines.append("#define REF_COUNT(x) (sizeof(x) / sizeof((x)[0]))")
    lines.append("#endif /* REF_VECTORS_H */")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "unit" / "ref_vectors.h"),
                        help="output header (default: tests/unit/ref_vectors.h)")
    args = parser.parse_args(argv)
    Path(args.out).write_text(render())
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    from gsscommon.cli import guarded

    sys.exit(guarded("python -m tests.ref.gen_vectors", main))
