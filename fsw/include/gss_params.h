/**
 * @file gss_params.h
 * @brief Every configuration parameter of gss_flight_config_t that a ground tool, the node or a
 *        scenario may set, declared once: its flag, its field, its kind, its unit, its range, the
 *        status code of a value outside it, the law that reads it, what it is and any rule beyond
 *        the range, and where a SIL scenario sets it.
 *
 * The flight software validates each field against this declaration (gss_flight_config_validate,
 * gss_ctrl_config_validate, gss_sk_config_validate expand the lists below); the command line
 * (cli/gss_cli.c) builds its flags, its help and its messages from it; `gss-design --names`
 * prints it (the "params" list), and the Python side (gsscommon/names.py, the scenario schema,
 * the runner's flags) reads that. The default of each field is gss_flight_config_default's.
 *
 * Each list entry is X(flag, field, kind, unit, lo, hi, lo_open, status, law, help, rule, scenario):
 *   flag      the command-line flag without "--"
 *   field     the field, relative to the list's structure (see each list)
 *   kind      NUMBER (a double), TRIPLE (double[3], each element), COUNT (unsigned int),
 *             RULE (gss_bound_rule_t by name), LAW (gss_law_t by name)
 *   unit      the unit of the value ("" for none)
 *   lo, hi    the range: lo < x (lo_open = 1) or lo <= x (0), and x <= hi; every value finite
 *   status    the code gss_flight_config_validate returns for a value outside the range
 *   law       GSS_PARAM_ANY_LAW, or GSS_PARAM_BOX_LAW when only the box law reads the field
 *   help      what the field is
 *   rule      the rule beyond the range, as "must be <rule>" reads ("" when the range says all)
 *   scenario  the SIL scenario's key that sets it ("" when none does)
 * Adding a parameter: its entry here, its field in gss_flight_config_t with its default in the
 * default function; the flags, messages, --names, the scenario schema and the node's command line
 * follow (CONTRIBUTING.md, "Adding a configuration parameter").
 */
#ifndef GSS_PARAMS_H
#define GSS_PARAMS_H

#include <float.h>

#include "gss_design_types.h"

/** Which law reads a parameter (entries' law column). */
#define GSS_PARAM_ANY_LAW 0
#define GSS_PARAM_BOX_LAW 1

/** Upper limits far above any GEO case and below where the validity region's arithmetic breaks
 *  (the one-period reach of a region grows with q and umax): q at most 1e-3 km/s^2 (the largest
 *  natural perturbation at GEO is the Moon's, ~7e-9), umax at most 1e-2 (chemical station
 *  keeping commands ~1e-5). */
#define GSS_PARAM_Q_MAX_KMPS2 1e-3
#define GSS_PARAM_UMAX_MAX_KMPS2 1e-2

/** The largest count a COUNT parameter may have (its hi): unsigned int's range on every target. */
#define GSS_PARAM_COUNT_MAX 4294967295.0

/** The gains of eq. (22) (fields s_per_s, tau_s, alpha of gss_ctrl_config_t). */
/* cppcheck-suppress misra-c2012-20.7 ; D6 an X-macro list: X is a macro, the columns initializers */
#define GSS_PARAMS_GAINS(X, o)                                                                                         \
    X((o), "s", s_per_s, TRIPLE, "1/s", 0.0, DBL_MAX, 1, GSS_ECFG_S, GSS_PARAM_ANY_LAW,                                \
      "kinematic gains s_11,s_22,s_33", "", "control.s_per_s")                                                         \
    X((o), "tau-s", tau_s, NUMBER, "s", 0.0, DBL_MAX, 1, GSS_ECFG_TAU, GSS_PARAM_ANY_LAW,                              \
      "dynamic-loop time constant tau", "", "control.tau_s")                                                           \
    X((o), "alpha", alpha, NUMBER, "", GSS_ALPHA_MIN, GSS_ALPHA_MAX, 0, GSS_ECFG_ALPHA, GSS_PARAM_ANY_LAW,             \
      "model-knowledge factor (the paper's robustness interval)", "", "control.alpha")

/** The control law's parameters (fields of gss_ctrl_config_t, the flight's cfg.ctrl). */
/* cppcheck-suppress misra-c2012-20.7 ; D6 an X-macro list: X is a macro, the columns initializers */
#define GSS_PARAMS_CTRL(X, o)                                                                                          \
    X((o), "lambda-deg", lambda_deg, NUMBER, "deg", -180.0, 180.0, 0, GSS_ECFG_LAMBDA, GSS_PARAM_ANY_LAW,              \
      "station longitude, deg east", "", "control.lambda_deg")                                                         \
    GSS_PARAMS_GAINS(X, (o))                                                                                           \
    X((o), "period-s", period_s, NUMBER, "s", 0.0, DBL_MAX, 1, GSS_ECFG_PERIOD, GSS_PARAM_ANY_LAW,                     \
      "control period T (zero-order hold)", "", "control.period_s")                                                    \
    X((o), "umax-kmps2", umax_kmps2, NUMBER, "km/s^2", 0.0, GSS_PARAM_UMAX_MAX_KMPS2, 1, GSS_ECFG_UMAX,                \
      GSS_PARAM_ANY_LAW, "thrust acceleration limit", "", "control.umax_kmps2")

/** The flight step's own parameters (fields of gss_flight_config_t). */
/* cppcheck-suppress misra-c2012-20.7 ; D6 an X-macro list: X is a macro, the columns initializers */
#define GSS_PARAMS_FLIGHT(X, o)                                                                                        \
    X((o), "q-kmps2", q_kmps2, NUMBER, "km/s^2", 0.0, GSS_PARAM_Q_MAX_KMPS2, 1, GSS_ECFG_Q, GSS_PARAM_ANY_LAW,         \
      "disturbance acceleration bound q (the bound is designed for q_eff >= q)", "", "control.q_kmps2")                \
    X((o), "method", bound.rule, RULE, "", 0.0, 2.0, 0, GSS_EBADARG, GSS_PARAM_ANY_LAW,                                \
      "onboard bound rule: normalized, scaled_trace or paper", "", "control.method")                                   \
    X((o), "nav-pos-err-km", nav_pos_err_km, NUMBER, "km", 0.0, DBL_MAX, 1, GSS_ECFG_NAV, GSS_PARAM_ANY_LAW,           \
      "navigation position error bound", "", "navigation.pos_err_km")                                                  \
    X((o), "nav-vel-err-kmps", nav_vel_err_kmps, NUMBER, "km/s", 0.0, DBL_MAX, 1, GSS_ECFG_NAV, GSS_PARAM_ANY_LAW,     \
      "navigation velocity error bound", "", "navigation.vel_err_kmps")                                                \
    X((o), "max-dev-pos-km", max_dev_pos_km, NUMBER, "km", 0.0, DBL_MAX, 1, GSS_ECFG_REGION, GSS_PARAM_ANY_LAW,        \
      "validity region |X| <= X (its linearization error joins q_eff)",                                                \
      "below r_S / 2 (21,082 km) with its one-period reach (it grows with q, umax, T, the gains), and holding "        \
      "the steady guaranteed set (sqrt(tr H_XX), gss-design's checks.set_pos_km: it grows with q and the "             \
      "navigation errors)",                                                                                            \
      "flight.max_dev_pos_km")                                                                                         \
    X((o), "max-dev-vel-kmps", max_dev_vel_kmps, NUMBER, "km/s", 0.0, DBL_MAX, 1, GSS_ECFG_REGION, GSS_PARAM_ANY_LAW,  \
      "validity region |V| <= X", "", "flight.max_dev_vel_kmps")                                                       \
    X((o), "max-fix-age-s", max_fix_age_s, NUMBER, "s", 0.0, DBL_MAX, 0, GSS_ECFG_FIX_AGE, GSS_PARAM_ANY_LAW,          \
      "oldest usable navigation fix (default: one period; its cost joins q_eff)",                                      \
      "within [0, T] (one control period), and 0 under the box law (current fixes only)", "flight.max_fix_age_s")

/** The mode machine's counts and the law (fields of gss_flight_config_t), validated after the
 *  fix age's rule (max_fix_age_s <= T). */
/* cppcheck-suppress misra-c2012-20.7 ; D6 an X-macro list: X is a macro, the columns initializers */
#define GSS_PARAMS_MODES(X, o)                                                                                         \
    X((o), "max-propagated-cycles", max_propagated_cycles, COUNT, "cycles", 1.0, (double)GSS_FLIGHT_MAX_PROPAGATED, 0, \
      GSS_ECFG_CYCLES, GSS_PARAM_ANY_LAW, "cycles without a usable fix before SAFE", "",                               \
      "flight.max_propagated_cycles")                                                                                  \
    X((o), "safe-exit-cycles", safe_exit_good_cycles, COUNT, "cycles", 1.0, GSS_PARAM_COUNT_MAX, 0, GSS_ECFG_CYCLES,   \
      GSS_PARAM_ANY_LAW, "consecutive usable fixes to leave SAFE", "", "flight.safe_exit_cycles")                      \
    X((o), "q-adapt-max", q_adapt_max, NUMBER, "", 1.0, 1e4, 0, GSS_ECFG_Q, GSS_PARAM_ANY_LAW,                         \
      "the most the self-check may raise q by when fixes falsify it (1: never)",                                       \
      "small enough that the steady set at q_eff + (q-adapt-max - 1) q fits the validity region",                      \
      "flight.q_adapt_max")                                                                                            \
    X((o), "adapt-window-cycles", adapt_window_cycles, COUNT, "cycles", 1.0, GSS_PARAM_COUNT_MAX, 0, GSS_ECFG_CYCLES,  \
      GSS_PARAM_ANY_LAW, "consistent fixes before a raised q is halved (and a falsified ceiling trusted)", "",         \
      "flight.adapt_window_cycles")                                                                                    \
    X((o), "law", sk.law, LAW, "", 0.0, (double)GSS_LAW_COUNT - 1.0, 0, GSS_ECFG_BOX, GSS_PARAM_ANY_LAW,               \
      "control law: paper (about the station) or box (about the onboard reference)", "", "control.law")

/** The box law's parameters (fields of gss_sk_config_t, the flight's cfg.sk; read only when
 *  sk.law = GSS_LAW_BOX). */
/* cppcheck-suppress misra-c2012-20.7 ; D6 an X-macro list: X is a macro, the columns initializers */
#define GSS_PARAMS_BOX(X, o)                                                                                           \
    X((o), "box-lon-deg", box_lon_deg, NUMBER, "deg", 1e-4, 1.0, 0, GSS_ECFG_BOX, GSS_PARAM_BOX_LAW,                   \
      "allocated longitude half-width",                                                                                \
      "at least the plan's footprint, 2 ecc_radius (as deg) + lon_window + 0.006 deg", "control.box_lon_deg")          \
    X((o), "box-lat-deg", box_lat_deg, NUMBER, "deg", 1e-4, 1.0, 0, GSS_ECFG_BOX, GSS_PARAM_BOX_LAW,                   \
      "allocated latitude half-width", "at least the plan's inclination dead band, incl-max-deg",                      \
      "control.box_lat_deg")                                                                                           \
    X((o), "lon-window-deg", lon_window_deg, NUMBER, "deg", 1e-5, 1.0, 0, GSS_ECFG_BOX, GSS_PARAM_BOX_LAW,             \
      "half-width of the plan's mean-longitude window", "", "control.lon_window_deg")                                  \
    X((o), "ecc-radius", ecc_radius, NUMBER, "", 0.0, 1e-2, 0, GSS_ECFG_BOX, GSS_PARAM_BOX_LAW,                        \
      "radius of the plan's eccentricity target circle", "", "control.ecc_radius")                                     \
    X((o), "plan-fraction", plan_fraction, NUMBER, "", 0.01, 0.99, 0, GSS_ECFG_BOX, GSS_PARAM_BOX_LAW,                 \
      "share of the thrust limit the plan's arcs may use (the rest is the tracking law's)", "",                        \
      "control.plan_fraction")                                                                                         \
    X((o), "ecc-tolerance", ecc_tolerance, NUMBER, "", 1e-7, 1e-2, 0, GSS_ECFG_BOX, GSS_PARAM_BOX_LAW,                 \
      "eccentricity error that starts a correcting pair of arcs", "", "control.ecc_tolerance")                         \
    X((o), "incl-cycle-days", incl_cycle_days, NUMBER, "days", 1.0, 365.0, 0, GSS_ECFG_BOX, GSS_PARAM_BOX_LAW,         \
      "period of the inclination corrections (13.66: the lunar sweep averages out)", "", "control.incl_cycle_days")    \
    X((o), "incl-max-deg", incl_max_deg, NUMBER, "deg", 1e-4, 1.0, 0, GSS_ECFG_BOX, GSS_PARAM_BOX_LAW,                 \
      "inclination beyond which a correction also nulls the cross component", "", "control.incl_max_deg")              \
    X((o), "lon-accel-radps2", lon_accel_radps2, NUMBER, "rad/s^2", -1e-12, 1e-12, 0, GSS_ECFG_BOX, GSS_PARAM_BOX_LAW, \
      "longitude acceleration the plan assumes (0: the onboard field's at the station)", "",                           \
      "control.lon_accel_radps2")

/** The box law's onboard model's parameters (fields of gss_orbit_model_t, the flight's
 *  cfg.sk.model; the epoch's range is that of the analytic Sun and Moon series, gss_orbit.h). */
/* cppcheck-suppress misra-c2012-20.7 ; D6 an X-macro list: X is a macro, the columns initializers */
#define GSS_PARAMS_MODEL(X, o)                                                                                         \
    X((o), "epoch-jd-tt", jd0_tt, NUMBER, "days (JD, TT)", 2415020.0, 2488070.0, 0, GSS_ECFG_BOX, GSS_PARAM_BOX_LAW,   \
      "Julian date (TT) at t = 0 (1900..2100)", "", "epoch")                                                           \
    X((o), "theta0-rad", theta0_rad, NUMBER, "rad", -100.0, 100.0, 0, GSS_ECFG_BOX, GSS_PARAM_BOX_LAW,                 \
      "Greenwich angle at t = 0", "", "epoch")                                                                         \
    X((o), "srp-k-km3ps2", srp_k_km3ps2, NUMBER, "km^3/s^2", 0.0, DBL_MAX, 0, GSS_ECFG_BOX, GSS_PARAM_BOX_LAW,         \
      "SRP constant 1e-3 P C_R (A/m) AU^2 (0: none)", "", "forces.cr / forces.area_to_mass_m2pkg")

#endif /* GSS_PARAMS_H */
