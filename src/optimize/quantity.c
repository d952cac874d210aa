/* The named quantities a constraint can bound: the rows of the quantities
 * table (model/quantities.h) marked `bound`, in its order, and every
 * numeric design key, and each of the parts' buildability margins.  A file of its own because it is the optimizer's
 * side of the one table: names, "did you mean", and the value of a
 * constraint's quantity where it applies.  A new quantity is one row in
 * model/quantities.h, not a change here. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>

#include "base/internal.h"
#include "sidewind/quantities.h"
#include "optimize/internal.h"

#define SW_Q_IF1(...) __VA_ARGS__
#define SW_Q_IF0(...)
#define SW_Q_IF_(bound) SW_Q_IF##bound
#define OPT_KIND(kind) ((kind) == SW_QK_RESULT ? SW_QTY_RESULT : (kind) == SW_QK_DERIVED ? SW_QTY_DERIVED : SW_QTY_DESIGN)

/* The bound rows: their public description and their row in the table. */
static const sw_opt_quantity_info qtys[] = {
#define ROW(id, name, kind, format, bound, typical, value, applies, help) SW_Q_IF_(bound)({name, OPT_KIND(kind), help},)
    SW_QUANTITIES(ROW)
#undef ROW
};
static const sw_qid qty_row[] = {
#define ROW(id, name, kind, format, bound, typical, value, applies, help) SW_Q_IF_(bound)(SW_Q_##id,)
    SW_QUANTITIES(ROW)
#undef ROW
};
#define NQTY (sizeof qtys / sizeof qtys[0])

/* Each buildability margin of the parts (sw_parts_margins) as a derived
 * quantity "margin.NAME_UNIT" (margin.shell.lug_layer_mm, ...; a rule
 * without a unit is "margin.NAME"), in the parts' order: the names of the
 * default design's rules, which are every design's (a rule that does not
 * apply reads +inf there, and a constraint on it is not applicable). */
static sw_opt_quantity_info mqs[SW_PARTS_MAX_MARGINS];
static char mq_name[SW_PARTS_MAX_MARGINS][64], mq_help[SW_PARTS_MAX_MARGINS][96];
static const char *mq_rule[SW_PARTS_MAX_MARGINS]; /* the parts' own name of each */
static size_t n_mqs;
static pthread_once_t mqs_once = PTHREAD_ONCE_INIT;

static void mqs_build(void)
{
    sw_design d;
    sw_parts_margin m[SW_PARTS_MAX_MARGINS];
    size_t n = 0;
    sw_design_default(&d);
    if (sw_parts_margins(&d, m, SW_PARTS_MAX_MARGINS, &n, NULL) != SW_OK) return;
    for (size_t i = 0; i < n && i < SW_PARTS_MAX_MARGINS; i++) {
        snprintf(mq_name[i], sizeof mq_name[i], "margin.%s%s%s", m[i].name, m[i].unit[0] ? "_" : "", m[i].unit);
        snprintf(mq_help[i], sizeof mq_help[i], "buildability margin %s (>= 0: the rule holds)%s%s", m[i].name,
                 m[i].unit[0] ? ", " : "", m[i].unit);
        mqs[i] = (sw_opt_quantity_info){mq_name[i], SW_QTY_DERIVED, mq_help[i]};
        mq_rule[i] = m[i].name;
        n_mqs = i + 1;
    }
}

static size_t margin_count(void)
{
    pthread_once(&mqs_once, mqs_build);
    return n_mqs;
}

/* -2 - i for margin quantity i, or 0 when name is none */
static int margin_code(const char *name)
{
    for (size_t i = 0; i < margin_count(); i++)
        if (!strcmp(mq_name[i], name)) return -2 - (int)i;
    return 0;
}

/* The value of margin quantity i for design d: NaN when it cannot be
 * computed or does not apply (returns 0 then). */
static int margin_value(size_t i, const sw_design *d, double *out)
{
    sw_parts_margin m[SW_PARTS_MAX_MARGINS];
    size_t n = 0;
    *out = NAN;
    if (i >= margin_count() || sw_parts_margins(d, m, SW_PARTS_MAX_MARGINS, &n, NULL) != SW_OK) return 0;
    for (size_t k = 0; k < n && k < SW_PARTS_MAX_MARGINS; k++)
        if (!strcmp(m[k].name, mq_rule[i])) {
            if (isinf(m[k].value) && m[k].value > 0) return 0; /* the rule does not apply */
            *out = m[k].value;
            return !isnan(*out);
        }
    return 0;
}

size_t sw_opt_quantity_count(void) { return NQTY + margin_count(); }

const sw_opt_quantity_info *sw_opt_quantity_at(size_t i)
{
    if (i < NQTY) return &qtys[i];
    return i - NQTY < margin_count() ? &mqs[i - NQTY] : NULL;
}

/* The numeric design keys as quantities (built once). */
static sw_opt_quantity_info dkeys[64];
static size_t n_dkeys;
static pthread_once_t dkeys_once = PTHREAD_ONCE_INIT;

static void dkeys_build(void)
{
    for (size_t i = 0; i < sw_design_key_count() && n_dkeys < 64; i++) {
        const sw_key_info *k = sw_design_key(i);
        if (k->type != SW_KEY_NUMBER && k->type != SW_KEY_INTEGER) continue;
        dkeys[n_dkeys].name = k->key;
        dkeys[n_dkeys].kind = SW_QTY_DESIGN;
        dkeys[n_dkeys].help = k->help;
        n_dkeys++;
    }
}

/* index into qtys, or -1 */
static int qty_index(const char *name)
{
    for (size_t i = 0; i < NQTY; i++)
        if (!strcmp(qtys[i].name, name)) return (int)i;
    return -1;
}

int sw__opt_qty_find(const char *name)
{
    int i = qty_index(name);
    if (i >= 0) return (int)qty_row[i];
    int m = margin_code(name);
    return m ? m : -1;
}

const sw_opt_quantity_info *sw_opt_quantity_find(const char *name)
{
    if (!name) return NULL;
    int i = qty_index(name);
    if (i >= 0) return &qtys[i];
    int m = margin_code(name);
    if (m) return &mqs[-2 - m];
    pthread_once(&dkeys_once, dkeys_build);
    for (size_t k = 0; k < n_dkeys; k++)
        if (!strcmp(dkeys[k].name, name)) return &dkeys[k];
    return NULL;
}

const char *sw_opt_quantity_suggest(const char *name)
{
    if (!name) return NULL;
    pthread_once(&dkeys_once, dkeys_build);
    const char *names[NQTY + SW_PARTS_MAX_MARGINS + 64];
    size_t n = 0;
    for (size_t i = 0; i < NQTY; i++) names[n++] = qtys[i].name;
    for (size_t i = 0; i < margin_count(); i++) names[n++] = mq_name[i];
    for (size_t i = 0; i < n_dkeys; i++) names[n++] = dkeys[i].name;
    /* the name with its unit left out ("amplitude" -> "amplitude_mm") */
    size_t l = strlen(name);
    for (size_t i = 0; i < n; i++)
        if (l > 0 && !strncmp(names[i], name, l) && names[i][l] == '_') return names[i];
    return sw__suggest_among(name, names, n);
}

int sw__opt_qty_value(int q, const char *name, const sw_design *d, const sw_derived *v, const sw_steady_result *r,
                      double *out)
{
    if (q <= -2) return margin_value((size_t)(-2 - q), d, out);
    if (q < 0) {
        *out = NAN;
        return sw_design_get(d, name, out) == SW_OK;
    }
    if (sw_quantity_row((sw_qid)q)->kind == SW_QK_RESULT && !r) {
        *out = NAN;
        return 0;
    }
    *out = sw_quantity_value((sw_qid)q, d, v, r);
    if (!sw_quantity_applies((sw_qid)q, d, r, *out)) {
        *out = NAN;
        return 0;
    }
    return 1;
}

int sw_opt_quantity_eval(double *out, const char *name, const sw_design *d, const sw_steady_result *r)
{
    if (!out || !name || !d) return sw__seterr(SW_ERR_INVALID, "sw_opt_quantity_eval: NULL argument");
    const sw_opt_quantity_info *q = sw_opt_quantity_find(name);
    if (!q) return sw__seterr(SW_ERR_INVALID, "unknown quantity '%s'", name);
    if (q->kind == SW_QTY_RESULT && !r)
        return sw__seterr(SW_ERR_INVALID, "quantity '%s' needs a steady-state result", name);
    sw_derived v;
    sw_design_derive(&v, d);
    sw__opt_qty_value(sw__opt_qty_find(name), name, d, &v, r, out);
    return SW_OK;
}
