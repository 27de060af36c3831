/* Ground-only reference bounds; see reference_bounds.h. */
#include "reference_bounds.h"

#include <math.h>

/* Gauss-Legendre nodes and weights on [-1, 1] by Newton's iteration on P_n (the standard
 * three-term recurrence; initial guesses cos(pi (i - 1/4) / (n + 1/2))). */
static void gauss_legendre(size_t n, double *x, double *w)
{
    const double pi = 3.14159265358979323846;
    size_t i;
    for (i = 0U; i < n; ++i) {
        double z = cos(pi * ((double)i + 0.75) / ((double)n + 0.5));
        double dp = 1.0;
        int it;
        for (it = 0; it < 100; ++it) {
            double p0 = 1.0;
            double p1 = z;
            double dz;
            size_t k;
            for (k = 2U; k <= n; ++k) {
                const double p2 = ((2.0 * (double)k - 1.0) * z * p1 - ((double)k - 1.0) * p0) / (double)k;
                p0 = p1;
                p1 = p2;
            }
            dp = (double)n * (z * p1 - p0) / (z * z - 1.0);
            dz = p1 / dp;
            z -= dz;
            if (fabs(dz) < 1e-16) {
                break;
            }
        }
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
}

/* B^T e^{A^T s} at one quadrature node (3 x 6). */
typedef struct {
    double r[3][6];
} node_map_t;

/* Rows of B^T e^{A^T s} at the nodes of a composite rule on [0, T] (panels of
 * GSS_EXACT_PANEL_NODES Gauss-Legendre nodes), and the scaled weights. */
static gss_status_t node_maps(const gss_mat6_t *a, double period_s, size_t panels, node_map_t *maps, double *weights,
                              gss_matfun_work_t *work)
{
    double x[GSS_EXACT_PANEL_NODES];
    double w[GSS_EXACT_PANEL_NODES];
    const double h = period_s / (double)panels;
    size_t i;
    gauss_legendre(GSS_EXACT_PANEL_NODES, x, w);
    for (i = 0U; i < panels * GSS_EXACT_PANEL_NODES; ++i) {
        const size_t panel = i / GSS_EXACT_PANEL_NODES;
        const size_t node = i % GSS_EXACT_PANEL_NODES;
        const double s = h * ((double)panel + 0.5 * (x[node] + 1.0));
        gss_mat6_t e;
        size_t r;
        size_t c;
        gss_status_t st = gss_discretize(a, s, &e, NULL, work);
        if (st != GSS_OK) {
            return st;
        }
        for (r = 0U; r < 3U; ++r) {
            for (c = 0U; c < 6U; ++c) {
                maps[i].r[r][c] = e.m[c][r + 3U]; /* (e^{As} B)^T */
            }
        }
        weights[i] = 0.5 * h * w[node];
    }
    return GSS_OK;
}

static double h_w(const node_map_t *maps, const double *weights, size_t n, const gss_vec6_t *m)
{
    double sum = 0.0;
    size_t i;
    for (i = 0U; i < n; ++i) {
        double u2 = 0.0;
        size_t r;
        for (r = 0U; r < 3U; ++r) {
            double u = 0.0;
            size_t c;
            for (c = 0U; c < 6U; ++c) {
                u += maps[i].r[r][c] * m->v[c];
            }
            u2 += u * u;
        }
        sum += weights[i] * sqrt(u2);
    }
    return sum;
}

static gss_status_t support_sum(const gss_mat6_t *phi_t, const node_map_t *maps, const double *weights, size_t n,
                                double q, const gss_vec6_t *l, double *out)
{
    gss_vec6_t m = *l;
    double total = 0.0;
    unsigned int quiet = 0U;
    unsigned long k;
    for (k = 0UL; k < GSS_BOUND_MAX_STEPS; ++k) {
        const double term = q * h_w(maps, weights, n, &m);
        total += term;
        quiet = (term <= 1e-17 * total) ? quiet + 1U : 0U;
        if (quiet >= 64U) {
            *out = total;
            return GSS_OK;
        }
        gss_mat6_mul_vec(phi_t, &m, &m);
    }
    return GSS_ENOCONV;
}

gss_status_t gss_exact_support(const gss_mat6_t *a, const gss_mat6_t *phi, double period_s, double q_kmps2,
                               const gss_vec6_t *l, size_t n, double *h, double *rel_accuracy, gss_matfun_work_t *work)
{
    static node_map_t maps_full[GSS_EXACT_MAX_PANELS * GSS_EXACT_PANEL_NODES];
    static node_map_t maps_half[GSS_EXACT_MAX_PANELS / 2 * GSS_EXACT_PANEL_NODES];
    static double w_full[GSS_EXACT_MAX_PANELS * GSS_EXACT_PANEL_NODES];
    static double w_half[GSS_EXACT_MAX_PANELS / 2 * GSS_EXACT_PANEL_NODES];
    size_t panels = (size_t)ceil(period_s / GSS_EXACT_PANEL_S);
    size_t n_full;
    size_t n_half;
    gss_mat6_t phi_t;
    double worst = 0.0;
    size_t k;
    gss_status_t st;
    panels += panels % 2U; /* even, so the coarse rule has exactly half */
    panels = (panels < GSS_EXACT_MIN_PANELS) ? GSS_EXACT_MIN_PANELS : panels;
    panels = (panels > GSS_EXACT_MAX_PANELS) ? GSS_EXACT_MAX_PANELS : panels;
    n_full = panels * GSS_EXACT_PANEL_NODES;
    n_half = panels / 2U * GSS_EXACT_PANEL_NODES;
    gss_mat6_transpose(phi, &phi_t);
    st = node_maps(a, period_s, panels, maps_full, w_full, work);
    if (st == GSS_OK) {
        st = node_maps(a, period_s, panels / 2U, maps_half, w_half, work);
    }
    for (k = 0U; k < n && st == GSS_OK; ++k) {
        double coarse;
        st = support_sum(&phi_t, maps_full, w_full, n_full, q_kmps2, &l[k], &h[k]);
        if (st == GSS_OK) {
            st = support_sum(&phi_t, maps_half, w_half, n_half, q_kmps2, &l[k], &coarse);
        }
        if (st == GSS_OK && fabs(coarse - h[k]) / h[k] > worst) {
            worst = fabs(coarse - h[k]) / h[k];
        }
    }
    *rel_accuracy = worst;
    return st;
}

gss_status_t gss_eq28_limit(const gss_mat6_t *a_c, double q_kmps2, gss_mat6_t *h, gss_matfun_work_t *work)
{
    gss_mat6_t shifted_t;
    gss_mat6_t rhs;
    double t = 1.0;
    int it;
    for (it = 0; it < 1000; ++it) {
        const double c = q_kmps2 * sqrt(6.0 / t);
        double t_new;
        size_t i;
        size_t j;
        gss_status_t st;
        for (i = 0U; i < 6U; ++i) {
            for (j = 0U; j < 6U; ++j) {
                /* gss_lyap6 solves X^T P + P X = -C: pass X = (A_C + c/2 I)^T */
                shifted_t.m[i][j] = a_c->m[j][i] + ((i == j) ? 0.5 * c : 0.0);
                rhs.m[i][j] = (i == j) ? q_kmps2 * sqrt(t / 6.0) : 0.0;
            }
        }
        st = gss_lyap6(&shifted_t, &rhs, h, work);
        if (st != GSS_OK) {
            return st;
        }
        t_new = gss_mat6_trace(h);
        if (fabs(t_new - t) <= 1e-14 * t_new) {
            return GSS_OK;
        }
        t = t_new;
    }
    return GSS_ENOCONV;
}

/* ---- Lyapunov limit set (seed 000, eqs. 29-41) ---- */

static gss_status_t sym6_inverse(const gss_mat6_t *a, gss_mat6_t *inv)
{
    gss_mat6_t l;
    gss_mat6_t r;
    size_t j;
    size_t i;
    gss_status_t st = gss_chol6(a, &l);
    if (st != GSS_OK) {
        return st;
    }
    for (j = 0U; j < 6U; ++j) {
        gss_vec6_t e = { { 0.0, 0.0, 0.0, 0.0, 0.0, 0.0 } };
        gss_vec6_t x;
        e.v[j] = 1.0;
        st = gss_chol6_solve(&l, &e, &x);
        if (st != GSS_OK) {
            return st;
        }
        for (i = 0U; i < 6U; ++i) {
            r.m[i][j] = x.v[i];
        }
    }
    gss_sym6_symmetrize(&r, inv);
    return GSS_OK;
}

gss_status_t gss_lyap_limit(const gss_mat6_t *a_c, const gss_mat6_t *c, double q_kmps2, gss_lyap_input_t input,
                            gss_mat6_t *h_m, double *rho, double *mu, gss_matfun_work_t *work)
{
    gss_mat6_t p;
    gss_mat6_t l;
    gss_mat6_t pinv;
    double wc[6];
    double wp[6];
    double norm_pg;
    double r;
    double m;
    gss_status_t st;
    if ((a_c == NULL) || (c == NULL) || (h_m == NULL) || (rho == NULL) || (mu == NULL) || (work == NULL)) {
        return GSS_EBADARG;
    }
    if (!gss_isfinite(q_kmps2) || !(q_kmps2 > 0.0)) {
        return GSS_ECFG_Q;
    }
    st = gss_chol6(c, &l);
    if (st != GSS_OK) {
        return st;
    }
    st = gss_lyap6(a_c, c, &p, work); /* eq. (31) */
    if (st != GSS_OK) {
        return st;
    }
    st = gss_chol6(&p, &l); /* P > 0 iff A_C Hurwitz (C > 0) */
    if (st != GSS_OK) {
        return st;
    }
    st = gss_sym6_eig(c, wc, NULL);
    if (st == GSS_OK) {
        st = gss_sym6_eig(&p, wp, NULL);
    }
    if (st != GSS_OK) {
        return st;
    }
    if (input == GSS_LYAP_INPUT_B) {
        /* ||P B|| = sqrt(lambda_max(B^T P^2 B)); P B = the last three columns of P. */
        gss_mat6_t n;
        double wn[6];
        size_t i;
        size_t j;
        size_t k;
        gss_mat6_zero(&n);
        for (i = 0U; i < 3U; ++i) {
            for (j = 0U; j < 3U; ++j) {
                double sum = 0.0;
                for (k = 0U; k < 6U; ++k) {
                    sum += p.m[k][i + 3U] * p.m[k][j + 3U];
                }
                n.m[i][j] = sum;
            }
        }
        st = gss_sym6_eig(&n, wn, NULL);
        if (st != GSS_OK) {
            return st;
        }
        norm_pg = gss_sqrt((wn[5] > 0.0) ? wn[5] : 0.0);
    } else {
        norm_pg = wp[5]; /* ||P|| = lambda_max(P) for P > 0 */
    }
    r = 2.0 * q_kmps2 * norm_pg / wc[0]; /* eq. (35) */
    m = r * r * wp[5];                   /* smallest mu with E_N inside E_M, eqs. (39)-(41) */
    st = sym6_inverse(&p, &pinv);
    if (st != GSS_OK) {
        return st;
    }
    gss_sym6_combine(m, &pinv, 0.0, &pinv, h_m); /* eq. (38) */
    *rho = r;
    *mu = m;
    return gss_mat6_all_finite(h_m) ? GSS_OK : GSS_ENONFINITE;
}

/* h_m of the scaled construction for one rate weight w; returns the position trace. */
static gss_status_t lyap_scaled(const gss_mat6_t *a_c, double q, double w, gss_mat6_t *h_m, double *pos_trace,
                                gss_matfun_work_t *work)
{
    gss_mat6_t as;
    gss_mat6_t eye;
    gss_mat6_t hs;
    double sc[6];
    double rho;
    double mu;
    size_t i;
    size_t j;
    gss_status_t st;
    for (i = 0U; i < 6U; ++i) {
        sc[i] = (i < 3U) ? 1.0 : (1.0 / w); /* S = diag(1, 1, 1, 1/w, 1/w, 1/w) */
    }
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            as.m[i][j] = sc[i] * a_c->m[i][j] / sc[j]; /* S A_C S^-1 */
        }
    }
    gss_mat6_identity(&eye);
    /* In scaled coordinates the disturbance is S B f = B f / w: ||P~ S B|| = ||P~ B|| / w. */
    st = gss_lyap_limit(&as, &eye, q / w, 1, &hs, &rho, &mu, work);
    if (st != GSS_OK) {
        return st;
    }
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            h_m->m[i][j] = hs.m[i][j] / (sc[i] * sc[j]); /* S^-1 H~ S^-T */
        }
    }
    *pos_trace = h_m->m[0][0] + h_m->m[1][1] + h_m->m[2][2];
    return GSS_OK;
}

gss_status_t gss_lyap_limit_improved(const gss_mat6_t *a_c, double q_kmps2, gss_mat6_t *h_m, double *rate_weight_out,
                                     gss_matfun_work_t *work)
{
    static const double coarse_ratio = 1.333521432163324; /* 10^(1/8) */
    static const double fine_ratio = 1.036632928437698;   /* 10^(1/64) */
    gss_mat6_t h;
    double best_w = 0.0;
    double best = 0.0;
    double w = 1e-7;
    double w_fine;
    int k;
    gss_status_t st;
    int found = 0;
    if ((a_c == NULL) || (h_m == NULL) || (work == NULL)) {
        return GSS_EBADARG;
    }
    for (k = 0; k <= 48; ++k) { /* 1e-7 .. 1e-1 */
        double tr;
        st = lyap_scaled(a_c, q_kmps2, w, &h, &tr, work);
        if ((st == GSS_ECFG_Q) || (st == GSS_EBADARG)) {
            return st;
        }
        if ((st == GSS_OK) && (!found || (tr < best))) {
            best = tr;
            best_w = w;
            *h_m = h;
            found = 1;
        }
        w *= coarse_ratio;
    }
    if (!found) {
        return GSS_ENOTPD;
    }
    w_fine = best_w / coarse_ratio;
    for (k = 0; k <= 16; ++k) { /* +- one coarse step around the best, 1/64 decade */
        double tr;
        st = lyap_scaled(a_c, q_kmps2, w_fine, &h, &tr, work);
        if ((st == GSS_OK) && (tr < best)) {
            best = tr;
            best_w = w_fine;
            *h_m = h;
        }
        w_fine *= fine_ratio;
    }
    if (rate_weight_out != NULL) {
        *rate_weight_out = best_w;
    }
    return GSS_OK;
}
