/* STUB */
#include "internal.h"
#include "sidewind/steady.h"
int sw_cycle_force_eval(sw_cycle_force *out, const sw_design *d, const sw_terrain *t, const sw_model_options *opt, double vx, double vy, double h) { (void)out; (void)d; (void)t; (void)opt; (void)vx; (void)vy; (void)h; return SW_ERR_INTERNAL; }
int sw_steady_solve(sw_steady_result *out, const sw_design *d, const sw_terrain *t, const sw_model_options *opt) { (void)out; (void)d; (void)t; (void)opt; return SW_ERR_INTERNAL; }
