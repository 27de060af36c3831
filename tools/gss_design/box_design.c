/* gss-design's box-keeping mode; see box_design.h. */
#include "box_design.h"

#include <math.h>
#include <stdio.h>

#include "gss_geo.h"
#include "gss_sk.h"

#define PI 3.14159265358979323846

void box_predict(const gss_flight_t *f, double days, box_prediction_t *p)
{
    /* The flight's own plan, alone in the onboard model: a copy of the designed state. */
    static gss_sk_t sk;
    const double period = f->cfg.ctrl.period_s;
    const long steps = (long)(days * 86400.0 / period);
    const double c = cos(f->cfg.ctrl.lambda_deg * PI / 180.0);
    const double s = sin(f->cfg.ctrl.lambda_deg * PI / 180.0);
    const gss_vec3_t v0 = { { 0.0, 0.0, 0.0 } };
    gss_vec3_t r0;
    long k;
    sk = f->sk;
    r0.v[0] = sk.r_station_km[0];
    r0.v[1] = sk.r_station_km[1];
    r0.v[2] = 0.0;
    gss_sk_start(&sk, &f->cfg.sk, 0.0, &r0, &v0);
    p->days = days;
    p->dv_radial_mps = 0.0;
    p->dv_east_mps = 0.0;
    p->dv_north_mps = 0.0;
    p->max_lon_deg = 0.0;
    p->max_lat_deg = 0.0;
    for (k = 0; k < steps; ++k) {
        const double *u = sk.plan_kmps2.v;
        double lon;
        double lat;
        gss_sk_plan(&sk, &f->cfg.sk, period);
        p->dv_radial_mps += fabs((c * u[0]) + (s * u[1])) * period * 1e3;
        p->dv_east_mps += fabs((-s * u[0]) + (c * u[1])) * period * 1e3;
        p->dv_north_mps += fabs(u[2]) * period * 1e3;
        gss_sk_advance(&sk, &f->cfg.sk, (double)(k + 1) * period, 1UL);
        lon = atan2(sk.ref.v[1], sk.ref.v[0]) * 180.0 / PI - f->cfg.ctrl.lambda_deg;
        lon = fmod(lon + 540.0, 360.0) - 180.0;
        lat = atan2(sk.ref.v[2], hypot(sk.ref.v[0], sk.ref.v[1])) * 180.0 / PI;
        p->max_lon_deg = (fabs(lon) > p->max_lon_deg) ? fabs(lon) : p->max_lon_deg;
        p->max_lat_deg = (fabs(lat) > p->max_lat_deg) ? fabs(lat) : p->max_lat_deg;
    }
    p->dv_mps_per_year = (p->dv_radial_mps + p->dv_east_mps + p->dv_north_mps) * (365.25 / days);
}

int box_inside(const gss_flight_t *f, const box_prediction_t *p, const double box[GSS_BOUND_OUTPUTS])
{
    if (f->cfg.sk.law != GSS_LAW_BOX) {
        return 1;
    }
    return ((p->max_lon_deg + box[GSS_OUT_LON] <= f->cfg.sk.box_lon_deg) &&
            (p->max_lat_deg + box[GSS_OUT_LAT] <= f->cfg.sk.box_lat_deg))
               ? 1
               : 0;
}

void box_print_json(const gss_flight_t *f, const box_prediction_t *p, const double box[GSS_BOUND_OUTPUTS])
{
    const gss_sk_config_t *k = &f->cfg.sk;
    const double g_lon = p->max_lon_deg + box[GSS_OUT_LON];
    const double g_lat = p->max_lat_deg + box[GSS_OUT_LAT];
    printf("\"box_law\": {\"allocated_deg\": {\"longitude\": %.17g, \"latitude\": %.17g}, "
           "\"station_radius_km\": %.17g, \"lon_accel_deg_per_day2\": %.17g, "
           "\"plan\": {\"plan_umax_kmps2\": %.17g, \"lon_window_deg\": %.17g, \"ecc_radius\": %.17g, "
           "\"ecc_tolerance\": %.17g, \"incl_cycle_days\": %.17g, \"incl_max_deg\": %.17g}, "
           "\"predicted\": {\"days\": %.17g, \"delta_v_mps_per_year\": %.17g, \"delta_v_axes_mps\": "
           "{\"radial\": %.17g, \"east\": %.17g, \"north\": %.17g}, \"reference_excursion_deg\": "
           "{\"longitude\": %.17g, \"latitude\": %.17g}}, \"residual_half_width_deg\": {\"longitude\": %.17g, "
           "\"latitude\": %.17g}, \"guaranteed_box_deg\": {\"longitude\": %.17g, \"latitude\": %.17g}, "
           "\"margin_deg\": {\"longitude\": %.17g, \"latitude\": %.17g}, \"inside\": %s}",
           k->box_lon_deg, k->box_lat_deg, f->sk.r_s_km, f->sk.lon_accel_radps2 * (180.0 / PI) * 86400.0 * 86400.0,
           f->sk.plan_umax_kmps2, k->lon_window_deg, k->ecc_radius, k->ecc_tolerance, k->incl_cycle_days,
           k->incl_max_deg, p->days, p->dv_mps_per_year, p->dv_radial_mps, p->dv_east_mps, p->dv_north_mps,
           p->max_lon_deg, p->max_lat_deg, box[GSS_OUT_LON], box[GSS_OUT_LAT], g_lon, g_lat, k->box_lon_deg - g_lon,
           k->box_lat_deg - g_lat, ((g_lon <= k->box_lon_deg) && (g_lat <= k->box_lat_deg)) ? "true" : "false");
}

void box_print_text(const gss_flight_t *f, const box_prediction_t *p, const double box[GSS_BOUND_OUTPUTS])
{
    const gss_sk_config_t *k = &f->cfg.sk;
    const double g_lon = p->max_lon_deg + box[GSS_OUT_LON];
    const double g_lat = p->max_lat_deg + box[GSS_OUT_LAT];
    printf("  box law: allocated +-%g deg (longitude) x +-%g deg (latitude); station radius %.4f km\n", k->box_lon_deg,
           k->box_lat_deg, f->sk.r_s_km);
    printf("  plan: window %g deg, eccentricity circle %g (tolerance %g), inclination every %g days, "
           "thrust %g km/s^2\n",
           k->lon_window_deg, k->ecc_radius, k->ecc_tolerance, k->incl_cycle_days, f->sk.plan_umax_kmps2);
    printf("  predicted over %g days in the onboard model: dV %.2f m/s per year (radial %.3f, east %.3f, north "
           "%.3f m/s); reference within %.4f x %.4f deg\n",
           p->days, p->dv_mps_per_year, p->dv_radial_mps, p->dv_east_mps, p->dv_north_mps, p->max_lon_deg,
           p->max_lat_deg);
    printf("  guaranteed box: %.4f x %.4f deg (reference + residual bound %.2e x %.2e); margins %.4f x %.4f deg%s\n",
           g_lon, g_lat, box[GSS_OUT_LON], box[GSS_OUT_LAT], k->box_lon_deg - g_lon, k->box_lat_deg - g_lat,
           ((g_lon <= k->box_lon_deg) && (g_lat <= k->box_lat_deg)) ? "" : "  -- OUTSIDE THE ALLOCATED BOX");
}

int box_choose(const gss_flight_config_t *cfg, double days, gss_flight_t *f, gss_matfun_work_t *work,
               box_prediction_t *best_pred, double box[GSS_BOUND_OUTPUTS])
{
    /* The plan's two box-shaping parameters: the eccentricity circle (its libration 2 e takes
     * most of the longitude box; a smaller circle costs eccentricity control) and the window of
     * the mean longitude. The lowest predicted dV whose guaranteed box fits wins. */
    static const double radii[] = { 2.0e-4, 2.2e-4, 2.4e-4, 2.6e-4, 2.8e-4, 3.0e-4, 3.2e-4, 3.4e-4 };
    static const double windows[] = { 0.004, 0.006, 0.008, 0.010 };
    gss_flight_config_t trial = *cfg;
    gss_flight_config_t best_cfg = *cfg;
    double best = INFINITY;
    double box_tight[GSS_BOUND_OUTPUTS];
    size_t i;
    size_t j;
    for (i = 0U; i < sizeof radii / sizeof radii[0]; ++i) {
        for (j = 0U; j < sizeof windows / sizeof windows[0]; ++j) {
            box_prediction_t p;
            trial.sk.ecc_radius = radii[i];
            trial.sk.lon_window_deg = windows[j];
            const gss_status_t st = gss_flight_init(f, &trial, work);
            if (st == GSS_ECFG_BOX) {
                continue; /* the plan's footprint does not fit this box */
            }
            if ((st != GSS_OK) || (gss_flight_box(f, box, box_tight) != GSS_OK)) {
                return 0;
            }
            box_predict(f, days, &p);
            fprintf(stderr,
                    "gss-design: eccentricity circle %.1e, window %.3f deg: %.2f m/s per year, %.4f x %.4f deg\n",
                    radii[i], windows[j], p.dv_mps_per_year, p.max_lon_deg + box[GSS_OUT_LON],
                    p.max_lat_deg + box[GSS_OUT_LAT]);
            if ((box_inside(f, &p, box) != 0) && (p.dv_mps_per_year < best)) {
                best = p.dv_mps_per_year;
                best_cfg = trial;
                *best_pred = p;
            }
        }
    }
    if (!isfinite(best)) {
        return 0;
    }
    return ((gss_flight_init(f, &best_cfg, work) == GSS_OK) && (gss_flight_box(f, box, box_tight) == GSS_OK)) ? 1 : 0;
}
