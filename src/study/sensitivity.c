/* Global sensitivities of a sampled study (issue 16; sidewind/study.h,
 * sw_gsa_* and sw_study_gsa_*): the first-order Sobol index of every
 * variable for every stored quantity by the given-data (binning, correlation
 * ratio) estimator, which works on any sample (grid, random, LHS), and on a
 * full grid the Morris-like elementary effects of one-step neighbours.  A
 * file of its own: it reads a finished database as a whole and computes
 * statistics; it neither runs cases (run.c) nor serves single values
 * (db_read.c).  docs/study.md, "Global sensitivities", gives the reasons for
 * the bin rule and the thresholds used here. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sqlite3.h>

#include "base/internal.h"
#include "sidewind/file.h"
#include "sidewind/text.h"
#include "study/db.h"

/* ---- the estimators ------------------------------------------------------------------ */

typedef struct xy {
    double x, y;
} xy;

/* By x, then y: a total order, so that the bootstrap's weights fall on the
 * same pairs whatever the C library's qsort does with ties. */
static int cmp_xy(const void *a, const void *b)
{
    const xy *u = a, *v = b;
    if (u->x != v->x) return u->x < v->x ? -1 : 1;
    return u->y < v->y ? -1 : u->y > v->y;
}

/* The bin count of a random/LHS sample of n: M = n^0.4.  The estimate's
 * error has two parts: E[Y|X] varies inside a bin (a bias that shrinks as
 * the bin width squared, M^-2, so M^-4 in the mean squared error) and each
 * bin mean carries noise (after the null-bias correction a variance of
 * about 2M/n^2).  Their sum is least for M proportional to n^(2/5). */
static int bins_for(long n)
{
    long m = lround(pow((double)n, 0.4));
    return (int)(m < 2 ? 2 : m > SW_GSA_MAX_BINS ? SW_GSA_MAX_BINS : m);
}

/* The bootstrap's standard error of the corrected index: B = 40 Poisson(1)
 * resamples of the pairs (each pair weighted by a Poisson count, the bins
 * kept), from a fixed seed so that the same sample gives the same se.  40
 * resamples estimate a standard deviation to about 11 % (1/sqrt(2B)),
 * enough to say which digit of an index means something. */
#define GSA_BOOTSTRAP 40
#define GSA_BOOTSTRAP_MAX 100000L
static double bootstrap_se(const xy *p, const int *bin_of, long m, int bins)
{
    double sw[SW_GSA_MAX_BINS + 1], sy[SW_GSA_MAX_BINS + 1], acc = 0, acc2 = 0;
    uint64_t rng = 0x5157u + (uint64_t)m;
    int ok = 0;
    for (int r = 0; r < GSA_BOOTSTRAP; r++) {
        memset(sw, 0, sizeof sw);
        memset(sy, 0, sizeof sy);
        double W = 0, S = 0, SS = 0;
        for (long j = 0; j < m; j++) {
            uint64_t z = (rng += 0x9e3779b97f4a7c15ULL);
            z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
            z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
            double u = (double)((z ^ (z >> 31)) >> 11) * 0x1.0p-53, pk = 0.36787944117144233, F = pk;
            int k = 0;
            while (u > F && k < 20) { /* Poisson(1) by its inverse CDF */
                pk /= ++k;
                F += pk;
            }
            if (!k) continue;
            double w = k, y = p[j].y;
            sw[bin_of[j]] += w;
            sy[bin_of[j]] += w * y;
            W += w;
            S += w * y;
            SS += w * y * y;
        }
        double sst = SS - S * S / W, ssb = -S * S / W;
        int nb = 0;
        for (int b = 0; b < bins; b++)
            if (sw[b] > 0) {
                ssb += sy[b] * sy[b] / sw[b];
                nb++;
            }
        if (!(sst > 0) || W <= nb) continue;
        double v = 1 - (W - 1) / (W - nb) * (sst - ssb) / sst;
        acc += v;
        acc2 += v * v;
        ok++;
    }
    if (ok < 2) return NAN;
    double var = (acc2 - acc * acc / ok) / (ok - 1);
    return sqrt(var > 0 ? var : 0);
}

int sw_gsa_first_order(double *s1, double *floor_out, double *se_out, int *bins_out, long *n_out, const double *x,
                       const double *y, long n, int balanced)
{
    if (!s1 || (n > 0 && (!x || !y))) return sw__seterr(SW_ERR_INVALID, "sw_gsa_first_order: NULL argument");
    *s1 = NAN;
    if (floor_out) *floor_out = NAN;
    if (se_out) *se_out = NAN;
    if (bins_out) *bins_out = 0;
    if (n_out) *n_out = 0;
    xy *p = sw__malloc((size_t)(n > 0 ? n : 1) * sizeof *p);
    int *bin_of = sw__malloc((size_t)(n > 0 ? n : 1) * sizeof *bin_of);
    if (!p || !bin_of) {
        free(p);
        free(bin_of);
        return sw__seterr(SW_ERR_NOMEM, "out of memory");
    }
    long m = 0;
    double mean = 0;
    for (long j = 0; j < n; j++)
        if (isfinite(x[j]) && isfinite(y[j])) {
            p[m].x = x[j];
            p[m++].y = y[j];
            mean += y[j];
        }
    if (n_out) *n_out = m;
    if (m < 2) goto done;
    mean /= (double)m;
    qsort(p, (size_t)m, sizeof *p, cmp_xy);
    long levels = 1;
    double sst = 0;
    for (long j = 0; j < m; j++) {
        sst += (p[j].y - mean) * (p[j].y - mean);
        if (j && p[j].x != p[j - 1].x) levels++;
    }
    if (levels < 2 || (balanced ? levels < 3 : m < SW_GSA_MIN_CASES)) goto done; /* not varied, or too few */
    if (!(sst > 1e-24 * (double)m * (mean * mean + 1e-300))) goto done; /* Y constant (to rounding) */
    int target = bins_for(m);
    /* balanced (a full grid) or few levels: one bin per level of x */
    int per_level = balanced || levels <= target;
    double ssb = 0, per = (double)m / target;
    int bins = 0;
    long start = 0;
    for (long j = 0; j < m; j++) {
        int tie_next = j + 1 < m && p[j + 1].x == p[j].x;
        int close = j + 1 == m || (!tie_next && (per_level || (double)(j + 1) >= (bins + 1) * per));
        if (!close) continue;
        double bm = 0;
        for (long t = start; t <= j; t++) {
            bm += p[t].y;
            bin_of[t] = bins;
        }
        long cnt = j + 1 - start;
        bm /= (double)cnt;
        ssb += (double)cnt * (bm - mean) * (bm - mean);
        bins++;
        start = j + 1;
    }
    double ssw = sst - ssb;
    if (balanced) {
        *s1 = ssb / sst; /* exact for the grid's points: nothing to correct */
        if (floor_out) *floor_out = 0;
    } else if (m > bins) {
        /* the correlation ratio's null bias: with no dependence E[SSB/SST]
         * = (M-1)/(n-1); epsilon-squared removes it */
        double f = (double)(m - 1) / (double)(m - bins);
        *s1 = 1 - f * ssw / sst;
        /* with no dependence SSB/SST ~ Beta((M-1)/2, (n-M)/2) */
        double a = 0.5 * (bins - 1), b = 0.5 * (double)(m - bins);
        if (floor_out) *floor_out = f * sqrt(a * b / ((a + b) * (a + b) * (a + b + 1)));
        /* beyond GSA_BOOTSTRAP_MAX pairs the bootstrap would cost more than
         * the rest (B n per index) and the error is below 1/sqrt(n) < 0.004 */
        if (se_out && m <= GSA_BOOTSTRAP_MAX) *se_out = bootstrap_se(p, bin_of, m, bins);
    }
    if (bins_out) *bins_out = bins;
done:
    free(p);
    free(bin_of);
    return SW_OK;
}

int sw_gsa_grid_effects(sw_gsa_effects *out, int n_vars, const int *points, const double *levels, const double *y,
                        int var)
{
    if (!out || !points || !levels || !y || n_vars < 1 || n_vars > SW_OPT_MAX_VARS || var < 0 || var >= n_vars)
        return sw__seterr(SW_ERR_INVALID, "sw_gsa_grid_effects: bad argument");
    memset(out, 0, sizeof *out);
    out->mu_star = out->mu = out->sigma = NAN;
    long total = 1, stride = 1, off = 0;
    for (int i = 0; i < n_vars; i++) {
        if (points[i] < 1) return sw__seterr(SW_ERR_INVALID, "sw_gsa_grid_effects: no points of variable %d", i);
        total *= points[i];
    }
    for (int i = n_vars - 1; i > var; i--) stride *= points[i];
    for (int i = 0; i < var; i++) off += points[i];
    const double *lev = levels + off;
    int L = points[var];
    double sa = 0, s = 0, s2 = 0;
    long n = 0;
    for (long c = 0; c < total; c++) {
        int l = (int)((c / stride) % L);
        if (l + 1 >= L) continue;
        double d = lev[l + 1] - lev[l], y0 = y[c], y1 = y[c + stride];
        if (!(d > 0) || !isfinite(y0) || !isfinite(y1)) continue;
        double e = (y1 - y0) / d;
        sa += fabs(e);
        s += e;
        s2 += e * e;
        n++;
    }
    out->n = n;
    if (!n) return SW_OK;
    out->mu_star = sa / (double)n;
    out->mu = s / (double)n;
    if (n > 1) {
        double v = (s2 - s * s / (double)n) / (double)(n - 1);
        out->sigma = sqrt(v > 0 ? v : 0);
    }
    return SW_OK;
}

/* ---- a study's table ---------------------------------------------------------------- */

/* The columns that are solver diagnostics or timing, not design quantities. */
static int column_skipped(const char *name)
{
    return !strcmp(name, "elapsed_s") || !strcmp(name, "residual_N") || !strcmp(name, "iterations") ||
           !strcmp(name, "evaluations");
}

/* What the table is computed from, read from the database in three queries. */
typedef struct gsa_data {
    long n_cases;
    int nv, nt, nq, version;
    int col[32];           /* result column index of quantity q */
    int *gen;              /* [case]: generator, -1 not in the sample */
    char *is_grid;         /* [case]: of a grid generator */
    double *x;             /* [case * nv + i] */
    signed char *status;   /* [case] on the terrain read last, -1: no result */
    double *y;             /* [q * n_cases + case] on the terrain read last (one terrain at a time:
                            * n_cases x nq doubles, 16 MB per 100 000 cases) */
    sqlite3 *db;           /* open while computing */
    const char *path;
} gsa_data;

static void data_free(gsa_data *d)
{
    free(d->gen);
    free(d->is_grid);
    free(d->x);
    free(d->status);
    free(d->y);
    sqlite3_close(d->db);
}

static int read_cases(gsa_data *d, sqlite3 *db, const char *path, sw_study_gsa *g)
{
    sqlite3_stmt *q = NULL;
    int rc, st = SW_OK, grid = 0, lhs = 0;
    if (sqlite3_prepare_v2(db, "SELECT id, generator, kind FROM cases", -1, &q, NULL) != SQLITE_OK)
        return sw__db_fail(db, SW_ERR_IO, path, "reading the cases");
    int *gen_all = sw__malloc((size_t)(d->n_cases + 1) * sizeof *gen_all);
    if (!gen_all) st = sw__seterr(SW_ERR_NOMEM, "out of memory");
    while (!st && (rc = sqlite3_step(q)) == SQLITE_ROW) {
        long id = (long)sqlite3_column_int64(q, 0);
        const unsigned char *k = sqlite3_column_text(q, 2);
        if (id < 0 || id >= d->n_cases || !k) continue;
        int is_grid = !strcmp((const char *)k, "grid"), is_lhs = !strcmp((const char *)k, "lhs");
        gen_all[id] = sqlite3_column_int(q, 1);
        d->is_grid[id] = (char)is_grid;
        d->gen[id] = is_grid || is_lhs ? gen_all[id] : -1;
        grid += is_grid;
        lhs += is_lhs;
    }
    sqlite3_finalize(q);
    if (!st && !grid && !lhs) /* no design of experiments: every case */
        for (long c = 0; c < d->n_cases; c++) d->gen[c] = gen_all[c];
    free(gen_all);
    snprintf(g->sample, sizeof g->sample, "%s", grid && lhs ? "grid+lhs" : grid ? "grid" : lhs ? "lhs"
                                                                                     : "all cases (no grid or lhs)");
    return st;
}

static int read_inputs(gsa_data *d, sqlite3 *db, const char *path)
{
    sqlite3_stmt *q = NULL;
    int rc, st = SW_OK;
    if (sqlite3_prepare_v2(db, "SELECT case_id, var, value FROM inputs", -1, &q, NULL) != SQLITE_OK)
        return sw__db_fail(db, SW_ERR_IO, path, "reading the inputs");
    while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
        long id = (long)sqlite3_column_int64(q, 0);
        int v = sqlite3_column_int(q, 1);
        if (id >= 0 && id < d->n_cases && v >= 0 && v < d->nv) d->x[id * d->nv + v] = sw__db_col_real(q, 2);
    }
    if (rc != SQLITE_DONE) st = sw__db_fail(db, SW_ERR_IO, path, "reading the inputs");
    sqlite3_finalize(q);
    return st;
}

/* Terrain k's statuses and values into d->status, d->y. */
static int read_terrain(gsa_data *d, int k)
{
    sqlite3 *db = d->db;
    const char *path = d->path;
    sqlite3_stmt *q = NULL;
    int rc = SQLITE_DONE, st = SW_OK;
    size_t n = (size_t)(d->n_cases ? d->n_cases : 1);
    memset(d->status, -1, n);
    for (size_t j = 0; j < n * (size_t)d->nq; j++) d->y[j] = NAN;
    char sql[2048];
    size_t u = (size_t)snprintf(sql, sizeof sql, "SELECT case_id, terrain, status");
    for (int j = 0; j < d->nq && u < sizeof sql; j++)
        u += (size_t)snprintf(sql + u, sizeof sql - u, ", %s", sw__study_column_since(d->col[j]) <= d->version
                                                                  ? sw_study_result_column(d->col[j]) : "NULL");
    if (u < sizeof sql) snprintf(sql + u, sizeof sql - u, " FROM results WHERE terrain = ?1");
    if (sqlite3_prepare_v2(db, sql, -1, &q, NULL) != SQLITE_OK) return sw__db_fail(db, SW_ERR_IO, path, "reading the results");
    if (sqlite3_bind_int(q, 1, k) != SQLITE_OK) st = sw__db_fail(db, SW_ERR_IO, path, "reading the results");
    while (!st && (rc = sqlite3_step(q)) == SQLITE_ROW) {
        long id = (long)sqlite3_column_int64(q, 0);
        const unsigned char *t = sqlite3_column_text(q, 2);
        int s = t ? sw__study_status_from_str((const char *)t) : -1;
        if (id < 0 || id >= d->n_cases || s < 0) continue;
        d->status[id] = (signed char)s;
        for (int j = 0; j < d->nq; j++) d->y[(long)j * d->n_cases + id] = sw__db_col_real(q, 3 + j);
    }
    if (!st && rc != SQLITE_DONE) st = sw__db_fail(db, SW_ERR_IO, path, "reading the results");
    sqlite3_finalize(q);
    return st;
}

static int data_read(gsa_data *d, sw_study_gsa *g, const char *path, sw_study_db *sdb)
{
    d->n_cases = sw_study_db_case_count(sdb);
    d->nv = g->n_vars;
    d->nt = g->n_terrains;
    d->nq = g->n_quantities;
    d->version = sw_study_db_schema_version(sdb);
    size_t n = (size_t)(d->n_cases ? d->n_cases : 1);
    d->gen = sw__malloc(n * sizeof *d->gen);
    d->is_grid = sw__calloc(n, 1);
    d->x = sw__malloc(n * (size_t)d->nv * sizeof *d->x);
    d->status = sw__malloc(n);
    d->y = sw__malloc(n * (size_t)d->nq * sizeof *d->y);
    if (!d->gen || !d->is_grid || !d->x || !d->status || !d->y) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    for (size_t c = 0; c < n; c++) d->gen[c] = -1;
    for (size_t j = 0; j < n * (size_t)d->nv; j++) d->x[j] = NAN;
    d->path = path;
    int st = sw__db_open_existing(&d->db, path, SQLITE_OPEN_READONLY);
    if (!st) st = read_cases(d, d->db, path, g);
    if (!st) st = read_inputs(d, d->db, path);
    return st;
}

/* The full grid of the sample: the grid generator with the most cases,
 * when its cases are every combination of their variables' levels once.
 * map[linear index, the last variable fastest] = case id. */
typedef struct gsa_grid {
    int gen, points[SW_OPT_MAX_VARS];
    long count, *map;
    double *levels; /* concatenated, sorted */
} gsa_grid;

static int cmp_double(const void *a, const void *b)
{
    double u = *(const double *)a, v = *(const double *)b;
    return u < v ? -1 : u > v;
}

static int find_grid(gsa_grid *G, const gsa_data *d)
{
    memset(G, 0, sizeof *G);
    G->gen = -1;
    long best = 0;
    for (int gi = 0; gi < SW_STUDY_MAX_GENERATORS; gi++) {
        long c = 0;
        for (long id = 0; id < d->n_cases; id++) c += d->is_grid[id] && d->gen[id] == gi;
        if (c > best) best = c, G->gen = gi;
    }
    if (best < 2) { /* no grid (a grid has two points of a variable at least) */
        G->gen = -1;
        return SW_OK;
    }
    G->count = best;
    G->levels = sw__malloc((size_t)best * (size_t)d->nv * sizeof *G->levels);
    G->map = sw__malloc((size_t)best * sizeof *G->map);
    double *tmp = sw__malloc((size_t)best * sizeof *tmp);
    if (!G->levels || !G->map || !tmp) {
        free(tmp);
        return sw__seterr(SW_ERR_NOMEM, "out of memory");
    }
    long off = 0, total = 1;
    for (int i = 0; i < d->nv; i++) {
        long m = 0;
        for (long id = 0; id < d->n_cases; id++)
            if (d->is_grid[id] && d->gen[id] == G->gen) tmp[m++] = d->x[id * d->nv + i];
        qsort(tmp, (size_t)m, sizeof *tmp, cmp_double);
        int L = 0;
        for (long j = 0; j < m; j++)
            if (!j || tmp[j] != tmp[j - 1]) G->levels[off + L++] = tmp[j];
        G->points[i] = L;
        off += L;
        total *= L;
    }
    free(tmp);
    int full = total == best;
    for (long j = 0; j < best; j++) G->map[j] = -1;
    for (long id = 0; id < d->n_cases && full; id++) {
        if (!(d->is_grid[id] && d->gen[id] == G->gen)) continue;
        long lin = 0;
        off = 0;
        for (int i = 0; i < d->nv; i++) {
            const double *lv = G->levels + off, xv = d->x[id * d->nv + i];
            int l = 0;
            while (l < G->points[i] && lv[l] != xv) l++;
            if (l == G->points[i]) full = 0; /* not one of the levels (NaN) */
            lin = lin * G->points[i] + l;
            off += G->points[i];
        }
        if (lin >= best || G->map[lin] >= 0) full = 0;
        else G->map[lin] = id;
    }
    if (!full) G->gen = -1;
    return SW_OK;
}

static int valid_status(int s) { return s == SW_CASE_OK || s == SW_CASE_STUCK; }

/* Terrain k, quantity j: every variable's entry. */
/* One quantity's entries row[0 .. nv-1] from its values y[case] (stt:
 * the cases' statuses on its terrain, NULL: every finite value counts). */
static int compute_one(sw_study_gsa *g, const gsa_data *d, const gsa_grid *G, const double *y, const signed char *stt,
                       sw_gsa_index *row, double *xs, double *ys, double *yg)
{
    long m = 0, grid_ok = 0, others = 0;
    for (long c = 0; c < d->n_cases; c++) {
        if (d->gen[c] < 0) continue;
        int ok = (!stt || valid_status(stt[c])) && isfinite(y[c]);
        if (G->gen >= 0 && d->is_grid[c] && d->gen[c] == G->gen) grid_ok += ok;
        else others++;
        ys[m++] = ok ? y[c] : NAN;
    }
    /* balanced: the sample is the full grid alone, every point with a value */
    int balanced = G->gen >= 0 && !others && grid_ok == G->count;
    if (G->gen >= 0)
        for (long l = 0; l < G->count; l++) {
            long c = G->map[l];
            yg[l] = !stt || valid_status(stt[c]) ? y[c] : NAN;
        }
    for (int i = 0; i < d->nv; i++) {
        sw_gsa_index *e = &row[i];
        long t = 0;
        for (long c = 0; c < d->n_cases; c++)
            if (d->gen[c] >= 0) xs[t++] = d->x[c * d->nv + i];
        int st = sw_gsa_first_order(&e->s1, &e->floor, &e->se, &e->bins, &e->n, xs, ys, m, balanced);
        if (st) return st;
        e->ee.mu_star = e->ee.mu = e->ee.sigma = e->mu_star_range = e->sigma_range = NAN;
        e->ee.n = 0;
        if (G->gen >= 0 && (st = sw_gsa_grid_effects(&e->ee, d->nv, G->points, G->levels, yg, i))) return st;
        double range = g->hi[i] - g->lo[i];
        e->mu_star_range = e->ee.mu_star * range;
        e->sigma_range = e->ee.sigma * range;
    }
    return SW_OK;
}

static int compute(sw_study_gsa *g, gsa_data *d, sw_study_db *sdb)
{
    gsa_grid G;
    int st = find_grid(&G, d);
    size_t n = (size_t)(d->n_cases ? d->n_cases : 1);
    double *xs = sw__malloc(n * sizeof *xs), *ys = sw__malloc(n * sizeof *ys);
    double *yg = sw__malloc((size_t)(G.count ? G.count : 1) * sizeof *yg);
    if (!st && (!xs || !ys || !yg)) st = sw__seterr(SW_ERR_NOMEM, "out of memory");
    g->grid = !st && G.gen >= 0;
    for (int i = 0; i < d->nv && g->grid; i++) g->grid_points[i] = G.points[i];
    for (int i = 0; i < d->nv; i++) {
        g->lo[i] = INFINITY;
        g->hi[i] = -INFINITY;
    }
    for (long c = 0; c < d->n_cases; c++) {
        if (d->gen[c] < 0) continue;
        g->sample_cases++;
        for (int i = 0; i < d->nv; i++) {
            double v = d->x[c * d->nv + i];
            if (v < g->lo[i]) g->lo[i] = v;
            if (v > g->hi[i]) g->hi[i] = v;
        }
    }
    for (int k = 0; k < d->nt && !st; k++) {
        if ((st = read_terrain(d, k))) break;
        for (long c = 0; c < d->n_cases; c++)
            if (d->gen[c] >= 0) {
                if (valid_status(d->status[c])) g->used[k]++;
                else g->excluded[k]++;
            }
        for (int j = 0; j < d->nq && !st; j++)
            st = compute_one(g, d, &G, d->y + (long)j * d->n_cases, d->status,
                             &g->index[((long)k * g->n_quantities + j) * g->n_vars], xs, ys, yg);
    }
    /* the study's objective over its terrains (sw_study_db_case: NaN when a
     * terrain failed), into d->y's first row */
    for (long c = 0; c < d->n_cases && !st; c++) {
        d->y[c] = NAN;
        if (d->gen[c] >= 0 && (st = sw_study_db_case(&d->y[c], NULL, NULL, 0, NULL, sdb, c))) break;
        if (d->gen[c] >= 0 && isfinite(d->y[c])) g->objective_used++;
    }
    if (!st) st = compute_one(g, d, &G, d->y, NULL, g->objective, xs, ys, yg);
    free(xs);
    free(ys);
    free(yg);
    free(G.levels);
    free(G.map);
    return st;
}

int sw_study_gsa_compute(sw_study_gsa **out, const char *db_path)
{
    if (!out || !db_path) return sw__seterr(SW_ERR_INVALID, "sw_study_gsa_compute: NULL argument");
    *out = NULL;
    sw_study_db *sdb = NULL;
    int st = sw_study_db_open(&sdb, db_path);
    if (st) return st;
    sw_study_gsa *g = sw__calloc(1, sizeof *g);
    gsa_data d;
    memset(&d, 0, sizeof d);
    if (!g) {
        sw_study_db_free(sdb);
        return sw__seterr(SW_ERR_NOMEM, "out of memory");
    }
    g->n_vars = sw_study_db_var_count(sdb);
    g->n_terrains = sw_study_db_terrain_count(sdb);
    for (int i = 0; i < g->n_vars; i++) snprintf(g->var[i], sizeof g->var[0], "%s", sw_study_db_var_key(sdb, i));
    for (int k = 0; k < g->n_terrains; k++)
        snprintf(g->terrain[k], sizeof g->terrain[0], "%s", sw_study_db_terrain_name(sdb, k));
    for (int c = 0; sw_study_result_column(c) && g->n_quantities < 32; c++)
        if (!column_skipped(sw_study_result_column(c))) {
            d.col[g->n_quantities] = c;
            g->quantity[g->n_quantities++] = sw_study_result_column(c);
        }
    g->index = sw__calloc((size_t)g->n_terrains * (size_t)g->n_quantities * (size_t)g->n_vars, sizeof *g->index);
    st = g->index ? data_read(&d, g, db_path, sdb) : sw__seterr(SW_ERR_NOMEM, "out of memory");
    snprintf(g->objective_name, sizeof g->objective_name, "%s", sw_study_db_objective(sdb));
    if (!st) st = compute(g, &d, sdb);
    data_free(&d);
    sw_study_db_free(sdb);
    if (st) {
        sw_study_gsa_free(g);
        return st;
    }
    *out = g;
    return SW_OK;
}

void sw_study_gsa_free(sw_study_gsa *g)
{
    if (!g) return;
    free(g->index);
    free(g);
}

const sw_gsa_index *sw_study_gsa_at(const sw_study_gsa *g, int k, int q, int i)
{
    if (!g || k < 0 || k >= g->n_terrains || q < 0 || q >= g->n_quantities || i < 0 || i >= g->n_vars) return NULL;
    return &g->index[((long)k * g->n_quantities + q) * g->n_vars + i];
}

int sw_study_gsa_quantity(const sw_study_gsa *g, const char *name)
{
    for (int q = 0; g && name && q < g->n_quantities; q++)
        if (!strcmp(g->quantity[q], name)) return q;
    return -1;
}

/* ---- JSON ------------------------------------------------------------------------------ */

static void jnum(FILE *f, double v)
{
    if (isfinite(v)) fprintf(f, "%.6g", v);
    else fputs("null", f);
}

/* {"key": {"S1": ..., ...}, ...}: one quantity's entries, a variable each. */
static void json_entries(FILE *f, const sw_study_gsa *g, const sw_gsa_index *row)
{
    fputc('{', f);
    for (int i = 0; i < g->n_vars; i++) {
        const sw_gsa_index *e = &row[i];
        fputs(i ? ", " : "", f);
        sw_json_string(f, g->var[i]);
        fputs(": {\"S1\": ", f);
        jnum(f, e->s1);
        fputs(", \"se\": ", f);
        jnum(f, e->se);
        fputs(", \"noise\": ", f);
        jnum(f, e->floor);
        fprintf(f, ", \"bins\": %d, \"n\": %ld", e->bins, e->n);
        if (g->grid) {
            fputs(", \"ee_mu_star\": ", f);
            jnum(f, e->ee.mu_star);
            fputs(", \"ee_mu\": ", f);
            jnum(f, e->ee.mu);
            fputs(", \"ee_sigma\": ", f);
            jnum(f, e->ee.sigma);
            fputs(", \"ee_mu_star_range\": ", f);
            jnum(f, e->mu_star_range);
            fprintf(f, ", \"ee_n\": %ld", e->ee.n);
        }
        fputc('}', f);
    }
    fputc('}', f);
}

void sw_study_gsa_json(FILE *f, const sw_study_gsa *g, int indent)
{
    if (!f || !g) return;
    int p = indent;
    fprintf(f, "{\n%*s\"estimator\": \"first-order Sobol indices by binning (correlation ratio); elementary effects "
               "of grid neighbours\",\n", p + 2, "");
    fprintf(f, "%*s\"sample\": ", p + 2, "");
    sw_json_string(f, g->sample);
    fprintf(f, ",\n%*s\"sample_cases\": %ld,\n%*s\"min_cases\": %d,\n%*s\"full_grid\": %s,\n", p + 2, "",
            g->sample_cases, p + 2, "", SW_GSA_MIN_CASES, p + 2, "", g->grid ? "true" : "false");
    fprintf(f, "%*s\"variables\": [", p + 2, "");
    for (int i = 0; i < g->n_vars; i++) {
        fprintf(f, "%s{\"key\": ", i ? ", " : "");
        sw_json_string(f, g->var[i]);
        fputs(", \"min\": ", f);
        jnum(f, g->lo[i]);
        fputs(", \"max\": ", f);
        jnum(f, g->hi[i]);
        if (g->grid) fprintf(f, ", \"grid_points\": %d", g->grid_points[i]);
        fputc('}', f);
    }
    fprintf(f, "],\n%*s\"terrains\": [\n", p + 2, "");
    for (int k = 0; k < g->n_terrains; k++) {
        fprintf(f, "%*s{\"terrain\": ", p + 4, "");
        sw_json_string(f, g->terrain[k]);
        fprintf(f, ", \"used\": %ld, \"excluded\": %ld, \"quantities\": {\n", g->used[k], g->excluded[k]);
        for (int q = 0; q < g->n_quantities; q++) {
            fprintf(f, "%*s\"%s\": ", p + 6, "", g->quantity[q]);
            json_entries(f, g, sw_study_gsa_at(g, k, q, 0));
            fprintf(f, "%s\n", q + 1 < g->n_quantities ? "," : "");
        }
        fprintf(f, "%*s}}%s\n", p + 4, "", k + 1 < g->n_terrains ? "," : "");
    }
    fprintf(f, "%*s],\n%*s\"objective\": {\"objective\": ", p + 2, "", p + 2, "");
    sw_json_string(f, g->objective_name);
    fprintf(f, ", \"used\": %ld, \"indices\": ", g->objective_used);
    json_entries(f, g, g->objective);
    fprintf(f, "}\n%*s}", p, "");
}

int sw_study_gsa_write_summary(const sw_study_gsa *g, const char *study_name, const char *db_path, const char *path)
{
    if (!g || !path) return sw__seterr(SW_ERR_INVALID, "sw_study_gsa_write_summary: NULL argument");
    sw_atomic_file a = {.f = NULL};
    int st = sw_atomic_open(&a, path, "w");
    if (st) return st;
    fputs("{\n  \"study\": ", a.f);
    sw_json_string(a.f, study_name ? study_name : "");
    fputs(",\n  \"database\": ", a.f);
    sw_json_string(a.f, db_path ? db_path : "");
    fputs(",\n  \"sensitivity\": ", a.f);
    sw_study_gsa_json(a.f, g, 2);
    fputs("\n}\n", a.f);
    return sw_atomic_commit(&a, 1);
}
