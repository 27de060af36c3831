/*
 * gss-design: ground design tool over the fsw/ modules. Takes the flight configuration as
 * flags (the same as gss-node's), designs it with the flight code's own init
 * (gss_flight_init: same functions, same numbers, the same q_eff), and prints the design, the
 * onboard guaranteed box and the other bound methods at the same q_eff, as text or JSON.
 *
 * Exit status: 0 design ok; 1 design rejected (unstable for this period, the bound outside the
 *              validity region, the thrust limit below the command on the bound, the box law's
 *              box outside the allocated one); 2 bad command line (message names the flag).
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gss_cli.h"
#include "gss_flight.h"
#include "gss_matfun.h"
#include "box_design.h"
#include "reference_bounds.h"

static void print_help(FILE *out)
{
    gss_flight_config_t d;
    gss_flight_config_default(&d);
    fprintf(out, "Usage: gss-design [options]\n"
                 "Design the GEO station-keeping law of seed 000 (decomposition, eqs. 17-23),\n"
                 "its sampled-data loop and its guaranteed bounds, with the same code the flight\n"
                 "software runs.\n"
                 "\n"
                 "Options (defaults are the paper's scenario):\n");
    gss_cli_print_common_help(out, &d);
    fprintf(out, "  --predict-days D  box law: days of the plan's prediction in the onboard model [365]\n"
                 "  --choose          box law: choose --ecc-radius and --lon-window-deg (a grid) for the\n"
                 "                    lowest predicted dV whose guaranteed box fits (progress on stderr)\n"
                 "  --export-design FILE  write the design as a blob for the flight software to load\n"
                 "                    (gss_flight_design_load; gss-node --design FILE): only when the\n"
                 "                    design is ok; its CRC-32 is printed (JSON \"design_blob\")\n"
                 "  --json            print the design and its bounds as JSON on stdout\n"
                 "  --names           print the names and defaults of the C side as JSON and exit\n"
                 "  --version         print the flight software version and exit\n"
                 "  --help            print this help and exit\n"
                 "Values may also be given as --flag=value.\n"
                 "\n"
                 "Bounds: steady-state half-widths of x, y, z (km), vx, vy, vz (km/s), longitude and\n"
                 "latitude (deg), radius (km) for each method at the flight's q_eff (q plus the\n"
                 "navigation, linearization and fix-age terms), the exact worst case of the sampled\n"
                 "loop (support function of its limit set, by quadrature), and the onboard box\n"
                 "(gss_flight_box: geographic widths for the true longitude, latitude and radius).\n"
                 "\n"
                 "\n"
                 "With --law box: the plan's dV per year predicted by flying the flight's own plan in\n"
                 "the onboard model for --predict-days from rest at the station, and the guaranteed box\n"
                 "it implies (the reference's excursion + the residual's steady-state bound), with the\n"
                 "margins to the allocated box (--box-lon-deg, --box-lat-deg). The epoch: --epoch-jd-tt,\n"
                 "--theta0-rad (Julian date TT and Greenwich angle at t = 0).\n"
                 "\n"
                 "Checks (JSON \"checks\"): the guaranteed position bound inside the validity region\n"
                 "(--max-dev-pos-km: beyond it the flight software reports no guarantee), and the thrust\n"
                 "limit above the largest command the law flies on its bound (max |K x| over the\n"
                 "ellipsoid, plus the plan's for the box law): a saturated law holds no bound.\n"
                 "\n"
                 "Exit status: 0 ok; 1 design rejected (JSON \"status\": unstable, no_convergence,\n"
                 "outside_validity_region, thrust_below_bound, box_outside_allocated, ...); 2 bad command\n"
                 "line. Under --json every outcome prints a JSON object with its status.\n");
}

static void json_row(const double *row, size_t n)
{
    size_t j;
    putchar('[');
    for (j = 0U; j < n; ++j) {
        printf("%s%.17g", (j == 0U) ? "" : ", ", row[j]);
    }
    putchar(']');
}

static void json_mat6(const char *name, const gss_mat6_t *m)
{
    size_t i;
    printf("\"%s\": [", name);
    for (i = 0U; i < 6U; ++i) {
        if (i > 0U) {
            printf(", ");
        }
        json_row(m->m[i], 6U);
    }
    putchar(']');
}

static void json_mat3(const char *name, const gss_mat3_t *m)
{
    size_t i;
    printf("\"%s\": [", name);
    for (i = 0U; i < 3U; ++i) {
        if (i > 0U) {
            printf(", ");
        }
        json_row(m->m[i], 3U);
    }
    putchar(']');
}

static void json_eig(const char *name, const double *re, const double *im)
{
    size_t i;
    printf("\"%s\": [", name);
    for (i = 0U; i < 6U; ++i) {
        printf("%s[%.17g, %.17g]", (i == 0U) ? "" : ", ", re[i], im[i]);
    }
    putchar(']');
}

static void json_config(const gss_flight_config_t *f)
{
    const gss_ctrl_config_t *c = &f->ctrl;
    printf("\"config\": {\"lambda_deg\": %.17g, \"s_per_s\": ", c->lambda_deg);
    json_row(c->s_per_s, 3U);
    printf(", \"tau_s\": %.17g, \"alpha\": %.17g, \"period_s\": %.17g, \"q_kmps2\": %.17g, "
           "\"umax_kmps2\": %.17g, \"nav_pos_err_km\": %.17g, \"nav_vel_err_kmps\": %.17g, "
           "\"max_dev_pos_km\": %.17g, \"max_dev_vel_kmps\": %.17g, \"max_fix_age_s\": %.17g, "
           "\"max_propagated_cycles\": %u, \"safe_exit_cycles\": %u, \"q_adapt_max\": %.17g, "
           "\"adapt_window_cycles\": %u}",
           c->tau_s, c->alpha, c->period_s, f->q_kmps2, c->umax_kmps2, f->nav_pos_err_km, f->nav_vel_err_kmps,
           f->max_dev_pos_km, f->max_dev_vel_kmps, f->max_fix_age_s, f->max_propagated_cycles, f->safe_exit_good_cycles,
           f->q_adapt_max, f->adapt_window_cycles);
}

static int eigenvalues6(const gss_mat6_t *a, double re[GSS_MATN_MAX], double im[GSS_MATN_MAX], gss_matfun_work_t *work)
{
    gss_matn_t an;
    gss_matn_from_mat6(a, &an);
    return gss_eig(&an, re, im, work) == GSS_OK;
}

/* Steady-state half-widths of every method along every output. */
enum { M_PAPER, M_SCALED, M_NORMALIZED, M_TIGHT, M_EQ28, M_LYAP_PAPER, M_LYAP_IMPROVED, M_COUNT };
static const char *const METHOD_NAMES[M_COUNT] = { "discrete_paper",   "discrete_scaled_trace", "discrete_normalized",
                                                   "discrete_tight",   "continuous_eq28",       "lyapunov_paper",
                                                   "lyapunov_improved" };

typedef struct {
    gss_mat6_t shape[M_COUNT]; /* (unused for M_TIGHT) */
    double half[M_COUNT][GSS_BOUND_OUTPUTS];
    double exact[GSS_BOUND_OUTPUTS];
    double exact_rel_accuracy;
    double lyap_rho;
    double lyap_mu;
    double lyap_rate_weight;
} bound_set_t;

/* Every method at the q the flight's bound design covers (q_eff), for comparison. */
static gss_status_t compute_bounds(const gss_ctrl_t *ctrl, const gss_bound_design_t *d, bound_set_t *b,
                                   gss_matfun_work_t *work)
{
    gss_mat6_t eye;
    gss_status_t st;
    size_t m;
    size_t k;
    b->shape[M_PAPER] = d->limit[GSS_BOUND_PAPER];
    b->shape[M_SCALED] = d->limit[GSS_BOUND_SCALED_TRACE];
    b->shape[M_NORMALIZED] = d->limit[GSS_BOUND_NORMALIZED];
    gss_mat6_zero(&b->shape[M_TIGHT]);
    st = gss_eq28_limit(&ctrl->a_c, d->q_eff_kmps2, &b->shape[M_EQ28], work);
    if (st != GSS_OK) {
        return st;
    }
    gss_mat6_identity(&eye);
    st = gss_lyap_limit(&ctrl->a_c, &eye, d->q_eff_kmps2, GSS_LYAP_INPUT_FULL, &b->shape[M_LYAP_PAPER], &b->lyap_rho,
                        &b->lyap_mu, work);
    if (st != GSS_OK) {
        return st;
    }
    st = gss_lyap_limit_improved(&ctrl->a_c, d->q_eff_kmps2, &b->shape[M_LYAP_IMPROVED], &b->lyap_rate_weight, work);
    if (st != GSS_OK) {
        return st;
    }
    for (m = 0U; m < M_COUNT; ++m) {
        for (k = 0U; k < GSS_BOUND_OUTPUTS; ++k) {
            b->half[m][k] = (m == M_TIGHT) ? d->tight_support[k] : sqrt(gss_sym6_quad(&b->shape[m], &d->out_dir[k]));
        }
    }
    return gss_exact_support(&ctrl->model.a, &ctrl->phi, ctrl->cfg.period_s, d->q_eff_kmps2, d->out_dir,
                             GSS_BOUND_OUTPUTS, b->exact, &b->exact_rel_accuracy, work);
}

static void json_fields(const double *h)
{
    printf("\"position_km\": [%.17g, %.17g, %.17g], \"velocity_kmps\": [%.17g, %.17g, %.17g], "
           "\"longitude_deg\": %.17g, \"latitude_deg\": %.17g, \"radius_km\": %.17g",
           h[GSS_OUT_X], h[GSS_OUT_Y], h[GSS_OUT_Z], h[GSS_OUT_VX], h[GSS_OUT_VY], h[GSS_OUT_VZ], h[GSS_OUT_LON],
           h[GSS_OUT_LAT], h[GSS_OUT_RADIUS]);
}

static void json_bounds(const gss_flight_t *f, const bound_set_t *b, const double box[GSS_BOUND_OUTPUTS],
                        const double box_tight[GSS_BOUND_OUTPUTS])
{
    const gss_bound_design_t *d = &f->design;
    static const char *const out_names[GSS_BOUND_OUTPUTS] = { "x",  "y",         "z",        "vx",    "vy",
                                                              "vz", "longitude", "latitude", "radius" };
    const size_t onboard = (d->cfg.rule == GSS_BOUND_PAPER)          ? M_PAPER
                           : (d->cfg.rule == GSS_BOUND_SCALED_TRACE) ? M_SCALED
                                                                     : M_NORMALIZED;
    size_t m;
    size_t k;
    printf("\"disturbance\": {\"q_kmps2\": %.17g, \"q_eff_kmps2\": %.17g, \"q_nav_kmps2\": %.17g, "
           "\"q_lin_kmps2\": %.17g, \"q_age_kmps2\": %.17g, \"x_reach_km\": %.17g, \"v_reach_kmps\": %.17g}, ",
           f->cfg.q_kmps2, f->q_eff_kmps2, f->q_nav_kmps2, f->q_lin_kmps2, f->q_age_kmps2, f->x_reach_km,
           f->v_reach_kmps);
    printf("\"onboard\": {\"rule\": \"%s\", \"box\": {", gss_cli_rule_name(d->cfg.rule));
    json_fields(box);
    printf("}, \"box_tight\": {");
    json_fields(box_tight);
    printf("}}, ");
    printf("\"bounds\": {\"q_eff_kmps2\": %.17g, \"onboard_method\": \"%s\", \"methods\": {", d->q_eff_kmps2,
           gss_cli_rule_name(d->cfg.rule));
    for (m = 0U; m < M_COUNT; ++m) {
        printf("\"%s\": {", METHOD_NAMES[m]);
        json_fields(b->half[m]);
        if (m == M_TIGHT) {
            printf(", \"shapes\": {");
            for (k = 0U; k < GSS_BOUND_OUTPUTS; ++k) {
                printf("%s", (k == 0U) ? "" : ", ");
                json_mat6(out_names[k], &d->tight_limit[k]);
            }
            printf("}");
        } else {
            printf(", ");
            json_mat6("shape", &b->shape[m]);
        }
        if (m == M_LYAP_PAPER) {
            printf(", \"rho\": %.17g, \"mu\": %.17g", b->lyap_rho, b->lyap_mu);
        }
        if (m == M_LYAP_IMPROVED) {
            printf(", \"rate_weight_radps\": %.17g", b->lyap_rate_weight);
        }
        if (m == M_SCALED) {
            printf(", \"rate_weight_radps\": %.17g", d->cfg.rate_weight_radps);
        }
        if (m == M_NORMALIZED) {
            printf(", \"vel_weight\": %.17g", d->cfg.vel_weight);
        }
        printf("}, ");
    }
    printf("\"discrete_default\": {\"rule\": \"%s\", ", gss_cli_rule_name(d->cfg.rule));
    json_fields(b->half[onboard]);
    printf(", ");
    json_mat6("shape", &b->shape[onboard]);
    printf("}}, \"exact\": {");
    json_fields(b->exact);
    printf("}, \"exact_rel_accuracy\": %.3g, \"limit_steps\": {\"paper\": %lu, \"scaled_trace\": %lu, "
           "\"normalized\": %lu, \"tight\": %lu}, \"tail_eps_max\": %.3g, \"output_directions\": [",
           b->exact_rel_accuracy, d->limit_steps[GSS_BOUND_PAPER], d->limit_steps[GSS_BOUND_SCALED_TRACE],
           d->limit_steps[GSS_BOUND_NORMALIZED], d->tight_steps, d->tail_eps_max);
    for (k = 0U; k < GSS_BOUND_OUTPUTS; ++k) {
        printf("%s", (k == 0U) ? "" : ", ");
        json_row(d->out_dir[k].v, 6U);
    }
    printf("]}");
}

static void text_bounds(const gss_bound_design_t *d, const bound_set_t *b)
{
    static const char *const heads[GSS_BOUND_OUTPUTS] = { "x km",    "y km",    "z km",    "vx km/s", "vy km/s",
                                                          "vz km/s", "lon deg", "lat deg", "r km" };
    size_t m;
    size_t k;
    printf("  steady-state bounds (half-widths; ratio to the exact worst case below each),\n"
           "  onboard rule '%s':\n  %-22s",
           gss_cli_rule_name(d->cfg.rule), "method");
    for (k = 0U; k < GSS_BOUND_OUTPUTS; ++k) {
        printf(" %10s", heads[k]);
    }
    printf("\n  %-22s", "exact");
    for (k = 0U; k < GSS_BOUND_OUTPUTS; ++k) {
        printf(" %10.4g", b->exact[k]);
    }
    for (m = 0U; m < M_COUNT; ++m) {
        printf("\n  %-22s", METHOD_NAMES[m]);
        for (k = 0U; k < GSS_BOUND_OUTPUTS; ++k) {
            printf(" %10.4g", b->half[m][k]);
        }
        printf("\n  %-22s", "   ratio");
        for (k = 0U; k < GSS_BOUND_OUTPUTS; ++k) {
            printf(" %10.4g", b->half[m][k] / b->exact[k]);
        }
    }
    printf("\n  exact: composite Gauss-Legendre (16 nodes per panel of <= %g s), est. rel. accuracy %.1e\n",
           GSS_EXACT_PANEL_S, b->exact_rel_accuracy);
}

static void print_text(const gss_flight_t *f, const bound_set_t *sets, const double box[GSS_BOUND_OUTPUTS],
                       const double box_tight[GSS_BOUND_OUTPUTS], const double *re_c, const double *im_c)
{
    const gss_ctrl_config_t *c = &f->cfg.ctrl;
    size_t k;
    printf("GEO station-keeping design (seed 000, eqs. 17-23), flight software %s\n", gss_version());
    printf("  station: lambda = %g deg, r_S = %.4f km\n", c->lambda_deg, f->ctrl.model.r_s_km);
    printf("  law: S = diag(%g, %g, %g) 1/s, tau = %g s, alpha = %g\n", c->s_per_s[0], c->s_per_s[1], c->s_per_s[2],
           c->tau_s, c->alpha);
    printf("  continuous closed-loop poles (1/s):\n");
    for (k = 0U; k < 6U; ++k) {
        printf("    %+.6e %+.6ei\n", re_c[k], im_c[k]);
    }
    printf("  sampled loop: T = %g s, spectral radius rho(Phi) = %.12f\n", c->period_s, f->ctrl.spectral_radius);
    printf("  thrust limit: %g km/s^2; disturbance bound q = %g km/s^2\n", c->umax_kmps2, f->cfg.q_kmps2);
    printf("  the bound covers q_eff = %.4g km/s^2 = q + navigation %.3g + linearization %.3g + fix age %.3g\n",
           f->q_eff_kmps2, f->q_nav_kmps2, f->q_lin_kmps2, f->q_age_kmps2);
    printf("  onboard guaranteed box (rule '%s'; tight family in brackets):\n"
           "    x %.4g [%.4g] km, y %.4g [%.4g] km, z %.4g [%.4g] km,\n"
           "    longitude %.4g [%.4g] deg, latitude %.4g [%.4g] deg, radius %.4g [%.4g] km\n",
           gss_cli_rule_name(f->design.cfg.rule), box[GSS_OUT_X], box_tight[GSS_OUT_X], box[GSS_OUT_Y],
           box_tight[GSS_OUT_Y], box[GSS_OUT_Z], box_tight[GSS_OUT_Z], box[GSS_OUT_LON], box_tight[GSS_OUT_LON],
           box[GSS_OUT_LAT], box_tight[GSS_OUT_LAT], box[GSS_OUT_RADIUS], box_tight[GSS_OUT_RADIUS]);
    text_bounds(&f->design, sets);
}

/* What makes a design meaningful beyond its stability: its guaranteed bound inside the region
 * where the flight software calls a bound guaranteed (the linear model's validity region,
 * --max-dev-pos-km), and the thrust limit above the largest command the law flies on that bound
 * (the bound assumes the command is not saturated). */
typedef struct {
    double bound_pos_km;   /* the onboard box's largest position half-width */
    double set_pos_km;     /* the steady set's position extent sqrt(tr H_XX): the per-cycle test */
    double ceiling_pos_km; /* the same at the self-check's ceiling (--q-adapt-max) */
    int ceiling_inside;
    double region_pos_km;  /* --max-dev-pos-km */
    double u_needed_kmps2; /* max |u| over the guaranteed ellipsoid: |K x| (+ the plan's, box law) */
    double umax_kmps2;
    int inside_region;
    int thrust_covers;
    const char *status; /* "ok" or the first check that failed */
} design_checks_t;

/* Largest eigenvalue of a symmetric positive semidefinite 3x3 matrix (power iteration; the
 * ground tool's accuracy need is a few digits: a margin test against umax). */
static double sym3_max_eig(const double m[3][3])
{
    double v[3] = { 1.0, 0.7, 0.4 };
    double lam = 0.0;
    int it;
    for (it = 0; it < 500; ++it) {
        double w[3];
        double n;
        size_t i;
        for (i = 0U; i < 3U; ++i) {
            w[i] = m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2];
        }
        n = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
        if (!(n > 0.0)) {
            return 0.0;
        }
        for (i = 0U; i < 3U; ++i) {
            v[i] = w[i] / n;
        }
        lam = n;
    }
    return lam;
}

static void design_check(const gss_flight_t *f, const double box[GSS_BOUND_OUTPUTS], int box_ok, design_checks_t *c)
{
    const gss_mat6_t *p = &f->design.limit[f->design.cfg.rule];
    const gss_mat36_t *k = &f->ctrl.k;
    double kp[3][6];
    double kpk[3][3];
    size_t i;
    size_t j;
    size_t l;
    for (i = 0U; i < 3U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            kp[i][j] = 0.0;
            for (l = 0U; l < 6U; ++l) {
                kp[i][j] += k->m[i][l] * p->m[l][j];
            }
        }
    }
    for (i = 0U; i < 3U; ++i) {
        for (j = 0U; j < 3U; ++j) {
            kpk[i][j] = 0.0;
            for (l = 0U; l < 6U; ++l) {
                kpk[i][j] += kp[i][l] * k->m[j][l];
            }
        }
    }
    c->bound_pos_km = fmax(box[GSS_OUT_X], fmax(box[GSS_OUT_Y], box[GSS_OUT_Z]));
    c->region_pos_km = f->cfg.max_dev_pos_km;
    c->u_needed_kmps2 =
        sqrt(sym3_max_eig((const double(*)[3])kpk)) + ((f->cfg.sk.law == GSS_LAW_BOX) ? f->sk.plan_umax_kmps2 : 0.0);
    c->umax_kmps2 = f->cfg.ctrl.umax_kmps2;
    {
        /* the flight's own judgment (gss_flight_check_fit: what gss-node refuses to fly) */
        const gss_status_t fit = gss_flight_check_fit(f, &c->set_pos_km, &c->ceiling_pos_km);
        c->inside_region = (fit != GSS_ECFG_REGION) ? 1 : 0;
        c->ceiling_inside = (fit == GSS_OK) ? 1 : 0;
    }
    c->thrust_covers = (c->u_needed_kmps2 <= c->umax_kmps2) ? 1 : 0;
    c->status = !c->inside_region    ? "outside_validity_region"
                : !c->ceiling_inside ? "ceiling_outside_validity_region"
                : !c->thrust_covers  ? "thrust_below_bound"
                : !box_ok            ? "box_outside_allocated"
                                     : "ok";
}

static void text_checks(const design_checks_t *c)
{
    if (!c->inside_region) {
        printf("  NOT MEANINGFUL: the guaranteed set (sqrt(tr H_XX) %.4g km, box %.4g km) leaves the validity region\n"
               "    (--max-dev-pos-km %g): the flight software would restart its bound from every fix; lower\n"
               "    --q-kmps2 or the navigation errors, or change the law\n",
               c->set_pos_km, c->bound_pos_km, c->region_pos_km);
    } else if (!c->ceiling_inside) {
        printf("  NOT MEANINGFUL: at the self-check's ceiling (--q-adapt-max) the guaranteed set (%.4g km) leaves the\n"
               "    validity region (--max-dev-pos-km %g); lower --q-adapt-max\n",
               c->ceiling_pos_km, c->region_pos_km);
    }
    if (!c->thrust_covers) {
        printf("  NOT MEANINGFUL: the thrust limit %.3g km/s^2 is below the command the law flies on its bound\n"
               "    (%.3g km/s^2): it saturates, and a saturated law holds no bound; raise --umax-kmps2 or\n"
               "    lower --q-kmps2\n",
               c->umax_kmps2, c->u_needed_kmps2);
    }
}

static void json_checks(const design_checks_t *c)
{
    printf("\"checks\": {\"bound_pos_km\": %.17g, \"set_pos_km\": %.17g, \"ceiling_set_pos_km\": %.17g, "
           "\"region_pos_km\": %.17g, \"bound_inside_region\": %s, \"ceiling_inside_region\": %s, "
           "\"u_needed_kmps2\": %.17g, \"umax_kmps2\": %.17g, \"thrust_covers_bound\": %s}",
           c->bound_pos_km, c->set_pos_km, c->ceiling_pos_km, c->region_pos_km, c->inside_region ? "true" : "false",
           c->ceiling_inside ? "true" : "false", c->u_needed_kmps2, c->umax_kmps2, c->thrust_covers ? "true" : "false");
}

/* A failure under --json: the status and the configuration on stdout too (the message is on stderr). */
static int json_failure(int json, const char *status, const gss_flight_config_t *cfg, int rc)
{
    if (json) {
        printf("{\"status\": \"%s\", \"exit_status\": %d, ", status, rc);
        json_config(cfg);
        printf("}\n");
    }
    return rc;
}

/* JSON string content (quotes and backslashes escaped, control characters dropped). */
static void json_text(const char *text)
{
    const char *p;
    for (p = text; *p != '\0'; ++p) {
        if ((*p == '"') || (*p == '\\')) {
            putchar('\\');
            putchar(*p);
        } else if ((unsigned char)*p >= 0x20U) {
            putchar(*p);
        }
    }
}

typedef struct {
    int written;
    uint32_t crc;
} design_export_t;

/* --export-design: the design (flight, initialized for cfg: the box law's prediction flies a copy
 * of its reference) as the flight software's blob, when it passed its checks. */
static int export_design(const char *path, const gss_flight_t *flight, const design_checks_t *checks,
                         design_export_t *done)
{
    static uint8_t blob[GSS_FLIGHT_DESIGN_BYTES];
    size_t len = 0U;
    FILE *file;
    gss_status_t st;
    if (strcmp(checks->status, "ok") != 0) {
        fprintf(stderr, "gss-design: --export-design: not written: the design is rejected (%s)\n", checks->status);
        return GSS_EXIT_REJECTED;
    }
    st = gss_flight_design_export(flight, blob, sizeof blob, &len);
    if (st != GSS_OK) {
        fprintf(stderr, "gss-design: --export-design: the export failed (status %s)\n", gss_status_name(st));
        return GSS_EXIT_REJECTED;
    }
    file = fopen(path, "wb");
    if (file == NULL) {
        fprintf(stderr, "gss-design: --export-design: cannot write '%s': %s\n", path, strerror(errno));
        return GSS_EXIT_USAGE;
    }
    if ((fwrite(blob, 1U, len, file) != len) || (fclose(file) != 0)) {
        fprintf(stderr, "gss-design: --export-design: writing '%s' failed: %s\n", path, strerror(errno));
        return GSS_EXIT_USAGE;
    }
    done->written = 1;
    done->crc = gss_crc32(blob, len - 4U); /* the CRC the blob carries */
    return 0;
}

/* The command line's own options (the flight configuration's are gss_cli_parse's). */
typedef struct {
    int json;
    int names;
    int choose;
    int version;
    int help;
    double predict_days;
    const char *export_path;
} design_opts_t;

/* Everything the tool computes for one configuration. */
typedef struct {
    gss_matfun_work_t work;
    gss_flight_t flight;
    bound_set_t sets;
    double re_c[GSS_MATN_MAX];
    double im_c[GSS_MATN_MAX];
    double re_d[GSS_MATN_MAX];
    double im_d[GSS_MATN_MAX];
    double box[GSS_BOUND_OUTPUTS];
    double box_tight[GSS_BOUND_OUTPUTS];
    box_prediction_t pred;
    design_checks_t checks;
    design_export_t exported;
} design_run_t;

/* The command line into cfg and o. @return -1 to go on, else the exit status. */
static int parse_options(int argc, char **argv, gss_flight_config_t *cfg, design_opts_t *o)
{
    const char *predict_text = NULL;
    const gss_cli_option_t extra[] = {
        { "--json", 1, NULL, &o->json },       { "--names", 1, NULL, &o->names },
        { "--version", 1, NULL, &o->version }, { "--predict-days", 0, &predict_text, NULL },
        { "--choose", 1, NULL, &o->choose },   { "--export-design", 0, &o->export_path, NULL }
    };
    const int rc = gss_cli_parse("gss-design", argc, argv, cfg, extra, 6U, &o->help);
    if (rc != 0) {
        int k;
        for (k = 1; k < argc; ++k) { /* --json may not have been reached: look for it */
            o->json = (strcmp(argv[k], "--json") == 0) ? 1 : o->json;
        }
        return json_failure(o->json, "bad_command_line", cfg, rc);
    }
    if (predict_text != NULL) {
        if (!gss_cli_number("gss-design", "--predict-days", predict_text, &o->predict_days)) {
            return GSS_EXIT_USAGE;
        }
        if (!(o->predict_days >= 1.0) || !(o->predict_days <= 3660.0)) {
            fprintf(stderr, "gss-design: --predict-days: in [1, 3660] days, got %s\n", predict_text);
            return GSS_EXIT_USAGE;
        }
    }
    return -1;
}

/* Design with the flight's own init, the eigenvalues, the comparison bounds, the box law's
 * prediction (or choice) and the checks. @return -1 on success, else the exit status (printed). */
static int design(gss_flight_config_t *cfg, const design_opts_t *o, design_run_t *d)
{
    gss_status_t st = gss_flight_init(&d->flight, cfg, &d->work);
    if (st == GSS_OK) {
        st = gss_flight_box(&d->flight, d->box, d->box_tight);
    }
    if (st != GSS_OK) {
        return json_failure(o->json, gss_status_name(st), cfg, gss_cli_report_init("gss-design", st, cfg, &d->flight));
    }
    if (!eigenvalues6(&d->flight.ctrl.a_c, d->re_c, d->im_c, &d->work) ||
        !eigenvalues6(&d->flight.ctrl.phi, d->re_d, d->im_d, &d->work)) {
        fprintf(stderr, "gss-design: eigenvalue computation failed\n");
        return json_failure(o->json, "eigenvalues_failed", cfg, GSS_EXIT_REJECTED);
    }
    st = compute_bounds(&d->flight.ctrl, &d->flight.design, &d->sets, &d->work);
    if (st != GSS_OK) {
        design_check(&d->flight, d->box, 1, &d->checks);
        fprintf(stderr, "gss-design: the comparison bounds failed (status %s)%s\n", gss_status_name(st),
                d->checks.inside_region ? ""
                                        : ": the design's bound is far outside the validity region "
                                          "(--max-dev-pos-km); lower --q-kmps2");
        return json_failure(o->json, d->checks.inside_region ? gss_status_name(st) : "outside_validity_region", cfg,
                            GSS_EXIT_REJECTED);
    }
    if ((cfg->sk.law == GSS_LAW_BOX) && (o->choose != 0)) {
        if (box_choose(cfg, o->predict_days, &d->flight, &d->work, &d->pred, d->box) == 0) {
            fprintf(stderr, "gss-design: --choose: no eccentricity circle and window of the grid fits the box\n");
            return json_failure(o->json, "no_box_design", cfg, GSS_EXIT_REJECTED);
        }
        *cfg = d->flight.cfg;
    } else if (cfg->sk.law == GSS_LAW_BOX) {
        box_predict(&d->flight, o->predict_days, &d->pred);
    }
    design_check(&d->flight, d->box, box_inside(&d->flight, &d->pred, d->box), &d->checks);
    return -1;
}

/* The design as one JSON object on stdout. */
static void print_json(const gss_flight_config_t *cfg, const design_opts_t *o, const design_run_t *d)
{
    const gss_ctrl_t *ctrl = &d->flight.ctrl;
    size_t r;
    printf("{\"status\": \"%s\", \"version\": \"%s\", ", d->checks.status, gss_version());
    json_config(cfg);
    printf(", ");
    json_checks(&d->checks);
    printf(", \"model\": {\"mu_km3ps2\": %.17g, \"rate_radps\": %.17g, \"r_s_km\": %.17g, "
           "\"r_station_km\": ",
           ctrl->model.mu_km3ps2, ctrl->model.rate_radps, ctrl->model.r_s_km);
    json_row(ctrl->model.r_station_km.v, 3U);
    printf(", ");
    json_mat3("A_tilde", &ctrl->model.a_tilde);
    printf(", ");
    json_mat3("A_under", &ctrl->model.a_under);
    printf(", ");
    json_mat6("A", &ctrl->model.a);
    printf("}, \"gains\": {\"K\": [");
    for (r = 0U; r < 3U; ++r) {
        if (r > 0U) {
            printf(", ");
        }
        json_row(ctrl->k.m[r], 6U);
    }
    printf("]}, \"closed_loop\": {");
    json_mat6("A_C", &ctrl->a_c);
    printf(", ");
    json_eig("eigenvalues", d->re_c, d->im_c);
    /* P of eq. (29) with C = I: the flight's Lyapunov value uses it (units: km, km/s). */
    printf(", ");
    json_mat6("P_lyapunov_C_identity", &d->flight.lyap_p);
    printf("}, \"discrete\": {\"period_s\": %.17g, ", cfg->ctrl.period_s);
    json_mat6("Phi", &ctrl->phi);
    printf(", ");
    json_eig("eigenvalues", d->re_d, d->im_d);
    printf(", \"spectral_radius\": %.17g}, ", ctrl->spectral_radius);
    json_bounds(&d->flight, &d->sets, d->box, d->box_tight);
    if (cfg->sk.law == GSS_LAW_BOX) {
        printf(", ");
        box_print_json(&d->flight, &d->pred, d->box);
    }
    if (d->exported.written) {
        printf(", \"design_blob\": {\"path\": \"");
        json_text(o->export_path);
        printf("\", \"bytes\": %u, \"format\": %u, \"crc32\": \"0x%08lx\"}", GSS_FLIGHT_DESIGN_BYTES,
               GSS_FLIGHT_DESIGN_FORMAT, (unsigned long)d->exported.crc);
    }
    printf("}\n");
}

/* The design as text on stdout. */
static void print_design_text(const gss_flight_config_t *cfg, const design_opts_t *o, const design_run_t *d)
{
    print_text(&d->flight, &d->sets, d->box, d->box_tight, d->re_c, d->im_c);
    if (cfg->sk.law == GSS_LAW_BOX) {
        box_print_text(&d->flight, &d->pred, d->box);
    }
    text_checks(&d->checks);
    if (d->exported.written) {
        printf("Design blob: %s, %u bytes, CRC-32 0x%08lx (load: gss-node --design %s)\n", o->export_path,
               GSS_FLIGHT_DESIGN_BYTES, (unsigned long)d->exported.crc, o->export_path);
    }
}

int main(int argc, char **argv)
{
    static design_run_t d;
    design_opts_t o = { 0, 0, 0, 0, 0, 365.0, NULL };
    gss_flight_config_t cfg;
    int rc;
    gss_flight_config_default(&cfg);
    rc = parse_options(argc, argv, &cfg, &o);
    if (rc >= 0) {
        return rc;
    }
    if (o.help) {
        print_help(stdout);
        return 0;
    }
    if (o.version) {
        printf("gss-design %s\n", gss_version());
        return 0;
    }
    if (o.names) {
        gss_cli_print_names_json(stdout);
        return 0;
    }
    rc = design(&cfg, &o, &d);
    if (rc >= 0) {
        return rc;
    }
    if (o.export_path != NULL) {
        rc = export_design(o.export_path, &d.flight, &d.checks, &d.exported);
        if (rc != 0) {
            return json_failure(o.json, (rc == GSS_EXIT_USAGE) ? "export_failed" : d.checks.status, &cfg, rc);
        }
    }
    if (o.json) {
        print_json(&cfg, &o, &d);
    } else {
        print_design_text(&cfg, &o, &d);
    }
    return (strcmp(d.checks.status, "ok") == 0) ? 0 : GSS_EXIT_REJECTED;
}
