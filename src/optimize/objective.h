/* The objective of a study over its terrains (not installed;
 * src/optimize/objective.c), for the optimizer (src/optimize/evaluate.c)
 * and whoever recomputes a study's objective from stored per-terrain
 * results (the case-study database, the report): one formula, so all give
 * the same bits. */
#ifndef SIDEWIND_OPTIMIZE_OBJECTIVE_H
#define SIDEWIND_OPTIMIZE_OBJECTIVE_H

#include "sidewind/optimize.h"

/* The value of term `term` on terrain k (k = -1: a design or derived
 * quantity, which has one value): NaN when it does not apply or failed. */
typedef double (*sw_obj_get)(void *ctx, int term, int k);

/* Objective o over n terrains with normalised weights w (summing to 1):
 * sum over its terms of weight x the term's value, which is the weighted
 * mean over the terrains (sum of w[k] value[k], k in order), the worst one
 * (the smallest of a term that should be large, the largest of one that
 * should be small; NaN if one is NaN) or one terrain's; a design or derived
 * quantity's one value.  Stuck terrains' values are as the getter gives
 * them (speed 0, cost of transport infinite). */
double sw__objective_combine(const sw_objective *o, int n, const double *w, sw_obj_get get, void *ctx);

/* The terms of "TERM [(+|-) TERM]..." at s into out->terms (text: for
 * messages); a constraint on an expression uses it. */
int sw__objective_parse_terms(sw_objective *out, const char *s, const char *text, int nt, const char *const *tnames);

/* The row of a quantity an objective may name (any row of the table, a
 * margin: <= -2), or -1 (a design key, or unknown). */
int sw__objective_qty_find(const char *name);
/* Whether name is a quantity or a numeric design key. */
int sw__objective_qty_known(const char *name);
/* Whether term t is a steady-state result (one value per terrain). */
int sw__objective_term_is_result(const sw_obj_term *t);
/* Whether the optimizer sees -(stick margin) x scale for term t on a stuck
 * terrain (a speed or body lengths per cycle that the objective wants larger). */
int sw__objective_term_guided(const sw_objective *o, const sw_obj_term *t);
/* The objective's scale (objective units): the base design's wave bound for
 * a speed term (an upper bound of its speed), the table's typical magnitude
 * for others, |the base value| for a design key, summed with |weight|. */
double sw__objective_scale(const sw_objective *o, const sw_design *base);
/* One term's part of it (without |weight|); the guided value's unit. */
double sw__objective_term_scale(const sw_obj_term *t, const sw_design *base);

#endif
