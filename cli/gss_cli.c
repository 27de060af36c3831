/* Shared command-line configuration; see gss_cli.h. */
#include "gss_cli.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gss_param_check.h"

static const char *const RULE_NAMES[GSS_BOUND_RULES] = { "paper", "scaled_trace", "normalized" };
static const char *const LAW_NAMES[GSS_LAW_COUNT] = { "paper", "box" }; /* by gss_law_t value */
static const char *const MODE_NAMES[GSS_MODE_COUNT] = { "nominal", "degraded", "safe" };
static const struct {
    unsigned int bit;
    const char *name;
} DEG_FLAGS[] = {
    { GSS_DEG_PROPAGATED, "propagated" }, { GSS_DEG_INFLATED, "inflated" },         { GSS_DEG_OUTSIDE, "outside" },
    { GSS_DEG_SATURATED, "saturated" },   { GSS_DEG_INCONSISTENT, "inconsistent" }, { GSS_DEG_ADAPTED, "adapted" },
    { GSS_DEG_CEILING, "ceiling" }
};
static const char *const OUTPUT_NAMES[GSS_BOUND_OUTPUTS] = { "x",  "y",         "z",        "vx",    "vy",
                                                             "vz", "longitude", "latitude", "radius" };

/* The flags of the flight configuration, from their declarations (gss_params.h): the flag, the
 * field it sets (by group: ctrl., sk., sk.model.), its kind, unit, range, status, law, help,
 * rule and the scenario key. */
typedef enum { FLAG_NUMBER, FLAG_TRIPLE, FLAG_COUNT, FLAG_RULE, FLAG_LAW } flag_kind_t;
typedef struct {
    const char *flag;  /* "--lambda-deg" */
    const char *field; /* "ctrl.lambda_deg" (gss_flight_config_t) */
    flag_kind_t kind;
    double *number;      /* FLAG_NUMBER, FLAG_TRIPLE (3 values) */
    unsigned int *count; /* FLAG_COUNT */
    const char *unit;
    double lo;
    double hi;
    int lo_open;
    gss_status_t status;
    int box_law_only;
    const char *help;
    const char *rule;
    const char *scenario;
} flag_t;

/* The declarations' lists expand into the table's rows: these macros build an initializer from
 * the list's columns (a field path, a string, a kind), which parentheses would break. */
/* NOLINTBEGIN(bugprone-macro-parentheses) */
#define CLI_PTR_NUMBER(o, field) &(o).field, NULL
#define CLI_PTR_TRIPLE(o, field) (o).field, NULL
#define CLI_PTR_COUNT(o, field) NULL, &(o).field
#define CLI_PTR_RULE(o, field) NULL, NULL
#define CLI_PTR_LAW(o, field) NULL, NULL
#define CLI_ENTRY(prefix, o, flag, field, kind, unit, lo, hi, lo_open, status, law, help, rule, scenario)              \
    { "--" flag, prefix #field, FLAG_##kind, CLI_PTR_##kind(o, field), unit, lo, hi, lo_open, status, law,             \
      help,      rule,          scenario },
#define CLI_CTRL(...) CLI_ENTRY("ctrl.", __VA_ARGS__)
#define CLI_TOP(...) CLI_ENTRY("", __VA_ARGS__)
#define CLI_BOX(...) CLI_ENTRY("sk.", __VA_ARGS__)
#define CLI_MODEL(...) CLI_ENTRY("sk.model.", __VA_ARGS__)
#define CLI_ONE(...) +1
enum {
    N_FLAGS = 0 GSS_PARAMS_CTRL(CLI_ONE, x) GSS_PARAMS_FLIGHT(CLI_ONE, x) GSS_PARAMS_MODES(CLI_ONE, x)
        GSS_PARAMS_BOX(CLI_ONE, x) GSS_PARAMS_MODEL(CLI_ONE, x)
};
/* NOLINTEND(bugprone-macro-parentheses) */

static void flag_table(gss_flight_config_t *c, flag_t t[N_FLAGS])
{
    const flag_t table[N_FLAGS] = { GSS_PARAMS_CTRL(CLI_CTRL, c->ctrl) GSS_PARAMS_FLIGHT(CLI_TOP, *c) GSS_PARAMS_MODES(
        CLI_TOP, *c) GSS_PARAMS_BOX(CLI_BOX, c->sk) GSS_PARAMS_MODEL(CLI_MODEL, c->sk.model) };
    size_t k;
    for (k = 0U; k < (size_t)N_FLAGS; ++k) {
        t[k] = table[k];
    }
}

/* The range as "must be ..." reads: "> 0", ">= 1", "within [-180, 180]", "within 1..1000". */
static void range_text(const flag_t *f, char *buf, size_t n)
{
    const int open_top = (f->hi >= DBL_MAX) || ((f->kind == FLAG_COUNT) && (f->hi >= GSS_PARAM_COUNT_MAX));
    if ((f->kind == FLAG_RULE) || (f->kind == FLAG_LAW)) {
        snprintf(buf, n, "one of the names");
    } else if (f->kind == FLAG_COUNT) {
        if (open_top) {
            snprintf(buf, n, "a whole number >= %.10g", f->lo);
        } else {
            snprintf(buf, n, "a whole number within %.10g..%.10g", f->lo, f->hi);
        }
    } else if (open_top) {
        snprintf(buf, n, "%s %.10g", f->lo_open ? ">" : ">=", f->lo);
    } else {
        snprintf(buf, n, "within %s%.10g, %.10g]", f->lo_open ? "(" : "[", f->lo, f->hi);
    }
    if ((f->unit[0] != '\0') && (f->kind != FLAG_COUNT) && (f->kind != FLAG_RULE) && (f->kind != FLAG_LAW)) {
        const size_t len = strlen(buf);
        snprintf(buf + len, n - len, " %s", f->unit);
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
        snprintf(buf, n, "%s", ((unsigned int)c->sk.law < GSS_LAW_COUNT) ? LAW_NAMES[c->sk.law] : "unknown");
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
            snprintf(value, sizeof value, "%.10g", *t[k].number); /* the help's short form */
        } else if (t[k].kind == FLAG_TRIPLE) {
            snprintf(value, sizeof value, "%.10g,%.10g,%.10g", t[k].number[0], t[k].number[1], t[k].number[2]);
        } else {
            flag_value(&t[k], &c, value, sizeof value);
        }
        snprintf(name, sizeof name, "%s%s", t[k].flag, arg);
        if ((t[k].kind == FLAG_RULE) || (t[k].kind == FLAG_LAW)) {
            fprintf(out, "  %-28s %s%s [%s]\n", name, t[k].box_law_only ? "box law: " : "", t[k].help, value);
        } else {
            char range[96];
            range_text(&t[k], range, sizeof range);
            fprintf(out, "  %-28s %s%s; %s%s%s [%s]\n", name, t[k].box_law_only ? "box law: " : "", t[k].help, range,
                    (t[k].rule[0] != '\0') ? ", " : "", t[k].rule, value);
        }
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
    unsigned int k;
    for (k = 0U; k < GSS_LAW_COUNT; ++k) {
        if (strcmp(value, LAW_NAMES[k]) == 0) {
            sk->law = (k == 0U) ? GSS_LAW_PAPER : GSS_LAW_BOX;
            return 1;
        }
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

/* The option argv[i] names (--name or --name=value): a program's own (*opt) or a flag of the
 * configuration (*flag). @return 0, or GSS_EXIT_USAGE for an unknown one (printed). */
static int find_option(const char *prog, const char *arg, const gss_cli_option_t *extra, size_t n_extra,
                       const flag_t t[N_FLAGS], char name[64], const gss_cli_option_t **opt, const flag_t **flag)
{
    const char *eq = strchr(arg, '=');
    const size_t name_len = (eq != NULL) ? (size_t)(eq - arg) : strlen(arg);
    size_t k;
    *opt = NULL;
    *flag = NULL;
    if (name_len >= 64U) {
        fprintf(stderr, "%s: unknown option '%s' (see --help)\n", prog, arg);
        return GSS_EXIT_USAGE;
    }
    memcpy(name, arg, name_len);
    name[name_len] = '\0';
    for (k = 0U; k < n_extra; ++k) {
        if (strcmp(name, extra[k].name) == 0) {
            *opt = &extra[k];
        }
    }
    for (k = 0U; k < (size_t)N_FLAGS; ++k) {
        if (strcmp(name, t[k].flag) == 0) {
            *flag = &t[k];
        }
    }
    if ((*opt == NULL) && (*flag == NULL) && (strcmp(name, "--help") != 0) && (strcmp(name, "-h") != 0)) {
        fprintf(stderr, "%s: unknown option '%s' (see --help)\n", prog, arg);
        return GSS_EXIT_USAGE;
    }
    return 0;
}

/* An option's value: after '=' or the next argument (*i moves on). NULL when missing (printed). */
static const char *option_value(const char *prog, const char *name, int argc, char **argv, int *i)
{
    const char *eq = strchr(argv[*i], '=');
    if (eq != NULL) {
        return eq + 1;
    }
    if (*i + 1 < argc) {
        ++*i;
        return argv[*i];
    }
    fprintf(stderr, "%s: %s needs a value (see --help)\n", prog, name);
    return NULL;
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
        const gss_cli_option_t *opt = NULL;
        const flag_t *flag = NULL;
        const char *value = NULL;
        char name[64];
        if (find_option(prog, argv[i], extra, n_extra, t, name, &opt, &flag) != 0) {
            return GSS_EXIT_USAGE;
        }
        if (strcmp(name, "--help") == 0 || strcmp(name, "-h") == 0) {
            *help = 1;
            return 0;
        }
        if (opt != NULL && opt->is_switch) {
            if (strchr(argv[i], '=') != NULL) {
                fprintf(stderr, "%s: %s takes no value\n", prog, name);
                return GSS_EXIT_USAGE;
            }
            if (opt->present != NULL) {
                *opt->present = 1;
            }
            continue;
        }
        value = option_value(prog, name, argc, argv, &i);
        if (value == NULL) {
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

/* A flag's value for a message: numbers to 10 digits. */
static void message_value(const flag_t *f, const gss_flight_config_t *c, char *buf, size_t n)
{
    if (f->kind == FLAG_NUMBER) {
        snprintf(buf, n, "%.10g", *f->number);
    } else if (f->kind == FLAG_TRIPLE) {
        snprintf(buf, n, "%.10g,%.10g,%.10g", f->number[0], f->number[1], f->number[2]);
    } else {
        flag_value(f, c, buf, n);
    }
}

/* 1 when the flag's value in c is inside its declared range (the flight's own check). */
static int in_range(const flag_t *f, const gss_flight_config_t *c)
{
    gss_status_t st = GSS_OK;
    if (f->kind == FLAG_NUMBER) {
        st = gss_param_check_NUMBER(GSS_OK, *f->number, f->lo, f->hi, f->lo_open, f->status);
    } else if (f->kind == FLAG_TRIPLE) {
        st = gss_param_check_TRIPLE(GSS_OK, f->number, f->lo, f->hi, f->lo_open, f->status);
    } else if (f->kind == FLAG_COUNT) {
        st = gss_param_check_COUNT(GSS_OK, *f->count, f->lo, f->hi, f->lo_open, f->status);
    } else if (f->kind == FLAG_LAW) {
        st = ((c->sk.law == GSS_LAW_PAPER) || (c->sk.law == GSS_LAW_BOX)) ? GSS_OK : f->status;
    } else {
        st = ((unsigned int)c->bound.rule < (unsigned int)GSS_BOUND_RULES) ? GSS_OK : f->status;
    }
    return (st == GSS_OK) ? 1 : 0;
}

/* Why a configuration status: the first flag of that status whose value is outside its range
 * ("FLAG: must be RANGE, got VALUE"), else the rules beyond the ranges of its flags ("FLAG: must
 * be RULE, got VALUE"; several joined by "; "). 0 when no flag has that status. */
static int config_reason(gss_status_t st, const gss_flight_config_t *cfg, char *buf, size_t n)
{
    gss_flight_config_t c = *cfg;
    flag_t t[N_FLAGS];
    size_t k;
    size_t len = 0U;
    int found = 0;
    flag_table(&c, t);
    buf[0] = '\0';
    for (k = 0U; (k < (size_t)N_FLAGS) && (found == 0); ++k) {
        if ((t[k].status == st) && (in_range(&t[k], &c) == 0)) {
            char range[96];
            char value[96];
            range_text(&t[k], range, sizeof range);
            message_value(&t[k], &c, value, sizeof value);
            snprintf(buf, n, "%s: must be %s, got %s", t[k].flag, range, value);
            found = 1;
        }
    }
    for (k = 0U; (k < (size_t)N_FLAGS) && (found != 1); ++k) {
        if ((t[k].status == st) && (t[k].rule[0] != '\0') && (len < n)) {
            char value[96];
            message_value(&t[k], &c, value, sizeof value);
            snprintf(buf + len, n - len, "%s%s: must be %s, got %s", (len > 0U) ? "; or " : "", t[k].flag, t[k].rule,
                     value);
            len = strlen(buf);
            found = (found == 0) ? 2 : 3;
        }
    }
    if (found == 3) { /* several rules of one status: say that one of them is broken */
        static const char lead[] = "one of the rules beyond the ranges is broken: ";
        const size_t shift = sizeof lead - 1U;
        size_t m = strlen(buf);
        if (m + shift >= n) {
            m = n - shift - 1U; /* cut the end off */
        }
        memmove(buf + shift, buf, m);
        buf[m + shift] = '\0';
        memcpy(buf, lead, shift);
    }
    return found;
}

int gss_cli_report_load(const char *prog, gss_status_t st, const gss_flight_config_t *blob_cfg)
{
    char reason[512];
    if (st == GSS_EDESIGN) {
        fprintf(stderr,
                "%s: --design: not a design blob of gss-design %s: wrong size, magic, format or library version, "
                "a failed CRC, a value out of range or numbers that disagree with its configuration (status %s); "
                "export it again with this version\n",
                prog, GSS_VERSION_STRING, gss_status_name(st));
        return GSS_EXIT_USAGE;
    }
    if ((blob_cfg != NULL) && (config_reason(st, blob_cfg, reason, sizeof reason) != 0)) {
        fprintf(stderr, "%s: --design: the design's configuration is out of range: %s (status %s)\n", prog, reason,
                gss_status_name(st));
        return GSS_EXIT_USAGE;
    }
    fprintf(stderr, "%s: --design: the design could not be loaded (status %s)\n", prog, gss_status_name(st));
    return GSS_EXIT_USAGE;
}

int gss_cli_report_init(const char *prog, gss_status_t st, const gss_flight_config_t *cfg, const gss_flight_t *f)
{
    char reason[512];
    if ((cfg != NULL) && (config_reason(st, cfg, reason, sizeof reason) != 0)) {
        fprintf(stderr, "%s: %s (status %s)\n", prog, reason, gss_status_name(st));
        return GSS_EXIT_USAGE;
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

/* A flag's value as JSON (a number, a list of three, a name). */
static void json_value(FILE *out, const flag_t *f, const gss_flight_config_t *c)
{
    char value[96];
    flag_value(f, c, value, sizeof value);
    if (f->kind == FLAG_TRIPLE) {
        fprintf(out, "[%.17g, %.17g, %.17g]", f->number[0], f->number[1], f->number[2]);
    } else if ((f->kind == FLAG_RULE) || (f->kind == FLAG_LAW)) {
        fprintf(out, "\"%s\"", value);
    } else {
        fprintf(out, "%s", value);
    }
}

/* A JSON string of text without quotes or backslashes (the declarations have none; anything
 * else is replaced by '?'). */
static void json_text(FILE *out, const char *text)
{
    const char *p;
    fputc('"', out);
    for (p = text; *p != '\0'; ++p) {
        fputc(((*p == '"') || (*p == '\\') || ((unsigned char)*p < 0x20U)) ? '?' : *p, out);
    }
    fputc('"', out);
}

/* "params": every flag's declaration (gss_params.h) with its default. */
static void json_params(FILE *out, const flag_t t[N_FLAGS], const gss_flight_config_t *c)
{
    static const char *const KINDS[] = { "number", "triple", "count", "rule", "law" };
    size_t k;
    fprintf(out, "\"params\": [");
    for (k = 0U; k < (size_t)N_FLAGS; ++k) {
        const flag_t *f = &t[k];
        fprintf(out, "%s{\"flag\": \"%s\", \"field\": \"%s\", \"kind\": \"%s\", \"unit\": ", (k == 0U) ? "" : ", ",
                f->flag + 2, f->field, KINDS[f->kind]);
        json_text(out, f->unit);
        fprintf(out, ", \"min\": %.17g, \"max\": ", f->lo);
        if (f->hi >= DBL_MAX) {
            fprintf(out, "null");
        } else {
            fprintf(out, "%.17g", f->hi);
        }
        fprintf(out,
                ", \"min_open\": %s, \"status\": \"%s\", \"law\": \"%s\", \"help\": ", f->lo_open ? "true" : "false",
                gss_status_name(f->status), f->box_law_only ? "box" : "any");
        json_text(out, f->help);
        fprintf(out, ", \"rule\": ");
        json_text(out, f->rule);
        {
            char range[96] = "";
            if ((f->kind != FLAG_RULE) && (f->kind != FLAG_LAW)) {
                range_text(f, range, sizeof range);
            }
            fprintf(out, ", \"must\": ");
            json_text(out, range); /* the range as "must be ..." reads in the messages */
        }
        fprintf(out, ", \"scenario\": ");
        json_text(out, f->scenario);
        fprintf(out, ", \"default\": ");
        json_value(out, f, c);
        fprintf(out, "}");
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
        fprintf(out, "%s\"%s\": ", (k == 0U) ? "" : ", ", t[k].flag + 2);
        json_value(out, &t[k], &c);
    }
    fprintf(out, "}, ");
    json_params(out, t, &c);
    fprintf(out, "}\n");
}
