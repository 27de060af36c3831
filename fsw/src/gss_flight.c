/* The flight step: configuration, init, the steady box and the cycle's orchestration; see
 * gss_flight.h. The rooms it calls: gss_budget.h (q_eff's terms), gss_fdir.h (timing, fix
 * classification, the mode machine), gss_law.h (what differs between the laws) and
 * gss_design_blob.h (the design's bytes). */
#include "gss_flight.h"

#include <float.h>

#include "gss_budget.h"
#include "gss_check.h"
#include "gss_control.h"
#include "gss_design_blob.h"
#include "gss_ellipsoid.h"
#include "gss_fdir.h"
#include "gss_law.h"
#include "gss_param_check.h"
#include "gss_sk.h"

void gss_flight_config_default(gss_flight_config_t *cfg)
{
    if (cfg != NULL) {
        gss_ctrl_config_default(&cfg->ctrl);
        gss_bound_config_default(&cfg->bound);
        cfg->q_kmps2 = GSS_DEFAULT_Q_KMPS2;
        cfg->nav_pos_err_km = 1e-3;
        cfg->nav_vel_err_kmps = 1e-6;
        cfg->max_dev_pos_km = 50.0;
        cfg->max_dev_vel_kmps = 0.1;
        cfg->max_fix_age_s = cfg->ctrl.period_s;
        cfg->max_propagated_cycles = 10U;
        cfg->safe_exit_good_cycles = 3U;
        cfg->q_adapt_max = 10.0;
        cfg->adapt_window_cycles = 1440U;
        gss_sk_config_default(&cfg->sk, 2451545.0, 0.0);
    }
}

/* What init leaves besides the design: SAFE, no bound, no reference, no command, every
 * counter zero, ready (gss_flight_init and gss_flight_design_load end here). */
static void start_safe(gss_flight_t *f)
{
    size_t k;
    gss_fdir_drop_bound(f);
    f->mode = GSS_MODE_SAFE;
    for (k = 0U; k < 3U; ++k) {
        f->last_cmd_kmps2.v[k] = 0.0;
    }
    f->pending_extra_kmps2 = 0.0;
    for (k = 0U; k < 3U; ++k) {
        f->last_plan_kmps2.v[k] = 0.0;
    }
    gss_law_reset(f);
    f->last_t_s = 0.0;
    f->last_step = -1;
    f->propagated_run = 0U;
    f->good_run = 0U;
    f->steps = 0UL;
    f->saturated_steps = 0UL;
    f->gaps = 0UL;
    f->invalid_fixes = 0UL;
    f->stale_fixes = 0UL;
    f->outside_fixes = 0UL;
    f->time_rejects = 0UL;
    f->propagated_cycles = 0UL;
    f->aged_fixes = 0UL;
    f->timing_restarts = 0UL;
    f->inhibited_cycles = 0UL;
    f->mode_changes = 0UL;
    for (k = 0U; k < GSS_MODE_COUNT; ++k) {
        f->mode_entries[k] = 0UL;
    }
    f->mode_entries[GSS_MODE_SAFE] = 1UL;
    for (k = 0U; k < GSS_STATUS_COUNT; ++k) {
        f->status_counts[k] = 0UL;
    }
    gss_check_reset(f);
    f->ready = 1;
}

/* cppcheck-suppress misra-c2012-8.7 ; D2 API used by ground tools and tests */
gss_status_t gss_flight_config_validate(const gss_flight_config_t *cfg)
{
    gss_status_t st;
    if (cfg == NULL) {
        return GSS_EBADARG;
    }
    st = gss_ctrl_config_validate(&cfg->ctrl);
    GSS_PARAMS_FLIGHT(GSS_PARAM_CHECK, cfg) /* each field against its declaration (gss_params.h) */
    if ((st == GSS_OK) && !(cfg->max_fix_age_s <= cfg->ctrl.period_s)) {
        st = GSS_ECFG_FIX_AGE; /* at most one period (the fix-age series and q_age) */
    }
    GSS_PARAMS_MODES(GSS_PARAM_CHECK, cfg)
    if (st == GSS_OK) {
        st = gss_law_config_validate(cfg);
    }
    return st;
}

gss_status_t gss_flight_init(gss_flight_t *f, const gss_flight_config_t *cfg, gss_matfun_work_t *work)
{
    gss_mat6_t eye;
    gss_status_t st;
    if ((f == NULL) || (cfg == NULL) || (work == NULL)) {
        return GSS_EBADARG;
    }
    f->ready = 0;
    st = gss_flight_config_validate(cfg);
    if (st != GSS_OK) {
        return st;
    }
    f->cfg = *cfg;
    st = gss_ctrl_init(&f->ctrl, &cfg->ctrl, work);
    if (st != GSS_OK) {
        return st;
    }
    st = gss_budget_derive_reach(f);
    if (st == GSS_OK) {
        st = gss_law_init(f);
    }
    if (st == GSS_OK) {
        st = gss_budget_age_bound(f, work);
    }
    if (st != GSS_OK) {
        return st;
    }
    gss_budget_derive_q(f);
    st = gss_bound_design(&f->design, &f->ctrl, &cfg->bound, f->q_eff_kmps2, work);
    if (st != GSS_OK) {
        return st;
    }
    gss_mat6_identity(&eye);
    st = gss_lyap6(&f->ctrl.a_c, &eye, &f->lyap_p, work);
    if (st != GSS_OK) {
        return st;
    }
    start_safe(f);
    return GSS_OK;
}

gss_status_t gss_flight_check_fit(const gss_flight_t *f, double *pos_km, double *pos_ceiling_km)
{
    gss_status_t st = GSS_OK;
    if ((f == NULL) || (pos_km == NULL) || (pos_ceiling_km == NULL) || (f->ready != 1)) {
        return GSS_EBADARG;
    }
    *pos_km = gss_check_steady_extent(f, 1.0);
    *pos_ceiling_km = gss_check_steady_extent(f, f->cfg.q_adapt_max);
    if (gss_check_steady_fits(f, 1.0) == 0) {
        st = GSS_ECFG_REGION;
    } else if (gss_check_steady_fits(f, f->cfg.q_adapt_max) == 0) {
        st = GSS_ECFG_Q;
    } else {
        /* fits at both */
    }
    return st;
}

gss_status_t gss_flight_box(const gss_flight_t *f, double box[GSS_BOUND_OUTPUTS], double box_tight[GSS_BOUND_OUTPUTS])
{
    /* The steady state is centred on the station; the geographic box holds for the true
     * geography (gss_bound_widen_geography), as |c| + h after the widening. */
    gss_bound_outputs_t steady;
    gss_status_t st;
    size_t k;
    if ((f == NULL) || (box == NULL) || (box_tight == NULL) || (f->ready != 1)) {
        return GSS_EBADARG;
    }
    for (k = 0U; k < GSS_BOUND_OUTPUTS; ++k) {
        const double quad = gss_sym6_quad(&f->design.limit[f->design.cfg.rule], &f->design.out_dir[k]);
        steady.center[k] = 0.0;
        steady.half_width[k] = gss_sqrt((quad > 0.0) ? quad : 0.0);
        steady.tight_half_width[k] = f->design.tight_support[k];
    }
    st = gss_bound_widen_geography(&f->design, &steady);
    for (k = 0U; (k < GSS_BOUND_OUTPUTS) && (st == GSS_OK); ++k) {
        box[k] = gss_fabs(steady.center[k]) + steady.half_width[k];
        box_tight[k] = gss_fabs(steady.center[k]) + steady.tight_half_width[k];
    }
    return st;
}

gss_status_t gss_flight_design_export(const gss_flight_t *f, uint8_t *blob, size_t cap, size_t *len)
{
    gss_status_t st;
    if ((f == NULL) || (blob == NULL) || (len == NULL) || (f->ready != 1) || (cap < (size_t)GSS_FLIGHT_DESIGN_BYTES)) {
        return GSS_EBADARG;
    }
    st = gss_blob_write(f, blob);
    if (st == GSS_OK) {
        *len = GSS_FLIGHT_DESIGN_BYTES;
    }
    return st;
}

gss_status_t gss_flight_design_load(gss_flight_t *f, const uint8_t *blob, size_t len)
{
    gss_status_t st;
    if (f == NULL) {
        return GSS_EBADARG;
    }
    f->ready = 0;
    if (blob == NULL) {
        return GSS_EBADARG;
    }
    st = gss_blob_read(f, blob, len);
    if (st == GSS_OK) {
        st = gss_flight_config_validate(&f->cfg);
    }
    if (st == GSS_OK) {
        st = gss_budget_derive_reach(f);
    }
    if (st != GSS_OK) {
        return st;
    }
    gss_budget_derive_q(f);
    if (gss_blob_consistent(f) == 0) {
        return GSS_EDESIGN;
    }
    start_safe(f);
    return GSS_OK;
}

/* Zero values (read-only: static storage, no state). */
static const gss_flight_output_t zero_output;

static void clear_output(gss_flight_output_t *out)
{
    *out = zero_output;
    out->mode = GSS_MODE_SAFE;
    out->status = GSS_OK;
    out->fix_level = -1.0;
}

/* |u - p - K z| (km/s^2): how far a flown command is from the law the bound assumes (p: the
 * box law's plan, which the reference flies too; zero for the paper's law). */
static double command_error(const gss_mat36_t *k, const gss_vec3_t *u, const gss_vec3_t *p, const gss_vec6_t *z)
{
    double sum = 0.0;
    size_t i;
    size_t j;
    for (i = 0U; i < 3U; ++i) {
        double kz = p->v[i];
        for (j = 0U; j < 6U; ++j) {
            kz += k->m[i][j] * z->v[j];
        }
        sum += (u->v[i] - kz) * (u->v[i] - kz);
    }
    return gss_sqrt(sum);
}

/* Start the bound from a fix propagated over `age`: Z is in e^{Aa} E_nav (+) E((a/T) Q_d),
 * E_nav the navigation error set (gss_ellipsoid_init_nav's shape) and (a/T) Q_d the disturbance
 * over the age (gss_budget_age_bound). */
static gss_status_t start_bound(gss_flight_t *f, const gss_vec6_t *z, double age)
{
    gss_status_t st = gss_check_nav_shape(f, age, &f->bound.h); /* the fix's own set (gss_check.h) */
    if (st == GSS_OK) {
        st = gss_ellipsoid_init(&f->bound, &f->design, z, &f->bound.h);
    }
    return st;
}

/* The whole ellipsoid (hence the true state) inside the validity region: |c_X| + sqrt(tr H_XX)
 * bounds |X| over it (and the same for V). Outside, the linearization term does not cover the
 * coming period. */
static int bound_in_region(const gss_flight_t *f) { return gss_check_in_region(f, 0); }

/* Bring a guaranteed bound from the last cycle to this one: the period after the last cycle
 * (with its pending extra) and each missed period, flown on the held command. Each missed
 * instant's set must lie in the validity region too (the linearization term covers one period
 * from it); *inside = 0 when one does not. Returns the bound-update status; *inflated set when
 * an extra disturbance was absorbed. */
static gss_status_t propagate_bound(gss_flight_t *f, long long missed, int absorb, int *inflated, int *inside)
{
    /* a period that ends on a cycle no fix checks absorbs the ceiling, else the adapted q */
    const double adapt = (absorb != 0) ? gss_check_ceiling_extra(f) : gss_check_adapt_extra(f);
    /* no fix checks this cycle: the last checked claim is the set to predict from */
    gss_status_t st = (absorb != 0) ? gss_check_absorb_band(f) : GSS_OK;
    long long m;
    if (st == GSS_OK) {
        st = gss_ellipsoid_predict_extra(&f->bound, &f->design, f->pending_extra_kmps2 + adapt);
    }
    if (f->pending_extra_kmps2 > 0.0) {
        *inflated = 1;
    }
    *inside = 1;
    for (m = 0LL; (m < missed) && (st == GSS_OK) && (*inside != 0); ++m) {
        if (bound_in_region(f) == 0) {
            *inside = 0;
        } else {
            const double extra = command_error(&f->ctrl.k, &f->last_cmd_kmps2, &f->last_plan_kmps2, &f->bound.center) +
                                 gss_budget_gain_spread(&f->ctrl.k, &f->bound.h) + adapt;
            st = gss_ellipsoid_predict_extra(&f->bound, &f->design, extra);
            *inflated = 1;
        }
    }
    if ((st == GSS_OK) && (*inside != 0)) {
        *inside = bound_in_region(f);
    }
    return st;
}

/* The command for z_cmd, and what the next prediction must absorb: the saturation deficit and,
 * for a propagated command, the spread of K over the bound. */
static gss_status_t fly(gss_flight_t *f, const gss_vec6_t *z_cmd, int propagated, const gss_vec3_t *plan,
                        gss_flight_output_t *out, unsigned int *flags)
{
    /* the box law's plan as a feedforward (the sum is limited to umax, direction kept) */
    const gss_status_t st =
        gss_ctrl_command_ff(&f->ctrl, z_cmd, gss_law_feedforward(f, plan), &out->accel_cmd_kmps2, &out->saturated);
    if (st == GSS_OK) {
        if (out->saturated != 0) { /* unsaturated, the command is K z_cmd exactly */
            ++f->saturated_steps;
            *flags |= GSS_DEG_SATURATED;
            f->pending_extra_kmps2 = command_error(&f->ctrl.k, &out->accel_cmd_kmps2, plan, z_cmd);
        }
        if ((propagated != 0) && (f->bound.ready == 1)) {
            f->pending_extra_kmps2 += gss_budget_gain_spread(&f->ctrl.k, &f->bound.h);
        }
    }
    return st;
}

/* Step, phase 1: a guaranteed bound is brought to this cycle over the elapsed periods; a gap
 * longer than max_propagated_cycles drops it, and so does a period off by more than rounding (it
 * restarts from this cycle's fix, if it has one) or a set that leaves the validity region. */
static gss_status_t step_bound(gss_flight_t *f, long long missed, int timing, gss_status_t fix_st, int *inflated,
                               unsigned int *flags)
{
    gss_status_t st = GSS_OK;
    if (missed > 0LL) {
        f->gaps += (unsigned long)missed;
    }
    if (f->bound.ready == 1) {
        if (missed > (long long)f->cfg.max_propagated_cycles) {
            gss_fdir_drop_bound(f);
        } else if (timing == 2) {
            gss_fdir_drop_bound(f);
            ++f->timing_restarts;
        } else {
            int inside = 1;
            int absorb = 1; /* no usable fix checks this cycle */
            if ((fix_st == GSS_OK) || (fix_st == GSS_ERANGE)) {
                absorb = 0;
            }
            st = propagate_bound(f, missed, absorb, inflated, &inside);
            if ((st == GSS_OK) && (inside == 0)) {
                gss_fdir_drop_bound(f); /* the coming period is not covered: restarts from a fix */
                ++f->region_drops;
                *flags |= GSS_DEG_OUTSIDE;
            }
        }
    }
    f->band = 0; /* a band is this cycle's, set again by a fix that passes the check */
    return st;
}

/* Step, phase 2: the mode and the deviation the command uses. Returns 1 when a command is flown. */
static int step_mode(gss_flight_t *f, const gss_flight_input_t *in, gss_status_t st, gss_status_t fix_st,
                     gss_vec6_t *z_cmd, int *propagated, unsigned int *flags)
{
    int command = 0;
    if (st != GSS_OK) {
        /* A numerical fault of the bound update: SAFE. */
        gss_fdir_drop_bound(f);
        f->good_run = 0U;
        gss_fdir_set_mode(f, GSS_MODE_SAFE);
    } else if (in->thrust_inhibited != 0) {
        /* The command will not be flown: the law the bound assumes is not flying. */
        ++f->inhibited_cycles;
        gss_fdir_drop_bound(f);
        f->good_run = 0U;
    } else {
        command = gss_fdir_decide(f, fix_st, z_cmd, propagated, flags);
    }
    return command;
}

/* Step, phase 2 for a command on this cycle's fix: the bound starts from it, or continues. */
static gss_status_t step_start(gss_flight_t *f, gss_status_t fix_st, const gss_vec6_t *z, double fix_age_s,
                               int *inflated, unsigned int *flags, double *fix_level)
{
    gss_status_t st = GSS_OK;
    int consistent = 1;
    f->propagated_run = 0U;
    if (fix_st == GSS_ERANGE) {
        gss_fdir_drop_bound(f); /* not guaranteed outside the region; restarts back inside */
        *flags |= GSS_DEG_OUTSIDE;
    } else if (f->bound.ready == 1) {
        /* the self-check: the fix against the bound brought to this cycle (gss_check.h) */
        st = gss_check_fix(f, z, fix_age_s, fix_level, &consistent);
        if ((st == GSS_OK) && (consistent == 0)) {
            *flags |= GSS_DEG_INCONSISTENT; /* not guaranteed this cycle; restarts from the fix */
            gss_fdir_drop_bound(f);
        } else if ((st == GSS_OK) && (gss_check_in_region(f, 1) == 0)) {
            gss_fdir_drop_bound(f); /* the claim reaches out of the region: restarts from the fix */
            f->band = 0;
            ++f->region_drops;
        } else {
            /* consistent, the claim inside the region */
        }
    } else {
        /* no bound: it starts from the fix */
    }
    if ((st == GSS_OK) && (f->bound.ready != 1) && (fix_st != GSS_ERANGE)) {
        st = start_bound(f, z, fix_age_s);
        *inflated = 0;
        *flags &= ~GSS_DEG_OUTSIDE;
        if ((st == GSS_OK) && (bound_in_region(f) == 0)) {
            gss_fdir_drop_bound(f); /* a fix at the region's edge with its error set */
            *flags |= GSS_DEG_OUTSIDE;
        }
    }
    return st;
}

/* Step, phase 3: the command (the law's feedforward and K z_cmd), or zero thrust and SAFE; what
 * the actuator holds and the next prediction must absorb. */
static gss_status_t step_command(gss_flight_t *f, int command, gss_status_t st_in, const gss_vec6_t *z_cmd,
                                 int propagated, gss_flight_output_t *out, unsigned int *flags)
{
    static const gss_vec3_t zero_vec3 = { { 0.0, 0.0, 0.0 } };
    gss_vec3_t plan = zero_vec3;
    gss_status_t st = st_in;
    int fly_it = 0;
    if ((command != 0) && (st == GSS_OK)) {
        fly_it = 1;
    }
    f->pending_extra_kmps2 = 0.0;
    if (fly_it != 0) {
        fly_it = gss_law_plan(f, &plan);
    }
    if (fly_it != 0) {
        st = fly(f, z_cmd, propagated, &plan, out, flags);
    }
    if ((fly_it == 0) || (st != GSS_OK)) {
        out->accel_cmd_kmps2 = zero_vec3;
        out->saturated = 0;
        *flags = 0U;
        if (st != GSS_OK) {
            gss_fdir_drop_bound(f);
            f->good_run = 0U;
        }
        gss_fdir_set_mode(f, GSS_MODE_SAFE);
        plan = zero_vec3;
        gss_law_stop(f); /* the plan is not flown: the reference stops (restarts with its plan zero) */
    } else {
        gss_fdir_set_mode(f, (*flags != 0U) ? GSS_MODE_DEGRADED : GSS_MODE_NOMINAL);
    }
    f->last_cmd_kmps2 = out->accel_cmd_kmps2;
    f->last_plan_kmps2 = plan;
    return st;
}

/* Step, phase 4: the outputs, the guaranteed set E(center_z, H) (about the law's reference), the
 * cycle's status and its count. */
static gss_status_t step_outputs(gss_flight_t *f, gss_status_t st, gss_status_t fix_st, const gss_vec6_t *z_cmd,
                                 unsigned int flags, gss_flight_output_t *out)
{
    /* not guaranteed: the law not flown as the bound assumes, or an assumption shown false */
    const unsigned int withdrawn = GSS_DEG_SATURATED | GSS_DEG_INCONSISTENT | GSS_DEG_CEILING;
    gss_status_t cycle_st = (st == GSS_OK) ? fix_st : st;
    if ((cycle_st == GSS_OK) && ((flags & GSS_DEG_INCONSISTENT) != 0U)) {
        cycle_st = GSS_EINCONSISTENT;
    }
    gss_law_centre(f, &out->center_z);
    if (f->bound.ready == 1) {
        const gss_status_t ost = gss_check_claim(f, &out->center_z, out);
        if ((ost == GSS_OK) && ((flags & withdrawn) == 0U) && (f->mode != GSS_MODE_SAFE)) {
            out->bound_valid = 1;
        }
    } else {
        out->center_z = zero_output.center_z;
    }
    if (out->bound_valid == 0) {
        out->shape = zero_output.shape;
    }
    out->q_used_kmps2 = gss_check_q_used(f);
    out->lyapunov_value = gss_sym6_quad(&f->lyap_p, z_cmd);
    if (!gss_isfinite(out->lyapunov_value)) {
        out->lyapunov_value = DBL_MAX; /* a deviation too large to evaluate (far outside the region) */
    }
    out->mode = f->mode;
    out->degraded = flags;
    out->status = cycle_st;
    ++f->status_counts[((size_t)cycle_st < GSS_STATUS_COUNT) ? (size_t)cycle_st : 0U];
    return cycle_st;
}

/* A cycle whose timing is rejected: nothing changes but the counters; the actuator keeps the
 * last command. */
static gss_status_t reject_time(gss_flight_t *f, gss_flight_output_t *out)
{
    ++f->time_rejects;
    ++f->status_counts[GSS_ETIME];
    out->q_used_kmps2 = gss_check_q_used(f);
    out->accel_cmd_kmps2 = f->last_cmd_kmps2;
    out->mode = f->mode;
    out->status = GSS_ETIME;
    return out->status;
}

gss_status_t gss_flight_step(gss_flight_t *f, const gss_flight_input_t *in, gss_flight_output_t *out)
{
    gss_vec6_t z;
    gss_vec6_t z_cmd;
    gss_status_t fix_st;
    gss_status_t st;
    unsigned int flags = 0U;
    int inflated = 0;
    int command;
    int propagated = 0;
    int timing;
    double fix_age_s = 0.0;
    double fix_level = -1.0;
    long long missed;
    if (out == NULL) {
        return GSS_EBADARG;
    }
    clear_output(out);
    if ((f == NULL) || (in == NULL) || (f->ready != 1)) {
        out->status = GSS_EBADARG;
        return out->status;
    }
    timing = gss_fdir_time_check(f, in);
    if (timing == 0) {
        return reject_time(f, out);
    }
    missed = (f->last_step >= 0LL) ? (in->step - f->last_step - 1LL) : 0LL;
    gss_law_advance(f, in, missed);
    fix_st = gss_fdir_classify_fix(f, in, (f->last_step < 0LL) ? 1 : 0, f->last_t_s, &z, &fix_age_s);
    f->last_step = in->step;
    f->last_t_s = in->t_s;
    ++f->steps;
    gss_fdir_count_fix(f, fix_st);
    if ((fix_st == GSS_OK) && (fix_age_s > 0.0)) {
        ++f->aged_fixes;
    }
    st = step_bound(f, missed, timing, fix_st, &inflated, &flags);
    z_cmd = z;
    command = step_mode(f, in, st, fix_st, &z_cmd, &propagated, &flags);
    if ((command != 0) && (propagated == 0)) {
        st = step_start(f, fix_st, &z, fix_age_s, &inflated, &flags, &fix_level);
    }
    if (inflated != 0) {
        flags |= GSS_DEG_INFLATED;
    }
    if (f->q_scale > 1.0) {
        flags |= GSS_DEG_ADAPTED;
    }
    if (f->ceiling_hold > 0U) {
        flags |= GSS_DEG_CEILING;
    }
    out->fix_level = fix_level;
    st = step_command(f, command, st, &z_cmd, propagated, out, &flags);
    return step_outputs(f, st, fix_st, &z_cmd, flags, out);
}
