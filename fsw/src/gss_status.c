/* Status names; see gss_types.h. */
#include "gss_types.h"

const char *gss_status_name(gss_status_t status)
{
    const char *name = "unknown";
    switch (status) {
    case GSS_OK:
        name = "ok";
        break;
    case GSS_EBADARG:
        name = "bad_argument";
        break;
    case GSS_ENONFINITE:
        name = "non_finite";
        break;
    case GSS_ESINGULAR:
        name = "singular";
        break;
    case GSS_ENOTPD:
        name = "not_positive_definite";
        break;
    case GSS_ENOCONV:
        name = "no_convergence";
        break;
    case GSS_EUNSTABLE:
        name = "unstable";
        break;
    case GSS_ETIME:
        name = "time_not_increasing";
        break;
    case GSS_ESTALE:
        name = "stale_fix";
        break;
    case GSS_ERANGE:
        name = "outside_validity_region";
        break;
    case GSS_ECFG_LAMBDA:
        name = "bad_lambda";
        break;
    case GSS_ECFG_S:
        name = "bad_s";
        break;
    case GSS_ECFG_TAU:
        name = "bad_tau";
        break;
    case GSS_ECFG_ALPHA:
        name = "bad_alpha";
        break;
    case GSS_ECFG_PERIOD:
        name = "bad_period";
        break;
    case GSS_ECFG_Q:
        name = "bad_q";
        break;
    case GSS_ECFG_NAV:
        name = "bad_nav_error";
        break;
    case GSS_ECFG_REGION:
        name = "bad_region";
        break;
    case GSS_ECFG_FIX_AGE:
        name = "bad_fix_age";
        break;
    case GSS_ECFG_CYCLES:
        name = "bad_cycles";
        break;
    case GSS_ECFG_BOX:
        name = "bad_box_config";
        break;
    case GSS_ECFG_UMAX:
        name = "bad_umax";
        break;
    case GSS_EDESIGN:
        name = "bad_design";
        break;
    case GSS_EINCONSISTENT:
        name = "inconsistent_fix";
        break;
    default:
        break;
    }
    return name;
}
