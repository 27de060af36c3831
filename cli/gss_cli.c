/* Shared command-line configuration; see gss_cli.h. */
#include "gss_cli.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *const RULE_NAMES[GSS_BOUND_RULES] = { "paper", "scaled_trace", "normalized" };
static const char *const LAW_NAMES[2] = { "paper", "box" };
static const char *const MODE_NAMES[GSS_MODE_COUNT] = { "nominal", "degraded", "safe" };
static const struct {
    unsigned int bit;
    const char *name;
} DEG_FLAGS[] = { { GSS_DEG_PROPAGATED, "propagated" },
                  { GSS_DEG_INFLATED, "inflated" },
                  { GSS_DEG_OUTSIDE, "outside" },
                  { GSS_DEG_SATURATED, "saturated" } };
static const char *const OUTPUT_NAMES[GSS_BOUND_OUTPUTS] = { "x",  "y",         "z",        "vx",    "vy",
                                                             "vz", "longitude", "latitude", "radius" };

/* The flags of the flight configuration: kind, the field each one sets, the help text. */
typedef enum { FLAG_NUMBER, FLAG_TRIPLE, FLAG_COUNT, FLAG_RULE, FLAG_LAW } flag_kind_t;
typedef struct {
    const char *flag;
    flag_kind_t kind;
    double *number;      /* FLAG_NUMBER, FLAG_TRIPLE (3 values) */
    unsigned int *count; /* FLAG_COUNT */
    const char *help;
} flag_t;
enum { N_FLAGS = 23 };

static void flag_table(gss_flight_config_t *c, flag_t t[N_FLAGS])
{
    const flag_t table[N_FLAGS] = {
        { "--lambda-deg", FLAG_NUMBER, &c->ctrl.lambda_deg, NULL, "station longitude, deg east, |X| <= 180" },
        { "--s", FLAG_TRIPLE, c->ctrl.s_per_s, NULL, "kinematic gains s_11,s_22,s_33, 1/s, > 0" },
        { "--tau-s", FLAG_NUMBER, &c->ctrl.tau_s, NULL, "dynamic-loop time constant tau, s, > 0" },
        { "--alpha", FLAG_NUMBER, &c->ctrl.alpha, NULL, "model-knowledge factor, 0.8..1.2" },
        { "--period-s", FLAG_NUMBER, &c->ctrl.period_s, NULL, "control period T (zero-order hold), s, > 0" },
        { "--umax-kmps2", FLAG_NUMBER, &c->ctrl.umax_kmps2, NULL, "thrust acceleration limit, km/s^2, > 0" },
        { "--q-kmps2", FLAG_NUMBER, &c->q_kmps2, NULL, "disturbance acceleration bound q, km/s^2, > 0" },
        { "--method", FLAG_RULE, NULL, NULL, "onboard bound rule: normalized, scaled_trace, paper" },
        { "--nav-pos-err-km", FLAG_NUMBER, &c->nav_pos_err_km, NULL, "navigation position error bound, km, > 0" },
        { "--nav-vel-err-kmps", FLAG_NUMBER, &c->nav_vel_err_kmps, NULL, "navigation velocity error bound, km/s, > 0" },
        { "--max-dev-pos-km", FLAG_NUMBER, &c->max_dev_pos_km, NULL,
          "validity region |X| <= X, km, 0 < X < r_S / 2 (its linearization error joins q_eff)" },
        { "--max-dev-vel-kmps", FLAG_NUMBER, &c->max_dev_vel_kmps, NULL, "validity region |V| <= X, km/s, > 0" },
        { "--max-fix-age-s", FLAG_NUMBER, &c->max_fix_age_s, NULL,
          "oldest usable navigation fix, s, 0..T (default: one period)" },
        { "--max-propagated-cycles", FLAG_COUNT, NULL, &c->max_propagated_cycles,
          "cycles without a usable fix before SAFE, 1..1000" },
        { "--safe-exit-cycles", FLAG_COUNT, NULL, &c->safe_exit_good_cycles,
          "consecutive usable fixes to leave SAFE, >= 1" },
        { "--law", FLAG_LAW, NULL, NULL,
          "control law: paper (about the station) or box (about the onboard reference)" },
        { "--box-lon-deg", FLAG_NUMBER, &c->sk.box_lon_deg, NULL, "box law: allocated longitude half-width, deg" },
        { "--box-lat-deg", FLAG_NUMBER, &c->sk.box_lat_deg, NULL, "box law: allocated latitude half-width, deg" },
        { "--epoch-jd-tt", FLAG_NUMBER, &c->sk.model.jd0_tt, NULL, "box law: Julian date (TT) at t = 0" },
        { "--theta0-rad", FLAG_NUMBER, &c->sk.model.theta0_rad, NULL, "box law: Greenwich angle at t = 0, rad" },
        { "--srp-k-km3ps2", FLAG_NUMBER, &c->sk.model.srp_k_km3ps2, NULL,
          "box law: SRP constant 1e-3 P C_R (A/m) AU^2, km^3/s^2 (0: none)" },
        { "--lon-window-deg", FLAG_NUMBER, &c->sk.lon_window_deg, NULL,
          "box law: half-width of the mean-longitude window, deg" },
        { "--ecc-radius", FLAG_NUMBER, &c->sk.ecc_radius, NULL, "box law: radius of the eccentricity target circle" },
    };
    size_t k;
    for (k = 0U; k < (size_t)N_FLAGS; ++k) {
        t[k] = table[k];
    }
}

const char *gss_cli_rule_name(gss_bound_rule_t rule)
{
    return ((unsigned int)rule < (unsigned int)GSS_BOUND_RULES) ? RULE_NAMES[rule] : "unknown";
}

/* The current value of a flag, as text (for the help and for --names). */
static void flag_value(const flag_t *f, const gss_flight_config_t *c, char *buf, size_t n)
{
    switch (f->kind) {
    case FLAG_NUMBER:
        snprintf(buf, n, "%.17g", *f->number);
        break;
    case FLAG_TRIPLE:
        snprintf(buf, n, "%.17g,%.17g,%.17g", f->number[0], f->number[1], f->number[2]);
        break;
    case FLAG_COUNT:
        snprintf(buf, n, "%u", *f->count);
        break;
    case FLAG_LAW:
        snprintf(buf, n, "%s", (c->sk.law == GSS_LAW_BOX) ? LAW_NAMES[1] : LAW_NAMES[0]);
        break;
    default:
        snprintf(buf, n, "%s", gss_cli_rule_name(c->bound.rule));
        break;
    }
}

void gss_cli_print_common_help(FILE *out, const gss_flight_config_t *cfg)
{
    gss_flight_config_t c = *cfg;
    flag_t t[N_FLAGS];
    size_t k;
    flag_table(&c, t);
    for (k = 0U; k < (size_t)N_FLAGS; ++k) {
        char value[96];
        char name[48];
        const char *arg = (t[k].kind == FLAG_TRIPLE)                              ? " A,B,C"
                          : (t[k].kind == FLAG_COUNT)                             ? " N"
                          : ((t[k].kind == FLAG_RULE) || (t[k].kind == FLAG_LAW)) ? " NAME"
                                                                                  : " X";
        if (t[k].number == &c.max_fix_age_s) {
            snprintf(value, sizeof value, "T");
        } else if (t[k].kind == FLAG_NUMBER) {
            snprintf(value, sizeof value, "%g", *t[k].number); /* the help's short form */
        } else if (t[k].kind == FLAG_TRIPLE) {
            snprintf(value, sizeof value, "%g,%g,%g", t[k].number[0], t[k].number[1], t[k].number[2]);
        } else {
            flag_value(&t[k], &c, value, sizeof value);
        }
        snprintf(name, sizeof name, "%s%s", t[k].flag, arg);
        fprintf(out, "  %-28s %s [%s]\n", name, t[k].help, value);
    }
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

int gss_cli_count(const char *prog, const char *flag, const char *text, unsigned int *out)
{
    double x;
    if (!gss_cli_number(prog, flag, text, &x)) {
        return 0;
    }
    if (x != floor(x) || x < 0.0 || x > 4294967295.0) {
        fprintf(stderr, "%s: %s: must be a whole number, got '%s'\n", prog, flag, text);
        return 0;
    }
    *out = (unsigned int)x;
    return 1;
}

static int parse_rule(const char *prog, const char *value, gss_bound_config_t *bcfg)
{
    int r;
    for (r = 0; r < (int)GSS_BOUND_RULES; ++r) {
        if (strcmp(value, RULE_NAMES[r]) == 0) {
            bcfg->rule = (gss_bound_rule_t)r;
            return 1;
        }
    }
    fprintf(stderr, "%s: --method: expected normalized, scaled_trace or paper, got '%s'\n", prog, value);
    return 0;
}

static int parse_law(const char *prog, const char *value, gss_sk_config_t *sk)
{
    if (strcmp(value, LAW_NAMES[0]) == 0) {
        sk->law = GSS_LAW_PAPER;
        return 1;
    }
    if (strcmp(value, LAW_NAMES[1]) == 0) {
        sk->law = GSS_LAW_BOX;
        return 1;
    }
    fprintf(stderr, "%s: --law: expected paper or box, got '%s'\n", prog, value);
    return 0;
}

static int set_flag(const char *prog, const flag_t *f, const char *value, gss_flight_config_t *cfg)
{
    switch (f->kind) {
    case FLAG_LAW:
        return parse_law(prog, value, &cfg->sk);
    case FLAG_NUMBER:
        return gss_cli_number(prog, f->flag, value, f->number);
    case FLAG_TRIPLE:
        return parse_triple(prog, f->flag, value, f->number);
    case FLAG_COUNT:
        return gss_cli_count(prog, f->flag, value, f->count);
    default:
        return parse_rule(prog, value, &cfg->bound);
    }
}

int gss_cli_parse(const char *prog, int argc, char **argv, gss_flight_config_t *cfg, const gss_cli_option_t *extra,
                  size_t n_extra, int *help)
{
    flag_t t[N_FLAGS];
    int age_given = 0;
    int i;
    flag_table(cfg, t);
    *help = 0;
    for (i = 1; i < argc; ++i) {
        const char *arg = argv[i];
        const char *eq = strchr(arg, '=');
        const size_t name_len = (eq != NULL) ? (size_t)(eq - arg) : strlen(arg);
        const gss_cli_option_t *opt = NULL;
        const flag_t *flag = NULL;
        const char *value = NULL;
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
        for (k = 0U; k < (size_t)N_FLAGS; ++k) {
            if (strcmp(name, t[k].flag) == 0) {
                flag = &t[k];
            }
        }
        if (opt == NULL && flag == NULL) {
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
        } else if (!set_flag(prog, flag, value, cfg)) {
            return GSS_EXIT_USAGE;
        } else if (flag->number == &cfg->max_fix_age_s) {
            age_given = 1;
        }
    }
    if (!age_given) {
        cfg->max_fix_age_s = cfg->ctrl.period_s; /* default: one period of the configured T */
    }
    return 0;
}

/* What each configuration code means, as flags and a rule. */
static const struct {
    gss_status_t st;
    const char *flag;
    const char *rule;
} CONFIG_RULES[] = {
    { GSS_ECFG_LAMBDA, "--lambda-deg", "must be within [-180, 180] deg" },
    { GSS_ECFG_S, "--s", "each s_ii must be > 0" },
    { GSS_ECFG_TAU, "--tau-s", "must be > 0" },
    { GSS_ECFG_ALPHA, "--alpha", "must be within [0.8, 1.2]" },
    { GSS_ECFG_PERIOD, "--period-s", "must be > 0" },
    { GSS_ECFG_Q, "--q-kmps2", "must be > 0 (a zero bound has no ellipsoid)" },
    { GSS_ECFG_UMAX, "--umax-kmps2", "must be > 0" },
    { GSS_ECFG_NAV, "--nav-pos-err-km / --nav-vel-err-kmps", "must be > 0" },
    { GSS_ECFG_REGION, "--max-dev-pos-km / --max-dev-vel-kmps",
      "must be > 0, with the position region and its one-period reach below r_S / 2 (21,082 km)" },
    { GSS_ECFG_FIX_AGE, "--max-fix-age-s",
      "must be within [0, T] (one control period), and 0 under the box law (current fixes only)" },
    { GSS_ECFG_CYCLES, "--max-propagated-cycles / --safe-exit-cycles", "must be within 1..1000 / >= 1" },
    { GSS_ECFG_BOX,
      "--box-lon-deg / --box-lat-deg / --epoch-jd-tt / --theta0-rad / --srp-k-km3ps2 / --lon-window-deg / --ecc-radius",
      "box half-widths within [1e-4, 1] deg, epoch JD(TT) within 1900..2100, |theta0| <= 100 rad, SRP k >= 0, "
      "window within [1e-5, 1] deg, eccentricity radius within [0, 0.01]" },
};

int gss_cli_report_load(const char *prog, gss_status_t st)
{
    size_t k;
    if (st == GSS_EDESIGN) {
        fprintf(stderr,
                "%s: --design: not a design blob of gss-design %s: wrong size, magic, format or library version, "
                "a failed CRC, a value out of range or numbers that disagree with its configuration (status %s); "
                "export it again with this version\n",
                prog, GSS_VERSION_STRING, gss_status_name(st));
        return GSS_EXIT_USAGE;
    }
    for (k = 0U; k < sizeof CONFIG_RULES / sizeof CONFIG_RULES[0]; ++k) {
        if (CONFIG_RULES[k].st == st) {
            fprintf(stderr, "%s: --design: the design's configuration is out of range: %s: %s (status %s)\n", prog,
                    CONFIG_RULES[k].flag, CONFIG_RULES[k].rule, gss_status_name(st));
            return GSS_EXIT_USAGE;
        }
    }
    fprintf(stderr, "%s: --design: the design could not be loaded (status %s)\n", prog, gss_status_name(st));
    return GSS_EXIT_USAGE;
}

int gss_cli_report_init(const char *prog, gss_status_t st, const gss_flight_t *f)
{
    size_t k;
    for (k = 0U; k < sizeof CONFIG_RULES / sizeof CONFIG_RULES[0]; ++k) {
        if (CONFIG_RULES[k].st == st) {
            fprintf(stderr, "%s: %s: %s (status %s)\n", prog, CONFIG_RULES[k].flag, CONFIG_RULES[k].rule,
                    gss_status_name(st));
            return GSS_EXIT_USAGE;
        }
    }
    if ((st == GSS_EUNSTABLE) && (f != NULL) && (f->ctrl.spectral_radius > 0.0)) {
        /* gss_ctrl_init computed rho(Phi) before rejecting the sampled loop */
        fprintf(stderr,
                "%s: design rejected: closed loop not stable (status %s); "
                "for a sampled loop shorten --period-s (rho(Phi) = %.6g)\n",
                prog, gss_status_name(st), f->ctrl.spectral_radius);
    } else if ((st == GSS_ENOCONV) && (f != NULL) && (f->ctrl.spectral_radius > 0.0)) {
        /* the bound's limit iteration contracts per cycle by about rho(Phi) */
        fprintf(stderr,
                "%s: bound design did not converge (status %s): its limit iteration contracts by rho(Phi) = "
                "%.12g per cycle, too slowly for its step limit; lengthen --period-s or speed up the law "
                "(--s, --tau-s)\n",
                prog, gss_status_name(st), f->ctrl.spectral_radius);
    } else if (st == GSS_EUNSTABLE) {
        fprintf(stderr, "%s: design rejected: continuous closed loop not stable (status %s)\n", prog,
                gss_status_name(st));
    } else {
        fprintf(stderr, "%s: flight software design failed (status %s)\n", prog, gss_status_name(st));
    }
    return GSS_EXIT_REJECTED;
}

/* Two flags' values equal (numbers exactly: the design is for these values). */
static int flag_equal(const flag_t *fa, const flag_t *fb, const gss_flight_config_t *a, const gss_flight_config_t *b)
{
    switch (fa->kind) {
    case FLAG_NUMBER:
        return *fa->number == *fb->number;
    case FLAG_TRIPLE:
        return (fa->number[0] == fb->number[0]) && (fa->number[1] == fb->number[1]) && (fa->number[2] == fb->number[2]);
    case FLAG_COUNT:
        return *fa->count == *fb->count;
    case FLAG_LAW:
        return a->sk.law == b->sk.law;
    default:
        return a->bound.rule == b->bound.rule;
    }
}

/* The first flag whose value differs (a: the command line's, b: the design's), with "FLAG
 * B-VALUE, not A-VALUE" in detail; NULL when every flag agrees. */
static const char *config_mismatch(const gss_flight_config_t *a, const gss_flight_config_t *b, char *detail, size_t n)
{
    gss_flight_config_t ca = *a;
    gss_flight_config_t cb = *b;
    flag_t ta[N_FLAGS];
    flag_t tb[N_FLAGS];
    size_t k;
    flag_table(&ca, ta);
    flag_table(&cb, tb);
    for (k = 0U; k < (size_t)N_FLAGS; ++k) {
        if (!flag_equal(&ta[k], &tb[k], &ca, &cb)) {
            char va[96];
            char vb[96];
            flag_value(&ta[k], &ca, va, sizeof va);
            flag_value(&tb[k], &cb, vb, sizeof vb);
            snprintf(detail, n, "%s %s, not %s", ta[k].flag, vb, va);
            return ta[k].flag;
        }
    }
    return NULL;
}

int gss_cli_check_design(const char *prog, const gss_flight_config_t *cmdline, const gss_flight_config_t *design)
{
    char detail[256];
    if (config_mismatch(cmdline, design, detail, sizeof detail) != NULL) {
        fprintf(stderr,
                "%s: --design: the design was made with %s on this command line; give the flags "
                "gss-design had\n",
                prog, detail);
        return GSS_EXIT_USAGE;
    }
    return 0;
}

int gss_cli_read_design(const char *prog, const char *path, uint8_t *blob, size_t cap, size_t *len)
{
    FILE *file = fopen(path, "rb");
    size_t got;
    if (file == NULL) {
        fprintf(stderr, "%s: --design: cannot open '%s': %s\n", prog, path, strerror(errno));
        return GSS_EXIT_USAGE;
    }
    got = fread(blob, 1U, cap, file);
    if ((got == cap) && (fgetc(file) != EOF)) {
        got = cap + 1U; /* longer than any design */
    }
    (void)fclose(file);
    if (got != (size_t)GSS_FLIGHT_DESIGN_BYTES) {
        fprintf(stderr, "%s: --design: '%s' is %s%lu bytes, a design blob is %u (gss-design --export-design)\n", prog,
                path, (got > cap) ? "more than " : "", (unsigned long)((got > cap) ? cap : got),
                GSS_FLIGHT_DESIGN_BYTES);
        return GSS_EXIT_USAGE;
    }
    *len = got;
    return 0;
}

static void json_string_list(FILE *out, const char *key, const char *const *names, size_t n)
{
    size_t k;
    fprintf(out, "\"%s\": [", key);
    for (k = 0U; k < n; ++k) {
        fprintf(out, "%s\"%s\"", (k == 0U) ? "" : ", ", names[k]);
    }
    fprintf(out, "]");
}

void gss_cli_print_names_json(FILE *out)
{
    gss_flight_config_t c;
    flag_t t[N_FLAGS];
    size_t k;
    gss_flight_config_default(&c); /* its fix age is one period, as gss_cli_parse's default */
    flag_table(&c, t);
    fprintf(out, "{\"version\": \"%s\", \"statuses\": [", gss_version());
    for (k = 0U; k < GSS_STATUS_COUNT; ++k) {
        fprintf(out, "%s\"%s\"", (k == 0U) ? "" : ", ", gss_status_name((gss_status_t)k));
    }
    fprintf(out, "], ");
    json_string_list(out, "modes", MODE_NAMES, GSS_MODE_COUNT);
    fprintf(out, ", \"degraded_flags\": {");
    for (k = 0U; k < sizeof DEG_FLAGS / sizeof DEG_FLAGS[0]; ++k) {
        fprintf(out, "%s\"%s\": %u", (k == 0U) ? "" : ", ", DEG_FLAGS[k].name, DEG_FLAGS[k].bit);
    }
    fprintf(out, "}, ");
    json_string_list(out, "bound_rules", RULE_NAMES, GSS_BOUND_RULES);
    fprintf(out, ", \"default_bound_rule\": \"%s\", ", gss_cli_rule_name(c.bound.rule));
    json_string_list(out, "outputs", OUTPUT_NAMES, GSS_BOUND_OUTPUTS);
    fprintf(out, ", \"max_propagated_cycles_limit\": %u, \"alpha_range\": [%.17g, %.17g], \"defaults\": {",
            GSS_FLIGHT_MAX_PROPAGATED, GSS_ALPHA_MIN, GSS_ALPHA_MAX);
    for (k = 0U; k < (size_t)N_FLAGS; ++k) {
        char value[96];
        flag_value(&t[k], &c, value, sizeof value);
        if (t[k].kind == FLAG_TRIPLE) {
            fprintf(out, "%s\"%s\": [%.17g, %.17g, %.17g]", (k == 0U) ? "" : ", ", t[k].flag + 2, t[k].number[0],
                    t[k].number[1], t[k].number[2]);
        } else if ((t[k].kind == FLAG_RULE) || (t[k].kind == FLAG_LAW)) {
            fprintf(out, "%s\"%s\": \"%s\"", (k == 0U) ? "" : ", ", t[k].flag + 2, value);
        } else {
            fprintf(out, "%s\"%s\": %s", (k == 0U) ? "" : ", ", t[k].flag + 2, value);
        }
    }
    fprintf(out, "}}\n");
}
