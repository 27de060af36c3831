/* The flight node's message handling; see node_core.h. */
#include "node_core.h"

#include <string.h>

/* The telemetry's fixed-size arrays must match the flight counters (compile-time check). */
typedef char gss_status_counts_fit[(sizeof(((gss_telemetry_t *)0)->status_counts) == GSS_STATUS_COUNT * sizeof(int32_t))
                                       ? 1
                                       : -1];
typedef char
    gss_mode_entries_fit[(sizeof(((gss_telemetry_t *)0)->mode_entries) == GSS_MODE_COUNT * sizeof(int32_t)) ? 1 : -1];

/* After the flight state's start (init or load, status st): the steady-state box for the
 * telemetry, no step seen yet. */
static gss_status_t started(gss_node_core_t *n, gss_status_t st_in, int zero_thrust)
{
    gss_status_t st = st_in;
    if (st == GSS_OK) {
        double pos_km;
        double pos_ceiling_km;
        /* a design whose steady set leaves its region is not flown (gss_flight_check_fit) */
        st = gss_flight_check_fit(&n->flight, &pos_km, &pos_ceiling_km);
    }
    if (st == GSS_OK) {
        (void)gss_flight_box(&n->flight, n->box, n->box_tight);
    } else {
        n->flight.ready = 0;
    }
    n->last_step = -1;
    n->zero_thrust = zero_thrust;
    return st;
}

gss_status_t gss_node_core_init(gss_node_core_t *n, const gss_flight_config_t *cfg, gss_matfun_work_t *work,
                                int zero_thrust)
{
    memset(n, 0, sizeof *n);
    return started(n, gss_flight_init(&n->flight, cfg, work), zero_thrust);
}

gss_status_t gss_node_core_load(gss_node_core_t *n, const uint8_t *blob, size_t len, int zero_thrust)
{
    memset(n, 0, sizeof *n);
    return started(n, gss_flight_design_load(&n->flight, blob, len), zero_thrust);
}

static void fill_telemetry(const gss_node_core_t *n, const gss_state_t *s, const gss_flight_output_t *o,
                           gss_telemetry_t *t)
{
    const gss_flight_t *f = &n->flight;
    const int valid = o->bound_valid;
    size_t k;
    memset(t, 0, sizeof *t);
    t->step = s->step;
    t->t_s = s->t_s;
    for (k = 0U; k < GSS_BOUND_OUTPUTS; ++k) {
        t->center[k] = valid ? o->bounds.center[k] : 0.0;
        t->half_width[k] = valid ? o->bounds.half_width[k] : -1.0;
        t->tight_half_width[k] = valid ? o->bounds.tight_half_width[k] : -1.0;
        t->box_half_width[k] = n->box[k];
        t->box_tight_half_width[k] = n->box_tight[k];
    }
    for (k = 0U; k < 36U; ++k) {
        t->shape[k] = valid ? o->shape.m[k / 6U][k % 6U] : 0.0;
    }
    for (k = 0U; k < 6U; ++k) {
        t->center_z[k] = valid ? o->center_z.v[k] : 0.0;
    }
    t->lyapunov_value = o->lyapunov_value;
    t->q_effective_kmps2 = f->q_eff_kmps2;
    t->q_kmps2 = f->cfg.q_kmps2;
    t->umax_kmps2 = f->cfg.ctrl.umax_kmps2;
    t->q_used_kmps2 = o->q_used_kmps2;
    t->q_scale = f->q_scale;
    t->fix_level = o->fix_level;
    t->mode = (int8_t)o->mode;
    t->degraded = (int32_t)o->degraded;
    t->bound_valid = valid ? 1 : 0;
    t->status = (int32_t)o->status;
    t->steps = (int32_t)f->steps;
    t->saturated_steps = (int32_t)f->saturated_steps;
    t->malformed = n->malformed;
    t->corrupt = n->corrupt;
    t->duplicates = n->duplicates;
    t->stale = n->stale;
    t->gaps = (int32_t)f->gaps;
    t->invalid_fixes = (int32_t)f->invalid_fixes;
    t->stale_fixes = (int32_t)f->stale_fixes;
    t->outside_fixes = (int32_t)f->outside_fixes;
    t->time_rejects = (int32_t)f->time_rejects;
    t->propagated_cycles = (int32_t)f->propagated_cycles;
    t->mode_changes = (int32_t)f->mode_changes;
    t->inconsistent_fixes = (int32_t)f->inconsistent_fixes;
    t->region_drops = (int32_t)f->region_drops;
    t->q_raises = (int32_t)f->q_raises;
    t->q_lowers = (int32_t)f->q_lowers;
    for (k = 0U; k < GSS_MODE_COUNT; ++k) {
        t->mode_entries[k] = (int32_t)f->mode_entries[k];
    }
    for (k = 0U; k < GSS_STATUS_COUNT; ++k) {
        t->status_counts[k] = (int32_t)f->status_counts[k];
    }
}

/* The state message's checks before a step: decodes, CRC, not a duplicate (answered again), not
 * stale. @return GSS_NODE_STEPPED to step, else the action taken (counted). */
static gss_node_action_t screen_state(gss_node_core_t *n, const uint8_t *data, size_t len, gss_state_t *s,
                                      gss_command_t *cmd)
{
    if ((data == NULL) || (len < 12U) || (len > GSS_NODE_MAX_MESSAGE) ||
        (gss_state_t_decode(data, 0, (int)len, s) != (int)len)) {
        ++n->malformed;
        return GSS_NODE_IGNORED;
    }
    if ((uint32_t)s->crc != gss_crc32(data, len - 4U)) {
        ++n->corrupt;
        return GSS_NODE_IGNORED;
    }
    if ((n->have_command != 0) && (s->step == n->last_step)) {
        ++n->duplicates; /* lost reply or duplicated state: answer again, do not re-run */
        *cmd = n->last_command;
        return GSS_NODE_REPEAT;
    }
    if ((s->step < n->last_step) || (s->step < 0)) {
        ++n->stale;
        return GSS_NODE_IGNORED;
    }
    return GSS_NODE_STEPPED;
}

/* The step's command message (kept: a duplicate state is answered with it). */
static void keep_command(gss_node_core_t *n, const gss_state_t *s, const gss_flight_output_t *o)
{
    size_t k;
    memset(&n->last_command, 0, sizeof n->last_command);
    n->last_command.step = s->step;
    for (k = 0U; k < 3U; ++k) {
        n->last_command.accel_kmps2[k] = o->accel_cmd_kmps2.v[k]; /* zero when inhibited */
    }
    n->last_command.mode = (int8_t)o->mode;
    n->last_command.degraded = (int32_t)o->degraded;
    n->last_command.saturated = o->saturated ? 1 : 0;
    n->last_command.bound_valid = o->bound_valid ? 1 : 0;
    n->last_command.status = (int32_t)o->status;
    n->have_command = 1;
}

gss_node_action_t gss_node_handle_state(gss_node_core_t *n, const uint8_t *data, size_t len, gss_command_t *cmd,
                                        gss_telemetry_t *tel)
{
    gss_state_t s;
    gss_flight_input_t in;
    gss_flight_output_t o;
    size_t k;
    const gss_node_action_t act = screen_state(n, data, len, &s, cmd);
    if (act != GSS_NODE_STEPPED) {
        return act;
    }
    in.step = (long long)s.step;
    in.t_s = s.t_s;
    in.fix_t_s = s.fix_t_s;
    for (k = 0U; k < 3U; ++k) {
        in.r_km.v[k] = s.r_km[k];
        in.v_kmps.v[k] = s.v_kmps[k];
    }
    in.valid = s.valid ? 1 : 0;
    in.thrust_inhibited = n->zero_thrust ? 1 : 0; /* the flight software knows the law is not flown */
    (void)gss_flight_step(&n->flight, &in, &o);
    n->last_step = s.step;
    keep_command(n, &s, &o);
    *cmd = n->last_command;
    fill_telemetry(n, &s, &o, tel);
    return GSS_NODE_STEPPED;
}
