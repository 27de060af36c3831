/* The range checks of the parameter declarations; see gss_param_check.h and gss_params.h. */
#include "gss_param_check.h"

#include "gss_linalg.h"

static int number_ok(double x, double lo, double hi, int lo_open)
{
    int ok = 0;
    if (gss_isfinite(x) && (x <= hi)) {
        if ((x > lo) || ((lo_open == 0) && (x >= lo))) {
            ok = 1;
        }
    }
    return ok;
}

gss_status_t gss_param_check_NUMBER(gss_status_t st, double x, double lo, double hi, int lo_open, gss_status_t bad)
{
    gss_status_t out = st;
    if ((st == GSS_OK) && (number_ok(x, lo, hi, lo_open) == 0)) {
        out = bad;
    }
    return out;
}

gss_status_t gss_param_check_TRIPLE(gss_status_t st, const double x[3], double lo, double hi, int lo_open,
                                    gss_status_t bad)
{
    gss_status_t out = st;
    size_t i;
    for (i = 0U; (i < 3U) && (out == GSS_OK); ++i) {
        out = gss_param_check_NUMBER(out, x[i], lo, hi, lo_open, bad);
    }
    return out;
}

gss_status_t gss_param_check_COUNT(gss_status_t st, unsigned int x, double lo, double hi, int lo_open, gss_status_t bad)
{
    (void)lo_open;
    return gss_param_check_NUMBER(st, (double)x, lo, hi, 0, bad);
}

gss_status_t gss_param_check_RULE(gss_status_t st, gss_bound_rule_t x, double lo, double hi, int lo_open,
                                  gss_status_t bad)
{
    (void)x;
    (void)lo;
    (void)hi;
    (void)lo_open;
    (void)bad;
    return st;
}

gss_status_t gss_param_check_LAW(gss_status_t st, gss_law_t x, double lo, double hi, int lo_open, gss_status_t bad)
{
    (void)x;
    (void)lo;
    (void)hi;
    (void)lo_open;
    (void)bad;
    return st;
}
