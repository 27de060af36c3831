/*
 * gss-design: ground design tool over the fsw/ modules. Takes the station-keeping
 * configuration as flags, designs the controller exactly as the flight code does at init
 * (same functions, same numbers), and prints it as text or JSON.
 *
 * Exit status: 0 design ok; 1 design rejected (e.g. unstable for this period);
 *              2 bad command line (message on stderr names the flag).
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gss_bounds.h"
#include "reference_bounds.h"

#define EXIT_REJECTED 1
#define EXIT_USAGE 2

static void print_help(FILE *out)
{
    gss_ctrl_config_t d;
    gss_ctrl_config_default(&d);
    fprintf(out,
            "Usage: gss-design [options]\n"
            "Design the GEO station-keeping law of seed 000 (decomposition, eqs. 17-23)\n"
            "and its sampled-data loop, with the same code the flight software runs.\n"
            "\n"
            "Options (defaults are the paper's scenario):\n"
            "  --lambda-deg X    station longitude, deg east, |X| <= 180      [%g]\n"
            "  --s A,B,C         kinematic gains s_11,s_22,s_33, 1/s, > 0     [%g,%g,%g]\n"
            "  --tau-s X         dynamic-loop time constant tau, s, > 0      [%g]\n"
            "  --alpha X         model-knowledge factor, %.1f..%.1f             [%g]\n"
            "  --period-s X      control period T (zero-order hold), s, > 0  [%g]\n"
            "  --q-kmps2 X       disturbance acceleration bound, km/s^2, >= 0 [%g]\n"
            "  --umax-kmps2 X    thrust acceleration limit, km/s^2, > 0     [%g]\n"
            "  --method NAME     onboard bound rule: normalized, scaled_trace, paper [normalized]\n"
            "  --json            print the design and its bounds as JSON on stdout\n"
            "  --help            print this help and exit\n"
            "Values may also be given as --flag=value.\n"
            "\n"
            "Bounds: steady-state half-widths of x, y, z (km), vx, vy, vz (km/s), longitude and\n"
            "latitude (deg), radius (km) for each method, and the exact worst case of the\n"
            "sampled loop (support function of its limit set, by quadrature).\n"
            "\n"
            "Exit status: 0 ok, 1 design rejected (not stable), 2 bad command line.\n",
            d.lambda_deg, d.s_per_s[0], d.s_per_s[1], d.s_per_s[2], d.tau_s, GSS_ALPHA_MIN,
            GSS_ALPHA_MAX, d.alpha, d.period_s, d.q_kmps2, d.umax_kmps2);
}

static int parse_number(const char *flag, const char *text, double *out)
{
    char *end = NULL;
    double value;
    errno = 0;
    value = strtod(text, &end);
    if (end == text || *end != '\0' || errno == ERANGE) {
        fprintf(stderr, "gss-design: %s: '%s' is not a number\n", flag, text);
        return 0;
    }
    if (value != value || value > 1.7976931348623157e308 || value < -1.7976931348623157e308) {
        fprintf(stderr, "gss-design: %s: '%s' is not finite\n", flag, text);
        return 0;
    }
    *out = value;
    return 1;
}

static int parse_triple(const char *flag, const char *text, double out[3])
{
    char buf[256];
    char *parts[3];
    size_t count = 0U;
    char *p;
    size_t i;
    if (strlen(text) >= sizeof buf) {
        fprintf(stderr, "gss-design: %s: value too long\n", flag);
        return 0;
    }
    strcpy(buf, text);
    p = buf;
    parts[count++] = p;
    for (; *p != '\0'; ++p) {
        if (*p == ',') {
            *p = '\0';
            if (count == 3U) {
                count = 4U;
                break;
            }
            parts[count++] = p + 1;
        }
    }
    if (count != 3U) {
        fprintf(stderr, "gss-design: %s: expected three comma-separated values, got '%s'\n",
                flag, text);
        return 0;
    }
    for (i = 0U; i < 3U; ++i) {
        if (!parse_number(flag, parts[i], &out[i])) {
            return 0;
        }
    }
    return 1;
}

static const char *flag_of_status(gss_status_t st)
{
    switch (st) {
    case GSS_ECFG_LAMBDA: return "--lambda-deg";
    case GSS_ECFG_S: return "--s";
    case GSS_ECFG_TAU: return "--tau-s";
    case GSS_ECFG_ALPHA: return "--alpha";
    case GSS_ECFG_PERIOD: return "--period-s";
    case GSS_ECFG_Q: return "--q-kmps2";
    case GSS_ECFG_UMAX: return "--umax-kmps2";
    default: return NULL;
    }
}

static const char *rule_of_status(gss_status_t st)
{
    switch (st) {
    case GSS_ECFG_LAMBDA: return "must be within [-180, 180] deg";
    case GSS_ECFG_S: return "each s_ii must be > 0";
    case GSS_ECFG_TAU: return "must be > 0";
    case GSS_ECFG_ALPHA: return "must be within [0.8, 1.2]";
    case GSS_ECFG_PERIOD: return "must be > 0";
    case GSS_ECFG_Q: return "must be >= 0";
    case GSS_ECFG_UMAX: return "must be > 0";
    default: return "invalid";
    }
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

static void json_config(const gss_ctrl_config_t *c)
{
    printf("\"config\": {\"lambda_deg\": %.17g, \"s_per_s\": ", c->lambda_deg);
    json_row(c->s_per_s, 3U);
    printf(", \"tau_s\": %.17g, \"alpha\": %.17g, \"period_s\": %.17g, \"q_kmps2\": %.17g, "
           "\"umax_kmps2\": %.17g}",
           c->tau_s, c->alpha, c->period_s, c->q_kmps2, c->umax_kmps2);
}

static int eigenvalues6(const gss_mat6_t *a, double re[GSS_MATN_MAX], double im[GSS_MATN_MAX],
                        gss_matfun_work_t *work)
{
    gss_matn_t an;
    gss_matn_from_mat6(a, &an);
    return gss_eig(&an, re, im, work) == GSS_OK;
}

static const char *const RULE_NAMES[GSS_BOUND_RULES] = {"paper", "scaled_trace", "normalized"};

static int parse_rule(const char *text, gss_bound_rule_t *rule)
{
    int r;
    for (r = 0; r < (int)GSS_BOUND_RULES; ++r) {
        if (strcmp(text, RULE_NAMES[r]) == 0) {
            *rule = (gss_bound_rule_t)r;
            return 1;
        }
    }
    return 0;
}

/* Steady-state half-widths of every method along every output. */
enum { M_PAPER, M_SCALED, M_NORMALIZED, M_TIGHT, M_EQ28, M_LYAP_PAPER, M_LYAP_IMPROVED, M_COUNT };
static const char *const METHOD_NAMES[M_COUNT] = {
    "discrete_paper", "discrete_scaled_trace", "discrete_normalized", "discrete_tight",
    "continuous_eq28", "lyapunov_paper", "lyapunov_improved"};

typedef struct {
    gss_mat6_t shape[M_COUNT];                       /* (unused for M_TIGHT) */
    double half[M_COUNT][GSS_BOUND_OUTPUTS];
    double exact[GSS_BOUND_OUTPUTS];
    double exact_rel_accuracy;
    double lyap_rho;
    double lyap_mu;
    double lyap_rate_weight;
} bound_set_t;

static gss_status_t compute_bounds(const gss_ctrl_t *ctrl, const gss_bound_config_t *bcfg,
                                   gss_bound_design_t *d, bound_set_t *b, gss_matfun_work_t *work)
{
    gss_mat6_t eye;
    gss_status_t st = gss_bound_design(d, ctrl, bcfg, work);
    size_t m;
    size_t k;
    if (st != GSS_OK) {
        return st;
    }
    b->shape[M_PAPER] = d->limit[GSS_BOUND_PAPER];
    b->shape[M_SCALED] = d->limit[GSS_BOUND_SCALED_TRACE];
    b->shape[M_NORMALIZED] = d->limit[GSS_BOUND_NORMALIZED];
    gss_mat6_zero(&b->shape[M_TIGHT]);
    st = gss_eq28_limit(&ctrl->a_c, ctrl->cfg.q_kmps2, &b->shape[M_EQ28], work);
    if (st != GSS_OK) {
        return st;
    }
    gss_mat6_identity(&eye);
    st = gss_lyap_limit(&ctrl->a_c, &eye, ctrl->cfg.q_kmps2, 0, &b->shape[M_LYAP_PAPER],
                        &b->lyap_rho, &b->lyap_mu, work);
    if (st != GSS_OK) {
        return st;
    }
    st = gss_lyap_limit_improved(&ctrl->a_c, ctrl->cfg.q_kmps2, &b->shape[M_LYAP_IMPROVED],
                                 &b->lyap_rate_weight, work);
    if (st != GSS_OK) {
        return st;
    }
    for (m = 0U; m < M_COUNT; ++m) {
        for (k = 0U; k < GSS_BOUND_OUTPUTS; ++k) {
            b->half[m][k] = (m == M_TIGHT) ? d->tight_support[k]
                                           : sqrt(gss_sym6_quad(&b->shape[m], &d->out_dir[k]));
        }
    }
    return gss_exact_support(&ctrl->model.a, &ctrl->phi, ctrl->cfg.period_s, ctrl->cfg.q_kmps2,
                             d->out_dir, GSS_BOUND_OUTPUTS, b->exact, &b->exact_rel_accuracy, work);
}

static void json_fields(const double *h)
{
    printf("\"position_km\": [%.17g, %.17g, %.17g], \"velocity_kmps\": [%.17g, %.17g, %.17g], "
           "\"longitude_deg\": %.17g, \"latitude_deg\": %.17g, \"radius_km\": %.17g",
           h[GSS_OUT_X], h[GSS_OUT_Y], h[GSS_OUT_Z], h[GSS_OUT_VX], h[GSS_OUT_VY], h[GSS_OUT_VZ],
           h[GSS_OUT_LON], h[GSS_OUT_LAT], h[GSS_OUT_RADIUS]);
}

static void json_bounds(const gss_bound_design_t *d, const bound_set_t *b)
{
    static const char *const out_names[GSS_BOUND_OUTPUTS] = {"x", "y", "z", "vx", "vy", "vz",
                                                             "longitude", "latitude", "radius"};
    const size_t onboard = (d->cfg.rule == GSS_BOUND_PAPER) ? M_PAPER
                           : (d->cfg.rule == GSS_BOUND_SCALED_TRACE) ? M_SCALED
                                                                     : M_NORMALIZED;
    size_t m;
    size_t k;
    printf("\"bounds\": {\"q_kmps2\": %.17g, \"onboard_method\": \"%s\", \"methods\": {",
           d->q_kmps2, RULE_NAMES[d->cfg.rule]);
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
    printf("\"discrete_default\": {\"rule\": \"%s\", ", RULE_NAMES[d->cfg.rule]);
    json_fields(b->half[onboard]);
    printf(", ");
    json_mat6("shape", &b->shape[onboard]);
    printf("}}, \"exact\": {");
    json_fields(b->exact);
    printf("}, \"exact_rel_accuracy\": %.3g, \"limit_steps\": {\"paper\": %lu, \"scaled_trace\": %lu, "
           "\"normalized\": %lu, \"tight\": %lu}, \"tail_eps_max\": %.3g, \"output_directions\": [",
           b->exact_rel_accuracy, d->limit_steps[GSS_BOUND_PAPER],
           d->limit_steps[GSS_BOUND_SCALED_TRACE], d->limit_steps[GSS_BOUND_NORMALIZED],
           d->tight_steps, d->tail_eps_max);
    for (k = 0U; k < GSS_BOUND_OUTPUTS; ++k) {
        printf("%s", (k == 0U) ? "" : ", ");
        json_row(d->out_dir[k].v, 6U);
    }
    printf("]}");
}

static void text_bounds(const gss_bound_design_t *d, const bound_set_t *b)
{
    static const char *const heads[GSS_BOUND_OUTPUTS] = {"x km", "y km", "z km", "vx km/s",
                                                         "vy km/s", "vz km/s", "lon deg",
                                                         "lat deg", "r km"};
    size_t m;
    size_t k;
    printf("  steady-state bounds (half-widths; ratio to the exact worst case below each),\n"
           "  onboard rule '%s':\n  %-22s", RULE_NAMES[d->cfg.rule], "method");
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

int main(int argc, char **argv)
{
    static gss_matfun_work_t work;
    static gss_ctrl_t ctrl;
    static gss_bound_design_t bounds;
    static bound_set_t sets;
    gss_ctrl_config_t cfg;
    gss_bound_config_t bcfg;
    double re_c[GSS_MATN_MAX];
    double im_c[GSS_MATN_MAX];
    double re_d[GSS_MATN_MAX];
    double im_d[GSS_MATN_MAX];
    int json = 0;
    int i;
    gss_status_t st;

    gss_ctrl_config_default(&cfg);
    gss_bound_config_default(&bcfg);
    for (i = 1; i < argc; ++i) {
        const char *arg = argv[i];
        const char *value = NULL;
        char name[64];
        const char *eq = strchr(arg, '=');
        size_t name_len = (eq != NULL) ? (size_t)(eq - arg) : strlen(arg);
        if (name_len >= sizeof name) {
            fprintf(stderr, "gss-design: unknown option '%s' (see --help)\n", arg);
            return EXIT_USAGE;
        }
        memcpy(name, arg, name_len);
        name[name_len] = '\0';
        if (strcmp(name, "--help") == 0 || strcmp(name, "-h") == 0) {
            print_help(stdout);
            return 0;
        }
        if (strcmp(name, "--json") == 0) {
            if (eq != NULL) {
                fprintf(stderr, "gss-design: --json takes no value\n");
                return EXIT_USAGE;
            }
            json = 1;
            continue;
        }
        if (strcmp(name, "--method") == 0) {
            const char *m = (eq != NULL) ? eq + 1 : ((i + 1 < argc) ? argv[++i] : NULL);
            if (m == NULL || !parse_rule(m, &bcfg.rule)) {
                fprintf(stderr, "gss-design: --method: expected normalized, scaled_trace or paper, got '%s'\n",
                        (m != NULL) ? m : "");
                return EXIT_USAGE;
            }
            continue;
        }
        if (strcmp(name, "--lambda-deg") != 0 && strcmp(name, "--s") != 0 &&
            strcmp(name, "--tau-s") != 0 && strcmp(name, "--alpha") != 0 &&
            strcmp(name, "--period-s") != 0 && strcmp(name, "--q-kmps2") != 0 &&
            strcmp(name, "--umax-kmps2") != 0) {
            fprintf(stderr, "gss-design: unknown option '%s' (see --help)\n", arg);
            return EXIT_USAGE;
        }
        if (eq != NULL) {
            value = eq + 1;
        } else if (i + 1 < argc) {
            value = argv[++i];
        } else {
            fprintf(stderr, "gss-design: %s needs a value (see --help)\n", name);
            return EXIT_USAGE;
        }
        if (strcmp(name, "--s") == 0) {
            if (!parse_triple(name, value, cfg.s_per_s)) {
                return EXIT_USAGE;
            }
        } else {
            double *target = (strcmp(name, "--lambda-deg") == 0) ? &cfg.lambda_deg
                             : (strcmp(name, "--tau-s") == 0)    ? &cfg.tau_s
                             : (strcmp(name, "--alpha") == 0)    ? &cfg.alpha
                             : (strcmp(name, "--period-s") == 0) ? &cfg.period_s
                             : (strcmp(name, "--q-kmps2") == 0)  ? &cfg.q_kmps2
                                                                 : &cfg.umax_kmps2;
            if (!parse_number(name, value, target)) {
                return EXIT_USAGE;
            }
        }
    }

    st = gss_ctrl_config_validate(&cfg);
    if (st != GSS_OK) {
        fprintf(stderr, "gss-design: %s: %s (status %s)\n", flag_of_status(st), rule_of_status(st),
                gss_status_name(st));
        return EXIT_USAGE;
    }
    st = gss_ctrl_init(&ctrl, &cfg, &work);
    if (st != GSS_OK) {
        if (st == GSS_EUNSTABLE) {
            fprintf(stderr,
                    "gss-design: design rejected: closed loop not stable (status %s); "
                    "for a sampled loop shorten --period-s (rho(Phi) = %.6g)\n",
                    gss_status_name(st), ctrl.spectral_radius);
        } else {
            fprintf(stderr, "gss-design: design failed (status %s)\n", gss_status_name(st));
        }
        if (json) {
            printf("{\"status\": \"%s\", ", gss_status_name(st));
            json_config(&cfg);
            printf("}\n");
        }
        return EXIT_REJECTED;
    }
    if (!eigenvalues6(&ctrl.a_c, re_c, im_c, &work) || !eigenvalues6(&ctrl.phi, re_d, im_d, &work)) {
        fprintf(stderr, "gss-design: eigenvalue computation failed\n");
        return EXIT_REJECTED;
    }
    st = compute_bounds(&ctrl, &bcfg, &bounds, &sets, &work);
    if (st != GSS_OK) {
        fprintf(stderr, "gss-design: bound design failed (status %s)%s\n", gss_status_name(st),
                (st == GSS_ECFG_Q) ? ": --q-kmps2 must be > 0 for bounds" : "");
        return (st == GSS_ECFG_Q) ? EXIT_USAGE : EXIT_REJECTED;
    }

    if (json) {
        size_t r;
        printf("{\"status\": \"ok\", ");
        json_config(&cfg);
        printf(", \"model\": {\"mu_km3ps2\": %.17g, \"rate_radps\": %.17g, \"r_s_km\": %.17g, "
               "\"r_station_km\": ",
               ctrl.model.mu_km3ps2, ctrl.model.rate_radps, ctrl.model.r_s_km);
        json_row(ctrl.model.r_station_km.v, 3U);
        printf(", ");
        json_mat3("A_tilde", &ctrl.model.a_tilde);
        printf(", ");
        json_mat3("A_under", &ctrl.model.a_under);
        printf(", ");
        json_mat6("A", &ctrl.model.a);
        printf("}, \"gains\": {\"K\": [");
        for (r = 0U; r < 3U; ++r) {
            if (r > 0U) {
                printf(", ");
            }
            json_row(ctrl.k.m[r], 6U);
        }
        printf("]}, \"closed_loop\": {");
        json_mat6("A_C", &ctrl.a_c);
        printf(", ");
        json_eig("eigenvalues", re_c, im_c);
        printf("}, \"discrete\": {\"period_s\": %.17g, ", cfg.period_s);
        json_mat6("Phi", &ctrl.phi);
        printf(", ");
        json_eig("eigenvalues", re_d, im_d);
        printf(", \"spectral_radius\": %.17g}, ", ctrl.spectral_radius);
        json_bounds(&bounds, &sets);
        printf("}\n");
    } else {
        size_t k;
        printf("GEO station-keeping design (seed 000, eqs. 17-23)\n");
        printf("  station: lambda = %g deg, r_S = %.4f km\n", cfg.lambda_deg, ctrl.model.r_s_km);
        printf("  law: S = diag(%g, %g, %g) 1/s, tau = %g s, alpha = %g\n", cfg.s_per_s[0],
               cfg.s_per_s[1], cfg.s_per_s[2], cfg.tau_s, cfg.alpha);
        printf("  continuous closed-loop poles (1/s):\n");
        for (k = 0U; k < 6U; ++k) {
            printf("    %+.6e %+.6ei\n", re_c[k], im_c[k]);
        }
        printf("  sampled loop: T = %g s, spectral radius rho(Phi) = %.12f\n", cfg.period_s,
               ctrl.spectral_radius);
        printf("  thrust limit: %g km/s^2; disturbance bound q = %g km/s^2\n", cfg.umax_kmps2,
               cfg.q_kmps2);
        text_bounds(&bounds, &sets);
    }
    return 0;
}
