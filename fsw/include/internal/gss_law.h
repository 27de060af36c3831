/**
 * @file gss_law.h
 * @brief The one place that chooses between the control laws (cfg.sk.law): everything the
 *        flight step does differently under the box law than under the paper's law.
 *
 * The paper's law (GSS_LAW_PAPER, eq. 22) acts on the deviation Z of the fix from the station
 * point r_S. The box law (GSS_LAW_BOX, internal/gss_sk.h and gss_flight.h, "Box keeping") acts on
 * E = Z - Z_ref, the deviation from a reference satellite flown onboard under a fuel-economic
 * plan u_p, and commands u_p + K E. Each function below is what the flight step asks of "the
 * law": under the paper's law the reference does not exist (reach 0, no plan, no centre offset).
 * A new law adds its case here and nowhere else in the flight step.
 *
 * Units: km, s, km/s, km/s^2; Greenwich frame.
 */
#ifndef GSS_LAW_H
#define GSS_LAW_H

#include "gss_flight.h"

/** The law's own configuration rules: the box and its plan (gss_sk_config_validate), and
 *  current fixes only under the box law (max_fix_age_s = 0). @return GSS_OK, GSS_ECFG_BOX,
 *  GSS_ECFG_FIX_AGE. */
gss_status_t gss_law_config_validate(const gss_flight_config_t *cfg);

/** The farthest the law's reference may be from r_S, km: GSS_LAW_REF_REACH_BOXES allocated
 *  boxes (its start transient) plus GSS_LAW_REF_REACH_RADIAL_KM of radial excursion under the box
 *  law; 0 under the paper's law (the law acts about r_S itself). */
double gss_law_ref_reach_km(const gss_flight_config_t *cfg, double r_s_km);

/** Bound on the gradient of the perturbations the law's onboard model adds between two states,
 *  1/s^2 (the box law's reference flies in the perturbed model; the paper's law has none: 0). */
double gss_law_model_gradient_ps2(const gss_flight_config_t *cfg);

/** The law's part of init: the box law's station and inclination prediction (gss_sk_init), or
 *  the box-keeping state's configuration and zeros under the paper's law (defined, so that the
 *  design blob is). @return GSS_OK or gss_sk_init's status. */
gss_status_t gss_law_init(gss_flight_t *f);

/** Stop the law's reference and clear its plan and arcs (what init leaves). */
void gss_law_reset(gss_flight_t *f);

/** Stop the law's reference where it is (a cycle that flies no command: SAFE); the next fix
 *  that starts a bound starts a new one. */
void gss_law_stop(gss_flight_t *f);

/** Box law: the reference flies the held plan over the elapsed periods (missed + 1; a gap longer
 *  than max_propagated_cycles stops it); with none flying, a new one starts at this cycle's fix
 *  when the fix is flagged valid and finite. Nothing under the paper's law. */
void gss_law_advance(gss_flight_t *f, const gss_flight_input_t *in, long long missed);

/** The fix's deviation z from r_S (in) becomes the deviation the law acts on (out): minus the
 *  reference's deviation under the box law. @return GSS_OK, or GSS_ERANGE when the reference is
 *  farther than its reach from r_S (the linearization term does not cover it). */
gss_status_t gss_law_error(const gss_flight_t *f, gss_vec6_t *z);

/** The law's feedforward over the coming period (the box law's plan, gss_sk_plan), zero under
 *  the paper's law. @return 1, or 0 when the law has no reference to track (no command). */
int gss_law_plan(gss_flight_t *f, gss_vec3_t *plan);

/** The feedforward the command adds (plan), or NULL under the paper's law (no feedforward). */
const gss_vec3_t *gss_law_feedforward(const gss_flight_t *f, const gss_vec3_t *plan);

/** The guaranteed set's centre as a deviation from r_S (c): the bound's centre, plus the
 *  reference's deviation under the box law (a box-law bound is held only while it flies). */
void gss_law_centre(const gss_flight_t *f, gss_vec6_t *c);

#endif /* GSS_LAW_H */
