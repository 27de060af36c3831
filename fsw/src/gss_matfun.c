/* Matrix functions for init-time design; see gss_matfun.h for each contract. */
#include "gss_matfun.h"

#include <float.h>

void gss_matn_from_mat6(const gss_mat6_t *a, gss_matn_t *out)
{
    size_t i;
    size_t j;
    out->n = 6U;
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            out->m[i][j] = a->m[i][j];
        }
    }
}

static int matn_valid(const gss_matn_t *a) { return (a != NULL) && (a->n > 0U) && (a->n <= GSS_MATN_MAX); }

static int matn_finite(const gss_matn_t *a)
{
    size_t i;
    for (i = 0U; i < a->n; ++i) {
        if (!gss_all_finite(a->m[i], a->n)) {
            return 0;
        }
    }
    return 1;
}

static double matn_norm_inf(const gss_matn_t *a)
{
    double best = 0.0;
    size_t i;
    size_t j;
    for (i = 0U; i < a->n; ++i) {
        double row = 0.0;
        for (j = 0U; j < a->n; ++j) {
            row += gss_fabs(a->m[i][j]);
        }
        if (row > best) {
            best = row;
        }
    }
    return best;
}

/* out = a * b; out must not alias a or b (callers use distinct work slots). */
static void matn_mul(const gss_matn_t *a, const gss_matn_t *b, gss_matn_t *out)
{
    const size_t n = a->n;
    size_t i;
    size_t j;
    size_t k;
    out->n = n;
    for (i = 0U; i < n; ++i) {
        for (j = 0U; j < n; ++j) {
            double sum = 0.0;
            for (k = 0U; k < n; ++k) {
                sum += a->m[i][k] * b->m[k][j];
            }
            out->m[i][j] = sum;
        }
    }
}

/* Bound on the doubling loops of the balancer: a finite double spans < 2^2100. */
#define GSS_BALANCE_MAX_DOUBLINGS 1100

void gss_balance(gss_matn_t *a, double d[GSS_MATN_MAX])
{
    const size_t n = a->n;
    int sweep;
    size_t i;
    size_t j;
    for (i = 0U; i < GSS_MATN_MAX; ++i) {
        d[i] = 1.0;
    }
    for (sweep = 0; sweep < GSS_BALANCE_MAX_SWEEPS; ++sweep) {
        int changed = 0;
        for (i = 0U; i < n; ++i) {
            double col = 0.0;
            double row = 0.0;
            double f = 1.0;
            double g;
            double total;
            int guard;
            int more;
            for (j = 0U; j < n; ++j) {
                if (j != i) {
                    col += gss_fabs(a->m[j][i]);
                    row += gss_fabs(a->m[i][j]);
                }
            }
            if ((col == 0.0) || (row == 0.0)) {
                continue;
            }
            total = col + row;
            /* f = 2^k with col f^2 ~ row; col tracks col * f^2 during the search. */
            g = row / 2.0;
            more = 1;
            for (guard = 0; (guard < GSS_BALANCE_MAX_DOUBLINGS) && (more != 0); ++guard) {
                if (col < g) {
                    f *= 2.0;
                    col *= 4.0;
                    g /= 4.0;
                } else {
                    more = 0;
                }
            }
            g = row * 2.0;
            more = 1;
            for (guard = 0; (guard < GSS_BALANCE_MAX_DOUBLINGS) && (more != 0); ++guard) {
                if (col >= g) {
                    f /= 2.0;
                    col /= 4.0;
                    g *= 4.0;
                } else {
                    more = 0;
                }
            }
            if (((col + row) / f) < (0.95 * total)) {
                changed = 1;
                d[i] *= f;
                for (j = 0U; j < n; ++j) {
                    a->m[i][j] /= f;
                    a->m[j][i] *= f;
                }
            }
        }
        if (!changed) {
            break;
        }
    }
}

/* ||a|| <= DBL_MAX < 2^1024, so 1100 halvings always reach the Pade region. */
#define GSS_EXPM_MAX_SQUARINGS 1100
/* Degree of the diagonal Pade approximant and the 1-norm up to which its relative backward
 * error is below 2^-53 (Higham, SIAM J. Matrix Anal. Appl. 26(4), 2005, Table 2.3). */
#define GSS_PADE_DEGREE 13
#define GSS_PADE_THETA 5.371920351148152

static double matn_norm_1(const gss_matn_t *a)
{
    double best = 0.0;
    size_t i;
    size_t j;
    for (j = 0U; j < a->n; ++j) {
        double col = 0.0;
        for (i = 0U; i < a->n; ++i) {
            col += gss_fabs(a->m[i][j]);
        }
        if (col > best) {
            best = col;
        }
    }
    return best;
}

gss_status_t gss_expm(const gss_matn_t *a, gss_matn_t *out, gss_matfun_work_t *work)
{
    double c[GSS_PADE_DEGREE + 1];
    double d[GSS_MATN_MAX];
    gss_matn_t *x;
    gss_matn_t *x2;
    gss_matn_t *x4;
    gss_matn_t *x6;
    gss_matn_t *u;
    gss_matn_t *v;
    double scale = 1.0;
    int squarings = 0;
    size_t n;
    size_t i;
    size_t j;
    int k;
    gss_status_t st;

    if (!matn_valid(a) || (out == NULL) || (work == NULL)) {
        return GSS_EBADARG;
    }
    if (!matn_finite(a)) {
        return GSS_ENONFINITE;
    }
    /* Pade [q/q] coefficients c_k = (2q-k)! q! / ((2q)! k! (q-k)!), by their recurrence. */
    c[0] = 1.0;
    for (k = 1; k <= GSS_PADE_DEGREE; ++k) {
        const int num = GSS_PADE_DEGREE - k + 1;
        const int den = (2 * GSS_PADE_DEGREE) - k + 1;
        c[k] = (c[k - 1] * (double)num) / ((double)den * (double)k);
    }
    n = a->n;
    x = &work->t[0];
    x2 = &work->t[1];
    x4 = &work->t[2];
    x6 = &work->t[3];
    u = &work->t[4];
    v = &work->t[5];

    *x = *a;
    gss_balance(x, d);
    {
        const double norm = matn_norm_1(x);
        int guard;
        /* The counter bounds the loop; scale follows it (MISRA 14.1: no float counter). */
        for (guard = 0; guard < GSS_EXPM_MAX_SQUARINGS; ++guard) {
            if ((norm * scale) > GSS_PADE_THETA) {
                scale *= 0.5;
                ++squarings;
            }
        }
    }
    for (i = 0U; i < n; ++i) {
        for (j = 0U; j < n; ++j) {
            x->m[i][j] *= scale; /* exact: scale is a power of two */
        }
    }
    matn_mul(x, x, x2);
    matn_mul(x2, x2, x4);
    matn_mul(x4, x2, x6);
    /* Higham's evaluation with 6 products:
     *   U = x [x6 (c13 x6 + c11 x4 + c9 x2) + c7 x6 + c5 x4 + c3 x2 + c1 I]
     *   V =    x6 (c12 x6 + c10 x4 + c8 x2) + c6 x6 + c4 x4 + c2 x2 + c0 I
     * u and v first hold the inner brackets. */
    u->n = n;
    v->n = n;
    for (i = 0U; i < n; ++i) {
        for (j = 0U; j < n; ++j) {
            u->m[i][j] = (c[13] * x6->m[i][j]) + (c[11] * x4->m[i][j]) + (c[9] * x2->m[i][j]);
            v->m[i][j] = (c[12] * x6->m[i][j]) + (c[10] * x4->m[i][j]) + (c[8] * x2->m[i][j]);
        }
    }
    {
        gss_matn_t *hold = &work->t[6];
        gss_matn_t *prod = &work->t[7];
        matn_mul(x6, u, hold);
        for (i = 0U; i < n; ++i) {
            for (j = 0U; j < n; ++j) {
                const double id = (i == j) ? 1.0 : 0.0;
                hold->m[i][j] += (c[7] * x6->m[i][j]) + (c[5] * x4->m[i][j]) + (c[3] * x2->m[i][j]) + (c[1] * id);
            }
        }
        matn_mul(x, hold, prod); /* prod = U */
        matn_mul(x6, v, hold);
        for (i = 0U; i < n; ++i) {
            for (j = 0U; j < n; ++j) {
                const double id = (i == j) ? 1.0 : 0.0;
                const double vij =
                    hold->m[i][j] + (c[6] * x6->m[i][j]) + (c[4] * x4->m[i][j]) + (c[2] * x2->m[i][j]) + (c[0] * id);
                work->dense.a[i][j] = vij - prod->m[i][j]; /* denominator V - U */
                work->dense.b[i][j] = vij + prod->m[i][j]; /* numerator V + U */
            }
        }
    }
    work->dense.n = n;
    work->dense.nrhs = n;
    st = gss_dense_solve(&work->dense);
    if (st != GSS_OK) {
        return st;
    }
    x->n = n;
    for (i = 0U; i < n; ++i) {
        for (j = 0U; j < n; ++j) {
            x->m[i][j] = work->dense.b[i][j];
        }
    }
    for (k = 0; k < squarings; ++k) {
        matn_mul(x, x, x2);
        *x = *x2;
        if (!matn_finite(x)) {
            return GSS_ENONFINITE;
        }
    }
    /* Undo the balancing: e^a = D e^{D^-1 a D} D^-1. */
    out->n = n;
    for (i = 0U; i < n; ++i) {
        for (j = 0U; j < n; ++j) {
            out->m[i][j] = x->m[i][j] * (d[i] / d[j]);
        }
    }
    return matn_finite(out) ? GSS_OK : GSS_ENONFINITE;
}

static int period_valid(double period_s) { return gss_isfinite(period_s) && (period_s > 0.0); }

gss_status_t gss_discretize(const gss_mat6_t *a, double period_s, gss_mat6_t *e_at, gss_mat6_t *int_e_as,
                            gss_matfun_work_t *work)
{
    gss_matn_t block;
    gss_status_t st;
    size_t i;
    size_t j;
    if ((a == NULL) || (work == NULL) || !period_valid(period_s)) {
        return GSS_EBADARG;
    }
    block.n = 12U;
    for (i = 0U; i < 12U; ++i) {
        for (j = 0U; j < 12U; ++j) {
            block.m[i][j] = 0.0;
        }
    }
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            block.m[i][j] = a->m[i][j] * period_s;
        }
        block.m[i][i + 6U] = period_s;
    }
    st = gss_expm(&block, &block, work);
    if (st != GSS_OK) {
        return st;
    }
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            if (e_at != NULL) {
                e_at->m[i][j] = block.m[i][j];
            }
            if (int_e_as != NULL) {
                int_e_as->m[i][j] = block.m[i][j + 6U];
            }
        }
    }
    return GSS_OK;
}

gss_status_t gss_gramian(const gss_mat6_t *a, const gss_mat6_t *q, double period_s, gss_mat6_t *g,
                         gss_matfun_work_t *work)
{
    gss_matn_t block;
    gss_mat6_t f22_t;
    gss_mat6_t f12;
    gss_mat6_t prod;
    gss_status_t st;
    size_t i;
    size_t j;
    if ((a == NULL) || (q == NULL) || (g == NULL) || (work == NULL) || !period_valid(period_s)) {
        return GSS_EBADARG;
    }
    block.n = 12U;
    for (i = 0U; i < 12U; ++i) {
        for (j = 0U; j < 12U; ++j) {
            block.m[i][j] = 0.0;
        }
    }
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            block.m[i][j] = -a->m[i][j] * period_s;
            block.m[i][j + 6U] = q->m[i][j] * period_s;
            block.m[i + 6U][j + 6U] = a->m[j][i] * period_s;
        }
    }
    st = gss_expm(&block, &block, work);
    if (st != GSS_OK) {
        return st;
    }
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            f22_t.m[i][j] = block.m[j + 6U][i + 6U]; /* (e^{a^T T})^T = e^{aT} */
            f12.m[i][j] = block.m[i][j + 6U];
        }
    }
    gss_mat6_mul(&f22_t, &f12, &prod);
    gss_sym6_symmetrize(&prod, g);
    return GSS_OK;
}

/* Index of the unknown p_ij (i <= j) in the packed upper triangle, row by row. */
static size_t sym_index(size_t i, size_t j)
{
    const size_t r = (i < j) ? i : j;
    const size_t c = (i < j) ? j : i;
    return ((r * (11U - r)) / 2U) + c; /* sum_{t<r} (6 - t) + (c - r) */
}

gss_status_t gss_lyap6(const gss_mat6_t *a, const gss_mat6_t *c, gss_mat6_t *p, gss_matfun_work_t *work)
{
    gss_matn_t ab;
    double d[GSS_MATN_MAX];
    gss_mat6_t residual;
    gss_mat6_t at;
    gss_mat6_t atp;
    gss_mat6_t pa;
    double limit;
    size_t i;
    size_t j;
    size_t k;
    gss_status_t st;
    if ((a == NULL) || (c == NULL) || (p == NULL) || (work == NULL)) {
        return GSS_EBADARG;
    }
    gss_mat6_zero(p);
    for (i = 0U; i < 6U; ++i) {
        if (!gss_all_finite(a->m[i], 6U) || !gss_all_finite(c->m[i], 6U)) {
            return GSS_ENONFINITE;
        }
    }
    gss_matn_from_mat6(a, &ab);
    gss_balance(&ab, d);
    work->dense.n = 21U;
    work->dense.nrhs = 1U;
    for (i = 0U; i < 21U; ++i) {
        for (j = 0U; j < 21U; ++j) {
            work->dense.a[i][j] = 0.0;
        }
    }
    /* Row (i, j), i <= j: sum_k a'_ki p'_kj + sum_k p'_ik a'_kj = -d_i c_ij d_j. */
    for (i = 0U; i < 6U; ++i) {
        for (j = i; j < 6U; ++j) {
            const size_t row = sym_index(i, j);
            for (k = 0U; k < 6U; ++k) {
                work->dense.a[row][sym_index(k, j)] += ab.m[k][i];
                work->dense.a[row][sym_index(i, k)] += ab.m[k][j];
            }
            work->dense.b[row][0] = -d[i] * 0.5 * (c->m[i][j] + c->m[j][i]) * d[j];
        }
    }
    st = gss_dense_solve(&work->dense);
    if (st != GSS_OK) {
        return st;
    }
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            p->m[i][j] = work->dense.b[sym_index(i, j)][0] / (d[i] * d[j]);
        }
    }
    /* Residual check in the caller's coordinates. */
    gss_mat6_transpose(a, &at);
    gss_mat6_mul(&at, p, &atp);
    gss_mat6_mul(p, a, &pa);
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            residual.m[i][j] = atp.m[i][j] + pa.m[i][j] + c->m[i][j];
        }
    }
    limit = 1e-9 * (2.0 * gss_mat6_norm_inf(a) * gss_mat6_norm_inf(p) + gss_mat6_norm_inf(c));
    if (!(gss_mat6_norm_inf(&residual) <= limit)) {
        gss_mat6_zero(p);
        return GSS_ESINGULAR;
    }
    return GSS_OK;
}

/* Householder vector for x (length len <= 3): v with v[0] = 1 implied by beta, so that
 * (I - beta v v^T) x = alpha e1. Returns 0 (and beta = 0) when x is already e1-aligned. */
static int householder(const double *x, size_t len, double *v, double *beta)
{
    double scale = 0.0;
    double norm2 = 0.0;
    double alpha;
    double vnorm2 = 0.0;
    size_t i;
    for (i = 0U; i < len; ++i) {
        if (gss_fabs(x[i]) > scale) {
            scale = gss_fabs(x[i]);
        }
    }
    *beta = 0.0;
    if (scale == 0.0) {
        return 0;
    }
    for (i = 0U; i < len; ++i) {
        v[i] = x[i] / scale;
        norm2 += v[i] * v[i];
    }
    alpha = gss_sqrt(norm2);
    if (v[0] > 0.0) {
        alpha = -alpha;
    }
    v[0] -= alpha;
    for (i = 0U; i < len; ++i) {
        vnorm2 += v[i] * v[i];
    }
    if (vnorm2 == 0.0) {
        return 0;
    }
    *beta = 2.0 / vnorm2;
    return 1;
}

/* h <- (I - beta v v^T) h on rows r0..r0+len-1, columns c0..c1. */
static void reflect_rows(gss_matn_t *h, const double *v, double beta, size_t len, size_t r0, size_t c0, size_t c1)
{
    size_t j;
    size_t i;
    for (j = c0; j <= c1; ++j) {
        double w = 0.0;
        for (i = 0U; i < len; ++i) {
            w += v[i] * h->m[r0 + i][j];
        }
        w *= beta;
        for (i = 0U; i < len; ++i) {
            h->m[r0 + i][j] -= w * v[i];
        }
    }
}

/* h <- h (I - beta v v^T) on columns c0..c0+len-1, rows r0..r1. */
static void reflect_cols(gss_matn_t *h, const double *v, double beta, size_t len, size_t c0, size_t r0, size_t r1)
{
    size_t i;
    size_t j;
    for (i = r0; i <= r1; ++i) {
        double w = 0.0;
        for (j = 0U; j < len; ++j) {
            w += h->m[i][c0 + j] * v[j];
        }
        w *= beta;
        for (j = 0U; j < len; ++j) {
            h->m[i][c0 + j] -= w * v[j];
        }
    }
}

static void hessenberg(gss_matn_t *h)
{
    const size_t n = h->n;
    double x[GSS_MATN_MAX];
    double v[GSS_MATN_MAX];
    double beta;
    size_t k;
    size_t i;
    for (k = 0U; (k + 2U) < n; ++k) {
        const size_t len = n - k - 1U;
        for (i = 0U; i < len; ++i) {
            x[i] = h->m[k + 1U + i][k];
        }
        if (householder(x, len, v, &beta) != 0) {
            reflect_rows(h, v, beta, len, k + 1U, 0U, n - 1U);
            reflect_cols(h, v, beta, len, k + 1U, 0U, n - 1U);
        }
        for (i = k + 2U; i < n; ++i) {
            h->m[i][k] = 0.0;
        }
    }
}

/* Eigenvalues of the 2x2 block [[a, b], [c, d]], without cancellation in the real case. */
static void eig2(double a, double b, double c, double d, double *re1, double *im1, double *re2, double *im2)
{
    const double p = 0.5 * (a - d);
    const double bc = b * c;
    const double disc = (p * p) + bc;
    if (disc >= 0.0) {
        const double r = gss_sqrt(disc);
        double z = p - r; /* same sign as p: no cancellation */
        if (p >= 0.0) {
            z = p + r;
        }
        *re1 = d + z;
        *re2 = (z != 0.0) ? (d - (bc / z)) : d;
        *im1 = 0.0;
        *im2 = 0.0;
    } else {
        const double mid = 0.5 * (a + d);
        const double w = gss_sqrt(-disc);
        *re1 = mid;
        *re2 = mid;
        *im1 = w;
        *im2 = -w;
    }
}

gss_status_t gss_eig(const gss_matn_t *a, double re[GSS_MATN_MAX], double im[GSS_MATN_MAX], gss_matfun_work_t *work)
{
    gss_matn_t *h;
    double d[GSS_MATN_MAX];
    double norm;
    size_t n;
    size_t hi;
    size_t i;
    int iter = 0;
    int total = 0;
    int total_limit;
    int done = 0;
    gss_status_t st = GSS_OK;
    if (!matn_valid(a) || (re == NULL) || (im == NULL) || (work == NULL)) {
        return GSS_EBADARG;
    }
    for (i = 0U; i < GSS_MATN_MAX; ++i) {
        re[i] = 0.0;
        im[i] = 0.0;
    }
    if (!matn_finite(a)) {
        return GSS_ENONFINITE;
    }
    n = a->n;
    h = &work->t[0];
    *h = *a;
    gss_balance(h, d);
    hessenberg(h);
    norm = matn_norm_inf(h);
    total_limit = GSS_QR_MAX_ITER_PER_EIG * (int)n;
    hi = n - 1U;
    while ((done == 0) && (st == GSS_OK)) {
        size_t l = hi;
        /* Deflation: find the lowest l with a negligible subdiagonal h[l][l-1]. */
        while (l > 0U) {
            double s = gss_fabs(h->m[l - 1U][l - 1U]) + gss_fabs(h->m[l][l]);
            if (s == 0.0) {
                s = norm;
            }
            if (gss_fabs(h->m[l][l - 1U]) <= (DBL_EPSILON * s)) {
                h->m[l][l - 1U] = 0.0;
                break;
            }
            --l;
        }
        if (l == hi) {
            re[hi] = h->m[hi][hi];
            im[hi] = 0.0;
            iter = 0;
            if (hi == 0U) {
                done = 1;
            } else {
                --hi;
            }
        } else if ((l + 1U) == hi) {
            eig2(h->m[hi - 1U][hi - 1U], h->m[hi - 1U][hi], h->m[hi][hi - 1U], h->m[hi][hi], &re[hi - 1U], &im[hi - 1U],
                 &re[hi], &im[hi]);
            iter = 0;
            if (hi < 2U) {
                done = 1;
            } else {
                hi -= 2U;
            }
        } else if ((total >= total_limit) || (iter >= GSS_QR_MAX_ITER_PER_EIG)) {
            st = GSS_ENOCONV;
        } else {
            /* Francis double shift on the active window l..hi. */
            double shift_sum = h->m[hi - 1U][hi - 1U] + h->m[hi][hi];
            double shift_prod = (h->m[hi - 1U][hi - 1U] * h->m[hi][hi]) - (h->m[hi - 1U][hi] * h->m[hi][hi - 1U]);
            double vec[3];
            double v[3];
            double beta;
            size_t k;
            ++iter;
            ++total;
            if ((iter % 10) == 0) {
                /* Exceptional shift (breaks cycles of the standard shift). */
                const double sigma = gss_fabs(h->m[hi][hi - 1U]) + gss_fabs(h->m[hi - 1U][hi - 2U]);
                shift_sum = 1.5 * sigma;
                shift_prod = sigma * sigma;
            }
            vec[0] =
                (h->m[l][l] * h->m[l][l]) + (h->m[l][l + 1U] * h->m[l + 1U][l]) - (shift_sum * h->m[l][l]) + shift_prod;
            vec[1] = h->m[l + 1U][l] * (h->m[l][l] + h->m[l + 1U][l + 1U] - shift_sum);
            vec[2] = h->m[l + 1U][l] * h->m[l + 2U][l + 1U];
            for (k = l; (k + 2U) <= hi; ++k) {
                /* Rows k..k+2 touch columns from c0 = max(k - 1, l); columns k..k+2 touch
                 * rows up to r1 = min(k + 3, hi). */
                size_t c0 = l;
                size_t r1 = hi;
                if (k > l) {
                    c0 = k - 1U;
                }
                if ((k + 3U) < hi) {
                    r1 = k + 3U;
                }
                if (householder(vec, 3U, v, &beta) != 0) {
                    reflect_rows(h, v, beta, 3U, k, c0, hi);
                    reflect_cols(h, v, beta, 3U, k, l, r1);
                }
                vec[0] = h->m[k + 1U][k];
                vec[1] = h->m[k + 2U][k];
                if ((k + 3U) <= hi) {
                    vec[2] = h->m[k + 3U][k];
                }
            }
            if (householder(vec, 2U, v, &beta) != 0) {
                reflect_rows(h, v, beta, 2U, hi - 1U, hi - 2U, hi);
                reflect_cols(h, v, beta, 2U, hi - 1U, l, hi);
            }
            if (!matn_finite(h)) {
                st = GSS_ENONFINITE;
            }
        }
    }
    if ((st == GSS_OK) && (!gss_all_finite(re, n) || !gss_all_finite(im, n))) {
        st = GSS_ENONFINITE;
    }
    return st;
}

gss_status_t gss_spectral_radius6(const gss_mat6_t *a, double *rho, gss_matfun_work_t *work)
{
    gss_matn_t an;
    double re[GSS_MATN_MAX];
    double im[GSS_MATN_MAX];
    double best = 0.0;
    size_t i;
    gss_status_t st;
    if ((a == NULL) || (rho == NULL) || (work == NULL)) {
        return GSS_EBADARG;
    }
    *rho = 0.0;
    gss_matn_from_mat6(a, &an);
    st = gss_eig(&an, re, im, work);
    if (st != GSS_OK) {
        return st;
    }
    for (i = 0U; i < 6U; ++i) {
        const double mag = gss_sqrt((re[i] * re[i]) + (im[i] * im[i]));
        if (mag > best) {
            best = mag;
        }
    }
    *rho = best;
    return GSS_OK;
}
