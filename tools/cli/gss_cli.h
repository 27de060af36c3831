/*
 * Command-line configuration shared by the host programs (gss-design, gss-node): the
 * control-law and bound flags, their parsing and validation with messages that name the
 * flag. Host code (stdio allowed), not flight code.
 */
#ifndef GSS_CLI_H
#define GSS_CLI_H

#include <stdio.h>

#include "gss_bounds.h"

/** A program-specific option: --name (a value unless is_switch). */
typedef struct {
    const char *name;         /**< e.g. "--lcm-url" */
    int is_switch;            /**< 1: takes no value */
    const char **value;       /**< receives the value (options with a value) */
    int *present;             /**< set to 1 when given (may be NULL) */
} gss_cli_option_t;

/** Exit statuses of the host programs. */
#define GSS_EXIT_REJECTED 1
#define GSS_EXIT_USAGE 2

/** Help lines of the shared flags, with units and the defaults in cfg/bcfg. */
void gss_cli_print_common_help(FILE *out, const gss_ctrl_config_t *cfg, const gss_bound_config_t *bcfg);

/**
 * Parse argv into cfg/bcfg (defaults must be filled first) and the extra options.
 * --flag value and --flag=value are both accepted. *help is set for --help/-h.
 * @return 0, or GSS_EXIT_USAGE after printing a message naming the bad flag to stderr.
 */
int gss_cli_parse(const char *prog, int argc, char **argv, gss_ctrl_config_t *cfg,
                  gss_bound_config_t *bcfg, const gss_cli_option_t *extra, size_t n_extra, int *help);

/** Parse a finite number for flag; prints the error. @return 1 on success. */
int gss_cli_number(const char *prog, const char *flag, const char *text, double *out);

/** Validate cfg; on failure print "PROG: FLAG: RULE (status NAME)". @return 0 or GSS_EXIT_USAGE. */
int gss_cli_validate(const char *prog, const gss_ctrl_config_t *cfg);

/** Name of a bound rule as used by --method ("paper", "scaled_trace", "normalized"). */
const char *gss_cli_rule_name(gss_bound_rule_t rule);

#endif
