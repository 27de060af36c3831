/*
 * gss-design's box-keeping mode (--law box): the plan the flight software would fly, predicted
 * by flying its reference alone in the onboard model from rest at the station for a number of
 * days (the same gss_sk functions as the flight cycle, on a copy of the designed state), and the
 * guaranteed box it implies: the reference's largest excursion plus the steady-state residual
 * bound of the error loop (gss_flight_box at the flight's q_eff). Ground only: uses libm.
 */
#ifndef BOX_DESIGN_H
#define BOX_DESIGN_H

#include "gss_flight.h"

typedef struct {
    double days;
    double dv_mps_per_year; /* the prediction's dV scaled to a year */
    double dv_radial_mps;   /* over the prediction, per axis of the station */
    double dv_east_mps;
    double dv_north_mps;
    double max_lon_deg; /* the reference's largest |longitude - station| and |latitude| */
    double max_lat_deg;
} box_prediction_t;

/* Fly the designed plan for `days` (> 0) from rest at the station. */
void box_predict(const gss_flight_t *f, double days, box_prediction_t *p);

/* --choose: the eccentricity circle and the longitude window (a grid) with the lowest predicted
 * dV whose guaranteed box fits the allocated one; f ends designed with them and best_pred and box
 * hold its prediction and residual box. Returns 0 when none fits (or a design fails). */
int box_choose(const gss_flight_config_t *cfg, double days, gss_flight_t *f, gss_matfun_work_t *work,
               box_prediction_t *best_pred, double box[GSS_BOUND_OUTPUTS]);

/* 1 when the law is not the box law, or its guaranteed box is inside the allocated one. */
int box_inside(const gss_flight_t *f, const box_prediction_t *p, const double box[GSS_BOUND_OUTPUTS]);

/* The box law's JSON object (the "box_law" key; documented in docs/tools.md) and its text. */
void box_print_json(const gss_flight_t *f, const box_prediction_t *p, const double box[GSS_BOUND_OUTPUTS]);
void box_print_text(const gss_flight_t *f, const box_prediction_t *p, const double box[GSS_BOUND_OUTPUTS]);

#endif /* BOX_DESIGN_H */
