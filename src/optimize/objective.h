/* The objective of a study over its terrains (not installed), for the
 * optimizer (src/optimize/evaluate.c) and whoever recomputes a study's
 * objective from stored per-terrain results (the case-study database):
 * one formula, so both give the same bits. */
#ifndef SIDEWIND_OPTIMIZE_OBJECTIVE_H
#define SIDEWIND_OPTIMIZE_OBJECTIVE_H

#include "sidewind/optimize.h"

/* Objective o over n terrains with normalised weights w (summing to 1) from
 * each terrain's value of the objective's quantity (value[k]: speed in
 * mm/s, body lengths per cycle or cost of transport) and whether it is
 * stuck (stuck may be NULL: none is):
 *   speed, body_lengths_per_cycle   sum of w[k] value[k], k in order;
 *   worst_case_speed                the smallest value[k];
 *   cost_of_transport               sum of w[k] value[k]; infinite when any
 *                                   terrain is stuck. */
double sw__objective_combine(sw_objective o, int n, const double *w, const double *value, const int *stuck);

#endif
