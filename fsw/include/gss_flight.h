/**
 * @file gss_flight.h
 * @brief The flight step: one control cycle of the station-keeping software — validate the
 *        navigation fix, choose the mode, compute the command (internal/gss_control.h), update the
 *        guaranteed bound (internal/gss_ellipsoid.h) and report both.
 *
 * Time and steps: the caller passes the cycle's step counter and time and the time the fix was
 * taken (this module never reads a clock). A cycle whose step or time does not increase is
 * rejected (GSS_ETIME) and changes nothing but a counter. A cycle for step k after one for
 * step j < k - 1 means k - j - 1 periods were missed: the bound is propagated over all of them
 * (never reset), with the actuator assumed to hold the last command (see "Bound").
 *
 * Fix validation, each cycle, in this order: the navigation's own flag and finiteness
 * (GSS_ENONFINITE), the fix's age a = t_s - fix_t_s in [0, max_fix_age_s] and the fix taken no
 * earlier than the previous accepted cycle (GSS_ESTALE: the command held since then is the only
 * one the propagation knows), the
 * deviation inside the validity region |X| <= max_dev_pos_km, |V| <= max_dev_vel_kmps
 * (GSS_ERANGE). An aged fix is then brought to the cycle time under the command the actuator
 * held meanwhile, z^ = e^{Aa} z_f + int_0^a e^{As} ds B u_held (Taylor series of phi1 with the
 * remainder below 1e-20), and must be inside the region after that too. What the age adds to
 * the command error (the navigation error moved by e^{Aa}, the disturbance over the age) is
 * bounded at max_fix_age_s and added to the disturbance bound (q_age).
 *
 * Validity region. For |X| <= X* the remainder of the point-mass gravity about r_S is at most
 * 3 mu X*^2 / (r_S - X*)^4 (the third derivative of 1/rho is bounded by 6 / rho^4); that
 * acceleration (q_lin) is added to the disturbance bound. X* is the reach of one period from
 * the region (x_reach_km: started inside with the largest velocity, command and disturbance, see
 * docs/guarantee.md), so q_lin covers every state between two cycles. The region is checked on
 * the fix and, every cycle, on the whole guaranteed ellipsoid (centre plus sqrt(tr H) per block).
 *
 * Timing. Step and time must advance by one period per step: within rounding (64 ulps) the
 * bound is propagated; off by more but within 1e-3 T it restarts from the cycle's fix (the bound
 * models whole periods only); further off is GSS_ETIME.
 *
 * Modes (out->mode) and what each does:
 *  - SAFE: zero thrust, bound not guaranteed. The initial mode; entered after more than
 *    max_propagated_cycles consecutive cycles without a usable fix, when the bound update
 *    fails (a numerical fault), or on any cycle with in->thrust_inhibited (the law is not
 *    flown, so nothing is guaranteed). Left after safe_exit_good_cycles consecutive usable fixes
 *    (finite, fresh; inside the region or not): for NOMINAL, the bound restarting from the
 *    last fix (gss_ellipsoid_init_nav), or for DEGRADED (OUTSIDE) when that fix is outside.
 *  - NOMINAL: a usable fix, the command K Z, the bound predicted and guaranteed.
 *  - DEGRADED: running with a flag in out->degraded (GSS_DEG_*), which says why:
 *      PROPAGATED  no usable fix (flag, age or finiteness): the command is K Z^ from the
 *                  propagated bound centre, and the bound absorbs the command error
 *                  |K (Z^ - Z)| <= sqrt(tr K H K^T) as an extra disturbance: still guaranteed;
 *      INFLATED    the bound absorbed an extra disturbance this cycle (a propagated command,
 *                  a gap flown on the held command, or last cycle's thrust saturation):
 *                  guaranteed, but larger than the nominal bound until the transient decays;
 *      OUTSIDE     the fix, or the guaranteed set, is outside the validity region: the command
 *                  K Z is flown (the law brings the satellite back) but the bound is not
 *                  guaranteed; it restarts from the first fix back inside;
 *      SATURATED   the thrust limit was applied: this cycle's bound is reported as not
 *                  guaranteed (the law the bound assumes is not flown), and the next
 *                  prediction absorbs the deficit |u_applied - K Z_meas| so the bound is
 *                  guaranteed again from the next cycle;
 *      INCONSISTENT the fix falsified the claimed set (see "Self-check"): not guaranteed this
 *                  cycle, the bound restarts from the fix;
 *      ADAPTED     the bound covers a raised disturbance bound (q_scale > 1): guaranteed;
 *      CEILING     the fixes falsified even the ceiling q_adapt_max: not guaranteed.
 *    A cycle with no flag is NOMINAL. The command is finite in every mode (zero otherwise).
 *
 * Bound: while guaranteed (out->bound_valid), at the cycle instant the true deviation is in the
 * ellipsoid and in every interval of both families, the geographic ones for the true longitude,
 * latitude and radius, provided |f| <= q held (docs/guarantee.md lists every assumption). With a
 * navigation error e the command K (Z + e) differs from K Z by K e, an acceleration held over the
 * period: it is added to the disturbance bound,
 *   q_eff = q + ||K_x||_F e_pos + ||K_v||_F e_vel + q_lin + q_age.
 *
 * Self-check (internal/gss_check.h; docs/guarantee.md, "The claim and its monitoring"). Every
 * usable fix of a cycle whose bound continues is tested against the bound brought to this cycle,
 * grown by the fix's own error set N (the navigation set, moved over the fix's age): a fix outside
 * E(c, H) (+) E(N) proves an assumption false (|f| <= q_used or the navigation bound). The test is
 * the gauge of the fix in that sum (gss_ellipsoid_sum_gauge, an upper bound) and, for every output
 * interval of both families, |l^T (z - c)| / (h_l + h_N(l)); out->fix_level is the largest.
 *  - Inconsistent (level > 1): GSS_EINCONSISTENT, DEGRADED (INCONSISTENT), not guaranteed this
 *    cycle; the bound restarts from the fix; q_scale doubles (up to q_adapt_max).
 *  - Consistent: with the navigation bound alone (and, for an aged fix, |f| at most the ceiling
 *    over its age, which N covers) the truth is in E(c, H) (+) E(4 N): that is the cycle's claim (out->bounds widened by 2 h_N(l), out->shape an outer ellipsoid of the sum). A
 *    truth outside E(c, H) by less than the fix's error set cannot be told from noise: the claim
 *    covers that band, and it must lie in the validity region (else the bound restarts from the
 *    fix). A cycle without a usable fix claims what no fix can check: the last checked claim
 *    becomes the bound's whole set, and every period since absorbs the ceiling
 *    (q_adapt_max - 1)(q + q_age), so its claim holds for any disturbance up to the ceiling.
 *  - The bound covers q_used = q_eff + (q_scale - 1)(q + q_age) (an extra disturbance each period:
 *    ADAPTED while q_scale > 1). After adapt_window_cycles consistent fixes all at levels <= 0.5
 *    q_scale halves. An inconsistent fix at q_scale = q_adapt_max (the ceiling): CEILING, not
 *    guaranteed until adapt_window_cycles consistent fixes have followed.
 * gss_flight_check_fit judges whether the steady set fits the validity region at q and at the
 * ceiling (gss-node refuses a design that does not); the one-period reach is taken with
 * q_adapt_max q.
 *
 * Box keeping (cfg.sk.law = GSS_LAW_BOX, internal/gss_sk.h). A reference satellite is flown
 * onboard in the onboard model (gss_orbit.h) from the first fix of a guaranteed bound, under a
 * fuel-economic plan u_p(t) (arcs of thrust for the secular drift only). The law of eq. (22)
 * then acts on E = Z - Z_ref, the deviation of the fix from the reference, and the command is
 * u = u_p + K E: the error obeys the same sampled closed loop Phi driven by the residual
 * f - f_model (|.| <= q = q_res: the model's measured error, docs/economy.md), so the bound is
 * the same machinery on E, and the guaranteed set is Z_ref + E(E^, H) (center_z). The
 * linearization term covers the reference's distance from r_S (at most ref_reach_km, from
 * the box) and the perturbations' gradient over the region. Missed periods fly the held command
 * (the reference flies the held plan); SAFE and inhibited cycles stop the reference, which
 * restarts at the fix that restarts the bound; with no reference flying, a fix farther than
 * ref_reach_km from r_S starts none (SAFE: zero thrust). Fix ages must be 0 with this law.
 *
 * Counters (gss_flight_t): fixes by outcome (inconsistent ones too), saturated cycles, missed
 * periods, bounds dropped for leaving the region, raises and halvings of q, mode entries, mode
 * changes and one count per status code.
 *
 * Units: km, s, km/s, km/s^2; Greenwich frame. Memory: gss_flight_t is caller-owned
 * (9,888 B on x86-64, sizeof); init needs a gss_matfun_work_t (a loaded design does not);
 * gss_flight_step needs nothing else.
 */
#ifndef GSS_FLIGHT_H
#define GSS_FLIGHT_H

#include <stdint.h>

#include "gss_design_types.h"
#include "gss_params.h"
#include "gss_version.h"

/** Flight modes (see the file comment for what each does and the transitions). */
typedef enum { GSS_MODE_NOMINAL = 0, GSS_MODE_DEGRADED = 1, GSS_MODE_SAFE = 2 } gss_mode_t;

/** Upper limit of max_propagated_cycles (bounds the per-cycle work of a gap). */
#define GSS_FLIGHT_MAX_PROPAGATED 1000U

/** Number of modes (size of per-mode counters). */
#define GSS_MODE_COUNT 3U

/** Reasons for DEGRADED, or-ed into gss_flight_output_t.degraded. */
#define GSS_DEG_PROPAGATED 1U    /**< no usable fix: command from the propagated estimate */
#define GSS_DEG_INFLATED 2U      /**< the bound absorbed an extra disturbance this cycle */
#define GSS_DEG_OUTSIDE 4U       /**< fix outside the validity region: bound not guaranteed */
#define GSS_DEG_SATURATED 8U     /**< thrust limit applied: bound not guaranteed this cycle */
#define GSS_DEG_INCONSISTENT 16U /**< the fix falsified the claimed set: not guaranteed, restarted */
#define GSS_DEG_ADAPTED 32U      /**< the bound covers a raised disturbance bound (q_scale > 1) */
#define GSS_DEG_CEILING 64U      /**< the fixes falsified even the ceiling: not guaranteed */

/** Configuration of the flight software. */
typedef struct {
    gss_ctrl_config_t ctrl;             /**< control law */
    gss_bound_config_t bound;           /**< onboard bound rule */
    double q_kmps2;                     /**< bound on the unmodelled acceleration |f| <= q, km/s^2, > 0
                                       (the bound covers q_eff >= q: see the file comment) */
    double nav_pos_err_km;              /**< bound on the navigation position error, km, > 0 */
    double nav_vel_err_kmps;            /**< bound on the navigation velocity error, km/s, > 0 */
    double max_dev_pos_km;              /**< validity region: |X| <= this, km, in (0, r_S / 2) */
    double max_dev_vel_kmps;            /**< validity region: |V| <= this, km/s, > 0 */
    double max_fix_age_s;               /**< oldest usable fix, s, in [0, T] (its cost is q_age) */
    unsigned int max_propagated_cycles; /**< cycles without a usable fix before SAFE, >= 1 */
    unsigned int safe_exit_good_cycles; /**< consecutive usable fixes to leave SAFE, >= 1 */
    double q_adapt_max;                 /**< the most the self-check may raise q by (the bound covers
                                       up to q_eff + (q_adapt_max - 1) q), in [1, 1e4]; 1: never */
    unsigned int adapt_window_cycles;   /**< consistent fixes before a raised q is halved, and
                                       before a falsified ceiling is trusted again, >= 1 */
    gss_sk_config_t sk;                 /**< the law (GSS_LAW_PAPER default) and, for GSS_LAW_BOX,
                                       the box and the onboard model (see "Box keeping") */
} gss_flight_config_t;

/**
 * Defaults: the paper's scenario (lambda 45 deg, S = 1e-4 diag(5, 2, 1.5) 1/s, tau 2500 s,
 * alpha 1, T = GSS_DEFAULT_PERIOD_S, umax = GSS_DEFAULT_UMAX_KMPS2), q = GSS_DEFAULT_Q_KMPS2,
 * the default bound rule (GSS_BOUND_NORMALIZED), 1 m / 1 mm/s
 * navigation; validity region 50 km and 0.1 km/s (one period reaches 56.3 km: the linearization
 * term is 1.20e-9 km/s^2, 6 % of the default q); fixes up to one period old (q_age 1.19e-9;
 * set max_fix_age_s to the navigation's latency, 0 for current fixes); SAFE after 10 cycles
 * without a usable fix, left after 3 usable ones.
 */
void gss_flight_config_default(gss_flight_config_t *cfg);

/** Flight state (caller-owned). */
typedef struct {
    gss_flight_config_t cfg;
    gss_ctrl_t ctrl;             /**< the designed law */
    gss_bound_design_t design;   /**< the bound's design, for |f| <= q_eff (design.q_eff_kmps2) */
    gss_ellipsoid_t bound;       /**< bound.ready = 0 while not guaranteed */
    gss_mat6_t lyap_p;           /**< P of A_C^T P + P A_C = -I, for the Lyapunov value */
    gss_sk_t sk;                 /**< box keeping: the reference and its plan (GSS_LAW_BOX) */
    gss_vec3_t last_plan_kmps2;  /**< the plan's part of the last command (0 for the paper's law) */
    double ref_reach_km;         /**< box keeping: the farthest the reference may be from r_S */
    double q_eff_kmps2;          /**< q + navigation + linearization + fix-age terms */
    double q_nav_kmps2;          /**< the navigation term of q_eff, ||K_x||_F e_pos + ||K_v||_F e_vel */
    double q_lin_kmps2;          /**< the linearization term of q_eff (taken at x_reach_km) */
    double x_reach_km;           /**< |X| bound over one period started inside the region */
    double v_reach_kmps;         /**< |V| bound over one period started inside the region */
    double u_bound_kmps2;        /**< |u| bound of any command flown from inside the region */
    double q_age_kmps2;          /**< the fix-age term of q_eff (0 when max_fix_age_s = 0) */
    double q_scale;              /**< the self-check's factor on q, in [1, q_adapt_max] */
    double window_level;         /**< the largest fix level since q_scale last changed */
    unsigned int window_run;     /**< consistent fixes since q_scale last changed */
    unsigned int ceiling_hold;   /**< consistent fixes still owed after a falsified ceiling */
    int band;                    /**< 1: the last cycle's claim was widened by its fix's error set */
    gss_mat6_t band_n;           /**< that fix's error set N (the claim's band is E(4 N)) */
    unsigned int age_terms;      /**< Taylor terms of the fix propagation (0: ages not allowed) */
    gss_mode_t mode;             /**< mode of the last cycle (SAFE before the first) */
    gss_vec3_t last_cmd_kmps2;   /**< command of the last cycle (held by the actuator) */
    double pending_extra_kmps2;  /**< extra disturbance of the period after the last cycle */
    double last_t_s;             /**< time of the last accepted cycle */
    long long last_step;         /**< step of the last accepted cycle, -1 before the first */
    unsigned int propagated_run; /**< consecutive cycles without a usable fix */
    unsigned int good_run;       /**< consecutive usable fixes (leaving SAFE) */
    unsigned long steps;         /**< cycles accepted */
    unsigned long saturated_steps;
    unsigned long gaps;                            /**< missed periods propagated over */
    unsigned long invalid_fixes;                   /**< fixes flagged invalid or not finite */
    unsigned long stale_fixes;                     /**< fixes older than max_fix_age_s (or from the future) */
    unsigned long outside_fixes;                   /**< fixes outside the validity region */
    unsigned long time_rejects;                    /**< cycles rejected for time not increasing */
    unsigned long propagated_cycles;               /**< cycles flown on the propagated estimate */
    unsigned long aged_fixes;                      /**< usable fixes propagated over a non-zero age */
    unsigned long timing_restarts;                 /**< bounds restarted for a period off by more than rounding */
    unsigned long inhibited_cycles;                /**< cycles with the thrusters inhibited */
    unsigned long mode_changes;                    /**< cycles whose mode differs from the previous one */
    unsigned long inconsistent_fixes;              /**< fixes that falsified the claimed set */
    unsigned long region_drops;                    /**< bounds dropped for leaving the validity region */
    unsigned long q_raises;                        /**< times the self-check doubled q_scale */
    unsigned long q_lowers;                        /**< times it halved q_scale */
    unsigned long mode_entries[GSS_MODE_COUNT];    /**< entries into each mode */
    unsigned long status_counts[GSS_STATUS_COUNT]; /**< cycles by returned status */
    int ready;
} gss_flight_t;

/** Everything one cycle reports. */
typedef struct {
    gss_vec3_t accel_cmd_kmps2; /**< command for the coming period (always finite) */
    int saturated;              /**< thrust limit applied */
    gss_mode_t mode;
    unsigned int degraded;      /**< GSS_DEG_* flags (0 in NOMINAL and SAFE) */
    gss_status_t status;        /**< status of this cycle (the fix's, or a fault's) */
    gss_bound_outputs_t bounds; /**< current bounds (guaranteed when bound_valid) */
    int bound_valid;            /**< 1: the true deviation is guaranteed inside the bounds */
    double lyapunov_value;      /**< Z^T P Z of the deviation used for the command (DBL_MAX when
                                     it overflows: a fix far outside the region) */
    gss_vec6_t center_z;        /**< centre of the guaranteed set as a deviation from r_S (km,
                                     km/s): the bound's centre, plus the reference's deviation
                                     for the box law (the set is E(center_z, shape)) */
    gss_mat6_t shape;           /**< the claimed set's ellipsoid (km, km/s)^2: bound.h, or an
                                     outer ellipsoid of bound.h (+) twice the fix's error set
                                     (see "Self-check"); zero when not guaranteed */
    double fix_level;           /**< the self-check's level of this cycle's fix (an upper bound
                                     of its gauge in the predicted set (+) its error set; > 1:
                                     inconsistent); -1 when no fix was checked */
    double q_used_kmps2;        /**< the disturbance bound the bound covers this cycle */
} gss_flight_output_t;

/** One cycle's input. */
typedef struct {
    long long step;       /**< control cycle counter, >= 0, increasing */
    double t_s;           /**< time of this cycle, s */
    double fix_t_s;       /**< time the fix was taken, s */
    gss_vec3_t r_km;      /**< position fix, Greenwich frame, km */
    gss_vec3_t v_kmps;    /**< velocity fix, km/s */
    int valid;            /**< the navigation's own validity flag (0: no fix) */
    int thrust_inhibited; /**< 1: the actuator will not fly this cycle's command
                                       (thrusters inhibited): SAFE, no guarantee */
} gss_flight_input_t;

/**
 * Check every field of a configuration against its range (no side effects, no design).
 * @return GSS_OK or the first failing field's code: the control law's (GSS_ECFG_LAMBDA,
 *         GSS_ECFG_S, GSS_ECFG_TAU, GSS_ECFG_ALPHA, GSS_ECFG_PERIOD, GSS_ECFG_UMAX), then
 *         GSS_ECFG_Q (q), GSS_ECFG_NAV (navigation errors), GSS_ECFG_REGION (validity region),
 *         GSS_ECFG_FIX_AGE (max_fix_age_s), GSS_ECFG_CYCLES (the two cycle counts);
 *         GSS_EBADARG on NULL.
 */
gss_status_t gss_flight_config_validate(const gss_flight_config_t *cfg);

/**
 * Validate cfg (gss_flight_config_validate), design everything (controller, bound limits,
 * Lyapunov P) and start in SAFE.
 * @return GSS_OK; the validate codes; GSS_ECFG_REGION also when the region is not below r_S / 2
 *         or its one-period reach is not; GSS_ECFG_FIX_AGE also when the age is too long for
 *         the propagation series; GSS_EUNSTABLE (closed loop not stable: T too long for these
 *         gains); bound-design statuses (GSS_ENOCONV, GSS_ENOTPD, ...); GSS_EBADARG on NULL.
 *         On failure f->ready = 0 and gss_flight_step refuses to run.
 */
gss_status_t gss_flight_init(gss_flight_t *f, const gss_flight_config_t *cfg, gss_matfun_work_t *work);

/**
 * Design on the ground, load on board. gss_flight_init designs everything on board: 5.0e7
 * instructions at T = 60 s (0.23 s on a 216 MHz Cortex-M7), 2.8e8 at T = 10 s. Instead, the
 * ground designs with the same code (gss-design --export-design FILE) and the flight software
 * loads the result: gss_flight_design_load checks and copies it, a few 1e5 instructions
 * (docs/pil.md, "Design on the ground"). A loaded state is the state gss_flight_init leaves:
 * every cycle after it is identical, bit for bit.
 *
 * The design blob, GSS_FLIGHT_DESIGN_BYTES bytes, little-endian whatever the processor:
 *   offset 0   magic "GSSD"
 *          4   u32 format version (GSS_FLIGHT_DESIGN_FORMAT)
 *          8   u32 library version that wrote it (GSS_VERSION_NUMBER)
 *         12   u32 payload length (GSS_FLIGHT_DESIGN_BYTES - 20)
 *         16   payload: what gss_flight_init computes or copies (the configuration once, the
 *              controller's model, K, A_C, Phi and its integrals, the bound design with every
 *              limit shape, the Lyapunov P, the box law's station and inclination prediction, the
 *              fix-age term of q_eff), in a fixed order, each double as its IEEE 754 bits in 8
 *              bytes and each count, flag or enum in 4 (u32); what init derives cheaply from
 *              these (q_eff's other terms, the command bound, the one-period reach, the fix-age
 *              series, the reference's reach) the load derives again with the same code
 *        end-4 u32 CRC-32 (gss_crc32) of every byte before it.
 * A blob loads only into the library version that wrote it: the design's numbers are that
 * version's (another version's flight code may rely on them differently).
 */
#define GSS_FLIGHT_DESIGN_FORMAT 2U
/** Size of the design blob, bytes (header 16, payload, CRC 4). */
#define GSS_FLIGHT_DESIGN_BYTES 7840U

/** CRC-32 of len bytes: IEEE 802.3 polynomial, reflected, initial and final xor 0xFFFFFFFF
 *  (zlib's crc32; "123456789" gives 0xCBF43926), by a 256-word table (1 KiB of constants).
 *  0 for NULL. */
uint32_t gss_crc32(const uint8_t *data, size_t len);

/**
 * Write the design of an initialized flight (gss_flight_init or gss_flight_design_load) into
 * blob (cap >= GSS_FLIGHT_DESIGN_BYTES bytes). f is not changed; the blob depends only on the
 * design (not on the cycles flown since).
 * @return GSS_OK (*len = GSS_FLIGHT_DESIGN_BYTES); GSS_EBADARG (NULL, f not ready, cap too small).
 */
gss_status_t gss_flight_design_export(const gss_flight_t *f, uint8_t *blob, size_t cap, size_t *len);

/**
 * Load a design written by gss_flight_design_export and start in SAFE, as gss_flight_init does.
 * Checks, in order: the size, the magic, the format and library versions, the CRC (GSS_EDESIGN
 * for any of them), every number finite and every count, flag and enum in its range
 * (GSS_EDESIGN), then the configuration it carries (gss_flight_config_validate's codes; the
 * region's and the fix age's, as init has them, when the derived reach or series refuses it)
 * and the design's own invariants (GSS_EDESIGN): ready flags, rho(Phi) < 1, the bound design
 * made for this configuration and for the q_eff derived again from it, bit for bit. The CRC
 * guards against corruption, not against a deliberate edit of the design's own numbers
 * (authenticate the uplink).
 * Needs no work area. On failure f->ready = 0 and gss_flight_step refuses to run.
 * f->cfg is the configuration the design was made for: compare it with the expected one.
 * @return GSS_OK; GSS_EDESIGN; a configuration code; GSS_EBADARG on NULL.
 */
gss_status_t gss_flight_design_load(gss_flight_t *f, const uint8_t *blob, size_t len);

/**
 * Does the design fit its validity region? The per-cycle test (the whole set inside the region:
 * sqrt(tr H) per block) on the steady set, at q and at the self-check's ceiling (the limit scaled
 * to q_eff + (q_adapt_max - 1)(q + q_age)). A design that fails at q would restart its bound from
 * the fix on every cycle; at the ceiling, an adapted bound would leave the region. gss_flight_init
 * does not refuse such a design (gss-design reports it as a check); gss-node refuses to fly it.
 * *pos_km, *pos_ceiling_km: the two position extents sqrt(tr H_XX), km.
 * @return GSS_OK; GSS_ECFG_REGION (not at q); GSS_ECFG_Q (not at the ceiling: lower
 *         q_adapt_max); GSS_EBADARG (NULL, not ready).
 */
gss_status_t gss_flight_check_fit(const gss_flight_t *f, double *pos_km, double *pos_ceiling_km);

/** Steady-state guaranteed box of the single ellipsoid and of the tight family (half-widths);
 *  the geographic ones include the nonlinear remainder (gss_bound_geo_remainder). */
gss_status_t gss_flight_box(const gss_flight_t *f, double box[GSS_BOUND_OUTPUTS], double box_tight[GSS_BOUND_OUTPUTS]);

/**
 * One control cycle. Always fills out (a zero command on any rejection).
 * @return the cycle's status (also out->status): GSS_OK; GSS_EBADARG (NULL, not ready: nothing
 *         changes); GSS_ETIME (step or time not increasing, or not one period per step:
 *         nothing changes but the counter, the held command is repeated); GSS_ENONFINITE,
 *         GSS_ESTALE (no usable fix: PROPAGATED); GSS_ERANGE (OUTSIDE); GSS_EINCONSISTENT (the
 *         self-check falsified the claimed set: INCONSISTENT); a bound-update status (then SAFE).
 */
gss_status_t gss_flight_step(gss_flight_t *f, const gss_flight_input_t *in, gss_flight_output_t *out);

#endif /* GSS_FLIGHT_H */
