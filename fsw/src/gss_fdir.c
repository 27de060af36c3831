/* Fault detection, isolation and recovery of the flight step; see gss_fdir.h. */
#include "gss_fdir.h"

#include <float.h>

#include "gss_budget.h"
#include "gss_geo.h"
#include "gss_law.h"

/* A cycle spacing within this many ulps of whole periods is rounding, not slack. */
#define GSS_TIME_ROUNDING_ULPS 64.0

/* A step difference (> 0) as a double from two 32-bit halves: no 64-bit integer conversion
 * helper (__aeabi_l2d, __floatdidf) is needed on the 32-bit targets. */
static double steps_to_double(long long diff)
{
    const unsigned long long u = (unsigned long long)diff;
    const unsigned long hi = (unsigned long)(u >> 32U);
    const unsigned long lo = (unsigned long)(u & 0xFFFFFFFFULL);
    return ((double)hi * 4294967296.0) + (double)lo;
}

int gss_fdir_time_check(const gss_flight_t *f, const gss_flight_input_t *in)
{
    int ok = 0;
    if (gss_isfinite(in->t_s) && (in->step >= 0LL) && (in->step > f->last_step)) {
        ok = 1;
    }
    if ((ok != 0) && (f->last_step >= 0LL)) {
        const double period = f->cfg.ctrl.period_s;
        const double elapsed = in->t_s - f->last_t_s;
        const double expected = steps_to_double(in->step - f->last_step) * period;
        const double slack = gss_fabs(elapsed - expected);
        const double rounding =
            GSS_TIME_ROUNDING_ULPS * DBL_EPSILON * (gss_fabs(in->t_s) + gss_fabs(f->last_t_s) + expected);
        if (!(elapsed > 0.0) || !(slack <= (1e-3 * period))) {
            ok = 0;
        } else if (slack > rounding) {
            ok = 2;
        } else {
            /* whole periods */
        }
    }
    return ok;
}

/* The fix's age: usable when finite, in [0, max_fix_age_s], and not taken before the previous
 * accepted cycle (unless this is the first). */
static int age_usable(const gss_flight_t *f, const gss_flight_input_t *in, int first, double held_since_s, double age)
{
    int ok = 0;
    if (gss_isfinite(in->fix_t_s) && (age >= 0.0) && (age <= f->cfg.max_fix_age_s)) {
        if ((first != 0) || !(in->fix_t_s < held_since_s)) {
            ok = 1;
        }
    }
    return ok;
}

/* 1 when |X| <= max_dev_pos_km and |V| <= max_dev_vel_kmps. */
static int in_region(const gss_flight_t *f, const gss_vec6_t *z)
{
    return ((gss_norm3(&z->v[0]) > f->cfg.max_dev_pos_km) || (gss_norm3(&z->v[3]) > f->cfg.max_dev_vel_kmps)) ? 0 : 1;
}

/* A usable, fresh fix: inside the region when taken and, brought to the cycle over its age under
 * the held command, inside now with the held command within the reach's command bound. */
static gss_status_t region_check(const gss_flight_t *f, double age, gss_vec6_t *z)
{
    gss_status_t st = GSS_OK;
    if (in_region(f, z) == 0) {
        st = GSS_ERANGE;
    } else if (age > 0.0) {
        gss_budget_propagate_fix(f, age, &f->last_cmd_kmps2, z);
        if ((in_region(f, z) == 0) || (gss_vec3_norm(&f->last_cmd_kmps2) > f->u_bound_kmps2)) {
            st = GSS_ERANGE;
        }
    } else {
        /* a fix of this instant */
    }
    return st;
}

gss_status_t gss_fdir_classify_fix(const gss_flight_t *f, const gss_flight_input_t *in, int first, double held_since_s,
                                   gss_vec6_t *z, double *age_out)
{
    gss_status_t st = GSS_ENONFINITE;
    double age = 0.0;
    if (in->valid != 0) {
        st = gss_geo_deviation(&f->ctrl.model, &in->r_km, &in->v_kmps, z);
    }
    if (st == GSS_OK) {
        st = gss_law_error(f, z);
    }
    if (st == GSS_OK) {
        age = in->t_s - in->fix_t_s;
        if (age_usable(f, in, first, held_since_s, age) == 0) {
            st = GSS_ESTALE;
        }
    }
    if (st == GSS_OK) {
        st = region_check(f, age, z);
    } else {
        size_t k;
        for (k = 0U; k < 6U; ++k) {
            z->v[k] = 0.0;
        }
        age = 0.0;
    }
    *age_out = age;
    return st;
}

void gss_fdir_count_fix(gss_flight_t *f, gss_status_t fix_st)
{
    if (fix_st == GSS_ENONFINITE) {
        ++f->invalid_fixes;
    } else if (fix_st == GSS_ESTALE) {
        ++f->stale_fixes;
    } else if (fix_st == GSS_ERANGE) {
        ++f->outside_fixes;
    } else {
        /* usable and inside the region */
    }
}

int gss_fdir_decide(gss_flight_t *f, gss_status_t fix_st, gss_vec6_t *z_cmd, int *propagated, unsigned int *flags)
{
    int command = 1;
    if (f->mode == GSS_MODE_SAFE) {
        f->good_run = ((fix_st == GSS_OK) || (fix_st == GSS_ERANGE)) ? (f->good_run + 1U) : 0U;
        if (f->good_run < f->cfg.safe_exit_good_cycles) {
            command = 0;
            gss_fdir_drop_bound(f);
        }
    } else if ((fix_st == GSS_ENONFINITE) || (fix_st == GSS_ESTALE)) {
        ++f->propagated_run;
        if ((f->bound.ready != 1) || (f->propagated_run > f->cfg.max_propagated_cycles)) {
            command = 0;
            gss_fdir_drop_bound(f);
            f->good_run = 0U;
        } else {
            *z_cmd = f->bound.center;
            *propagated = 1;
            ++f->propagated_cycles;
            *flags |= GSS_DEG_PROPAGATED;
        }
    } else {
        /* a usable fix: the caller starts or keeps the bound */
    }
    return command;
}

void gss_fdir_set_mode(gss_flight_t *f, gss_mode_t mode)
{
    if (mode != f->mode) {
        ++f->mode_changes;
        ++f->mode_entries[(size_t)mode];
        f->mode = mode;
    }
}

void gss_fdir_drop_bound(gss_flight_t *f) { f->bound.ready = 0; }
