/**
 * @file gss_param_check.h
 * @brief The range check of gss_params.h's declarations: GSS_PARAM_CHECK(o, ...) is one list
 *        entry's check of (o)->field, chained through st so that the first field out of range
 *        gives the status (each validator writes `gss_status_t st = ...; GSS_PARAMS_X(
 *        GSS_PARAM_CHECK, cfg)`). RULE and LAW fields are checked where they are used (the bound
 *        design; gss_sk_config_validate), their check here passes st on.
 */
#ifndef GSS_PARAM_CHECK_H
#define GSS_PARAM_CHECK_H

#include "gss_params.h"

/* cppcheck-suppress misra-c2012-20.10 ; D6 the kind column names its check function */
/* cppcheck-suppress misra-c2012-20.7 ; D6 field is a member name, not an operand */
#define GSS_PARAM_CHECK(o, flag, field, kind, unit, lo, hi, lo_open, status, law, help, rule, scenario)                \
    st = gss_param_check_##kind(st, (o)->field, (lo), (hi), (lo_open), (status));

/** st when st is not GSS_OK; else GSS_OK when x is finite, above lo (lo_open) or at least lo, and
 *  at most hi; else bad. */
gss_status_t gss_param_check_NUMBER(gss_status_t st, double x, double lo, double hi, int lo_open, gss_status_t bad);

/** The same for each of x[0..2]. */
gss_status_t gss_param_check_TRIPLE(gss_status_t st, const double x[3], double lo, double hi, int lo_open,
                                    gss_status_t bad);

/** The same for a count (lo_open unused: counts are whole). */
gss_status_t gss_param_check_COUNT(gss_status_t st, unsigned int x, double lo, double hi, int lo_open,
                                   gss_status_t bad);

/** st: the bound rule is checked by the bound design (GSS_EBADARG). */
gss_status_t gss_param_check_RULE(gss_status_t st, gss_bound_rule_t x, double lo, double hi, int lo_open,
                                  gss_status_t bad);

/** st: the law is checked by gss_sk_config_validate (GSS_ECFG_BOX). */
gss_status_t gss_param_check_LAW(gss_status_t st, gss_law_t x, double lo, double hi, int lo_open, gss_status_t bad);

#endif /* GSS_PARAM_CHECK_H */
