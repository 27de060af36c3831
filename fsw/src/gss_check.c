/* The guarantee's self-check; see gss_check.h. */
#include "gss_check.h"

#include <float.h>

#include "gss_budget.h"
#include "gss_ellipsoid.h"
#include "gss_law.h"

void gss_check_reset(gss_flight_t *f)
{
    f->q_scale = 1.0;
    f->window_level = 0.0;
    f->window_run = 0U;
    f->ceiling_hold = 0U;
    f->band = 0;
    gss_mat6_zero(&f->band_n);
    f->inconsistent_fixes = 0UL;
    f->region_drops = 0UL;
    f->q_raises = 0UL;
    f->q_lowers = 0UL;
}

double gss_check_adapt_extra(const gss_flight_t *f) { return (f->q_scale - 1.0) * (f->cfg.q_kmps2 + f->q_age_kmps2); }

double gss_check_ceiling_extra(const gss_flight_t *f)
{
    return (f->cfg.q_adapt_max - 1.0) * (f->cfg.q_kmps2 + f->q_age_kmps2);
}

gss_status_t gss_check_nav_shape(const gss_flight_t *f, double age_s, gss_mat6_t *n)
{
    /* The deviation is r - r_S of two ~r_S vectors: its rounding (a few ulps of r_S) joins the
     * position error, so that a fix at its error bound is inside, not on the rounding's edge. */
    const double e_pos = f->cfg.nav_pos_err_km + (8.0 * DBL_EPSILON * f->ctrl.model.r_s_km);
    const double e_vel = f->cfg.nav_vel_err_kmps * (1.0 + (8.0 * DBL_EPSILON));
    gss_status_t st = GSS_OK;
    size_t i;
    gss_mat6_zero(n);
    for (i = 0U; i < 3U; ++i) {
        n->m[i][i] = 2.0 * e_pos * e_pos;
        n->m[i + 3U][i + 3U] = 2.0 * e_vel * e_vel;
    }
    if (age_s > 0.0) {
        /* the disturbance over the age, which no fix sees: at the ceiling, as on a cycle no fix checks */
        const double r = (f->q_eff_kmps2 + gss_check_ceiling_extra(f)) / f->q_eff_kmps2;
        gss_budget_move_diagonal_shape(f, age_s, n); /* e^{Aa} E_nav e^{Aa}^T (E_nav is diagonal) */
        st = gss_ellipsoid_shape_sum(&f->design, n, &f->design.q_d, (age_s / f->cfg.ctrl.period_s) * (r * r), n);
    }
    return st;
}

/* After a consistent fix at level: the window's run and largest level; a whole window at low
 * levels halves a raised q (the bound keeps its set: a smaller q from now on is checked by the
 * coming fixes); a falsified ceiling's hold counts down. */
static void consistent_fix(gss_flight_t *f, double level)
{
    f->window_level = (level > f->window_level) ? level : f->window_level;
    ++f->window_run;
    if (f->ceiling_hold > 0U) {
        --f->ceiling_hold;
    }
    if ((f->window_run >= f->cfg.adapt_window_cycles) && (f->q_scale > 1.0)) {
        if (f->window_level <= GSS_CHECK_LOWER_LEVEL) {
            f->q_scale = (f->q_scale > 2.0) ? (0.5 * f->q_scale) : 1.0;
            ++f->q_lowers;
        }
        f->window_run = 0U;
        f->window_level = 0.0;
    }
}

/* After an inconsistent fix: q doubled up to the ceiling; at the ceiling, the hold. */
static void inconsistent_fix(gss_flight_t *f)
{
    ++f->inconsistent_fixes;
    if (f->q_scale < f->cfg.q_adapt_max) {
        f->q_scale = ((2.0 * f->q_scale) < f->cfg.q_adapt_max) ? (2.0 * f->q_scale) : f->cfg.q_adapt_max;
        ++f->q_raises;
    } else {
        f->ceiling_hold = f->cfg.adapt_window_cycles;
    }
    f->window_run = 0U;
    f->window_level = 0.0;
}

/* The fix against every linear interval the flight would claim (both families; for the
 * geographic outputs the linearized one, before the remainder, which covers the truth's nonlinear
 * output about its own linear projection): |l^T z - l^T c| <= h_l + h_N(l), h_N(l) = sqrt(l^T n l)
 * the fix's error set's support. The largest ratio (the single ellipsoid's intervals are implied
 * by the gauge; the tight family's are not). z, c in the law's frame: z the fix's deviation plus
 * the reference's. */
static gss_status_t interval_level(const gss_flight_t *f, const gss_vec6_t *z, const gss_mat6_t *n, double *level)
{
    gss_bound_outputs_t o;
    gss_vec6_t cz;
    gss_vec6_t za;
    size_t i;
    size_t k;
    gss_status_t st;
    gss_law_centre(f, &cz);
    st = gss_ellipsoid_outputs_linear(&f->bound, &f->design, &cz, NULL, &o);
    for (i = 0U; i < 6U; ++i) {
        za.v[i] = z->v[i] + (cz.v[i] - f->bound.center.v[i]);
    }
    for (k = 0U; (k < GSS_BOUND_OUTPUTS) && (st == GSS_OK); ++k) {
        const double qn = gss_sym6_quad(n, &f->design.out_dir[k]);
        const double hn = gss_sqrt((qn > 0.0) ? qn : 0.0);
        const double dev = gss_fabs(gss_vec6_dot(&f->design.out_dir[k], &za) - o.center[k]);
        const double single = dev / (o.half_width[k] + hn);
        const double tight = dev / (o.tight_half_width[k] + hn);
        *level = (single > *level) ? single : *level;
        *level = (tight > *level) ? tight : *level;
    }
    return st;
}

gss_status_t gss_check_fix(gss_flight_t *f, const gss_vec6_t *z, double age_s, double *level, int *consistent)
{
    gss_mat6_t n;
    gss_vec6_t d;
    double lower = 0.0;
    size_t i;
    gss_status_t st = gss_check_nav_shape(f, age_s, &n);
    *level = -1.0;
    *consistent = 0;
    for (i = 0U; i < 6U; ++i) {
        d.v[i] = z->v[i] - f->bound.center.v[i];
    }
    if (st == GSS_OK) {
        st = gss_ellipsoid_sum_gauge(&f->bound.h, &n, &d, f->design.weight[GSS_BOUND_NORMALIZED], level, &lower);
    }
    if (st == GSS_OK) {
        st = interval_level(f, z, &n, level);
    }
    if (st == GSS_OK) {
        if (*level <= 1.0) {
            *consistent = 1;
            f->band = 1;
            f->band_n = n;
            consistent_fix(f, *level);
        } else {
            inconsistent_fix(f);
        }
    }
    return st;
}

/* The band's shape: the checked fix's error set twice over, E(4 N). */
static void band_shape(const gss_flight_t *f, gss_mat6_t *b) { gss_sym6_combine(4.0, &f->band_n, 0.0, &f->band_n, b); }

gss_status_t gss_check_absorb_band(gss_flight_t *f)
{
    gss_mat6_t b;
    gss_mat6_t claim;
    gss_status_t st = GSS_OK;
    if (f->band != 0) {
        /* The checked claim E(H) (+) E(4 N) is all the last fix proved: it becomes the whole set
         * (transient and single shape alike), so the prediction starts from it and not from the
         * transient's structure, which the fix did not check (the limit is counted again: loose,
         * sound, and only across a run of cycles without a fix). */
        band_shape(f, &b);
        st = gss_ellipsoid_shape_sum(&f->design, &f->bound.h, &b, 1.0, &claim);
        if (st == GSS_OK) {
            st = gss_ellipsoid_set_shape(&f->bound, &claim);
        }
        f->band = 0;
    }
    return st;
}

/* sqrt(tr) of a 3x3 diagonal block (block 0: positions, 3: velocities): the largest norm of that
 * part over the ellipsoid. */
static double block_extent(const gss_mat6_t *h, size_t block)
{
    const double t = h->m[block][block] + h->m[block + 1U][block + 1U] + h->m[block + 2U][block + 2U];
    return gss_sqrt((t > 0.0) ? t : 0.0);
}

int gss_check_in_region(const gss_flight_t *f, int with_band)
{
    const gss_ellipsoid_t *e = &f->bound;
    double x = gss_norm3(&e->center.v[0]) + block_extent(&e->h, 0U);
    double v = gss_norm3(&e->center.v[3]) + block_extent(&e->h, 3U);
    if ((with_band != 0) && (f->band != 0)) {
        /* over E(H) (+) E(4 N) the supports add: sqrt(tr 4 N) = 2 sqrt(tr N) more */
        x += 2.0 * block_extent(&f->band_n, 0U);
        v += 2.0 * block_extent(&f->band_n, 3U);
    }
    return ((x <= f->cfg.max_dev_pos_km) && (v <= f->cfg.max_dev_vel_kmps)) ? 1 : 0;
}

double gss_check_q_used(const gss_flight_t *f) { return f->q_eff_kmps2 + gss_check_adapt_extra(f); }

gss_status_t gss_check_claim(const gss_flight_t *f, const gss_vec6_t *center, gss_flight_output_t *out)
{
    gss_mat6_t b;
    gss_status_t st;
    if (f->band == 0) {
        out->shape = f->bound.h;
        return gss_ellipsoid_outputs_at(&f->bound, &f->design, center, &out->bounds);
    }
    band_shape(f, &b);
    st = gss_ellipsoid_shape_sum(&f->design, &f->bound.h, &b, 1.0, &out->shape);
    if (st == GSS_OK) {
        st = gss_ellipsoid_outputs_band(&f->bound, &f->design, center, &b, &out->bounds);
    }
    return st;
}

/* sqrt(tr) of the steady limit's position (block 0) or velocity (block 3) part, scaled to the
 * disturbance bound at factor (the limit's shape scales with the square of the bound). */
static double steady_block(const gss_flight_t *f, double factor, size_t block)
{
    const double q = f->q_eff_kmps2 + ((factor - 1.0) * (f->cfg.q_kmps2 + f->q_age_kmps2));
    return (q / f->q_eff_kmps2) * block_extent(&f->design.limit[f->design.cfg.rule], block);
}

double gss_check_steady_extent(const gss_flight_t *f, double factor) { return steady_block(f, factor, 0U); }

int gss_check_steady_fits(const gss_flight_t *f, double factor)
{
    return ((steady_block(f, factor, 0U) <= f->cfg.max_dev_pos_km) &&
            (steady_block(f, factor, 3U) <= f->cfg.max_dev_vel_kmps))
               ? 1
               : 0;
}
