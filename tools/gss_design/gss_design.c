/*
 * gss-design: ground design tool over the fsw/ modules. Takes the station-keeping
 * configuration as flags, designs the controller exactly as the flight code does at init
 * (same functions, same numbers), and prints it as text or JSON.
 *
 * Exit status: 0 design ok; 1 design rejected (e.g. unstable for this period);
 *              2 bad command line (message on stderr names the flag).
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gss_control.h"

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
            "  --json            print the design as JSON on stdout\n"
            "  --help            print this help and exit\n"
            "Values may also be given as --flag=value.\n"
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

int main(int argc, char **argv)
{
    static gss_matfun_work_t work;
    static gss_ctrl_t ctrl;
    gss_ctrl_config_t cfg;
    double re_c[GSS_MATN_MAX];
    double im_c[GSS_MATN_MAX];
    double re_d[GSS_MATN_MAX];
    double im_d[GSS_MATN_MAX];
    int json = 0;
    int i;
    gss_status_t st;

    gss_ctrl_config_default(&cfg);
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
        printf(", \"spectral_radius\": %.17g}, \"bounds\": {}}\n", ctrl.spectral_radius);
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
    }
    return 0;
}
