/* The flight step; see gss_flight.h. */
#include "gss_flight.h"

void gss_flight_config_default(gss_flight_config_t *cfg)
{
    if (cfg != NULL) {
        gss_ctrl_config_default(&cfg->ctrl);
        gss_bound_config_default(&cfg->bound);
        cfg->nav_pos_err_km = 1e-3;
        cfg->nav_vel_err_kmps = 1e-6;
        cfg->max_dev_pos_km = 50.0;
        cfg->max_dev_vel_kmps = 0.1;
        cfg->max_fix_age_s = cfg->ctrl.period_s;
        cfg->max_propagated_cycles = 10U;
        cfg->safe_exit_good_cycles = 3U;
    }
}

static double block_frobenius(const gss_mat36_t *k, size_t col0)
{
    double sum = 0.0;
    size_t i;
    size_t j;
    for (i = 0U; i < 3U; ++i) {
        for (j = col0; j < (col0 + 3U); ++j) {
            sum += k->m[i][j] * k->m[i][j];
        }
    }
    return gss_sqrt(sum);
}

/* Sound bound on the linearization error of the point-mass gravity for |X| <= x_max: the
 * Taylor remainder is at most (1/2) sup ||D^2 g|| |X|^2 with ||D^2 g|| <= 6 mu / rho^4 (the
 * third derivative of mu / rho), rho >= r_S - x_max. The rotation terms of eq. (5) are linear. */
static double linearization_bound(double mu_km3ps2, double r_s_km, double x_max_km)
{
    const double rho_min = r_s_km - x_max_km;
    const double rho2 = rho_min * rho_min;
    return (3.0 * mu_km3ps2 * x_max_km * x_max_km) / (rho2 * rho2);
}

static int config_valid(const gss_flight_config_t *cfg)
{
    return gss_isfinite(cfg->nav_pos_err_km) && gss_isfinite(cfg->nav_vel_err_kmps) &&
           (cfg->nav_pos_err_km > 0.0) && (cfg->nav_vel_err_kmps > 0.0) &&
           gss_isfinite(cfg->max_dev_pos_km) && (cfg->max_dev_pos_km > 0.0) &&
           gss_isfinite(cfg->max_dev_vel_kmps) && (cfg->max_dev_vel_kmps > 0.0) &&
           gss_isfinite(cfg->max_fix_age_s) && (cfg->max_fix_age_s >= 0.0) &&
           (cfg->max_propagated_cycles >= 1U) &&
           (cfg->max_propagated_cycles <= GSS_FLIGHT_MAX_PROPAGATED) &&
           (cfg->safe_exit_good_cycles >= 1U);
}

gss_status_t gss_flight_init(gss_flight_t *f, const gss_flight_config_t *cfg, gss_matfun_work_t *work)
{
    gss_ctrl_config_t ctrl_cfg;
    gss_mat6_t eye;
    gss_status_t st;
    size_t k;
    if ((f == NULL) || (cfg == NULL) || (work == NULL)) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    f->ready = 0;
    if (config_valid(cfg) == 0) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    f->cfg = *cfg;
    st = gss_ctrl_init(&f->ctrl, &cfg->ctrl, work);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    if (!(cfg->max_dev_pos_km < (0.5 * f->ctrl.model.r_s_km))) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    /* The navigation error enters as the held acceleration K e, the linearization error as
     * its bound over the validity region (see the header). */
    f->q_lin_kmps2 = linearization_bound(f->ctrl.model.mu_km3ps2, f->ctrl.model.r_s_km,
                                         cfg->max_dev_pos_km);
    f->q_eff_kmps2 = cfg->ctrl.q_kmps2 + (block_frobenius(&f->ctrl.k, 0U) * cfg->nav_pos_err_km) +
                     (block_frobenius(&f->ctrl.k, 3U) * cfg->nav_vel_err_kmps) + f->q_lin_kmps2;
    ctrl_cfg = cfg->ctrl;
    ctrl_cfg.q_kmps2 = f->q_eff_kmps2;
    st = gss_ctrl_init(&f->ctrl, &ctrl_cfg, work);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    st = gss_bound_design(&f->design, &f->ctrl, &cfg->bound, work);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    gss_mat6_identity(&eye);
    st = gss_lyap6(&f->ctrl.a_c, &eye, &f->lyap_p, work);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    f->bound.ready = 0;
    f->mode = GSS_MODE_SAFE;
    for (k = 0U; k < 3U; ++k) {
        f->last_cmd_kmps2.v[k] = 0.0;
    }
    f->pending_extra_kmps2 = 0.0;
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
    f->mode_changes = 0UL;
    for (k = 0U; k < GSS_MODE_COUNT; ++k) {
        f->mode_entries[k] = 0UL;
    }
    f->mode_entries[GSS_MODE_SAFE] = 1UL;
    for (k = 0U; k < GSS_STATUS_COUNT; ++k) {
        f->status_counts[k] = 0UL;
    }
    f->ready = 1;
    return GSS_OK;
}

gss_status_t gss_flight_box(const gss_flight_t *f, double box[GSS_BOUND_OUTPUTS],
                            double box_tight[GSS_BOUND_OUTPUTS])
{
    size_t k;
    if ((f == NULL) || (box == NULL) || (box_tight == NULL) || (f->ready != 1)) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    for (k = 0U; k < GSS_BOUND_OUTPUTS; ++k) {
        const double quad = gss_sym6_quad(&f->design.limit[f->design.cfg.rule], &f->design.out_dir[k]);
        box[k] = gss_sqrt((quad > 0.0) ? quad : 0.0);
        box_tight[k] = f->design.tight_support[k];
    }
    return GSS_OK;
}

static void clear_output(gss_flight_output_t *out)
{
    size_t k;
    for (k = 0U; k < 3U; ++k) {
        out->accel_cmd_kmps2.v[k] = 0.0;
    }
    for (k = 0U; k < GSS_BOUND_OUTPUTS; ++k) {
        out->bounds.center[k] = 0.0;
        out->bounds.half_width[k] = 0.0;
        out->bounds.tight_half_width[k] = 0.0;
    }
    out->saturated = 0;
    out->mode = GSS_MODE_SAFE;
    out->degraded = 0U;
    out->status = GSS_OK;
    out->bound_valid = 0;
    out->lyapunov_value = 0.0;
}

/* |u - K z| (km/s^2): how far a flown command is from the law the bound assumes. */
static double command_error(const gss_mat36_t *k, const gss_vec3_t *u, const gss_vec6_t *z)
{
    double sum = 0.0;
    size_t i;
    size_t j;
    for (i = 0U; i < 3U; ++i) {
        double kz = 0.0;
        for (j = 0U; j < 6U; ++j) {
            kz += k->m[i][j] * z->v[j];
        }
        sum += (u->v[i] - kz) * (u->v[i] - kz);
    }
    return gss_sqrt(sum);
}

/* sqrt(tr K H K^T) >= max |K (Z - Z^)| over the ellipsoid E(Z^, H): the command error of
 * flying K Z^ instead of K Z (Frobenius, so an upper bound of the spectral norm). */
static double gain_spread(const gss_mat36_t *k, const gss_mat6_t *h)
{
    double sum = 0.0;
    size_t i;
    size_t j;
    for (i = 0U; i < 3U; ++i) {
        gss_vec6_t row;
        for (j = 0U; j < 6U; ++j) {
            row.v[j] = k->m[i][j];
        }
        sum += gss_sym6_quad(h, &row);
    }
    return gss_sqrt((sum > 0.0) ? sum : 0.0);
}

/* A step difference (> 0) as a double from two 32-bit halves: no 64-bit integer conversion
 * helper (__aeabi_l2d, __floatdidf) is needed on the 32-bit targets. */
static double steps_to_double(long long diff)
{
    const unsigned long long u = (unsigned long long)diff;
    const unsigned long hi = (unsigned long)(u >> 32U);
    const unsigned long lo = (unsigned long)(u & 0xFFFFFFFFULL);
    return ((double)hi * 4294967296.0) + (double)lo;
}

/* Accept a cycle's time: step and time increase by one period per step (1e-3 T slack). */
static int time_ok(const gss_flight_t *f, const gss_flight_input_t *in)
{
    int ok = 0;
    if (gss_isfinite(in->t_s) && (in->step >= 0LL) && (in->step > f->last_step)) {
        ok = 1;
    }
    if ((ok != 0) && (f->last_step >= 0LL)) {
        const double period = f->cfg.ctrl.period_s;
        const double elapsed = in->t_s - f->last_t_s;
        const double expected = steps_to_double(in->step - f->last_step) * period;
        if (!(elapsed > 0.0) || !(gss_fabs(elapsed - expected) <= (1e-3 * period))) {
            ok = 0;
        }
    }
    return ok;
}

/* Classify the fix: GSS_OK (usable, inside the region), GSS_ERANGE (usable, outside),
 * GSS_ENONFINITE (flagged invalid or not finite), GSS_ESTALE (too old or from the future). */
static gss_status_t classify_fix(const gss_flight_t *f, const gss_flight_input_t *in, gss_vec6_t *z)
{
    gss_status_t st = GSS_ENONFINITE;
    if (in->valid != 0) {
        st = gss_geo_deviation(&f->ctrl.model, &in->r_km, &in->v_kmps, z);
    }
    if (st == GSS_OK) {
        const double age = in->t_s - in->fix_t_s;
        if (!gss_isfinite(in->fix_t_s) || !(age >= 0.0) || (age > f->cfg.max_fix_age_s)) {
            st = GSS_ESTALE;
        }
    }
    if (st == GSS_OK) {
        const double pos = gss_sqrt((z->v[0] * z->v[0]) + (z->v[1] * z->v[1]) + (z->v[2] * z->v[2]));
        const double vel = gss_sqrt((z->v[3] * z->v[3]) + (z->v[4] * z->v[4]) + (z->v[5] * z->v[5]));
        if ((pos > f->cfg.max_dev_pos_km) || (vel > f->cfg.max_dev_vel_kmps)) {
            st = GSS_ERANGE;
        }
    } else {
        size_t k;
        for (k = 0U; k < 6U; ++k) {
            z->v[k] = 0.0;
        }
    }
    return st;
}

/* Bring a guaranteed bound from the last cycle to this one: the period after the last cycle
 * (with its pending extra) and each missed period, flown on the held command. Returns the
 * bound-update status; *inflated set when an extra disturbance was absorbed. */
static gss_status_t propagate_bound(gss_flight_t *f, long long missed, int *inflated)
{
    gss_status_t st = gss_ellipsoid_predict_extra(&f->bound, &f->design, f->pending_extra_kmps2);
    long long m;
    if (f->pending_extra_kmps2 > 0.0) {
        *inflated = 1;
    }
    for (m = 0LL; (m < missed) && (st == GSS_OK); ++m) {
        const double extra = command_error(&f->ctrl.k, &f->last_cmd_kmps2, &f->bound.center) +
                             gain_spread(&f->ctrl.k, &f->bound.h);
        st = gss_ellipsoid_predict_extra(&f->bound, &f->design, extra);
        *inflated = 1;
    }
    return st;
}

static void count_fix(gss_flight_t *f, gss_status_t fix_st)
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

/* Mode decision for a cycle whose bound update succeeded. Returns 1 when a command is flown
 * (0: SAFE, zero thrust); *propagated when it uses the propagated centre (then z_cmd holds it). */
static int decide(gss_flight_t *f, gss_status_t fix_st, gss_vec6_t *z_cmd, int *propagated,
                  unsigned int *flags)
{
    int command = 1;
    if (f->mode == GSS_MODE_SAFE) {
        f->good_run = ((fix_st == GSS_OK) || (fix_st == GSS_ERANGE)) ? (f->good_run + 1U) : 0U;
        if (f->good_run < f->cfg.safe_exit_good_cycles) {
            command = 0;
            f->bound.ready = 0;
        }
    } else if ((fix_st == GSS_ENONFINITE) || (fix_st == GSS_ESTALE)) {
        ++f->propagated_run;
        if ((f->bound.ready != 1) || (f->propagated_run > f->cfg.max_propagated_cycles)) {
            command = 0;
            f->bound.ready = 0;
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

/* The command for z_cmd, and what the next prediction must absorb: the saturation deficit and,
 * for a propagated command, the spread of K over the bound. */
static gss_status_t fly(gss_flight_t *f, const gss_vec6_t *z_cmd, int propagated, gss_flight_output_t *out,
                        unsigned int *flags)
{
    const gss_status_t st = gss_ctrl_command(&f->ctrl, z_cmd, &out->accel_cmd_kmps2, &out->saturated);
    if (st == GSS_OK) {
        if (out->saturated != 0) { /* unsaturated, the command is K z_cmd exactly */
            ++f->saturated_steps;
            *flags |= GSS_DEG_SATURATED;
            f->pending_extra_kmps2 = command_error(&f->ctrl.k, &out->accel_cmd_kmps2, z_cmd);
        }
        if ((propagated != 0) && (f->bound.ready == 1)) {
            f->pending_extra_kmps2 += gain_spread(&f->ctrl.k, &f->bound.h);
        }
    }
    return st;
}

static void set_mode(gss_flight_t *f, gss_mode_t mode)
{
    if (mode != f->mode) {
        ++f->mode_changes;
        ++f->mode_entries[(size_t)mode];
        f->mode = mode;
    }
}

gss_status_t gss_flight_step(gss_flight_t *f, const gss_flight_input_t *in, gss_flight_output_t *out)
{
    gss_vec6_t z;
    gss_vec6_t z_cmd;
    gss_status_t fix_st;
    gss_status_t st = GSS_OK;
    unsigned int flags = 0U;
    int inflated = 0;
    int command = 1;
    int propagated = 0;
    long long missed;
    if (out == NULL) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    clear_output(out);
    if ((f == NULL) || (in == NULL) || (f->ready != 1)) {
        out->status = GSS_EBADARG;
        return out->status; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    if (time_ok(f, in) == 0) {
        /* Nothing changes: the actuator keeps the last command. */
        ++f->time_rejects;
        ++f->status_counts[GSS_ETIME];
        out->accel_cmd_kmps2 = f->last_cmd_kmps2;
        out->mode = f->mode;
        out->status = GSS_ETIME;
        return out->status; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    missed = (f->last_step >= 0LL) ? (in->step - f->last_step - 1LL) : 0LL;
    f->last_step = in->step;
    f->last_t_s = in->t_s;
    ++f->steps;
    fix_st = classify_fix(f, in, &z);
    count_fix(f, fix_st);

    /* 1. The bound, if guaranteed, is brought to this cycle over the elapsed periods; a gap
     * longer than max_propagated_cycles drops it (it restarts from a fix). */
    if (missed > 0LL) {
        f->gaps += (unsigned long)missed;
    }
    if (f->bound.ready == 1) {
        if (missed > (long long)f->cfg.max_propagated_cycles) {
            f->bound.ready = 0;
        } else {
            st = propagate_bound(f, missed, &inflated);
        }
    }

    /* 2. The mode and the deviation the command uses. */
    z_cmd = z;
    if (st != GSS_OK) {
        /* A numerical fault of the bound update: SAFE. */
        f->bound.ready = 0;
        f->good_run = 0U;
        command = 0;
        set_mode(f, GSS_MODE_SAFE);
    } else {
        command = decide(f, fix_st, &z_cmd, &propagated, &flags);
    }
    if ((command != 0) && (propagated == 0)) {
        f->propagated_run = 0U;
        if (fix_st == GSS_ERANGE) {
            f->bound.ready = 0; /* not guaranteed outside the region; restarts back inside */
            flags |= GSS_DEG_OUTSIDE;
        } else if (f->bound.ready != 1) {
            st = gss_ellipsoid_init_nav(&f->bound, &f->design, &z, f->cfg.nav_pos_err_km,
                                        f->cfg.nav_vel_err_kmps);
            inflated = 0;
        } else {
            /* the propagated bound continues */
        }
    }
    if (inflated != 0) {
        flags |= GSS_DEG_INFLATED;
    }

    /* 3. The command, and what the next prediction must absorb. */
    f->pending_extra_kmps2 = 0.0;
    if ((command != 0) && (st == GSS_OK)) {
        st = fly(f, &z_cmd, propagated, out, &flags);
    }
    if ((command == 0) || (st != GSS_OK)) {
        size_t k;
        for (k = 0U; k < 3U; ++k) {
            out->accel_cmd_kmps2.v[k] = 0.0;
        }
        out->saturated = 0;
        flags = 0U;
        if (st != GSS_OK) {
            f->bound.ready = 0;
            f->good_run = 0U;
        }
        set_mode(f, GSS_MODE_SAFE);
    } else {
        set_mode(f, (flags != 0U) ? GSS_MODE_DEGRADED : GSS_MODE_NOMINAL);
    }
    f->last_cmd_kmps2 = out->accel_cmd_kmps2;

    /* 4. Outputs. */
    if (f->bound.ready == 1) {
        const gss_status_t ost = gss_ellipsoid_outputs(&f->bound, &f->design, &out->bounds);
        if ((ost == GSS_OK) && ((flags & GSS_DEG_SATURATED) == 0U) && (f->mode != GSS_MODE_SAFE)) {
            out->bound_valid = 1;
        }
    }
    out->lyapunov_value = gss_sym6_quad(&f->lyap_p, &z_cmd);
    out->mode = f->mode;
    out->degraded = flags;
    if (st == GSS_OK) {
        st = fix_st;
    }
    out->status = st;
    ++f->status_counts[((size_t)st < GSS_STATUS_COUNT) ? (size_t)st : 0U];
    return st;
}
