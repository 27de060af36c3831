/*
 * Command-line configuration shared by the host programs (gss-design, gss-node): the flags of
 * the whole flight configuration (control law, disturbance bound, bound rule, navigation,
 * validity region, fix age, cycle counts), their parsing and validation with messages that
 * name the flag, and the names of the C enums for the Python side (gss-design --names).
 * Host code (stdio allowed), not flight code.
 */
#ifndef GSS_CLI_H
#define GSS_CLI_H

#include <stdio.h>

#include "gss_flight.h"

/** A program-specific option: --name (a value unless is_switch). */
typedef struct {
    const char *name;   /**< e.g. "--lcm-url" */
    int is_switch;      /**< 1: takes no value */
    const char **value; /**< receives the value (options with a value) */
    int *present;       /**< set to 1 when given (may be NULL) */
} gss_cli_option_t;

/** Exit statuses of the host programs (docs/tools.md): 0 ok, 1 rejected, 2 bad input. */
#define GSS_EXIT_REJECTED 1
#define GSS_EXIT_USAGE 2

/** Help lines of the shared flags, with units and the defaults in cfg. */
void gss_cli_print_common_help(FILE *out, const gss_flight_config_t *cfg);

/**
 * Parse argv into cfg (defaults must be filled first) and the extra options.
 * --flag value and --flag=value are both accepted. *help is set for --help/-h. When
 * --max-fix-age-s is not given it becomes one period of the configured T.
 * @return 0, or GSS_EXIT_USAGE after printing a message naming the bad flag to stderr.
 */
int gss_cli_parse(const char *prog, int argc, char **argv, gss_flight_config_t *cfg, const gss_cli_option_t *extra,
                  size_t n_extra, int *help);

/** Parse a finite number for flag; prints the error. @return 1 on success. */
int gss_cli_number(const char *prog, const char *flag, const char *text, double *out);

/** Parse a count, a whole number in 0..UINT_MAX (its own range is the caller's); prints the
 *  error. @return 1 on success. */
int gss_cli_count(const char *prog, const char *flag, const char *text, unsigned int *out);

/** Print why gss_flight_init failed, naming the flag where a field is at fault: the first flag of
 *  the status whose value in cfg is outside its declared range, else the rules beyond the ranges
 *  of the status's flags (gss_params.h); f (may be NULL) is the flight state init left, for the
 *  spectral radius of an unstable sampled loop.
 *  @return the exit status: GSS_EXIT_USAGE for a configuration code, else GSS_EXIT_REJECTED. */
int gss_cli_report_init(const char *prog, gss_status_t st, const gss_flight_config_t *cfg, const gss_flight_t *f);

/** Print why gss_flight_design_load refused a blob (naming --design; a configuration code is
 *  the blob's, blob_cfg, not the command line's; may be NULL). @return GSS_EXIT_USAGE. */
int gss_cli_report_load(const char *prog, gss_status_t st, const gss_flight_config_t *blob_cfg);

/** A loaded design's configuration against the command line's: every flag must have the same
 *  value (numbers exactly). Prints the first that differs. @return 0 or GSS_EXIT_USAGE. */
int gss_cli_check_design(const char *prog, const gss_flight_config_t *cmdline, const gss_flight_config_t *design);

/** Read a design blob file (gss-design --export-design) into blob (cap bytes); prints the error
 *  naming --design. @return 0 (*len = its size), or GSS_EXIT_USAGE. */
int gss_cli_read_design(const char *prog, const char *path, uint8_t *blob, size_t cap, size_t *len);

/** Name of a bound rule as used by --method ("paper", "scaled_trace", "normalized"). */
const char *gss_cli_rule_name(gss_bound_rule_t rule);

/** The names of the C side as one JSON object on out: status names by value, modes, the
 *  degradation flags, bound rules, output names, the flags with their defaults, every flag's
 *  declaration ("params": field, kind, unit, range, status, law, help, rule, scenario key,
 *  default; gss_params.h), the version.
 *  Python reads this (generated at build time) instead of copying the names. */
void gss_cli_print_names_json(FILE *out);

#endif
