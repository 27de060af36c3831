/* Box keeping: the reference and its plan; see gss_sk.h. */
#include "gss_sk.h"

#include "gss_control.h"
#include "gss_geo.h"
#include "gss_param_check.h"

#define GSS_SK_PI 3.14159265358979323846
#define GSS_SK_TWO_PI (2.0 * GSS_SK_PI)
#define GSS_SK_DEG2RAD (GSS_SK_PI / 180.0)
/* Slots of gss_sk_t.arc */
#define GSS_SK_ARC_NS 0U
#define GSS_SK_ARC_EW1 1U
#define GSS_SK_ARC_EW2 2U
/* Longest arc, as a half-angle of the orbit (sin(th)/th = 0.989 at 15 deg); more waits for the
 * next node. */
#define GSS_SK_MAX_HALF_ARC_RAD (15.0 * GSS_SK_DEG2RAD)
/* The east-west decision looks this far ahead: the longest wait for the arc's centre (one
 * sidereal day) plus the longest arc. */
#define GSS_SK_LEAD_S (86164.1 + 14400.0)
/* Longitude kept free of the plan's footprint for the short-period lunisolar terms (~0.002 deg)
 * and the residual's bound, deg. */
#define GSS_SK_LON_GUARD_DEG 0.006
/* Step of the inclination drift prediction (the Moon moves ~6.6 deg in it). */
#define GSS_SK_INCL_STEP_S 43200.0
/* A correction ends when less than this is left, rad (0.001 deg). */
#define GSS_SK_INCL_DONE_RAD 1.75e-5
/* Span of the year's prediction at the start (the mean direction and the cross swing). */
#define GSS_SK_INCL_YEAR_S (365.25 * 86400.0)
/* A pure eccentricity pair is not started while a drift arc is due within this long. */
#define GSS_SK_PAIR_QUIET_S (3.0 * 86400.0)

static void incl_year(gss_sk_t *sk, const gss_sk_config_t *cfg);

void gss_sk_config_default(gss_sk_config_t *cfg, double jd0_tt, double theta0_rad)
{
    if (cfg == NULL) {
        return;
    }
    cfg->law = GSS_LAW_PAPER;
    gss_orbit_model_default(&cfg->model, jd0_tt, theta0_rad);
    cfg->box_lon_deg = 0.05;
    cfg->box_lat_deg = 0.05;
    cfg->plan_fraction = 0.9;
    cfg->ecc_radius = 2.6e-4;
    cfg->ecc_tolerance = 3e-5;
    cfg->lon_window_deg = 0.006;
    cfg->incl_cycle_days = 13.66;
    cfg->incl_max_deg = 0.045;
    cfg->lon_accel_radps2 = 0.0;
}

gss_status_t gss_sk_config_validate(const gss_sk_config_t *cfg)
{
    gss_status_t st;
    if (cfg == NULL) {
        return GSS_EBADARG;
    }
    if ((unsigned int)cfg->law >= (unsigned int)GSS_LAW_COUNT) {
        return GSS_ECFG_BOX;
    }
    if (cfg->law == GSS_LAW_PAPER) {
        return GSS_OK; /* nothing else is used */
    }
    st = gss_orbit_model_validate(&cfg->model);
    GSS_PARAMS_BOX(GSS_PARAM_CHECK, cfg) /* every field against its declaration (gss_params.h) */
    /* The plan's footprint must fit the box it is given: in longitude the eccentricity's daily
     * libration 2 e, the mean-longitude window and a guard for the short-period terms and the
     * residual; in latitude the inclination that starts an early correction. */
    if (st == GSS_OK) {
        const double footprint_lon_deg =
            (((2.0 * cfg->ecc_radius) / GSS_SK_DEG2RAD) + cfg->lon_window_deg) + GSS_SK_LON_GUARD_DEG;
        if ((footprint_lon_deg > cfg->box_lon_deg) || (cfg->incl_max_deg > cfg->box_lat_deg)) {
            st = GSS_ECFG_BOX;
        }
    }
    return st;
}

/* x wrapped into [-pi, pi) */
static double wrap_pi(double x)
{
    const double turns = (x + GSS_SK_PI) / GSS_SK_TWO_PI;
    long whole = (long)turns;
    double r;
    if (turns < (double)whole) {
        --whole;
    }
    r = x - (GSS_SK_TWO_PI * (double)whole);
    if (r >= GSS_SK_PI) {
        r -= GSS_SK_TWO_PI;
    }
    return r;
}

/* x wrapped into [0, 2 pi) */
static double wrap_2pi(double x)
{
    double r = wrap_pi(x);
    if (r < 0.0) {
        r += GSS_SK_TWO_PI;
    }
    return r;
}

static void sincos_rad(double x, double *s, double *c) { (void)gss_sincos_deg(wrap_pi(x) * (180.0 / GSS_SK_PI), s, c); }

gss_status_t gss_sk_init(gss_sk_t *sk, const gss_sk_config_t *cfg, const gss_ctrl_config_t *ctrl)
{
    double s;
    double c;
    gss_status_t st;
    if ((sk == NULL) || (cfg == NULL) || (ctrl == NULL)) {
        return GSS_EBADARG;
    }
    sk->ready = 0;
    st = gss_sk_config_validate(cfg);
    if (st == GSS_OK) {
        st = gss_ctrl_config_validate(ctrl); /* the station and the thrust limit: their declarations */
    }
    if (st != GSS_OK) {
        return st;
    }
    st = gss_orbit_station_radius(&cfg->model, ctrl->lambda_deg, &sk->r_s_km);
    if (st != GSS_OK) {
        return st;
    }
    st = gss_sincos_deg(ctrl->lambda_deg, &s, &c);
    if (st != GSS_OK) {
        return st;
    }
    sk->r_station_km[0] = sk->r_s_km * c;
    sk->r_station_km[1] = sk->r_s_km * s;
    sk->r_station_km[2] = 0.0;
    sk->lambda_rad = ctrl->lambda_deg * GSS_SK_DEG2RAD;
    sk->cos_lambda = c;
    sk->sin_lambda = s;
    if (cfg->lon_accel_radps2 != 0.0) {
        sk->lon_accel_radps2 = cfg->lon_accel_radps2;
    } else {
        /* the field's east acceleration at the station, at rest (the lunisolar terms average
         * out over a year, their long-period part is left to the feedback on L and D) */
        gss_orbit_model_t field = cfg->model;
        gss_vec6_t y = { { 0.0, 0.0, 0.0, 0.0, 0.0, 0.0 } };
        gss_vec3_t a;
        gss_vec3_t p;
        size_t k;
        field.sun = 0;
        field.moon = 0;
        field.srp_k_km3ps2 = 0.0;
        for (k = 0U; k < 3U; ++k) {
            y.v[k] = sk->r_station_km[k];
        }
        gss_orbit_accel(&field, 0.0, &y, NULL, &a, &p);
        sk->lon_accel_radps2 = (-3.0 * ((-s * a.v[0]) + (c * a.v[1]))) / sk->r_s_km;
    }
    sk->plan_umax_kmps2 = cfg->plan_fraction * ctrl->umax_kmps2;
    gss_sk_reset(sk);
    incl_year(sk, cfg); /* at init, not in a flight cycle: the year from the epoch */
    return GSS_OK;
}

void gss_sk_reset(gss_sk_t *sk)
{
    size_t k;
    sk->ready = 0;
    sk->ref_t_s = 0.0;
    for (k = 0U; k < 6U; ++k) {
        sk->ref.v[k] = 0.0;
    }
    for (k = 0U; k < 3U; ++k) {
        sk->plan_kmps2.v[k] = 0.0;
        sk->plan_local_kmps2[k] = 0.0;
    }
    for (k = 0U; k < GSS_SK_ARCS; ++k) {
        sk->arc[k].active = 0;
        sk->arc[k].t_start_s = 0.0; /* read (not used) by the plan before the first arc */
        sk->arc[k].t_end_s = 0.0;
        sk->arc[k].accel_kmps2 = 0.0;
        sk->arc[k].axis = 0U;
    }
}

void gss_sk_start(gss_sk_t *sk, const gss_sk_config_t *cfg, double t_s, const gss_vec3_t *r_km,
                  const gss_vec3_t *v_kmps)
{
    size_t k;
    for (k = 0U; k < 3U; ++k) {
        sk->ref.v[k] = r_km->v[k];
        sk->ref.v[k + 3U] = v_kmps->v[k];
        sk->plan_kmps2.v[k] = 0.0;
        sk->plan_local_kmps2[k] = 0.0;
    }
    for (k = 0U; k < GSS_SK_ARCS; ++k) {
        sk->arc[k].active = 0;
    }
    for (k = 0U; k < GSS_SK_ELEMENTS; ++k) {
        sk->thrust_effect[k] = 0.0;
        sk->sum[k] = 0.0;
        sk->mean[k] = 0.0;
        sk->rate[k] = 0.0;
    }
    sk->sum_t_s = 0.0;
    sk->samples = 0UL;
    sk->block_start_s = t_s;
    sk->mean_t_s = t_s;
    sk->days = 0U;
    sk->mean_dt_s = 0.0;
    sk->incl_active = 0;
    sk->incl_started = 0;
    sk->incl_cross_fixed = 0;
    sk->incl_last_t_s = t_s;
    sk->incl_goal[0] = 0.0;
    sk->incl_goal[1] = 0.0;
    sk->ref_t_s = t_s;
    {
        gss_sk_elements_t el;
        gss_sk_elements(sk, cfg, t_s, &sk->ref, &el);
        sk->u_rad = el.u_rad;
    }
    sk->ready = 1;
}

void gss_sk_elements(const gss_sk_t *sk, const gss_sk_config_t *cfg, double t_s, const gss_vec6_t *y,
                     gss_sk_elements_t *el)
{
    const gss_orbit_model_t *m = &cfg->model;
    const double eps = m->rate_radps;
    const double r_s = sk->r_s_km;
    const double x = y->v[0];
    const double yy = y->v[1];
    const double z = y->v[2];
    const double rho2 = (x * x) + (yy * yy);
    const double rho = gss_sqrt(rho2);
    const double r = gss_sqrt(rho2 + (z * z));
    const double lam = gss_atan2(yy, x);
    const double lam_s = sk->lambda_rad;
    const double lam_dot = ((x * y->v[4]) - (yy * y->v[3])) / rho2;
    const double rho_dot = ((x * y->v[3]) + (yy * y->v[4])) / rho;
    const double dr = rho - r_s;
    const double c1 = (r_s * lam_dot) + (2.0 * eps * dr);
    const double x_osc = dr - ((2.0 * c1) / eps);
    const double e1 = -x_osc / r_s;
    const double e2 = -rho_dot / (eps * r_s);
    double su;
    double cu;
    el->u_rad = wrap_pi(m->theta0_rad + (eps * t_s) + lam);
    sincos_rad(el->u_rad, &su, &cu);
    el->lon_rad = wrap_pi(lam - lam_s);
    el->drift_radps = -3.0 * (lam_dot + ((2.0 * eps * dr) / r_s));
    el->mean_lon_rad = el->lon_rad - ((2.0 * rho_dot) / (eps * r_s));
    el->ecc[0] = (cu * e1) - (su * e2);
    el->ecc[1] = (su * e1) + (cu * e2);
    el->inc[0] = ((su * y->v[5]) / (eps * r)) - ((cu * z) / r);
    el->inc[1] = -(((cu * y->v[5]) / (eps * r)) + ((su * z) / r));
}

/* Seconds until the right ascension u reaches u_target (the station turns at eps). */
static double time_to(double u_now, double u_target, double eps) { return wrap_2pi(u_target - u_now) / eps; }

static void latch(gss_sk_arc_t *arc, double t_c, double duration, double accel, unsigned int axis)
{
    arc->t_start_s = t_c - (0.5 * duration);
    arc->t_end_s = t_c + (0.5 * duration);
    arc->accel_kmps2 = accel;
    arc->axis = axis;
    arc->active = 1;
}

/* The orbit-averaged natural drift of the inclination vector of a circular equatorial orbit of
 * radius r under the Sun and the Moon at t (rad/s): the tidal normal acceleration
 * 3 mu_b r (b.r^) b_z / d^3 averaged against (sin u, -cos u) / V over u gives
 * 3 mu_b r b_z / (2 d^3 V) (b_y, -b_x), b the body's unit vector (series frame). */
static void incl_rate_model(const gss_sk_t *sk, const gss_sk_config_t *cfg, double t_s, double w[2])
{
    const gss_orbit_model_t *m = &cfg->model;
    const double r = sk->r_s_km;
    const double v = m->rate_radps * r;
    double sun[3];
    double moon[3];
    const double *body[2] = { sun, moon };
    const double gm[2] = { GSS_GM_SUN_KM3PS2, GSS_GM_MOON_KM3PS2 };
    const int on[2] = { m->sun, m->moon };
    size_t b;
    gss_orbit_bodies_inertial(m, t_s, sun, moon);
    w[0] = 0.0;
    w[1] = 0.0;
    for (b = 0U; b < 2U; ++b) {
        if (on[b] != 0) {
            const double *p = body[b];
            const double d = gss_sqrt((p[0] * p[0]) + (p[1] * p[1]) + (p[2] * p[2]));
            const double k = (3.0 * gm[b] * r * (p[2] / d)) / (2.0 * d * d * d * v);
            w[0] += (k * p[1]) / d;
            w[1] -= (k * p[0]) / d;
        }
    }
}

/* The natural inclination drift over [t0, t0 + span] by the rate model (trapezoids every
 * GSS_SK_INCL_STEP_S or less). */
static void incl_drift(const gss_sk_t *sk, const gss_sk_config_t *cfg, double t0, double span, double drift[2])
{
    const double steps = span / GSS_SK_INCL_STEP_S;
    const unsigned long n = (unsigned long)steps + 1UL;
    const double h = span / (double)n;
    double w0[2];
    double w1[2];
    unsigned long j;
    drift[0] = 0.0;
    drift[1] = 0.0;
    incl_rate_model(sk, cfg, t0, w0);
    for (j = 1UL; j <= n; ++j) {
        incl_rate_model(sk, cfg, t0 + ((double)j * h), w1);
        drift[0] += 0.5 * h * (w0[0] + w1[0]);
        drift[1] += 0.5 * h * (w0[1] + w1[1]);
        w0[0] = w1[0];
        w0[1] = w1[1];
    }
}

/* The year's predicted drift from the epoch (at init): its direction g and the centre of its
 * swing across g, from the path in steps of GSS_SK_INCL_STEP_S. */
static void incl_year(gss_sk_t *sk, const gss_sk_config_t *cfg)
{
    const double steps = GSS_SK_INCL_YEAR_S / GSS_SK_INCL_STEP_S;
    const unsigned long n = (unsigned long)steps;
    double drift[2];
    double path[2] = { 0.0, 0.0 };
    double c_min = 0.0;
    double c_max = 0.0;
    double norm;
    unsigned long j;
    incl_drift(sk, cfg, 0.0, GSS_SK_INCL_YEAR_S, drift);
    norm = gss_sqrt((drift[0] * drift[0]) + (drift[1] * drift[1]));
    sk->incl_dir[0] = (norm > 0.0) ? (drift[0] / norm) : 1.0;
    sk->incl_dir[1] = (norm > 0.0) ? (drift[1] / norm) : 0.0;
    for (j = 0UL; j < n; ++j) {
        double c;
        incl_drift(sk, cfg, (double)j * GSS_SK_INCL_STEP_S, GSS_SK_INCL_STEP_S, drift);
        path[0] += drift[0];
        path[1] += drift[1];
        c = (-path[0] * sk->incl_dir[1]) + (path[1] * sk->incl_dir[0]);
        c_min = (c < c_min) ? c : c_min;
        c_max = (c > c_max) ? c : c_max;
    }
    sk->incl_cross_centre = 0.5 * (c_min + c_max);
}

/* North-south (see the header). The drift of i sweeps about its mean direction g over half a
 * month (the Moon's declination) and over half a year (the Sun's, +-25 deg): following it
 * costs the path's length, not its chord (~5 % for the Sun, ~1.27x nulling it daily). So i is
 * corrected along g only, once per incl_cycle_days (13.66: the lunar sweep averages out), to
 * -p / 2, p the parallel drift the rate model predicts over the coming cycle; across g it rides
 * the Sun's half-year swing, centred once at the first correction by the year's prediction.
 * Outside incl_max_deg a correction also nulls the cross component. A correction flies as arcs
 * at successive nodes until what is left is below one period of thrust. */
/* A new correction's goal (once per cycle, or at once outside incl_max_deg): along g, -p / 2 of
 * the coming cycle's parallel drift p; across g, the year's swing centred at the first correction,
 * nulled outside incl_max_deg, untouched otherwise. */
static void incl_set_goal(gss_sk_t *sk, const gss_sk_config_t *cfg, const gss_sk_elements_t *el, double cycle_s,
                          double inc, double i_max)
{
    const double t = sk->ref_t_s;
    const double *g = sk->incl_dir;
    const double i_cross = (-el->inc[0] * g[1]) + (el->inc[1] * g[0]);
    double drift[2];
    double goal_par;
    double goal_cross = i_cross;
    incl_drift(sk, cfg, t, cycle_s, drift);
    goal_par = -0.5 * ((drift[0] * g[0]) + (drift[1] * g[1]));
    if (sk->incl_started == 0) {
        goal_cross = -sk->incl_cross_centre; /* centre the year's swing across g */
    } else if (inc > i_max) {
        goal_cross = 0.0;
    } else {
        /* across g: untouched */
    }
    sk->incl_goal[0] = (goal_par * g[0]) - (goal_cross * g[1]);
    sk->incl_goal[1] = (goal_par * g[1]) + (goal_cross * g[0]);
    if (goal_cross != i_cross) {
        sk->incl_cross_fixed = 1;
    } else {
        sk->incl_cross_fixed = 0;
    }
    sk->incl_last_t_s = t;
    sk->incl_started = 1;
    sk->incl_active = 1;
}

/* The correction's arc of dur s at the node where a_N moves i along di, committed when it starts
 * within this period (the state then is the one the arc corrects); an arc whose start has passed
 * waits for the other node. */
static void incl_arc(gss_sk_t *sk, const gss_sk_elements_t *el, const double di[2], double dur, double period_s,
                     double eps)
{
    const double a = sk->plan_umax_kmps2;
    const double t = sk->ref_t_s;
    /* a_N > 0 moves i along (sin u, -cos u): along di at u+ = atan2(di_x, -di_y) */
    const double u_plus = gss_atan2(di[0], -di[1]);
    const double dt_plus = time_to(el->u_rad, u_plus, eps);
    const double dt_minus = time_to(el->u_rad, u_plus + GSS_SK_PI, eps);
    double t_c;
    double accel;
    if (dt_plus <= dt_minus) {
        t_c = t + dt_plus;
        accel = a;
    } else {
        t_c = t + dt_minus;
        accel = -a;
    }
    if (((t_c - (0.5 * dur)) >= t) && ((t_c - (0.5 * dur)) < (t + period_s))) {
        latch(&sk->arc[GSS_SK_ARC_NS], t_c, dur, accel, 2U);
    }
}

static void plan_north_south(gss_sk_t *sk, const gss_sk_config_t *cfg, const gss_sk_elements_t *el, double period_s)
{
    const double eps = cfg->model.rate_radps;
    const double v = eps * sk->r_s_km;
    const double a = sk->plan_umax_kmps2;
    const double t = sk->ref_t_s;
    const double cycle_s = cfg->incl_cycle_days * 86400.0;
    const double max_dur = (2.0 * GSS_SK_MAX_HALF_ARC_RAD) / eps;
    const double inc = gss_sqrt((el->inc[0] * el->inc[0]) + (el->inc[1] * el->inc[1]));
    const double i_max = cfg->incl_max_deg * GSS_SK_DEG2RAD;
    double di[2];
    double di_norm;
    double dur;
    if ((sk->incl_active == 0) && ((sk->incl_started == 0) || ((t - sk->incl_last_t_s) >= cycle_s) || (inc > i_max))) {
        incl_set_goal(sk, cfg, el, cycle_s, inc, i_max);
    }
    if (sk->incl_active == 0) {
        return;
    }
    di[0] = sk->incl_goal[0] - el->inc[0];
    di[1] = sk->incl_goal[1] - el->inc[1];
    if (sk->incl_cross_fixed == 0) {
        /* across g the correction rides too: only the parallel part (the cross drift during
         * the correction's days, at the same lunar phase every cycle, would add up) */
        const double p = (di[0] * sk->incl_dir[0]) + (di[1] * sk->incl_dir[1]);
        di[0] = p * sk->incl_dir[0];
        di[1] = p * sk->incl_dir[1];
    }
    di_norm = gss_sqrt((di[0] * di[0]) + (di[1] * di[1]));
    dur = (v * di_norm) / a; /* dv = V |di| */
    if ((dur < period_s) || (di_norm < GSS_SK_INCL_DONE_RAD)) {
        /* done: what is left waits for the next cycle (chasing it would follow the sweep) */
        sk->incl_active = 0;
        return;
    }
    dur = (dur < max_dur) ? dur : max_dur;
    incl_arc(sk, el, di, dur, period_s, eps);
}

/* The drift change dD' an arc centred tc from now must make so that the parabola of L' under
 * the acceleration turns at -w (0 when L' is already below -w there). */
static double drift_change(double lp, double dp, double acc, double w, double tc)
{
    const double l_c = lp + (dp * tc) + (0.5 * acc * tc * tc);
    const double d_c = dp + (acc * tc);
    const double target = ((l_c + w) > 0.0) ? -gss_sqrt(2.0 * acc * (l_c + w)) : 0.0;
    return target - d_c;
}

/* The eccentricity's error from its sun-pointing target circle at t. */
static void ecc_error(const gss_sk_config_t *cfg, double t, const gss_sk_elements_t *el, double e_err[2])
{
    double sun[3];
    double moon[3];
    double s_a;
    double c_a;
    gss_orbit_bodies_inertial(&cfg->model, t, sun, moon); /* the Sun's right ascension: no rotation needed */
    sincos_rad(gss_atan2(sun[1], sun[0]), &s_a, &c_a);
    e_err[0] = el->ecc[0] - (cfg->ecc_radius * c_a);
    e_err[1] = el->ecc[1] - (cfg->ecc_radius * s_a);
}

/* The east-west problem in L', D' of the header (A' = |A| > 0): L' and D', A', the window w, the
 * sign of A, the plan's thrust limit and the speed. */
typedef struct {
    double lp;
    double dp;
    double acc;
    double w;
    double sgn;
    double a;
    double v;
    double eps;
} ew_t;

/* A drift arc is due: L' ahead by the lead leaves the window at +w, or its parabola turns below
 * -w, or L' is outside; soon: it leaves within the lead and the pair's quiet time. */
static int drift_due(const ew_t *p, int *soon)
{
    const double ahead = p->lp + (p->dp * GSS_SK_LEAD_S) + (0.5 * p->acc * GSS_SK_LEAD_S * GSS_SK_LEAD_S);
    const double turn = p->lp - ((p->dp * p->dp) / (2.0 * p->acc));
    const double later = GSS_SK_LEAD_S + GSS_SK_PAIR_QUIET_S;
    const double ahead_soon = p->lp + (p->dp * later) + (0.5 * p->acc * later * later);
    int due = 0;
    if (((p->dp > -1e-30) && (ahead >= p->w)) || ((p->dp < 0.0) && (turn < -p->w)) || (p->lp > p->w)) {
        due = 1;
    }
    *soon = 0;
    if (ahead_soon >= p->w) {
        *soon = 1;
    }
    return due;
}

/* The drift arc: the tangential sign that lowers D' (the usual case) or raises it (an
 * overshoot); a_T > 0 moves e along (cos u, sin u): the arc is centred where that is along
 * -e_err, unless waiting for that point would leave the window. */
static void drift_arc(gss_sk_t *sk, const gss_sk_elements_t *el, const ew_t *p, const double e_err[2], double period_s)
{
    const double u_e = gss_atan2(-e_err[1], -e_err[0]);
    double dd = drift_change(p->lp, p->dp, p->acc, p->w, time_to(el->u_rad, u_e, p->eps));
    const double sign_at = ((dd * p->sgn) < 0.0) ? 1.0 : -1.0; /* dD = sgn dD' = -3 a_T dt / r_S */
    double dt_c = time_to(el->u_rad, (sign_at > 0.0) ? u_e : (u_e + GSS_SK_PI), p->eps);
    const double l_c = p->lp + (p->dp * dt_c) + (0.5 * p->acc * dt_c * dt_c);
    const double max_dur = (2.0 * GSS_SK_MAX_HALF_ARC_RAD) / p->eps;
    double dur = 0.0;
    size_t pass;
    if ((l_c > (2.0 * p->w)) || (l_c < (-2.0 * p->w))) {
        dt_c = 0.0; /* waiting for the eccentricity's point would leave the window: now */
    }
    for (pass = 0U; pass < 2U; ++pass) { /* the centre moves by half the arc */
        dt_c = (dt_c > (0.5 * dur)) ? dt_c : (0.5 * dur);
        dd = drift_change(p->lp, p->dp, p->acc, p->w, dt_c);
        dur = (gss_fabs(dd) * sk->r_s_km) / (3.0 * p->a);
        dur = (dur < max_dur) ? dur : max_dur;
    }
    dt_c = (dt_c > (0.5 * dur)) ? dt_c : (0.5 * dur); /* starts now at the earliest */
    if ((dur >= (0.05 * period_s)) && ((dt_c - (0.5 * dur)) < period_s)) {
        latch(&sk->arc[GSS_SK_ARC_EW1], sk->ref_t_s + dt_c, dur, (((dd * p->sgn) < 0.0) ? 1.0 : -1.0) * p->a, 1U);
    }
}

/* Two arcs half a day apart, +a then -a (or -a then +a): each moves e by 2 a dur / V along
 * -e_err; the drift changes cancel. Between the arcs the drift is off by 3 a dur / r_S for half
 * a day: L moves by (3 pi / 4) de. A pair moves e by at most GSS_SK_PAIR_MAX_ECC (L by <= a
 * quarter of the window), and its first arc is the one that moves L towards the centre. */
static void ecc_pair(gss_sk_t *sk, const gss_sk_elements_t *el, const ew_t *p, const double e_err[2], double e_norm,
                     double period_s)
{
    const double t = sk->ref_t_s;
    const double u1 = gss_atan2(-e_err[1], -e_err[0]);
    const double half_day = GSS_SK_PI / p->eps;
    const double de_max = (0.25 * p->w) / (0.75 * GSS_SK_PI);
    const double de = (e_norm < de_max) ? e_norm : de_max;
    const double dur = (p->v * de) / (4.0 * p->a);
    /* a first arc of +a lowers D (dD = -3 a dur / r_S): L' moves by -sgn */
    const double first = ((p->sgn * p->lp) > 0.0) ? p->a : -p->a;
    const double t_c = t + time_to(el->u_rad, (first > 0.0) ? u1 : (u1 + GSS_SK_PI), p->eps);
    if ((dur >= period_s) && ((t_c - (0.5 * dur)) >= t) && ((t_c - (0.5 * dur)) < (t + period_s))) {
        latch(&sk->arc[GSS_SK_ARC_EW1], t_c, dur, first, 1U);
        latch(&sk->arc[GSS_SK_ARC_EW2], t_c + half_day, dur, -first, 1U);
    }
}

/* East-west: the drift cycle and the eccentricity (see the header). */
static void plan_east_west(gss_sk_t *sk, const gss_sk_config_t *cfg, const gss_sk_elements_t *el, double period_s)
{
    ew_t p;
    double e_err[2];
    double e_norm;
    int soon = 0;
    p.eps = cfg->model.rate_radps;
    p.v = p.eps * sk->r_s_km;
    p.a = sk->plan_umax_kmps2;
    p.sgn = (sk->lon_accel_radps2 < 0.0) ? -1.0 : 1.0;
    p.acc = (gss_fabs(sk->lon_accel_radps2) > 1e-18) ? gss_fabs(sk->lon_accel_radps2) : 1e-18;
    p.w = cfg->lon_window_deg * GSS_SK_DEG2RAD;
    p.lp = p.sgn * el->mean_lon_rad;
    p.dp = p.sgn * el->drift_radps;
    ecc_error(cfg, sk->ref_t_s, el, e_err);
    if (drift_due(&p, &soon) != 0) {
        drift_arc(sk, el, &p, e_err, period_s);
        return;
    }
    if (soon != 0) {
        return; /* the coming drift arc will move e for free */
    }
    e_norm = gss_sqrt((e_err[0] * e_err[0]) + (e_err[1] * e_err[1]));
    if (e_norm > cfg->ecc_tolerance) {
        ecc_pair(sk, el, &p, e_err, e_norm, period_s);
    }
}

/* The daily means brought to t: the thrust-free mean and its natural rate from the last day's
 * centre, the drift under the longitude acceleration, plus what the thrust did since (the
 * osculating elements carry daily and twice-daily lunisolar terms of ~1e-5 in e and i and
 * ~1e-8 rad/s in D, which the means remove). Only the L, D, e, i fields of el change. */
static void predict_means(const gss_sk_t *sk, double t_s, gss_sk_elements_t *el)
{
    const double tau = t_s - sk->mean_t_s;
    const double acc = sk->lon_accel_radps2;
    /* the drift from the daily means of L (at the midpoint of their centres), brought to the
     * last centre: the osculating D of the header is biased by the mean lunisolar and SRP
     * radial acceleration (~3e-9 km/s^2: ~5e-3 deg/day) */
    const double drift = (sk->days > 1U) ? (sk->rate[0] + (0.5 * acc * sk->mean_dt_s)) : sk->mean[1];
    el->mean_lon_rad = sk->mean[0] + (drift * tau) + (0.5 * acc * tau * tau) + sk->thrust_effect[0];
    el->drift_radps = drift + (acc * tau) + sk->thrust_effect[1];
    el->ecc[0] = sk->mean[2] + (sk->rate[2] * tau) + sk->thrust_effect[2];
    el->ecc[1] = sk->mean[3] + (sk->rate[3] * tau) + sk->thrust_effect[3];
    el->inc[0] = sk->mean[4] + (sk->rate[4] * tau) + sk->thrust_effect[4];
    el->inc[1] = sk->mean[5] + (sk->rate[5] * tau) + sk->thrust_effect[5];
}

/* The committed arcs' thrust over [t0, t1] as the overlap fraction of each (the period's ZOH
 * command), added into local (radial, east, north). */
static void arcs_over(const gss_sk_t *sk, double t0, double t1, double period_s, double local[3])
{
    size_t k;
    for (k = 0U; k < GSS_SK_ARCS; ++k) {
        const gss_sk_arc_t *arc = &sk->arc[k];
        if (arc->active != 0) {
            const double lo = (arc->t_start_s > t0) ? arc->t_start_s : t0;
            const double hi = (arc->t_end_s < t1) ? arc->t_end_s : t1;
            if (hi > lo) {
                local[arc->axis] += arc->accel_kmps2 * ((hi - lo) / period_s);
            }
        }
    }
}

void gss_sk_plan(gss_sk_t *sk, const gss_sk_config_t *cfg, double period_s)
{
    gss_sk_elements_t el;
    double local[3] = { 0.0, 0.0, 0.0 };
    const double t0 = sk->ref_t_s;
    const double t1 = t0 + period_s;
    const double s = sk->sin_lambda;
    const double c = sk->cos_lambda;
    double norm;
    size_t k;
    for (k = 0U; k < GSS_SK_ARCS; ++k) {
        if (!(sk->arc[k].t_end_s > t0)) {
            sk->arc[k].active = 0;
        }
    }
    gss_sk_elements(sk, cfg, t0, &sk->ref, &el);
    if (sk->days > 0U) { /* the plan works on daily means: none during the first day */
        predict_means(sk, t0, &el);
        if ((sk->days > 1U) && (sk->arc[GSS_SK_ARC_NS].active == 0)) { /* needs the rates */
            plan_north_south(sk, cfg, &el, period_s);
        }
        if ((sk->arc[GSS_SK_ARC_EW1].active == 0) && (sk->arc[GSS_SK_ARC_EW2].active == 0)) {
            plan_east_west(sk, cfg, &el, period_s);
        }
    }
    arcs_over(sk, t0, t1, period_s, local);
    norm = gss_sqrt((local[0] * local[0]) + (local[1] * local[1]) + (local[2] * local[2]));
    if (norm > sk->plan_umax_kmps2) {
        for (k = 0U; k < 3U; ++k) {
            local[k] *= sk->plan_umax_kmps2 / norm;
        }
    }
    for (k = 0U; k < 3U; ++k) {
        sk->plan_local_kmps2[k] = local[k];
    }
    sk->plan_kmps2.v[0] = (c * local[0]) - (s * local[1]);
    sk->plan_kmps2.v[1] = (s * local[0]) + (c * local[1]);
    sk->plan_kmps2.v[2] = local[2];
}

/* What the plan's command held over dt did to the elements (Gauss, near-circular: the header),
 * with u at the middle of the step; L integrates the drift change. */
static void add_thrust_effect(gss_sk_t *sk, const gss_sk_config_t *cfg, double u_mid, double dt)
{
    const double eps = cfg->model.rate_radps;
    const double v = eps * sk->r_s_km;
    double su;
    double cu;
    double a_r;
    double a_t;
    double a_n;
    double d_drift;
    sincos_rad(u_mid, &su, &cu);
    a_r = sk->plan_local_kmps2[0];
    a_t = sk->plan_local_kmps2[1];
    a_n = sk->plan_local_kmps2[2];
    d_drift = (-3.0 * a_t * dt) / sk->r_s_km;
    sk->thrust_effect[0] += (sk->thrust_effect[1] * dt) + (0.5 * d_drift * dt) - ((2.0 * a_r * dt) / v);
    sk->thrust_effect[1] += d_drift;
    sk->thrust_effect[2] += (((2.0 * a_t * cu) + (a_r * su)) * dt) / v;
    sk->thrust_effect[3] += (((2.0 * a_t * su) - (a_r * cu)) * dt) / v;
    sk->thrust_effect[4] += (a_n * su * dt) / v;
    sk->thrust_effect[5] += (-a_n * cu * dt) / v;
}

/* One sample of the thrust-free elements into the day's sums; a complete sidereal day becomes
 * the means (and, with the day before, their rates). */
static void sample(gss_sk_t *sk, const gss_sk_elements_t *el)
{
    static const double sidereal_day_s = 86164.0905;
    const double x[GSS_SK_ELEMENTS] = { el->mean_lon_rad, el->drift_radps, el->ecc[0],
                                        el->ecc[1],       el->inc[0],      el->inc[1] };
    size_t k;
    for (k = 0U; k < GSS_SK_ELEMENTS; ++k) {
        sk->sum[k] += x[k] - sk->thrust_effect[k];
    }
    sk->sum_t_s += sk->ref_t_s - sk->block_start_s;
    ++sk->samples;
    if ((sk->ref_t_s - sk->block_start_s) >= sidereal_day_s) {
        const double n = (double)sk->samples;
        const double t_mean = sk->block_start_s + (sk->sum_t_s / n);
        for (k = 0U; k < GSS_SK_ELEMENTS; ++k) {
            const double m = sk->sum[k] / n;
            sk->rate[k] = (sk->days > 0U) ? ((m - sk->mean[k]) / (t_mean - sk->mean_t_s)) : 0.0;
            sk->mean_dt_s = t_mean - sk->mean_t_s;
            sk->mean[k] = m;
            sk->sum[k] = 0.0;
        }
        sk->mean_t_s = t_mean;
        sk->sum_t_s = 0.0;
        sk->samples = 0UL;
        sk->block_start_s = sk->ref_t_s;
        sk->days = (sk->days < 2U) ? (sk->days + 1U) : 2U;
    }
}

void gss_sk_advance(gss_sk_t *sk, const gss_sk_config_t *cfg, double t_s, unsigned long n)
{
    const unsigned long steps = (n < 1UL) ? 1UL : n;
    const double dt = (t_s - sk->ref_t_s) / (double)steps;
    gss_sk_elements_t el;
    unsigned long i;
    for (i = 0UL; i < steps; ++i) {
        /* u moves at eps with the station: its middle over the step */
        add_thrust_effect(sk, cfg, sk->u_rad + (0.5 * cfg->model.rate_radps * dt), dt);
        gss_orbit_rk4(&cfg->model, sk->ref_t_s, dt, &sk->ref, &sk->plan_kmps2);
        sk->ref_t_s += dt;
        gss_sk_elements(sk, cfg, sk->ref_t_s, &sk->ref, &el);
        sk->u_rad = el.u_rad;
        sample(sk, &el);
    }
    sk->ref_t_s = t_s;
}
