/* The one place that chooses between the control laws; see gss_law.h. */
#include "gss_law.h"

#include "gss_sk.h"

/* Box keeping: a bound on the gradient of the perturbations the onboard model predicts (J2
 * 4 (3/2) J2 mu R^2 / r^5 = 7.9e-13, the Moon's and the Sun's tides 2 mu_b / d^3 = 1.7e-13 and
 * 0.8e-13, the tesserals and SRP far below), 1/s^2, with a margin of 2.5. */
#define GSS_PERT_GRADIENT_PS2 3e-12
/* The reference may be this many times the allocated box from r_S (its start transient) plus
 * the radial excursion, km, before the bound stops being guaranteed. */
#define GSS_REF_REACH_BOXES 2.0
#define GSS_REF_REACH_RADIAL_KM 10.0

static int is_box(const gss_flight_config_t *cfg) { return (cfg->sk.law == GSS_LAW_BOX) ? 1 : 0; }

gss_status_t gss_law_config_validate(const gss_flight_config_t *cfg)
{
    gss_status_t st = gss_sk_config_validate(&cfg->sk);
    if ((st == GSS_OK) && (is_box(cfg) != 0) && (cfg->max_fix_age_s != 0.0)) {
        st = GSS_ECFG_FIX_AGE; /* the box law takes current fixes only (gss_flight.h) */
    }
    return st;
}

double gss_law_ref_reach_km(const gss_flight_config_t *cfg, double r_s_km)
{
    double reach = 0.0;
    if (is_box(cfg) != 0) {
        reach = (GSS_REF_REACH_BOXES * r_s_km *
                 ((cfg->sk.box_lon_deg + cfg->sk.box_lat_deg) * (3.14159265358979323846 / 180.0))) +
                GSS_REF_REACH_RADIAL_KM;
    }
    return reach;
}

double gss_law_model_gradient_ps2(const gss_flight_config_t *cfg)
{
    return (is_box(cfg) != 0) ? GSS_PERT_GRADIENT_PS2 : 0.0;
}

/* The box-keeping part of the state under the paper's law: zeros (the law never reads it;
 * defined so that the design blob is). */
static void sk_unused(gss_sk_t *sk)
{
    size_t k;
    for (k = 0U; k < 3U; ++k) {
        sk->r_station_km[k] = 0.0;
    }
    sk->r_s_km = 0.0;
    sk->lambda_rad = 0.0;
    sk->cos_lambda = 0.0;
    sk->sin_lambda = 0.0;
    sk->lon_accel_radps2 = 0.0;
    sk->plan_umax_kmps2 = 0.0;
    sk->incl_dir[0] = 0.0;
    sk->incl_dir[1] = 0.0;
    sk->incl_cross_centre = 0.0;
    gss_sk_reset(sk);
}

gss_status_t gss_law_init(gss_flight_t *f)
{
    gss_status_t st = GSS_OK;
    if (is_box(&f->cfg) != 0) {
        st = gss_sk_init(&f->sk, &f->cfg.sk, &f->cfg.ctrl);
    } else {
        sk_unused(&f->sk);
    }
    return st;
}

void gss_law_reset(gss_flight_t *f) { gss_sk_reset(&f->sk); }

void gss_law_stop(gss_flight_t *f) { f->sk.ready = 0; }

void gss_law_advance(gss_flight_t *f, const gss_flight_input_t *in, long long missed)
{
    if (is_box(&f->cfg) == 0) {
        return;
    }
    if (f->sk.ready == 1) {
        if (missed > (long long)f->cfg.max_propagated_cycles) {
            f->sk.ready = 0;
        } else {
            gss_sk_advance(&f->sk, &f->cfg.sk, in->t_s, (unsigned long)missed + 1UL);
        }
    }
    if ((f->sk.ready != 1) && (in->valid != 0) && (gss_all_finite(in->r_km.v, 3U) != 0) &&
        (gss_all_finite(in->v_kmps.v, 3U) != 0)) {
        gss_sk_start(&f->sk, &f->cfg.sk, in->t_s, &in->r_km, &in->v_kmps); /* a new reference at this fix */
    }
}

gss_status_t gss_law_error(const gss_flight_t *f, gss_vec6_t *z)
{
    /* the box law works on the fix's deviation from the reference (one flies: gss_law_advance);
     * a reference beyond its reach of r_S leaves the linearization term: OUTSIDE (the plan alone
     * is flown until it is back) */
    gss_status_t st = GSS_OK;
    if (is_box(&f->cfg) != 0) {
        gss_vec3_t d;
        size_t k;
        for (k = 0U; k < 3U; ++k) {
            d.v[k] = f->sk.ref.v[k] - f->ctrl.model.r_station_km.v[k];
            z->v[k] -= d.v[k];
            z->v[k + 3U] -= f->sk.ref.v[k + 3U];
        }
        if (!(gss_vec3_norm(&d) <= f->ref_reach_km)) {
            st = GSS_ERANGE;
        }
    }
    return st;
}

int gss_law_plan(gss_flight_t *f, gss_vec3_t *plan)
{
    int command = 1;
    if (is_box(&f->cfg) != 0) {
        if (f->sk.ready == 1) {
            gss_sk_plan(&f->sk, &f->cfg.sk, f->cfg.ctrl.period_s);
            *plan = f->sk.plan_kmps2;
        } else {
            command = 0;
        }
    }
    return command;
}

const gss_vec3_t *gss_law_feedforward(const gss_flight_t *f, const gss_vec3_t *plan)
{
    return (is_box(&f->cfg) != 0) ? plan : NULL;
}

void gss_law_centre(const gss_flight_t *f, gss_vec6_t *c)
{
    *c = f->bound.center;
    if ((is_box(&f->cfg) != 0) && (f->sk.ready == 1)) {
        size_t k;
        for (k = 0U; k < 3U; ++k) {
            c->v[k] += f->sk.ref.v[k] - f->ctrl.model.r_station_km.v[k];
            c->v[k + 3U] += f->sk.ref.v[k + 3U];
        }
    }
}
