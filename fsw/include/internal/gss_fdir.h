/**
 * @file gss_fdir.h
 * @brief Fault detection, isolation and recovery of the flight step: the cycle's timing, the
 *        fix's classification, the counters, the mode machine and the end of a guarantee.
 *
 * Detection: time_check (step and time advance one period per step) and classify_fix (the
 * navigation's flag, finiteness, age, the validity region; gss_flight.h, "Fix validation").
 * Isolation: the fix's status decides what the cycle flies on (the fix, the propagated centre,
 * nothing). Recovery: the mode machine (gss_flight.h, "Modes": SAFE entered and left, the run
 * of cycles without a usable fix). Adding a rule: its detection and its decision here, its flag
 * or status in gss_flight.h / gss_types.h, its words in docs/guarantee.md.
 */
#ifndef GSS_FDIR_H
#define GSS_FDIR_H

#include "gss_flight.h"

/** The cycle's timing. @return 0: rejected (step or time not increasing, or off by more than
 *  1e-3 T from one period per step); 1: whole periods to rounding (64 ulps); 2: accepted but off
 *  by more than rounding (the bound cannot be propagated over a period it does not model). */
int gss_fdir_time_check(const gss_flight_t *f, const gss_flight_input_t *in);

/**
 * Classify the fix: GSS_OK (usable, inside the region), GSS_ERANGE (usable, outside, or the
 * law's reference beyond its reach), GSS_ENONFINITE (flagged invalid or not finite), GSS_ESTALE
 * (too old, from the future, or taken before the previous cycle: the command held since then is
 * the only one known). z: the deviation the law acts on (gss_law_error), brought to the cycle
 * time over its age (*age_out, gss_budget_propagate_fix); it must be inside the region both when
 * taken and now, and the command held meanwhile within the bound the region's reach assumes.
 * first: no cycle accepted before; held_since_s: time of the previous accepted cycle. z is zero
 * and *age_out 0 for an unusable fix.
 */
gss_status_t gss_fdir_classify_fix(const gss_flight_t *f, const gss_flight_input_t *in, int first, double held_since_s,
                                   gss_vec6_t *z, double *age_out);

/** Count the fix by its class (invalid, stale, outside). */
void gss_fdir_count_fix(gss_flight_t *f, gss_status_t fix_st);

/** End the guarantee (the only place the flight code does; the ellipsoid module starts one). */
void gss_fdir_drop_bound(gss_flight_t *f);

/**
 * Mode decision for a cycle whose bound update succeeded: in SAFE, count usable fixes towards
 * safe_exit_good_cycles; without a usable fix, fly the propagated centre (PROPAGATED) while the
 * bound holds, for at most max_propagated_cycles. @return 1 when a command is flown (0: SAFE,
 * zero thrust); *propagated when it uses the propagated centre (then z_cmd holds it).
 */
int gss_fdir_decide(gss_flight_t *f, gss_status_t fix_st, gss_vec6_t *z_cmd, int *propagated, unsigned int *flags);

/** Enter a mode (counts the change and the entry). */
void gss_fdir_set_mode(gss_flight_t *f, gss_mode_t mode);

#endif /* GSS_FDIR_H */
