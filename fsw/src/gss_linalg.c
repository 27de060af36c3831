/* Fixed-size linear algebra; see gss_linalg.h for the contract of each function. */
#include "gss_linalg.h"

#include <float.h>

int gss_all_finite(const double *x, size_t n)
{
    size_t i;
    if (x == NULL) {
        return 0;
    }
    for (i = 0U; i < n; ++i) {
        if (!gss_isfinite(x[i])) {
            return 0;
        }
    }
    return 1;
}

/* Taylor series of sin and cos on |x| <= pi/4. With 11 terms the first omitted term of
 * sin is (pi/4)^23 / 23! < 2e-25 and of cos (pi/4)^22 / 22! < 1e-23, far below 1 ulp.
 * Terms are summed smallest first. */
#define GSS_TAYLOR_TERMS 11
static void sincos_small(double x, double *s, double *c)
{
    double sin_terms[GSS_TAYLOR_TERMS];
    double cos_terms[GSS_TAYLOR_TERMS];
    const double x2 = x * x;
    double sin_term = x;
    double cos_term = 1.0;
    double sin_sum = 0.0;
    double cos_sum = 0.0;
    int k;
    for (k = 0; k < GSS_TAYLOR_TERMS; ++k) {
        const double two_k = 2.0 * (double)k;
        sin_terms[k] = sin_term;
        cos_terms[k] = cos_term;
        sin_term *= -x2 / ((two_k + 2.0) * (two_k + 3.0));
        cos_term *= -x2 / ((two_k + 1.0) * (two_k + 2.0));
    }
    for (k = GSS_TAYLOR_TERMS - 1; k >= 0; --k) {
        sin_sum += sin_terms[k];
        cos_sum += cos_terms[k];
    }
    *s = sin_sum;
    *c = cos_sum;
}

/* atan of 0 <= t <= 1 (see gss_atan2). */
#define GSS_ATAN_TERMS 14
static double atan_unit(double t_in)
{
    double t = t_in;
    double t2;
    double term;
    double terms[GSS_ATAN_TERMS];
    double sum = 0.0;
    int k;
    /* atan t = 2 atan(t / (1 + sqrt(1 + t^2))), twice: t <= tan(pi/16) < 0.2 */
    t = t / (1.0 + gss_sqrt(1.0 + (t * t)));
    t = t / (1.0 + gss_sqrt(1.0 + (t * t)));
    t2 = t * t;
    term = t;
    for (k = 0; k < GSS_ATAN_TERMS; ++k) {
        terms[k] = term / ((2.0 * (double)k) + 1.0);
        term *= -t2;
    }
    for (k = GSS_ATAN_TERMS - 1; k >= 0; --k) { /* smallest first */
        sum += terms[k];
    }
    return 4.0 * sum;
}

double gss_atan2(double y, double x)
{
    static const double pi = 3.14159265358979323846;
    const double ay = gss_fabs(y);
    const double ax = gss_fabs(x);
    double a;
    if (!gss_isfinite(y) || !gss_isfinite(x) || ((ay == 0.0) && (ax == 0.0))) {
        return 0.0;
    }
    if (ay <= ax) {
        a = atan_unit(ay / ax);
    } else {
        a = (0.5 * pi) - atan_unit(ax / ay);
    }
    if (x < 0.0) {
        a = pi - a;
    }
    return (y < 0.0) ? -a : a;
}

gss_status_t gss_sincos_deg(double deg, double *sin_out, double *cos_out)
{
    static const double pi = 3.14159265358979323846;
    double s;
    double c;
    double quarter_turns;
    double reduced_deg;
    long q;
    long quadrant;
    if ((sin_out == NULL) || (cos_out == NULL)) {
        return GSS_EBADARG;
    }
    *sin_out = 0.0;
    *cos_out = 0.0;
    if (!gss_isfinite(deg)) {
        return GSS_ENONFINITE;
    }
    if (gss_fabs(deg) > 1.0e6) {
        return GSS_EBADARG;
    }
    /* Nearest multiple of 90 deg. deg - 90 q is exact: both are multiples of ulp(deg)
     * and the result is smaller in magnitude than deg. */
    quarter_turns = deg / 90.0;
    q = (long)(quarter_turns + ((quarter_turns >= 0.0) ? 0.5 : -0.5));
    reduced_deg = deg - (90.0 * (double)q);
    sincos_small(reduced_deg * (pi / 180.0), &s, &c);
    quadrant = ((q % 4L) + 4L) % 4L;
    switch (quadrant) {
    case 0L:
        *sin_out = s;
        *cos_out = c;
        break;
    case 1L:
        *sin_out = c;
        *cos_out = -s;
        break;
    case 2L:
        *sin_out = -s;
        *cos_out = -c;
        break;
    default:
        *sin_out = -c;
        *cos_out = s;
        break;
    }
    return GSS_OK;
}

/* ---- vectors ---- */

static double scaled_norm(const double *x, size_t n)
{
    double scale = 0.0;
    double sum = 0.0;
    size_t i;
    for (i = 0U; i < n; ++i) {
        const double a = gss_fabs(x[i]);
        if (a > scale) {
            scale = a;
        }
    }
    if ((scale == 0.0) || !gss_isfinite(scale)) {
        return scale;
    }
    for (i = 0U; i < n; ++i) {
        const double r = x[i] / scale;
        sum += r * r;
    }
    return scale * gss_sqrt(sum);
}

double gss_vec3_norm(const gss_vec3_t *a) { return scaled_norm(a->v, 3U); }

double gss_vec6_dot(const gss_vec6_t *a, const gss_vec6_t *b)
{
    double sum = 0.0;
    size_t i;
    for (i = 0U; i < 6U; ++i) {
        sum += a->v[i] * b->v[i];
    }
    return sum;
}

double gss_vec6_norm(const gss_vec6_t *a) { return scaled_norm(a->v, 6U); }

/* ---- 3x3 ---- */

void gss_mat3_zero(gss_mat3_t *out)
{
    size_t i;
    size_t j;
    for (i = 0U; i < 3U; ++i) {
        for (j = 0U; j < 3U; ++j) {
            out->m[i][j] = 0.0;
        }
    }
}

/* ---- 6x6 ---- */

void gss_mat6_zero(gss_mat6_t *out)
{
    size_t i;
    size_t j;
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            out->m[i][j] = 0.0;
        }
    }
}

void gss_mat6_identity(gss_mat6_t *out)
{
    size_t i;
    gss_mat6_zero(out);
    for (i = 0U; i < 6U; ++i) {
        out->m[i][i] = 1.0;
    }
}

void gss_mat6_mul(const gss_mat6_t *a, const gss_mat6_t *b, gss_mat6_t *out)
{
    gss_mat6_t r;
    size_t i;
    size_t j;
    size_t k;
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            double sum = 0.0;
            for (k = 0U; k < 6U; ++k) {
                sum += a->m[i][k] * b->m[k][j];
            }
            r.m[i][j] = sum;
        }
    }
    *out = r;
}

void gss_mat6_transpose(const gss_mat6_t *a, gss_mat6_t *out)
{
    gss_mat6_t r;
    size_t i;
    size_t j;
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            r.m[j][i] = a->m[i][j];
        }
    }
    *out = r;
}

void gss_mat6_mul_vec(const gss_mat6_t *a, const gss_vec6_t *x, gss_vec6_t *out)
{
    gss_vec6_t r;
    size_t i;
    size_t k;
    for (i = 0U; i < 6U; ++i) {
        double sum = 0.0;
        for (k = 0U; k < 6U; ++k) {
            sum += a->m[i][k] * x->v[k];
        }
        r.v[i] = sum;
    }
    *out = r;
}

double gss_mat6_norm_inf(const gss_mat6_t *a)
{
    double best = 0.0;
    size_t i;
    size_t j;
    for (i = 0U; i < 6U; ++i) {
        double row = 0.0;
        for (j = 0U; j < 6U; ++j) {
            row += gss_fabs(a->m[i][j]);
        }
        if (row > best) {
            best = row;
        }
    }
    return best;
}

double gss_mat6_trace(const gss_mat6_t *a)
{
    double sum = 0.0;
    size_t i;
    for (i = 0U; i < 6U; ++i) {
        sum += a->m[i][i];
    }
    return sum;
}

/* ---- symmetric helpers ---- */

void gss_sym6_symmetrize(const gss_mat6_t *a, gss_mat6_t *out)
{
    gss_mat6_t r;
    size_t i;
    size_t j;
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            r.m[i][j] = 0.5 * (a->m[i][j] + a->m[j][i]);
        }
    }
    *out = r;
}

double gss_sym6_asymmetry(const gss_mat6_t *a)
{
    double biggest = 0.0;
    double worst = 0.0;
    size_t i;
    size_t j;
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            const double d = gss_fabs(a->m[i][j] - a->m[j][i]);
            const double e = gss_fabs(a->m[i][j]);
            if (d > worst) {
                worst = d;
            }
            if (e > biggest) {
                biggest = e;
            }
        }
    }
    return worst / ((biggest > 1e-300) ? biggest : 1e-300);
}

void gss_sym6_congruence(const gss_mat6_t *f, const gss_mat6_t *h, gss_mat6_t *out)
{
    double fh[6][6];
    size_t i;
    size_t j;
    /* The 6-term inner products are written out: this is the flight step's hot loop
     * (342 multiply-adds), and the unrolled form halves its instruction count. */
    for (i = 0U; i < 6U; ++i) { /* f h, fully read before out (which may alias h) is written */
        const double *fi = f->m[i];
        for (j = 0U; j < 6U; ++j) {
            fh[i][j] = (fi[0] * h->m[0][j]) + (fi[1] * h->m[1][j]) + (fi[2] * h->m[2][j]) + (fi[3] * h->m[3][j]) +
                       (fi[4] * h->m[4][j]) + (fi[5] * h->m[5][j]);
        }
    }
    for (i = 0U; i < 6U; ++i) { /* (f h) f^T, upper triangle mirrored */
        const double *gi = fh[i];
        for (j = i; j < 6U; ++j) {
            const double *fj = f->m[j];
            const double sum = (gi[0] * fj[0]) + (gi[1] * fj[1]) + (gi[2] * fj[2]) + (gi[3] * fj[3]) + (gi[4] * fj[4]) +
                               (gi[5] * fj[5]);
            out->m[i][j] = sum;
            out->m[j][i] = sum;
        }
    }
}

double gss_sym6_quad(const gss_mat6_t *h, const gss_vec6_t *l)
{
    /* Only the non-zero components of l take part (output directions are sparse: a unit
     * vector costs one term); symmetric: l^T h l = sum_i h_ii l_i^2 + 2 sum_{i<j} h_ij l_i l_j. */
    size_t idx[6] = { 0U, 0U, 0U, 0U, 0U, 0U };
    size_t nnz = 0U;
    double sum = 0.0;
    size_t a;
    size_t b;
    for (a = 0U; a < 6U; ++a) {
        if (l->v[a] != 0.0) {
            idx[nnz] = a;
            ++nnz;
        }
    }
    for (a = 0U; a < nnz; ++a) {
        const double la = l->v[idx[a]];
        double cross = 0.0;
        for (b = a + 1U; b < nnz; ++b) {
            cross += h->m[idx[a]][idx[b]] * l->v[idx[b]];
        }
        sum += la * ((h->m[idx[a]][idx[a]] * la) + (2.0 * cross));
    }
    return sum;
}

/* Cholesky core: the factor of a's lower triangle into the lower triangle of l (the upper
 * part of l is not touched). The computed pivot carries an error of about j eps a_jj: a
 * pivot below 8 eps a_jj is indistinguishable from zero, i.e. a is not PD to working
 * precision. */
static gss_status_t chol6_core(const gss_mat6_t *a, double l[6][6])
{
    size_t i;
    size_t j;
    size_t k;
    for (j = 0U; j < 6U; ++j) {
        double pivot = a->m[j][j];
        double inv;
        for (k = 0U; k < j; ++k) {
            pivot -= l[j][k] * l[j][k];
        }
        if (!(pivot > (8.0 * DBL_EPSILON * gss_fabs(a->m[j][j]))) || !(pivot > 0.0)) {

            return gss_isfinite(pivot) ? GSS_ENOTPD : GSS_ENONFINITE;
        }
        l[j][j] = gss_sqrt(pivot);
        inv = 1.0 / l[j][j];
        for (i = j + 1U; i < 6U; ++i) {
            double sum = a->m[i][j];
            for (k = 0U; k < j; ++k) {
                sum -= l[i][k] * l[j][k];
            }
            l[i][j] = sum * inv;
        }
    }
    return GSS_OK;
}

/* 1 when every entry of the lower triangle is finite: x * 0 is 0 for finite x, NaN else. */
static int lower_finite(const gss_mat6_t *a)
{
    double zero = 0.0;
    size_t i;
    size_t j;
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j <= i; ++j) {
            zero += a->m[i][j] * 0.0;
        }
    }
    return zero == 0.0;
}

gss_status_t gss_chol6(const gss_mat6_t *a, gss_mat6_t *l)
{
    gss_status_t st;
    if ((a == NULL) || (l == NULL)) {
        return GSS_EBADARG;
    }
    gss_mat6_zero(l);
    if (!lower_finite(a)) {
        return GSS_ENONFINITE;
    }
    st = chol6_core(a, l->m);
    if (st != GSS_OK) {
        gss_mat6_zero(l);
    }
    return st;
}

gss_status_t gss_sym6_check_pd(const gss_mat6_t *a)
{
    double l[6][6];
    if (a == NULL) {
        return GSS_EBADARG;
    }
    if (!lower_finite(a)) {
        return GSS_ENONFINITE;
    }
    return chol6_core(a, l);
}

gss_status_t gss_chol6_solve(const gss_mat6_t *l, const gss_vec6_t *b, gss_vec6_t *x)
{
    gss_vec6_t y;
    size_t i;
    size_t k;
    size_t r;
    if ((l == NULL) || (b == NULL) || (x == NULL)) {
        return GSS_EBADARG;
    }
    for (i = 0U; i < 6U; ++i) {
        if (l->m[i][i] == 0.0) {
            return GSS_EBADARG;
        }
    }
    for (i = 0U; i < 6U; ++i) { /* forward: l y = b */
        double sum = b->v[i];
        for (k = 0U; k < i; ++k) {
            sum -= l->m[i][k] * y.v[k];
        }
        y.v[i] = sum / l->m[i][i];
    }
    for (r = 0U; r < 6U; ++r) { /* backward: l^T x = y */
        double sum;
        i = 5U - r;
        sum = y.v[i];
        for (k = i + 1U; k < 6U; ++k) {
            sum -= l->m[k][i] * y.v[k];
        }
        y.v[i] = sum / l->m[i][i];
    }
    *x = y;
    return GSS_OK;
}

/* One Jacobi rotation in the (p, q) plane that zeroes a_pq (Golub & Van Loan, sym.schur2). */
static void jacobi_rotate(gss_mat6_t *a, gss_mat6_t *v, size_t p, size_t q)
{
    const double apq = a->m[p][q];
    const double theta = (a->m[q][q] - a->m[p][p]) / (2.0 * apq);
    double t;
    double c;
    double s;
    size_t r;
    if (gss_fabs(theta) > 1.0e150) {
        t = 0.5 / theta; /* theta^2 would overflow; t ~ 1/(2 theta) to full precision */
    } else {
        t = 1.0 / (gss_fabs(theta) + gss_sqrt((theta * theta) + 1.0));
        if (theta < 0.0) {
            t = -t;
        }
    }
    c = 1.0 / gss_sqrt((t * t) + 1.0);
    s = t * c;
    a->m[p][p] -= t * apq;
    a->m[q][q] += t * apq;
    a->m[p][q] = 0.0;
    a->m[q][p] = 0.0;
    for (r = 0U; r < 6U; ++r) {
        if ((r != p) && (r != q)) {
            const double arp = a->m[r][p];
            const double arq = a->m[r][q];
            a->m[r][p] = (c * arp) - (s * arq);
            a->m[p][r] = a->m[r][p];
            a->m[r][q] = (s * arp) + (c * arq);
            a->m[q][r] = a->m[r][q];
        }
        if (v != NULL) {
            const double vrp = v->m[r][p];
            const double vrq = v->m[r][q];
            v->m[r][p] = (c * vrp) - (s * vrq);
            v->m[r][q] = (s * vrp) + (c * vrq);
        }
    }
}

/* After this many sweeps the relative skip test is joined by an absolute one
 * (|a_pq| <= eps ||a||_F), so rounding noise in an indefinite matrix cannot keep the
 * iteration alive; positive definite inputs converge long before. */
#define GSS_JACOBI_RELATIVE_SWEEPS 15

gss_status_t gss_sym6_eig(const gss_mat6_t *a, double eigvals[6], gss_mat6_t *eigvecs)
{
    gss_mat6_t w;
    double fro = 0.0;
    int sweep;
    size_t i;
    size_t j;
    if ((a == NULL) || (eigvals == NULL)) {
        return GSS_EBADARG;
    }
    for (i = 0U; i < 6U; ++i) {
        eigvals[i] = 0.0;
        if (!gss_all_finite(a->m[i], 6U)) {
            return GSS_ENONFINITE;
        }
    }
    w = *a;
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            fro += w.m[i][j] * w.m[i][j];
        }
    }
    fro = gss_sqrt(fro);
    if (eigvecs != NULL) {
        gss_mat6_identity(eigvecs);
    }
    for (sweep = 0; sweep < GSS_JACOBI_MAX_SWEEPS; ++sweep) {
        int rotated = 0;
        size_t p;
        size_t q;
        for (p = 0U; p < 5U; ++p) {
            for (q = p + 1U; q < 6U; ++q) {
                const double apq = gss_fabs(w.m[p][q]);
                const double rel = DBL_EPSILON * gss_sqrt(gss_fabs(w.m[p][p])) * gss_sqrt(gss_fabs(w.m[q][q]));
                /* Relative test first; absolute floor after the relative sweeps. */
                double absolute = 1e-300 * fro;
                if (sweep >= GSS_JACOBI_RELATIVE_SWEEPS) {
                    absolute = DBL_EPSILON * fro;
                }
                if ((apq <= rel) || (apq <= absolute)) {
                    w.m[p][q] = 0.0;
                    w.m[q][p] = 0.0;
                } else {
                    jacobi_rotate(&w, eigvecs, p, q);
                    rotated = 1;
                }
            }
        }
        if (!rotated) {
            break;
        }
    }
    if (sweep == GSS_JACOBI_MAX_SWEEPS) {
        return GSS_ENOCONV;
    }
    for (i = 0U; i < 6U; ++i) {
        eigvals[i] = w.m[i][i];
    }
    /* Selection sort, ascending, carrying the eigenvector columns along. */
    for (i = 0U; i < 5U; ++i) {
        size_t best = i;
        for (j = i + 1U; j < 6U; ++j) {
            if (eigvals[j] < eigvals[best]) {
                best = j;
            }
        }
        if (best != i) {
            const double tmp = eigvals[i];
            eigvals[i] = eigvals[best];
            eigvals[best] = tmp;
            if (eigvecs != NULL) {
                size_t r;
                for (r = 0U; r < 6U; ++r) {
                    const double t = eigvecs->m[r][i];
                    eigvecs->m[r][i] = eigvecs->m[r][best];
                    eigvecs->m[r][best] = t;
                }
            }
        }
    }
    return gss_all_finite(eigvals, 6U) ? GSS_OK : GSS_ENONFINITE;
}

gss_status_t gss_dense_solve(gss_dense_t *sys)
{
    size_t n;
    size_t nrhs;
    size_t i;
    size_t j;
    size_t k;
    double threshold;
    if ((sys == NULL) || (sys->n == 0U) || (sys->n > GSS_DENSE_MAX_N) || (sys->nrhs == 0U) ||
        (sys->nrhs > GSS_DENSE_MAX_NRHS)) {
        return GSS_EBADARG;
    }
    n = sys->n;
    nrhs = sys->nrhs;
    /* Row equilibration: scale each equation so its largest coefficient is 1. */
    for (i = 0U; i < n; ++i) {
        double row_max = 0.0;
        if (!gss_all_finite(sys->a[i], n) || !gss_all_finite(sys->b[i], nrhs)) {
            return GSS_ENONFINITE;
        }
        for (j = 0U; j < n; ++j) {
            if (gss_fabs(sys->a[i][j]) > row_max) {
                row_max = gss_fabs(sys->a[i][j]);
            }
        }
        if (row_max == 0.0) {
            return GSS_ESINGULAR;
        }
        for (j = 0U; j < n; ++j) {
            sys->a[i][j] /= row_max;
        }
        for (j = 0U; j < nrhs; ++j) {
            sys->b[i][j] /= row_max;
        }
    }
    threshold = (double)n * DBL_EPSILON;
    for (k = 0U; k < n; ++k) {
        size_t pivot_row = k;
        double pivot_abs = gss_fabs(sys->a[k][k]);
        for (i = k + 1U; i < n; ++i) {
            if (gss_fabs(sys->a[i][k]) > pivot_abs) {
                pivot_abs = gss_fabs(sys->a[i][k]);
                pivot_row = i;
            }
        }
        if (!(pivot_abs > threshold)) {
            return GSS_ESINGULAR;
        }
        if (pivot_row != k) {
            for (j = 0U; j < n; ++j) {
                const double t = sys->a[k][j];
                sys->a[k][j] = sys->a[pivot_row][j];
                sys->a[pivot_row][j] = t;
            }
            for (j = 0U; j < nrhs; ++j) {
                const double t = sys->b[k][j];
                sys->b[k][j] = sys->b[pivot_row][j];
                sys->b[pivot_row][j] = t;
            }
        }
        for (i = k + 1U; i < n; ++i) {
            const double factor = sys->a[i][k] / sys->a[k][k];
            if (factor != 0.0) {
                for (j = k + 1U; j < n; ++j) {
                    sys->a[i][j] -= factor * sys->a[k][j];
                }
                for (j = 0U; j < nrhs; ++j) {
                    sys->b[i][j] -= factor * sys->b[k][j];
                }
            }
            sys->a[i][k] = 0.0;
        }
    }
    for (j = 0U; j < nrhs; ++j) {
        size_t r;
        for (r = 0U; r < n; ++r) { /* back substitution, row n-1 first */
            double sum;
            i = n - 1U - r;
            sum = sys->b[i][j];
            for (k = i + 1U; k < n; ++k) {
                sum -= sys->a[i][k] * sys->b[k][j];
            }
            sys->b[i][j] = sum / sys->a[i][i];
        }
    }
    for (i = 0U; i < n; ++i) {
        if (!gss_all_finite(sys->b[i], nrhs)) {
            return GSS_ENONFINITE;
        }
    }
    return GSS_OK;
}

int gss_mat6_all_finite(const gss_mat6_t *a)
{
    size_t i;
    for (i = 0U; i < 6U; ++i) {
        if (!gss_all_finite(a->m[i], 6U)) {
            return 0;
        }
    }
    return 1;
}
