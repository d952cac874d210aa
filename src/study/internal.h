/* Internal helpers of the case-study modules (src/study/: plan.c, db.c,
 * db_read.c, run.c); not installed. */
#ifndef SIDEWIND_STUDY_INTERNAL_H
#define SIDEWIND_STUDY_INTERNAL_H

#include <stdint.h>
#include <stdio.h>

#include "sidewind/study.h"

/* Result columns stored per (case, terrain), in file units; the last one
 * (elapsed_s) is timing, not content. */
#define SW_STUDY_NCOL 25
#define SW_STUDY_COL_ELAPSED (SW_STUDY_NCOL - 1)

/* Values of the result columns of a steady state (NaN where nothing
 * applies); elapsed is the solve's wall time. */
void sw__study_result_values(double *v, sw_case_status st, const sw_steady_result *r, const sw_design *d,
                             double elapsed);


/* FNV-1a, 64 bit: the plan's hash (not for security; a change detector). */
uint64_t sw__fnv1a(uint64_t h, const void *data, size_t n);
#define SW_FNV_OFFSET 0xcbf29ce484222325ULL


/* A number for CSV: "" for NaN, "inf"/"-inf", else the shortest text that
 * reads back to the same double. */
void sw__study_num(char *buf, size_t cap, double v);

#endif
