/* sidewind study: design studies into a SQLite database (issue 6).  Thin:
 * load the study and its cases, make the plan, call sw_study_run(), print
 * the summary.  Under mpirun (Open MPI; MPICH's PMI too) each rank runs its
 * shard of the plan into its own database, and rank 0 merges them at the
 * end.  The program does not link MPI: when launched that way it loads the
 * MPI module (cli/mpi_glue.h) from beside its own installed path, so plain
 * runs and other commands never map MPI.  docs/study.md. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/stat.h>
#include <unistd.h>

#include <omp.h>

#include "cli/cli.h"
#include "sidewind/study.h"

#ifdef SW_HAVE_MPI
#include <dlfcn.h>

#include "cli/mpi_glue.h"
#endif


static const char study_usage[] =
    "usage: sidewind study STUDY.yaml [--db FILE] [--resume] [--jobs N] [--shard K/N] [--quiet]\n"
    "       sidewind study export DB --csv FILE [--no-timing]\n"
    "       sidewind study merge [--force] OUT SHARD...\n"
    "       sidewind study info DB\n"
    "\n"
    "Run a design study: every case of the study file's 'cases:' generators\n"
    "(grid, lhs, list, csv, optimize; docs/study.md) on every terrain, each\n"
    "result committed to a SQLite database as it finishes.  Failed cases are\n"
    "stored with their status and message; the study goes on.  Prints a summary\n"
    "(counts by status, best cases per objective) at the end.\n"
    "\n"
    "options:\n"
    "  --db FILE        the database (default export/<study name>/study.db)\n"
    "  --resume         continue an existing database of the same study: run only the\n"
    "                   cases without a result (refused if the study file changed)\n"
    "  --jobs N         threads (default: all cores)\n"
    "  --shard K/N      run only the cases with index % N == K (0 <= K < N), into --db;\n"
    "                   join the shards with 'sidewind study merge'\n"
    "  --quiet          no progress line (it shows only on a terminal) and no summary\n"
    "  -h, --help       this help\n"
    "\n"
    "Under mpirun (e.g. mpirun -n 4 sidewind study S.yaml --db D) rank K of N\n"
    "runs shard K/N into D.shard-K-of-N; rank 0 merges them into D at the end.\n"
    "\n"
    "export writes one CSV row per case and terrain (atomically); --no-timing\n"
    "leaves out the elapsed_s column, for comparing databases.  merge joins shard\n"
    "databases of one study into OUT.  info prints the summary of a database.\n"
    "\n"
    "Exit status: 0 done (failed cases are data), 1 runtime failure (cannot write\n"
    "the database, or another study is writing it), 2 bad study file, option or\n"
    "database (foreign, corrupt, of another study), 130 interrupted (SIGINT/SIGTERM;\n"
    "the database is consistent and --resume finishes it).\n";

static const char export_usage[] =
    "usage: sidewind study export DB --csv FILE [--no-timing]\n"
    "\n"
    "Write one CSV row per case and terrain of the study database DB into FILE\n"
    "(atomically).\n"
    "\n"
    "options:\n"
    "  --csv FILE   the CSV file to write\n"
    "  --no-timing  leave out the elapsed_s column, for comparing databases\n"
    "  -h, --help   this help\n";

static const char merge_usage[] =
    "usage: sidewind study merge [--force] OUT SHARD...\n"
    "\n"
    "Join the shard databases of one study (sidewind study --shard K/N) into\n"
    "OUT, a new file, then print its summary.\n"
    "\n"
    "options:\n"
    "  --force     replace OUT if it exists (it is refused otherwise)\n"
    "  -h, --help  this help\n";

static const char info_usage[] =
    "usage: sidewind study info DB\n"
    "\n"
    "Print the summary of a study database: counts by status, best cases per\n"
    "objective.\n"
    "\n"
    "options:\n"
    "  -h, --help  this help\n";

/* ---- signals and progress ------------------------------------------------------ */

typedef struct progress_state {
    int tty;
    double last;
    int shown;
} progress_state;

static double mono(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Cases done, rate and ETA on a terminal, at most ten times a second. */
static int show_progress(const sw_study_progress *p, void *payload)
{
    progress_state *ps = payload;
    if (ps->tty) {
        double t = mono();
        if (!ps->shown || t - ps->last >= 0.1 || p->done == p->total) {
            ps->last = t;
            ps->shown = 1;
            double rate = p->elapsed > 0 ? (double)p->ran / p->elapsed : 0;
            long eta = rate > 0 ? (long)((double)(p->total - p->done) / rate + 0.5) : 0;
            fprintf(stderr, "\rstudy: %ld/%ld cases (%ld failed), %.0f cases/s, ETA %ld:%02ld   ", p->done, p->total,
                    p->failed, rate, eta / 60, eta % 60);
            fflush(stderr);
        }
    }
    return cli_interrupted != 0;
}

/* ---- summary ---------------------------------------------------------------------- */

static void print_case(sw_study_db *db, long id)
{
    double x[SW_OPT_MAX_VARS];
    if (sw_study_db_case(NULL, NULL, NULL, 0, x, db, id) != SW_OK) return;
    printf(" (");
    for (int i = 0; i < sw_study_db_var_count(db); i++)
        printf("%s%s %.6g", i ? ", " : "", sw_study_db_var_key(db, i), x[i]);
    printf(")");
}

static void print_best(sw_study_db *db, const char *label, const sw_study_best *b, int nt, const char *unit)
{
    for (int k = 0; k < nt; k++) {
        printf("  %-10s %s: ", k ? "" : label, sw_study_db_terrain_name(db, k));
        if (b[k].id < 0) {
            printf("none\n");
            continue;
        }
        printf("case %ld, %.6g%s", b[k].id, b[k].value, unit);
        print_case(db, b[k].id);
        printf("\n");
    }
}

/* The largest first-order indices of the main quantities on each terrain
 * (sidewind/study.h: sw_study_gsa_*), with the elementary effects on a
 * full grid; docs/study.md, "Global sensitivities". */
/* One quantity's line: its largest three indices (row: an entry per variable). */
static void print_indices(const sw_study_gsa *g, const char *label, const sw_gsa_index *row)
{
    int order[SW_OPT_MAX_VARS] = {0}, n = 0;
    for (int i = 0; i < g->n_vars; i++) order[n++] = i;
    for (int a = 1; a < n; a++) /* by S1, largest first (NaN last) */
        for (int b = a; b > 0; b--) {
            double u = row[order[b]].s1, v = row[order[b - 1]].s1;
            if (!(u > v || (isnan(v) && !isnan(u)))) break;
            int t = order[b];
            order[b] = order[b - 1];
            order[b - 1] = t;
        }
    printf("      %-22s", label);
    if (isnan(row[order[0]].s1)) {
        printf(" no index: %ld valid values (a sample needs %d, or a full grid of 3 levels with every point valid; "
               "or the values are constant)\n", row[order[0]].n, SW_GSA_MIN_CASES);
        return;
    }
    for (int j = 0; j < n && j < 3; j++) {
        const sw_gsa_index *e = &row[order[j]];
        printf("%s S1(%s) %.3f", j ? "," : "", g->var[order[j]], e->s1);
        if (isfinite(e->se)) printf(" +- %.2g", e->se);
        if (e->s1 < 2 * e->floor) printf(" (noise)");
        if (g->grid && e->ee.n) printf(" mu* %.3g", e->mu_star_range);
    }
    printf("\n");
}

/* The largest first-order indices of the main quantities on each terrain
 * and of the objective (sidewind/study.h: sw_study_gsa_*), with the
 * elementary effects on a full grid; docs/study.md, "Global sensitivities". */
static void print_sensitivity(const sw_study_gsa *g)
{
    static const char *const main_q[] = {"speed_mm_s", "cost_of_transport", "body_lengths_per_cycle", "power_W"};
    printf("  sensitivity first-order Sobol indices S1 (+- standard error) from the %s sample (%ld cases)%s:\n", g->sample,
           g->sample_cases, g->grid ? " and elementary effects mu* x range on its full grid" : "");
    for (int k = 0; k < g->n_terrains; k++) {
        printf("    %s: %ld cases used, %ld excluded (failed or without a result)\n", g->terrain[k], g->used[k],
               g->excluded[k]);
        for (size_t m = 0; m < sizeof main_q / sizeof main_q[0]; m++) {
            int q = sw_study_gsa_quantity(g, main_q[m]);
            if (q >= 0) print_indices(g, main_q[m], sw_study_gsa_at(g, k, q, 0));
        }
    }
    printf("    objective %s, the terrains together: %ld cases with a value\n", g->objective_name, g->objective_used);
    print_indices(g, "objective", g->objective);
}

static int print_summary(const char *path)
{
    sw_study_db *db = NULL;
    int st = sw_study_db_open(&db, path);
    if (st) return cli_fail_status(st);
    sw_study_summary s;
    if ((st = sw_study_db_summary(&s, db))) {
        sw_study_db_free(db);
        return cli_fail_status(st);
    }
    int nt = s.n_terrains;
    printf("study %s: %s over %ld cases on", sw_study_db_name(db), sw_study_db_objective(db), s.cases);
    for (int k = 0; k < nt; k++) printf("%s %s", k ? "," : "", sw_study_db_terrain_name(db, k));
    printf("\n  database   %s: %ld of %ld cases done, %ld results\n", path, s.done, s.cases, s.results);
    if (sw_study_db_schema_version(db) < SW_STUDY_SCHEMA_VERSION)
        printf("  schema     version %d, of an older sidewind: no %s (empty); read only\n",
               sw_study_db_schema_version(db),
               sw_study_db_schema_version(db) < 2 ? "roll and yaw moments, per-case mass or buildability margin"
                                                  : "per-case mass or buildability margin");
    for (int k = 0; k < nt; k++) {
        printf("  %-10s %s:", k ? "" : "status", sw_study_db_terrain_name(db, k));
        for (int j = 0; j < SW_CASE_NSTATUS; j++) printf(" %s %ld", sw_case_status_str((sw_case_status)j), s.count[k][j]);
        printf("\n");
    }
    if (s.unbuildable)
        printf("  buildable  %ld cases fail a buildability margin (buildability_margin < 0): none of them is a best\n",
               s.unbuildable);
    print_best(db, "fastest", s.fastest, nt, " mm/s");
    print_best(db, "farthest", s.farthest, nt, " body lengths per cycle");
    print_best(db, "cheapest", s.cheapest, nt, " cost of transport");
    printf("  objective  %s: ", sw_study_db_objective(db));
    if (s.objective.id < 0) printf("no case with a value\n");
    else {
        printf("case %ld, %.6g", s.objective.id, s.objective.value);
        print_case(db, s.objective.id);
        printf("\n");
    }
    sw_study_db_free(db);
    sw_study_gsa *g = NULL;
    if ((st = sw_study_gsa_compute(&g, path))) return cli_fail_status(st);
    print_sensitivity(g);
    sw_study_gsa_free(g);
    return CLI_OK;
}

/* The run's summary beside the database (DB without .db + .summary.json):
 * the global sensitivities as "sensitivity". */
static int write_run_summary(const char *db, int quiet)
{
    char out[4300];
    size_t n = strlen(db);
    int cut = n > 3 && !strcmp(db + n - 3, ".db") ? 3 : 0;
    snprintf(out, sizeof out, "%.*s.summary.json", (int)(n - (size_t)cut), db);
    sw_study_db *d = NULL;
    sw_study_gsa *g = NULL;
    int st = sw_study_db_open(&d, db);
    if (!st) st = sw_study_gsa_compute(&g, db);
    if (!st) st = sw_study_gsa_write_summary(g, sw_study_db_name(d), db, out);
    sw_study_gsa_free(g);
    sw_study_db_free(d);
    if (st) return cli_fail_status(st);
    if (!quiet) printf("  wrote      %s (sensitivity)\n", out);
    return CLI_OK;
}

/* ---- export, merge, info ------------------------------------------------------------ */

/* Whether paths a and b name one existing file (by device and inode: two
 * spellings of one path, or links). */
static int same_file(const char *a, const char *b)
{
    struct stat sa, sb;
    return stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

static int cmd_export_db(int argc, char **argv)
{
    const char *db = NULL, *csv = NULL;
    int timing = 1;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--csv")) {
            if (i + 1 >= argc || !*argv[i + 1]) return cli_fail(CLI_INPUT, "--csv needs a file");
            csv = argv[++i];
        } else if (!strcmp(argv[i], "--no-timing")) {
            timing = 0;
        } else if (cli_is_help(argv[i])) {
            fputs(export_usage, stdout);
            return CLI_OK;
        } else if (argv[i][0] == '-' && argv[i][1]) {
            return cli_fail(CLI_INPUT, "study export: unknown option '%s'", argv[i]);
        } else if (!db) {
            db = argv[i];
        } else {
            return cli_fail(CLI_INPUT, "study export: one database expected, got '%s' and '%s'", db, argv[i]);
        }
    }
    if (!db || !csv) return cli_fail(CLI_INPUT, "usage: sidewind study export DB --csv FILE [--no-timing]");
    if (cli_parse_only) return CLI_OK;
    if (same_file(db, csv))
        return cli_fail(CLI_INPUT, "study export: --csv %s is the database %s itself: name another file", csv, db);
    sw_study_db *d = NULL;
    int st = sw_study_db_open(&d, db);
    if (st) return cli_fail_status(st);
    st = sw_study_db_export_csv(d, csv, timing);
    long rows = sw_study_db_result_count(d);
    sw_study_db_free(d);
    if (st) { /* the database was checked when opened: an I/O failure now is the output's, a runtime one */
        int code = cli_fail_status(st);
        return st == SW_ERR_IO ? CLI_RUNTIME : code;
    }
    printf("wrote %s (%ld results)\n", csv, rows);
    return CLI_OK;
}

static int cmd_merge(int argc, char **argv)
{
    for (int i = 1; i < argc; i++)
        if (cli_is_help(argv[i])) {
            fputs(merge_usage, stdout);
            return CLI_OK;
        }
    int force = argc > 1 && !strcmp(argv[1], "--force");
    argc -= force;
    argv += force;
    if (argc < 3) return cli_fail(CLI_INPUT, "usage: sidewind study merge [--force] OUT SHARD...");
    for (int i = 1; i < argc; i++)
        if (argv[i][0] == '-') return cli_fail(CLI_INPUT, "study merge: unknown option '%s'", argv[i]);
    for (int i = 2; i < argc; i++)
        if (!strcmp(argv[1], argv[i]) || same_file(argv[1], argv[i]))
            return cli_fail(CLI_INPUT, "study merge: OUT %s is also a shard", argv[1]);
    if (cli_parse_only) return CLI_OK;
    /* a merge makes a new database: one that exists (a finished study, a
     * shard) is kept unless asked */
    struct stat so;
    if (!force && lstat(argv[1], &so) == 0)
        return cli_fail(CLI_INPUT, "study merge: %s exists; merge into a new file, or give --force to replace it",
                        argv[1]);
    int st = sw_study_merge(argv[1], argc - 2, (const char *const *)(argv + 2));
    if (st) return cli_fail_status(st);
    return print_summary(argv[1]);
}

/* ---- running ----------------------------------------------------------------------------- */

typedef struct run_args {
    const char *study, *db;
    int resume, quiet, shard, n_shards, shard_given;
    long jobs;
    char defdb[4200];
} run_args;

static int parse_run_args(run_args *a, int argc, char **argv)
{
    memset(a, 0, sizeof *a);
    a->n_shards = 1;
    for (int i = 1; i < argc; i++) {
        const char *o = argv[i];
        int takes = !strcmp(o, "--db") || !strcmp(o, "--jobs") || !strcmp(o, "--shard");
        if (takes && (i + 1 >= argc || !*argv[i + 1]))
            return cli_missing_value("study", o);
        if (cli_is_help(o)) {
            fputs(study_usage, stdout);
            return -1;
        } else if (!strcmp(o, "--db")) {
            a->db = argv[++i];
        } else if (!strcmp(o, "--jobs")) {
            if (cli_opt_jobs(argv[++i], &a->jobs)) return CLI_INPUT;
        } else if (!strcmp(o, "--shard")) {
            const char *v = argv[++i];
            char *slash = strchr(v, '/');
            long k, n;
            char kb[32];
            if (!slash || (size_t)(slash - v) >= sizeof kb) return cli_fail(CLI_INPUT, "--shard needs K/N, got '%s'", v);
            snprintf(kb, sizeof kb, "%.*s", (int)(slash - v), v);
            if (cli_parse_int(kb, 0, 1000000, &k) || cli_parse_int(slash + 1, 1, 1000000, &n) || k >= n)
                return cli_fail(CLI_INPUT, "--shard %s: need K/N with 0 <= K < N", v);
            a->shard = (int)k;
            a->n_shards = (int)n;
            a->shard_given = 1;
        } else if (!strcmp(o, "--resume")) {
            a->resume = 1;
        } else if (!strcmp(o, "--quiet")) {
            a->quiet = 1;
        } else if (o[0] == '-' && o[1]) {
            return cli_fail(CLI_INPUT, "study: unknown option '%s' (see sidewind study --help)", o);
        } else if (!a->study) {
            a->study = o;
        } else {
            return cli_fail(CLI_INPUT, "study: one study file expected, got '%s' and '%s'", a->study, o);
        }
    }
    if (!a->study) return cli_fail(CLI_INPUT, "study: give a study file (see sidewind study --help)");
    return CLI_OK;
}

/* Launched by mpirun?  Only then is MPI initialised. */
static int mpi_launched(void)
{
    return getenv("OMPI_COMM_WORLD_SIZE") || getenv("PMI_SIZE") || getenv("PMIX_RANK");
}

/* Threads per process: all cores, shared among the ranks on this node. */
static int default_jobs(void)
{
    const char *local = getenv("OMPI_COMM_WORLD_LOCAL_SIZE");
    int n = omp_get_num_procs(), per = local ? atoi(local) : 1;
    if (per < 1) per = 1;
    return n / per > 0 ? n / per : 1;
}

typedef struct mpi_info {
    int on, rank, size;
} mpi_info;

#ifdef SW_HAVE_MPI
/* The MPI module's functions (cli/mpi_glue.h), filled by mpi_load(). */
typedef struct mpi_glue {
    int (*init)(void);
    int (*rank_size)(int *, int *);
    int (*max_int)(int, int *);
    int (*finalize)(void);
} mpi_glue;

/* OUT = the directory of this program's file (/proc/self/exe, symbolic
 * links resolved) + "/" + REL; -1 when it cannot be read or OUT is short. */
static int beside_exe(char *out, size_t cap, const char *rel)
{
    char exe[4096];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0) return -1;
    exe[n] = '\0';
    char *slash = strrchr(exe, '/');
    if (!slash) return -1;
    *slash = '\0';
    int k = snprintf(out, cap, "%s/%s", exe, rel);
    return k < 0 || (size_t)k >= cap ? -1 : 0;
}

/* dlopen the MPI module, RTLD_GLOBAL as MPI's own plugins expect its
 * symbols to be: SW_MPI_MODULE (cmake/study.cmake) is its installed path
 * relative to the installed program's directory; in the build tree it
 * lies beside the program (SW_MPI_MODULE_NAME).  Once loaded, never closed. */
static int mpi_load(mpi_glue *g)
{
    static const char *const names[] = {"sw_mpi_glue_init", "sw_mpi_glue_rank_size", "sw_mpi_glue_max_int",
                                        "sw_mpi_glue_finalize"};
    void *slot[] = {&g->init, &g->rank_size, &g->max_int, &g->finalize};
    char why[4400] = "cannot read this program's path (/proc/self/exe)";
    const char *rel[] = {SW_MPI_MODULE, SW_MPI_MODULE_NAME};
    for (int i = 0; i < 2; i++) {
        char p[4300];
        if (beside_exe(p, sizeof p, rel[i])) break;
        if (i && access(p, F_OK)) break; /* no build-tree module: report the installed one */
        dlerror();
        void *h = dlopen(p, RTLD_NOW | RTLD_GLOBAL);
        int ok = h != NULL;
        for (size_t k = 0; ok && k < sizeof names / sizeof names[0]; k++) {
            void *f = dlsym(h, names[k]);
            if (f) memcpy(slot[k], &f, sizeof f); /* POSIX: function and data pointers alike */
            else ok = 0;
        }
        if (ok) return CLI_OK;
        const char *e = dlerror();
        snprintf(why, sizeof why, "%s", e && *e ? e : "no reason given");
        if (h) dlclose(h);
    }
    return cli_fail(CLI_RUNTIME, "`sidewind study` under mpirun needs its MPI module (%s), which could not be loaded: %s",
                    SW_MPI_MODULE_NAME, why);
}
#endif

static void shard_name(char *out, size_t cap, const char *db, int k, int n)
{
    snprintf(out, cap, "%s.shard-%d-of-%d", db, k, n);
}

#ifdef SW_HAVE_MPI
/* Rank 0, after every rank finished its shard: one database, shards removed. */
static int merge_shards(const char *db, int n)
{
    char **names = calloc((size_t)n, sizeof *names);
    int st = names ? SW_OK : SW_ERR_NOMEM;
    for (int k = 0; k < n && !st; k++) {
        names[k] = malloc(4200);
        if (!names[k]) st = SW_ERR_NOMEM;
        else shard_name(names[k], 4200, db, k, n);
    }
    if (!st) st = sw_study_merge(db, n, (const char *const *)names);
    for (int k = 0; k < n && names; k++) {
        if (!st && names[k]) unlink(names[k]);
        free(names[k]);
    }
    free(names);
    return st;
}
#endif

static int report_run(const run_args *a, const sw_study_run_info *info, const char *db, const mpi_info *m, int jobs)
{
    if (info->stopped) {
        fprintf(stderr,
                "sidewind: interrupted: %ld of %ld cases are done and saved in %s (%ld in this run); finish with:\n"
                "  %ssidewind study %s --db %s --resume\n",
                info->done, info->total, db, info->ran, m->on ? "mpirun ... " : "", a->study, a->db);
        return CLI_INTERRUPTED;
    }
    if (!a->quiet && (!m->on || m->rank == 0))
        fprintf(stderr, "study: ran %ld cases (%ld failed, %ld done before) with %d thread%s%s in %.3g s, %.0f cases/s\n",
                info->ran, info->failed, info->before, jobs, jobs == 1 ? "" : "s", m->on ? " per rank" : "", info->wall_time,
                info->wall_time > 0 ? (double)info->ran / info->wall_time : 0.0);
    return CLI_OK;
}

static int run_study(run_args *a, mpi_info *m)
{
    sw_problem *s = malloc(sizeof *s);
    sw_study_cases *cases = malloc(sizeof *cases);
    sw_study_plan *plan = NULL;
    if (!s || !cases) {
        free(s);
        free(cases);
        return cli_fail(CLI_RUNTIME, "out of memory");
    }
    int rc = CLI_OK, st = sw_study_load_cases(s, cases, a->study);
    if (!st) st = sw_parts_resolve_mass(&s->base, a->study); /* the base design's mass_g: auto */
    if (!st) {
        if (a->jobs > 0) s->threads = (int)a->jobs; /* the optimize generator's threads too */
        st = sw_study_plan_make(&plan, s, cases);
    }
    if (st) {
        rc = cli_fail_file(st, a->study, SW_FILE_CASE_STUDY);
        if (sw_file_kind_of(a->study) == SW_FILE_STUDY) /* no cases: an optimization */
            fprintf(stderr, "sidewind: %s is a study file without cases: run `sidewind optimize %s`\n", a->study, a->study);
        goto cleanup;
    }
    if (!a->quiet && (!m->on || m->rank == 0)) cli_warn_plausibility(&s->base);
    char shard[4300];
    if (!a->db) {
        snprintf(a->defdb, sizeof a->defdb, "export/%s/study.db", s->name);
        a->db = a->defdb;
    }
    const char *db = a->db;
    sw_study_run_options o = SW_STUDY_RUN_OPTIONS_INIT;
    o.resume = a->resume;
    o.jobs = a->jobs > 0 ? (int)a->jobs : default_jobs();
    o.shard = a->shard;
    o.n_shards = a->n_shards;
    if (access(db, F_OK) == 0 && !a->resume) {
        rc = cli_fail(CLI_INPUT, "%s exists: resume it (--resume) or give another database (--db)", db);
        goto cleanup;
    }
    if (m->on) {
        o.shard = m->rank;
        o.n_shards = m->size;
        shard_name(shard, sizeof shard, db, m->rank, m->size);
        db = shard;
        o.resume = 1; /* a shard left by an interrupted run continues; a new one is made */
        if (access(a->db, F_OK) == 0 && access(shard, F_OK) != 0) {
            rc = cli_fail(CLI_INPUT, "%s is already merged: resume it without mpirun (or with --shard)", a->db);
            goto cleanup;
        }
    }
    progress_state ps = {!a->quiet && isatty(2) && (!m->on || m->rank == 0), 0, 0};
    o.progress = show_progress;
    o.payload = &ps;
    /* SIGINT/SIGTERM ask the run to stop; a second signal kills as usual,
     * for a user who does not want to wait for running cases */
    cli_catch_signals(0);
    sw_study_run_info info;
    st = sw_study_run(&info, s, plan, db, &o);
    if (ps.shown) fputc('\n', stderr);
    if (st) rc = cli_fail_status(st);
    else rc = report_run(a, &info, db, m, o.jobs);
    if (rc == CLI_OK && !a->quiet && !m->on) rc = print_summary(db);
    if (rc == CLI_OK && !m->on && !info.stopped) rc = write_run_summary(db, a->quiet);
cleanup:
    sw_study_plan_free(plan);
    sw_study_cases_clear(cases);
    free(cases);
    free(s);
    return rc;
}

static int cmd_run(int argc, char **argv)
{
    run_args a;
    int rc = parse_run_args(&a, argc, argv);
    if (rc) return rc < 0 ? CLI_OK : rc;
    if (cli_parse_only) return CLI_OK;
    mpi_info m = {0, 0, 1};
#ifdef SW_HAVE_MPI
    mpi_glue g = {0};
    if (mpi_launched()) {
        if ((rc = mpi_load(&g))) return rc;
        if (g.init()) return cli_fail(CLI_RUNTIME, "MPI_Init failed");
        if (g.rank_size(&m.rank, &m.size)) {
            g.finalize();
            return cli_fail(CLI_RUNTIME, "MPI_Comm_rank/MPI_Comm_size failed");
        }
        m.on = m.size > 1;
        if (m.on && a.shard_given) {
            g.finalize();
            return cli_fail(CLI_INPUT, "--shard and mpirun: give one (mpirun makes each rank a shard)");
        }
    }
#else
    if (mpi_launched() && !a.shard_given)
        fprintf(stderr, "sidewind: this sidewind was built without MPI: every rank runs the whole study\n");
#endif
    rc = run_study(&a, &m);
#ifdef SW_HAVE_MPI
    if (m.on) { /* every rank gets here, also after a failure: merge only when all finished */
        int worst = rc;
        if (g.max_int(rc, &worst)) worst = CLI_RUNTIME;
        if (worst == CLI_OK && m.rank == 0) {
            int st = merge_shards(a.db, m.size);
            if (st) rc = cli_fail_status(st);
            else if (!a.quiet) rc = print_summary(a.db);
            if (!st && rc == CLI_OK) rc = write_run_summary(a.db, a.quiet);
        } else if (worst != CLI_OK && rc == CLI_OK) {
            rc = worst;
        }
    }
    if (g.finalize) g.finalize();
#endif
    return rc;
}

int cmd_study(int argc, char **argv)
{
    if (argc >= 2 && !strcmp(argv[1], "export")) return cmd_export_db(argc - 1, argv + 1);
    if (argc >= 2 && !strcmp(argv[1], "merge")) return cmd_merge(argc - 1, argv + 1);
    if (argc >= 2 && !strcmp(argv[1], "info")) {
        for (int i = 2; i < argc; i++)
            if (cli_is_help(argv[i])) {
                fputs(info_usage, stdout);
                return CLI_OK;
            }
        if (argc != 3 || argv[2][0] == '-') return cli_fail(CLI_INPUT, "usage: sidewind study info DB");
        if (cli_parse_only) return CLI_OK;
        return print_summary(argv[2]);
    }
    return cmd_run(argc, argv);
}
