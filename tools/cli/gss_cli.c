/* Shared command-line configuration; see gss_cli.h. */
#include "gss_cli.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *const RULE_NAMES[GSS_BOUND_RULES] = {"paper", "scaled_trace", "normalized"};

const char *gss_cli_rule_name(gss_bound_rule_t rule)
{
    return ((int)rule >= 0 && rule < GSS_BOUND_RULES) ? RULE_NAMES[rule] : "unknown";
}

void gss_cli_print_common_help(FILE *out, const gss_ctrl_config_t *cfg, const gss_bound_config_t *bcfg)
{
    fprintf(out,
            "  --lambda-deg X    station longitude, deg east, |X| <= 180      [%g]\n"
            "  --s A,B,C         kinematic gains s_11,s_22,s_33, 1/s, > 0     [%g,%g,%g]\n"
            "  --tau-s X         dynamic-loop time constant tau, s, > 0      [%g]\n"
            "  --alpha X         model-knowledge factor, %.1f..%.1f             [%g]\n"
            "  --period-s X      control period T (zero-order hold), s, > 0  [%g]\n"
            "  --q-kmps2 X       disturbance acceleration bound, km/s^2, > 0 [%g]\n"
            "  --umax-kmps2 X    thrust acceleration limit, km/s^2, > 0     [%g]\n"
            "  --method NAME     onboard bound rule: normalized, scaled_trace, paper [%s]\n",
            cfg->lambda_deg, cfg->s_per_s[0], cfg->s_per_s[1], cfg->s_per_s[2], cfg->tau_s,
            GSS_ALPHA_MIN, GSS_ALPHA_MAX, cfg->alpha, cfg->period_s, cfg->q_kmps2, cfg->umax_kmps2,
            gss_cli_rule_name(bcfg->rule));
}

int gss_cli_number(const char *prog, const char *flag, const char *text, double *out)
{
    char *end = NULL;
    double value;
    errno = 0;
    value = strtod(text, &end);
    if (end == text || *end != '\0' || errno == ERANGE) {
        fprintf(stderr, "%s: %s: '%s' is not a number\n", prog, flag, text);
        return 0;
    }
    if (!isfinite(value)) {
        fprintf(stderr, "%s: %s: '%s' is not finite\n", prog, flag, text);
        return 0;
    }
    *out = value;
    return 1;
}

static int parse_triple(const char *prog, const char *flag, const char *text, double out[3])
{
    char buf[256];
    char *parts[3];
    size_t count = 0U;
    char *p;
    size_t i;
    if (strlen(text) >= sizeof buf) {
        fprintf(stderr, "%s: %s: value too long\n", prog, flag);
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
        fprintf(stderr, "%s: %s: expected three comma-separated values, got '%s'\n", prog, flag, text);
        return 0;
    }
    for (i = 0U; i < 3U; ++i) {
        if (!gss_cli_number(prog, flag, parts[i], &out[i])) {
            return 0;
        }
    }
    return 1;
}

static double *number_target(const char *name, gss_ctrl_config_t *cfg)
{
    const struct {
        const char *flag;
        double *field;
    } table[] = {
        {"--lambda-deg", &cfg->lambda_deg}, {"--tau-s", &cfg->tau_s},
        {"--alpha", &cfg->alpha},           {"--period-s", &cfg->period_s},
        {"--q-kmps2", &cfg->q_kmps2},       {"--umax-kmps2", &cfg->umax_kmps2},
    };
    size_t k;
    for (k = 0U; k < sizeof table / sizeof table[0]; ++k) {
        if (strcmp(name, table[k].flag) == 0) {
            return table[k].field;
        }
    }
    return NULL;
}

int gss_cli_parse(const char *prog, int argc, char **argv, gss_ctrl_config_t *cfg,
                  gss_bound_config_t *bcfg, const gss_cli_option_t *extra, size_t n_extra, int *help)
{
    int i;
    *help = 0;
    for (i = 1; i < argc; ++i) {
        const char *arg = argv[i];
        const char *eq = strchr(arg, '=');
        const size_t name_len = (eq != NULL) ? (size_t)(eq - arg) : strlen(arg);
        const gss_cli_option_t *opt = NULL;
        const char *value = NULL;
        double *target;
        char name[64];
        size_t k;
        if (name_len >= sizeof name) {
            fprintf(stderr, "%s: unknown option '%s' (see --help)\n", prog, arg);
            return GSS_EXIT_USAGE;
        }
        memcpy(name, arg, name_len);
        name[name_len] = '\0';
        if (strcmp(name, "--help") == 0 || strcmp(name, "-h") == 0) {
            *help = 1;
            return 0;
        }
        for (k = 0U; k < n_extra; ++k) {
            if (strcmp(name, extra[k].name) == 0) {
                opt = &extra[k];
            }
        }
        target = number_target(name, cfg);
        if (opt == NULL && target == NULL && strcmp(name, "--s") != 0 && strcmp(name, "--method") != 0) {
            fprintf(stderr, "%s: unknown option '%s' (see --help)\n", prog, arg);
            return GSS_EXIT_USAGE;
        }
        if (opt != NULL && opt->is_switch) {
            if (eq != NULL) {
                fprintf(stderr, "%s: %s takes no value\n", prog, name);
                return GSS_EXIT_USAGE;
            }
            if (opt->present != NULL) {
                *opt->present = 1;
            }
            continue;
        }
        if (eq != NULL) {
            value = eq + 1;
        } else if (i + 1 < argc) {
            value = argv[++i];
        } else {
            fprintf(stderr, "%s: %s needs a value (see --help)\n", prog, name);
            return GSS_EXIT_USAGE;
        }
        if (opt != NULL) {
            *opt->value = value;
            if (opt->present != NULL) {
                *opt->present = 1;
            }
        } else if (strcmp(name, "--s") == 0) {
            if (!parse_triple(prog, name, value, cfg->s_per_s)) {
                return GSS_EXIT_USAGE;
            }
        } else if (strcmp(name, "--method") == 0) {
            int r;
            int found = 0;
            for (r = 0; r < (int)GSS_BOUND_RULES; ++r) {
                if (strcmp(value, RULE_NAMES[r]) == 0) {
                    bcfg->rule = (gss_bound_rule_t)r;
                    found = 1;
                }
            }
            if (!found) {
                fprintf(stderr, "%s: --method: expected normalized, scaled_trace or paper, got '%s'\n",
                        prog, value);
                return GSS_EXIT_USAGE;
            }
        } else if (!gss_cli_number(prog, name, value, target)) {
            return GSS_EXIT_USAGE;
        }
    }
    return 0;
}

int gss_cli_validate(const char *prog, const gss_ctrl_config_t *cfg)
{
    static const struct {
        gss_status_t st;
        const char *flag;
        const char *rule;
    } rules[] = {
        {GSS_ECFG_LAMBDA, "--lambda-deg", "must be within [-180, 180] deg"},
        {GSS_ECFG_S, "--s", "each s_ii must be > 0"},
        {GSS_ECFG_TAU, "--tau-s", "must be > 0"},
        {GSS_ECFG_ALPHA, "--alpha", "must be within [0.8, 1.2]"},
        {GSS_ECFG_PERIOD, "--period-s", "must be > 0"},
        {GSS_ECFG_Q, "--q-kmps2", "must be > 0 (a zero bound has no ellipsoid)"},
        {GSS_ECFG_UMAX, "--umax-kmps2", "must be > 0"},
    };
    gss_status_t st = gss_ctrl_config_validate(cfg);
    size_t k;
    if ((st == GSS_OK) && !(cfg->q_kmps2 > 0.0)) {
        st = GSS_ECFG_Q; /* the bounds need q > 0 (gss_bound_design); the law alone accepts 0 */
    }
    if (st == GSS_OK) {
        return 0;
    }
    for (k = 0U; k < sizeof rules / sizeof rules[0]; ++k) {
        if (rules[k].st == st) {
            fprintf(stderr, "%s: %s: %s (status %s)\n", prog, rules[k].flag, rules[k].rule,
                    gss_status_name(st));
            return GSS_EXIT_USAGE;
        }
    }
    fprintf(stderr, "%s: invalid configuration (status %s)\n", prog, gss_status_name(st));
    return GSS_EXIT_USAGE;
}
