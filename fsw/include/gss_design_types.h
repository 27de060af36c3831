/**
 * @file gss_design_types.h
 * @brief The types the flight state embeds: the station model, the designed controller, the
 *        bound design, the onboard ellipsoid and the init workspace.
 *
 * Public so that the caller can own their storage (gss_flight_t holds them by value; no fsw/
 * function allocates). Their fields are read-only to the caller: the flight code fills them at
 * init and updates them each cycle. The functions that work on them are internal
 * (fsw/include/internal/) and not part of the stable API; see docs/api.md.
 */
#ifndef GSS_DESIGN_TYPES_H
#define GSS_DESIGN_TYPES_H

#include "gss_types.h"

/* ---- linear systems (gss_linalg.h) ---- */

/** Largest dense system: 21 = unknowns of a symmetric 6x6 Lyapunov equation. */
#define GSS_DENSE_MAX_N 21U
/** Largest number of right-hand sides (12 = columns of a 12x12 Pade denominator solve). */
#define GSS_DENSE_MAX_NRHS 12U

/** A square system a x = b with several right-hand sides, in caller-owned storage. */
typedef struct {
    size_t n;                                      /**< order, 1..GSS_DENSE_MAX_N */
    size_t nrhs;                                   /**< right-hand sides, 1..MAX_NRHS */
    double a[GSS_DENSE_MAX_N][GSS_DENSE_MAX_N];    /**< matrix, destroyed */
    double b[GSS_DENSE_MAX_N][GSS_DENSE_MAX_NRHS]; /**< rhs in, solution out */
} gss_dense_t;

/* ---- matrix functions (gss_matfun.h) ---- */

/** Largest order of a general matrix here: 12 = the Van Loan block of a 6x6 system. */
#define GSS_MATN_MAX 12U

/** Square matrix of order n <= GSS_MATN_MAX, row-major, entries beyond n unused. */
typedef struct {
    size_t n;
    double m[GSS_MATN_MAX][GSS_MATN_MAX];
} gss_matn_t;

/** Scratch for the functions of this module. Contents are meaningless between calls. */
typedef struct {
    gss_matn_t t[8];
    gss_dense_t dense;
} gss_matfun_work_t;

/* ---- station model (gss_geo.h) ---- */

/** The model at one station point. Filled by gss_geo_init; read-only afterwards. */
typedef struct {
    double mu_km3ps2;        /**< gravitational parameter, km^3/s^2 */
    double rate_radps;       /**< Earth rotation rate eps, rad/s */
    double r_s_km;           /**< station radius (mu/eps^2)^(1/3), km */
    double lambda_deg;       /**< station longitude, deg east */
    gss_vec3_t r_station_km; /**< station point r_S, Greenwich frame, km */
    gss_mat3_t a_tilde;      /**< A~ of eq. (7), 1/s^2 */
    gss_mat3_t a_under;      /**< A_ of eq. (7), 1/s */
    gss_mat6_t a;            /**< A of eq. (7) */
    gss_mat36_t b_t;         /**< B^T = [0 I] (B of eq. 7 is 6x3) */
} gss_geo_model_t;

/* ---- control law (gss_control.h) ---- */

/** Accepted range of alpha: the interval over which seed 000 claims robustness
 *  (eq. 21) and over which the tests verify the continuous loop is Hurwitz. */
#define GSS_ALPHA_MIN 0.8
#define GSS_ALPHA_MAX 1.2

/** Configuration of the control law (ground-set, validated at init). The disturbance bound q
 *  belongs to the bounds: gss_flight_config_t.q_kmps2. */
typedef struct {
    double lambda_deg; /**< station longitude, deg east, |lambda| <= 180 (paper: 45) */
    double s_per_s[3]; /**< kinematic gains s_ii, 1/s, > 0 (paper: 5e-4, 2e-4, 1.5e-4) */
    double tau_s;      /**< dynamic-loop time constant tau, s, > 0 (paper: 2500) */
    double alpha;      /**< model-knowledge factor, [GSS_ALPHA_MIN, GSS_ALPHA_MAX] (1) */
    double period_s;   /**< control period T, s, > 0 (default 60) */
    double umax_kmps2; /**< thrust acceleration limit, km/s^2, > 0 */
} gss_ctrl_config_t;

/** Default period, s: ~1/40 of the fastest closed-loop time constant (1/5e-4 = 2000 s). */
#define GSS_DEFAULT_PERIOD_S 60.0
/** Default q, km/s^2: the sum of the largest unmodelled accelerations at GEO — Moon
 *  ~7.3e-9, Sun ~3.4e-9, J2 ~8.3e-9 (3/2 J2 mu R_E^2 / r^4), SRP ~1e-10 — rounded up. */
#define GSS_DEFAULT_Q_KMPS2 2.0e-8
/** Default thrust limit, km/s^2 (0.1 m/s^2): leaves the paper's transient from
 *  Z0 = (100, 200, 300, 0, 0, 0) unsaturated (peak |U| = 1.78e-5 km/s^2, at t = 0). */
#define GSS_DEFAULT_UMAX_KMPS2 1.0e-4

/** Designed controller: configuration and everything derived from it at init. */
typedef struct {
    gss_ctrl_config_t cfg;  /**< validated copy */
    gss_geo_model_t model;  /**< model at the station point */
    gss_mat36_t k;          /**< gain K, U = K Z */
    gss_mat6_t a_c;         /**< continuous closed loop A_C(alpha) */
    gss_mat6_t e_at;        /**< open-loop transition e^{AT} */
    gss_mat6_t int_e_as;    /**< int_0^T e^{As} ds, s */
    gss_mat6_t phi;         /**< sampled closed loop Phi */
    double spectral_radius; /**< rho(Phi) < 1 */
    int ready;              /**< 1 after a successful gss_ctrl_init, else 0 */
} gss_ctrl_t;

/* ---- bounds (gss_bound_design.h, gss_ellipsoid.h) ---- */

/** Output directions of the bounds, in this order (unsigned: they index arrays). */
#define GSS_OUT_X 0U
#define GSS_OUT_Y 1U
#define GSS_OUT_Z 2U
#define GSS_OUT_VX 3U
#define GSS_OUT_VY 4U
#define GSS_OUT_VZ 5U
#define GSS_OUT_LON 6U
#define GSS_OUT_LAT 7U
#define GSS_OUT_RADIUS 8U
#define GSS_BOUND_OUTPUTS 9U

/** Rule that defines the single onboard ellipsoid. */
typedef enum {
    GSS_BOUND_PAPER = 0,
    GSS_BOUND_SCALED_TRACE = 1,
    GSS_BOUND_NORMALIZED = 2,
    GSS_BOUND_RULES = 3
} gss_bound_rule_t;

/** Bound on the steps of any limit iteration (T = 1 s needs ~3e5 for these loops). */
#define GSS_BOUND_MAX_STEPS 2000000UL
/** Default beta: weight of velocities relative to positions in GSS_BOUND_NORMALIZED. */
#define GSS_BOUND_DEFAULT_VEL_WEIGHT 0.1

/** Bound configuration. */
typedef struct {
    gss_bound_rule_t rule;    /**< rule of the single onboard ellipsoid (default NORMALIZED) */
    double rate_weight_radps; /**< w of SCALED_TRACE, rad/s; <= 0 selects the default */
    double vel_weight;        /**< beta of NORMALIZED, > 0 (default 0.1) */
} gss_bound_config_t;

/** Everything computed at init from the designed controller (read-only afterwards). */
typedef struct {
    gss_bound_config_t cfg;
    double q_eff_kmps2;                         /**< disturbance bound the design covers, km/s^2
                                                  (the flight's q_eff, gss_budget.h) */
    double period_s;                            /**< T, s */
    gss_mat6_t phi;                             /**< sampled closed loop */
    gss_mat6_t q_d;                             /**< one-step disturbance shape q^2 T G_T (inflated) */
    gss_vec6_t out_dir[GSS_BOUND_OUTPUTS];      /**< output directions (per km, per km/s) */
    double weight[GSS_BOUND_RULES][6];          /**< diagonal trace weights of each rule */
    double qd_trace[GSS_BOUND_RULES];           /**< tr_w Q_d per rule (constant, used each step) */
    double limit_trace[GSS_BOUND_RULES];        /**< tr_w of each rule's limit (idem) */
    gss_mat6_t limit[GSS_BOUND_RULES];          /**< sound steady-state shape of each rule */
    gss_mat6_t tight_limit[GSS_BOUND_OUTPUTS];  /**< direction-tight limit S_l per output */
    double tight_support[GSS_BOUND_OUTPUTS];    /**< sqrt(l^T S_l l): its bound along l */
    unsigned long limit_steps[GSS_BOUND_RULES]; /**< steps each limit took */
    unsigned long tight_steps;                  /**< steps of the direction-tight pass */
    double tail_eps_max;                        /**< largest tail factor eps applied */
    double r_s_km;                              /**< station radius (geographic outputs), km */
    int ready;                                  /**< 1 after a successful design */
} gss_bound_design_t;

/** Per-step state of the onboard bound: Z is in E(center, h) and in every E(center, H_l). */
typedef struct {
    gss_vec6_t center;    /**< Z^, km and km/s */
    gss_mat6_t h;         /**< shape of the single ellipsoid of d->cfg.rule */
    gss_mat6_t transient; /**< M = Phi^k H_0 Phi^kT (accumulation-form rules, tight family) */
    unsigned long steps;  /**< predict steps since init */
    int ready;            /**< 1 while the bound is valid */
} gss_ellipsoid_t;

/** Bounds of every output, centre +- half-width. */
typedef struct {
    double center[GSS_BOUND_OUTPUTS];           /**< l^T Z^ */
    double half_width[GSS_BOUND_OUTPUTS];       /**< single ellipsoid: sqrt(l^T h l) */
    double tight_half_width[GSS_BOUND_OUTPUTS]; /**< tight family: sqrt(l^T M l) + sqrt(l^T S_l l) */
} gss_bound_outputs_t;

/* ---- onboard orbit model and station keeping in a box (gss_orbit.h, gss_sk.h) ---- */

/** Largest degree and order of the onboard gravity field. */
#define GSS_FIELD_MAX_DEGREE 4U

/** The onboard force model (gss_orbit.h): Earth's field, the analytic Sun and Moon, SRP with
 *  the conical shadow, in the Greenwich frame. Ground-set; validated at init. */
typedef struct {
    double gm_km3ps2;    /**< the field's GM, km^3/s^2 (EGM96 398600.4415) */
    double radius_km;    /**< the field's reference radius, km (EGM96 6378.1363) */
    unsigned int degree; /**< degree = order of the field, 0 (central) .. GSS_FIELD_MAX_DEGREE */
    double c[GSS_FIELD_MAX_DEGREE + 1U][GSS_FIELD_MAX_DEGREE + 1U]; /**< unnormalized C_nm (C_00 = 1) */
    double s[GSS_FIELD_MAX_DEGREE + 1U][GSS_FIELD_MAX_DEGREE + 1U]; /**< unnormalized S_nm */
    double rate_radps;                                              /**< Earth's rotation rate eps, rad/s */
    double theta0_rad;   /**< Greenwich angle at t = 0, rad: theta(t) = theta0 + eps t */
    double jd0_tt;       /**< Julian date (TT) at t = 0, days */
    int sun;             /**< 1: the Sun's third-body term */
    int moon;            /**< 1: the Moon's third-body term */
    double srp_k_km3ps2; /**< SRP constant 1e-3 P C_R (A/m) AU^2, km^3/s^2 (0: no SRP) */
} gss_orbit_model_t;

/** Control laws of the flight software. */
typedef enum {
    GSS_LAW_PAPER = 0, /**< eq. (22) about the station point (the paper's law) */
    GSS_LAW_BOX = 1    /**< eq. (22) about a reference flown onboard by the box-keeping plan */
} gss_law_t;

/** Number of laws (a new law: its value here, its name in cli/gss_cli.c, its cases in gss_law.c). */
#define GSS_LAW_COUNT 2U

/** Box keeping (gss_sk.h): the allocated box and the plan that keeps the reference in it. */
typedef struct {
    gss_law_t law;           /**< GSS_LAW_PAPER (default) or GSS_LAW_BOX */
    gss_orbit_model_t model; /**< the onboard model the reference flies in */
    double box_lon_deg;      /**< allocated half-width in longitude, deg, (0, 1] */
    double box_lat_deg;      /**< allocated half-width in latitude, deg, (0, 1] */
    double plan_fraction;    /**< the plan's thrust limit as a fraction of umax, (0, 1) */
    double ecc_radius;       /**< target radius of the sun-pointing eccentricity circle, >= 0 */
    double ecc_tolerance;    /**< eccentricity error that starts a pure eccentricity pair, > 0 */
    double lon_window_deg;   /**< half-width of the mean-longitude window, deg, > 0 */
    double incl_cycle_days;  /**< days between inclination corrections, [1, 365] */
    double incl_max_deg;     /**< inclination that starts a correction early, deg, > 0 */
    double lon_accel_radps2; /**< mean longitude acceleration the plan expects, rad/s^2
                                    (0: from the onboard field at the station) */
} gss_sk_config_t;

/** A firing arc the plan has committed to: thrust `accel_kmps2` along `axis` (0 radial,
 *  1 east, 2 north of the station) over [t_start_s, t_end_s]. */
typedef struct {
    double t_start_s;
    double t_end_s;
    double accel_kmps2; /**< signed */
    unsigned int axis;
    int active;
} gss_sk_arc_t;

/** Synchronous elements the plan averages over a day (gss_sk.h). */
#define GSS_SK_ELEMENTS 6U

/** Number of arcs the plan can hold at once (a north-south arc and an east-west pair). */
#define GSS_SK_ARCS 3U

/** State of the box-keeping plan and its reference (caller-owned inside gss_flight_t; its
 *  configuration is gss_flight_config_t's sk, passed to every call that needs it). */
typedef struct {
    double r_station_km[3]; /**< the station at the onboard field's radial equilibrium, km */
    double r_s_km;          /**< its radius, km */
    double lambda_rad;      /**< the station's longitude, rad */
    double cos_lambda;      /**< its cosine and sine */
    double sin_lambda;
    double lon_accel_radps2;    /**< the mean longitude acceleration the plan uses, rad/s^2 */
    double plan_umax_kmps2;     /**< the plan's thrust limit, km/s^2 */
    gss_vec6_t ref;             /**< reference state (r, v) in the Greenwich frame, km, km/s */
    double ref_t_s;             /**< its time, s */
    gss_vec3_t plan_kmps2;      /**< the plan's command over the period from ref_t_s */
    double plan_local_kmps2[3]; /**< the same along the station's radial, east, north */
    gss_sk_arc_t arc[GSS_SK_ARCS];
    double thrust_effect[GSS_SK_ELEMENTS]; /**< what the plan's thrust did to the elements
                                                (L, D, e_x, e_y, i_x, i_y) since the start */
    double sum[GSS_SK_ELEMENTS];           /**< this day's sums of the thrust-free elements */
    double sum_t_s;                        /**< ... and of their times */
    unsigned long samples;                 /**< samples in this day's sums */
    double block_start_s;                  /**< start of this day */
    double mean[GSS_SK_ELEMENTS];          /**< thrust-free daily means of the last complete day */
    double mean_t_s;                       /**< their mean time */
    double mean_dt_s;                      /**< from the day before's mean time */
    double rate[GSS_SK_ELEMENTS];          /**< their rates from the day before (0 until two days) */
    unsigned int days;                     /**< complete days averaged (saturates at 2) */
    double incl_goal[2];                   /**< the inclination the current correction aims at, rad */
    double incl_dir[2];                    /**< direction of the year's predicted inclination drift */
    double incl_cross_centre;              /**< centre of its predicted swing across that direction, rad */
    double incl_last_t_s;                  /**< time of the last correction's start, s */
    int incl_active;                       /**< 1 while a correction is flying */
    int incl_started;                      /**< 1 after the first correction */
    int incl_cross_fixed;                  /**< 1: the correction also sets i across the drift */
    double u_rad;                          /**< the reference's right ascension at ref_t_s, rad */
    int ready;                             /**< 1 while a reference is flying */
} gss_sk_t;

#endif /* GSS_DESIGN_TYPES_H */
