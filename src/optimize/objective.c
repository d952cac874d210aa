/* Objectives (issue 16): any quantity a design or a steady state reports,
 * maximized or minimized, combined over the terrains by their weighted
 * mean, their worst or one terrain's value, and weighted sums of such
 * terms; the text a study file gives them and outputs name them by, and
 * the one formula that turns per-terrain values into the objective's
 * value.  A file of its own because three modules compute objectives: the
 * optimizer from its steady states (evaluate.c), the case-study database
 * from its stored columns (src/study/db_read.c) and the report from the
 * database (src/report/files.c); each hands this file a getter, so a name
 * gives the same bits everywhere. */
#define _POSIX_C_SOURCE 200809L

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "sidewind/quantities.h"
#include "optimize/internal.h"
#include "optimize/objective.h"

/* The objectives of the first studies: their texts and column names, kept
 * byte for byte (the outputs of earlier studies name them so). */
static const struct {
    const char *text, *what, *quantity, *term;
    int maximize, over;
} legacy[] = {
    {"maximize speed", "speed", "speed_mm_s", "speed_mm_s", 1, SW_OVER_MEAN},
    {"maximize body_lengths_per_cycle", "body_lengths_per_cycle", "body_lengths_per_cycle", "body_lengths_per_cycle", 1,
     SW_OVER_MEAN},
    {"minimize cost_of_transport", "cost_of_transport", "cost_of_transport", "cost_of_transport", 0, SW_OVER_MEAN},
    {"maximize worst_case_speed", "worst_case_speed", "worst_case_speed_mm_s", "speed_mm_s", 1, SW_OVER_WORST},
};
#define NLEGACY (sizeof legacy / sizeof legacy[0])

void sw_objective_speed(sw_objective *out)
{
    int st = sw_objective_parse(out, "maximize speed", 0, NULL);
    (void)st; /* the text is ours */
}

const char *sw_objective_str(const sw_objective *o) { return o && o->text[0] ? o->text : "unknown objective"; }

const char *sw_objective_quantity(const sw_objective *o) { return o && o->quantity[0] ? o->quantity : "objective"; }

/* ---- parsing ---------------------------------------------------------------- */

static const char *skip_blank(const char *s)
{
    while (*s == ' ' || *s == '\t') s++;
    return s;
}

/* A word of [A-Za-z0-9_.@-] (a quantity, a terrain, a keyword) into w. */
static const char *read_word(const char *s, char *w, size_t cap)
{
    size_t n = 0;
    while (*s && (isalnum((unsigned char)*s) || strchr("_.@-", *s))) {
        if (n + 1 < cap) w[n++] = *s;
        else return NULL;
        s++;
    }
    w[n] = '\0';
    return s;
}

/* The quantity of a term: its table name, "speed" for speed_mm_s. */
static int term_quantity(sw_obj_term *t, const char *name, const char *text)
{
    if (!strcmp(name, "speed")) name = "speed_mm_s";
    if (strlen(name) >= sizeof t->quantity || !sw__objective_qty_known(name)) {
        const char *sug = sw_opt_quantity_suggest(name);
        return sw__seterr(SW_ERR_INVALID, "objective '%s': unknown quantity '%s'%s%s%s (sidewind's quantities: "
                                          "a design key, a derived or steady-state quantity, a margin.NAME)",
                          text, name, sug ? " (did you mean '" : "", sug ? sug : "", sug ? "'?)" : "");
    }
    snprintf(t->quantity, sizeof t->quantity, "%s", name);
    return SW_OK;
}

/* One term "[C [*]] [mean|worst] NAME[@TERRAIN]" at *ps, sign given. */
static int parse_term(sw_obj_term *t, const char **ps, double sign, const char *text, int nt,
                      const char *const *tnames)
{
    const char *s = skip_blank(*ps);
    double coef = 1.0;
    char *end;
    if (isdigit((unsigned char)*s) || *s == '.') {
        coef = strtod(s, &end);
        if (end == s || !isfinite(coef))
            return sw__seterr(SW_ERR_INVALID, "objective '%s': '%s' is not a coefficient", text, s);
        s = skip_blank(end);
        if (*s == '*') s = skip_blank(s + 1);
    }
    char w[SW_OPT_KEY_MAX + 64];
    const char *e = read_word(s, w, sizeof w);
    if (!e || !w[0]) return sw__seterr(SW_ERR_INVALID, "objective '%s': a quantity is missing at '%s'", text, s);
    t->over = SW_OVER_MEAN;
    t->terrain = -1;
    if (!strcmp(w, "mean") || !strcmp(w, "worst")) {
        t->over = w[0] == 'w' ? SW_OVER_WORST : SW_OVER_MEAN;
        s = skip_blank(e);
        e = read_word(s, w, sizeof w);
        if (!e || !w[0]) return sw__seterr(SW_ERR_INVALID, "objective '%s': a quantity is missing at '%s'", text, s);
    }
    if (!strcmp(w, "worst_case_speed")) {
        snprintf(w, sizeof w, "speed_mm_s");
        t->over = SW_OVER_WORST;
    }
    char *at = strchr(w, '@');
    if (at) {
        *at = '\0';
        const char *tn = at + 1;
        for (int k = 0; k < nt; k++)
            if (tnames && tnames[k] && !strcmp(tnames[k], tn)) t->terrain = k;
        if (t->terrain < 0)
            return sw__seterr(SW_ERR_INVALID, "objective '%s': '%s' is not one of the study's terrains", text, tn);
        t->over = SW_OVER_TERRAIN;
    }
    int st = term_quantity(t, w, text);
    if (st) return st;
    t->weight = sign * coef;
    *ps = e;
    return SW_OK;
}

/* The canonical text and column name of a parsed objective. */
static void objective_names(sw_objective *o, const char *const *tnames)
{
    size_t u = (size_t)snprintf(o->text, sizeof o->text, "%s", o->maximize ? "maximize" : "minimize");
    for (int i = 0; i < o->n_terms && u < sizeof o->text; i++) {
        const sw_obj_term *t = &o->terms[i];
        double c = fabs(t->weight);
        const char *sep = i == 0 ? (t->weight < 0 ? " -" : "") : (t->weight < 0 ? " -" : " +");
        char coef[40] = "";
        if (c != 1.0) snprintf(coef, sizeof coef, " %.10g", c);
        u += (size_t)snprintf(o->text + u, sizeof o->text - u, "%s%s %s%s%s%s", sep, coef,
                              t->over == SW_OVER_WORST ? "worst " : "", t->quantity, t->over == SW_OVER_TERRAIN ? "@" : "",
                              t->over == SW_OVER_TERRAIN && tnames ? tnames[t->terrain] : "");
    }
    const sw_obj_term *t = &o->terms[0];
    if (o->n_terms == 1 && t->weight == 1.0) {
        if (t->over == SW_OVER_MEAN) snprintf(o->quantity, sizeof o->quantity, "%s", t->quantity);
        else if (t->over == SW_OVER_WORST) snprintf(o->quantity, sizeof o->quantity, "worst_%.57s", t->quantity);
        else snprintf(o->quantity, sizeof o->quantity, "objective"); /* NAME@TERRAIN is a history column already */
    } else {
        snprintf(o->quantity, sizeof o->quantity, "objective");
    }
    /* the four of the first studies keep their names */
    for (size_t i = 0; i < NLEGACY; i++)
        if (o->n_terms == 1 && t->weight == 1.0 && o->maximize == legacy[i].maximize && t->over == legacy[i].over &&
            !strcmp(t->quantity, legacy[i].term)) {
            snprintf(o->text, sizeof o->text, "%s", legacy[i].text);
            snprintf(o->quantity, sizeof o->quantity, "%s", legacy[i].quantity);
        }
}

int sw__objective_parse_terms(sw_objective *out, const char *s, const char *text, int nt, const char *const *tnames)
{
    double sign = 1.0;
    out->n_terms = 0;
    for (;;) {
        if (out->n_terms >= SW_OBJ_MAX_TERMS)
            return sw__seterr(SW_ERR_LIMIT, "objective '%s': at most %d terms", text, SW_OBJ_MAX_TERMS);
        int st = parse_term(&out->terms[out->n_terms], &s, sign, text, nt, tnames);
        if (st) return st;
        out->n_terms++;
        s = skip_blank(s);
        if (!*s) break;
        if (*s != '+' && *s != '-')
            return sw__seterr(SW_ERR_INVALID, "objective '%s': '%s' is not + or - and a term", text, s);
        sign = *s == '-' ? -1.0 : 1.0;
        s++;
    }
    return SW_OK;
}

int sw_objective_parse(sw_objective *out, const char *text, int n_terrains, const char *const *terrain_names)
{
    if (!out || !text) return sw__seterr(SW_ERR_INVALID, "no objective given");
    memset(out, 0, sizeof *out);
    static const char *const opts = "e.g. maximize speed, minimize cost_of_transport, maximize worst speed_mm_s, "
                                    "minimize torque_Nm + 0.01 mass_g";
    if (strlen(text) >= SW_OBJ_TEXT_MAX)
        return sw__seterr(SW_ERR_LIMIT, "objective: longer than %d characters", SW_OBJ_TEXT_MAX - 1);
    const char *s = skip_blank(text);
    char sense[32];
    const char *e = read_word(s, sense, sizeof sense);
    if (!e) return sw__seterr(SW_ERR_INVALID, "objective '%s': start with maximize or minimize (%s)", text, opts);
    if (!strcmp(sense, "maximize") || !strcmp(sense, "maximise") || !strcmp(sense, "max")) out->maximize = 1;
    else if (!strcmp(sense, "minimize") || !strcmp(sense, "minimise") || !strcmp(sense, "min")) out->maximize = 0;
    else return sw__seterr(SW_ERR_INVALID, "objective '%s': start with maximize or minimize (%s)", text, opts);
    if (!*skip_blank(e)) return sw__seterr(SW_ERR_INVALID, "objective '%s': what to %s? (%s)", text, sense, opts);
    int st = sw__objective_parse_terms(out, e, text, n_terrains, terrain_names);
    if (st) return st;
    objective_names(out, terrain_names);
    return SW_OK;
}

/* ---- values ---------------------------------------------------------------- */

int sw__objective_qty_find(const char *name)
{
    int q = sw__opt_qty_find(name);
    if (q != -1) return q;
    int r = sw_quantity_find(name); /* the table's rows no constraint bounds (wave_bound_mm_s, ...) */
    return r >= 0 ? r : -1;
}

int sw__objective_qty_known(const char *name)
{
    return sw__objective_qty_find(name) != -1 || sw_opt_quantity_find(name) != NULL;
}

int sw__objective_term_is_result(const sw_obj_term *t)
{
    int q = sw__objective_qty_find(t->quantity);
    return q >= 0 && sw_quantity_row((sw_qid)q)->kind == SW_QK_RESULT;
}

/* Whether a larger value of term t serves objective o. */
static int wants_larger(const sw_objective *o, const sw_obj_term *t) { return (t->weight > 0) == (o->maximize != 0); }

int sw__objective_term_guided(const sw_objective *o, const sw_obj_term *t)
{
    return wants_larger(o, t) && (!strcmp(t->quantity, "speed_mm_s") || !strcmp(t->quantity, "body_lengths_per_cycle"));
}

double sw__objective_combine(const sw_objective *o, int n, const double *w, sw_obj_get get, void *ctx)
{
    double total = 0;
    for (int i = 0; i < o->n_terms; i++) {
        const sw_obj_term *t = &o->terms[i];
        double v;
        if (!sw__objective_term_is_result(t)) {
            v = get(ctx, i, -1);
        } else if (t->over == SW_OVER_TERRAIN) {
            v = t->terrain < n ? get(ctx, i, t->terrain) : NAN;
        } else if (t->over == SW_OVER_WORST) {
            int larger = wants_larger(o, t);
            v = larger ? INFINITY : -INFINITY;
            for (int k = 0; k < n; k++) {
                double x = get(ctx, i, k);
                if (isnan(x)) v = x;
                else if (larger ? x < v : x > v) v = x;
            }
        } else {
            v = 0;
            for (int k = 0; k < n; k++) v += w[k] * get(ctx, i, k);
        }
        total += t->weight * v;
    }
    return total;
}

double sw__objective_term_scale(const sw_obj_term *t, const sw_design *base)
{
    sw_derived bv;
    sw_design_derive(&bv, base);
    double ti;
    int q = sw__objective_qty_find(t->quantity);
    if (!strcmp(t->quantity, "speed_mm_s")) ti = bv.wave_speed_bound * MM; /* an upper bound of the speed */
    else if (!strcmp(t->quantity, "body_lengths_per_cycle"))
        ti = bv.wave_speed_bound / (base->motor_rps * bv.axial_length);
    else if (q >= 0) ti = sw_quantity_row((sw_qid)q)->typical;
    else if (q <= -2) ti = 1.0; /* a margin, mm or deg */
    else {
        double x = NAN;
        ti = sw_design_get(base, t->quantity, &x) == SW_OK && fabs(x) > 0 ? fabs(x) : 1.0;
    }
    return ti > 0 && isfinite(ti) ? ti : 1.0;
}

double sw__objective_scale(const sw_objective *o, const sw_design *base)
{
    double sc = 0;
    for (int i = 0; i < o->n_terms; i++) sc += fabs(o->terms[i].weight) * sw__objective_term_scale(&o->terms[i], base);
    return sc > 0 && isfinite(sc) ? sc : 1.0;
}
