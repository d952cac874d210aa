/* Shared helpers of the CLI subcommands. */
#define _POSIX_C_SOURCE 200809L /* sigaction, SIGHUP */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli/cli.h"

int cli_parse_only = 0;

volatile sig_atomic_t cli_interrupted = 0;

static void on_signal(int sig)
{
    (void)sig;
    cli_interrupted = 1;
}

void cli_catch_signals(int flags)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND | ((flags & CLI_SIG_RESTART) ? SA_RESTART : 0);
    cli_interrupted = 0;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL); /* a closed terminal: the study's WAL was left (exit 129) */
    /* blocked by whoever started us, they would never arrive (and one
     * already pending is delivered now: tests/cli_exit.sh starts commands
     * that way, an interrupt at a known point without a clock) */
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGHUP);
    sigprocmask(SIG_UNBLOCK, &set, NULL);
}

int cli_is_help(const char *arg) { return !strcmp(arg, "-h") || !strcmp(arg, "--help"); }

int cli_missing_value(const char *cmd, const char *opt)
{
    return cli_fail(CLI_INPUT, "%s needs a value (see sidewind %s --help)", opt, cmd);
}

int cli_opt_jobs(const char *val, long *jobs)
{
    int rc = cli_parse_int(val, 1, 4096, jobs);
    if (rc == -1) return cli_fail(CLI_INPUT, "--jobs needs a number 1..4096");
    if (rc) return cli_fail(CLI_INPUT, "--jobs %s %s: give a number 1..4096", val, cli_number_problem(rc));
    return 0;
}

int cli_model_option(sw_model_options *m, int which, const char *opt, const char *val)
{
    long n;
    if ((which & CLI_MODEL_RES) && (!strcmp(opt, "--n-phi") || !strcmp(opt, "--n-psi"))) {
        int rc = cli_parse_int(val, 1, 100000000, &n);
        if (rc == -1) return cli_fail(CLI_INPUT, "%s needs a positive integer", opt);
        if (rc) return cli_fail(CLI_INPUT, "%s %s %s: give 1 to 100000000", opt, val, cli_number_problem(rc));
        if (opt[5] == 'h') m->n_phi = (int)n;
        else m->n_psi = (int)n;
    } else if ((which & CLI_MODEL_TOL) && !strcmp(opt, "--tol")) {
        int rc = cli_parse_double(val, &m->tol);
        if (rc == -1 || (!rc && !(m->tol > 0))) return cli_fail(CLI_INPUT, "--tol needs a positive number");
        if (rc) return cli_fail(CLI_INPUT, "--tol %s %s: give a positive number below 1, at least 1e-300", val,
                                cli_number_problem(rc));
    } else {
        return -1;
    }
    return 0;
}

int cli_fail_status(int status)
{
    const char *m = sw_errmsg();
    fprintf(stderr, "sidewind: %s\n", (m && *m) ? m : sw_status_str(status));
    return sw_status_is_input_error(status) ? CLI_INPUT : CLI_RUNTIME;
}

/* The command that reads a file of kind k, as advice; NULL for none. */
static void kind_advice(char *buf, size_t cap, sw_file_kind k, const char *path)
{
    switch (k) {
    case SW_FILE_DESIGN: snprintf(buf, cap, "run `sidewind eval %s`", path); break;
    case SW_FILE_TERRAIN:
        snprintf(buf, cap, "give it with --terrain %s, or run `sidewind terrain show %s`", path, path);
        break;
    case SW_FILE_STUDY: snprintf(buf, cap, "run `sidewind optimize %s`", path); break;
    case SW_FILE_CASE_STUDY: snprintf(buf, cap, "run `sidewind study %s`", path); break;
    case SW_FILE_HOLES: snprintf(buf, cap, "run `sidewind holes %s`", path); break;
    case SW_FILE_EXPERIMENTS: snprintf(buf, cap, "run `sidewind validate --experiments %s`", path); break;
    default: buf[0] = '\0';
    }
}

static const char *kind_noun(sw_file_kind k)
{
    switch (k) {
    case SW_FILE_DESIGN: return "a design";
    case SW_FILE_TERRAIN: return "a terrain";
    case SW_FILE_STUDY: return "a study";
    case SW_FILE_CASE_STUDY: return "a case study";
    case SW_FILE_HOLES: return "a hole-set problem";
    default: return "an experiments file";
    }
}

int cli_fail_file(int status, const char *path, sw_file_kind want)
{
    if (status != SW_ERR_PARSE || !path) return cli_fail_status(status);
    sw_file_kind k = sw_file_kind_of(path);
    /* optimize reads a case study too (its cases: aside), and a study
     * without cases gets the study reader's own message */
    int study_like = (want == SW_FILE_STUDY || want == SW_FILE_CASE_STUDY) &&
                     (k == SW_FILE_STUDY || k == SW_FILE_CASE_STUDY);
    if (k == SW_FILE_UNKNOWN || k == want || study_like) return cli_fail_status(status);
    char advice[9000];
    kind_advice(advice, sizeof advice, k, path);
    const char *ks = sw_file_kind_str(k);
    return cli_fail(CLI_INPUT, "%s is %s %s, not %s: %s", path, strchr("aeiou", ks[0]) ? "an" : "a", ks,
                    kind_noun(want), advice);
}

void cli_warn_plausibility(const sw_design *d)
{
    sw_plausibility w;
    int n = sw_design_plausibility(d, &w);
    for (int i = 0; i < n; i++) fprintf(stderr, "sidewind: warning: %s\n", w.msg[i]);
}

int cli_commit(sw_atomic_file *af, int st)
{
    if (cli_interrupted) {
        sw_atomic_commit(af, 0);
        return CLI_INTERRUPTED;
    }
    /* a write that failed: the commit says why, the system's reason */
    int cst = sw_atomic_commit(af, !st);
    if (!st && !cst) return CLI_OK;
    return cli_fail(CLI_RUNTIME, "%s", sw_errmsg());
}

int cli_stdout_check(int rc)
{
    /* as gnulib's close_stdout: output still buffered, or an error met
     * while writing, is a failure of the command (a full disk, a closed
     * pipe), never a success with a short output */
    int failed = ferror(stdout);
    errno = 0;
    if (fflush(stdout) != 0) failed = errno ? errno : EIO;
    else if (failed) failed = -1; /* the reason is lost: the buffer was discarded */
    if (!failed) return rc;
    clearerr(stdout);
    fprintf(stderr, "sidewind: writing standard output: %s\n", failed > 0 ? strerror(failed) : "write error");
    return rc == CLI_OK ? CLI_RUNTIME : rc;
}

int cli_fail(int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("sidewind: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    return code;
}

int cli_parse_double(const char *s, double *out)
{
    if (!s || !*s) return -1;
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (*end != '\0' || !isfinite(v)) return errno == ERANGE && *end == '\0' ? CLI_NUM_TOO_LARGE : -1;
    if (errno == ERANGE) return fabs(v) < 1.0 ? CLI_NUM_TOO_SMALL : CLI_NUM_TOO_LARGE;
    *out = v;
    return 0;
}

const char *cli_number_problem(int rc)
{
    return rc == CLI_NUM_TOO_LARGE ? "is too large"
           : rc == CLI_NUM_TOO_SMALL ? "is too small"
           : rc == CLI_NUM_BELOW     ? "is too small"
                                     : "is not a number";
}

int cli_parse_vec(const char *s, double *out, int n)
{
    if (!s) return -1;
    const char *p = s;
    for (int i = 0; i < n; i++) {
        char *end;
        errno = 0;
        double v = strtod(p, &end);
        if (end == p || errno == ERANGE || !isfinite(v)) return -1;
        out[i] = v;
        if (i < n - 1) {
            if (*end != ',') return -1;
            p = end + 1;
        } else if (*end != '\0') {
            return -1;
        }
    }
    return 0;
}

int cli_parse_int(const char *s, long lo, long hi, long *out)
{
    if (!s || !*s) return -1;
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (*end != '\0' || end == s) return -1;
    if (errno == ERANGE) return v > 0 ? CLI_NUM_TOO_LARGE : CLI_NUM_BELOW;
    if (v < lo) return CLI_NUM_BELOW;
    if (v > hi) return CLI_NUM_TOO_LARGE;
    *out = v;
    return 0;
}

int cli_load_design(sw_design *d, const char *path) { return cli_load_design_sets(d, path, NULL); }

/* "--set KEY=VALUE: <library message>", CLI_INPUT; for --slope and --rps
 * the message alone, which names their key and value */
static int set_fail(const cli_set *e, int st)
{
    const char *m = sw_errmsg();
    if (!m || !*m) m = sw_status_str(st);
    if (e->text) return cli_fail(CLI_INPUT, "%s %s=%s: %s", e->opt, e->key, e->text, m);
    return cli_fail(CLI_INPUT, "%s", m);
}

static int apply_one(sw_design *d, const cli_set *e)
{
    int st = e->text ? sw_design_set_text(d, e->key, e->text) : sw_design_set(d, e->key, e->value);
    return st ? set_fail(e, st) : CLI_OK;
}

static cli_set *sets_add(cli_sets *s, const char *opt)
{
    if (s->n >= CLI_MAX_SETS) {
        cli_fail(CLI_INPUT, "%s: at most %d design keys set on one command line", opt, CLI_MAX_SETS);
        return NULL;
    }
    cli_set *e = &s->s[s->n];
    memset(e, 0, sizeof *e);
    e->opt = opt;
    return e;
}

int cli_opt_set(cli_sets *s, int argc, char **argv, int *i)
{
    if (strcmp(argv[*i], "--set")) return -1;
    const char *val = *i + 1 < argc ? argv[*i + 1] : NULL;
    const char *eq = val ? strchr(val, '=') : NULL;
    if (!val) return cli_fail(CLI_INPUT, "--set needs KEY=VALUE (a design key as in a design file, e.g. rod.coils=3)");
    if (!eq || eq == val)
        return cli_fail(CLI_INPUT, "--set needs KEY=VALUE (a design key as in a design file, e.g. rod.coils=3), got '%s'",
                        val);
    cli_set *e = sets_add(s, "--set");
    if (!e) return CLI_INPUT;
    size_t kl = (size_t)(eq - val);
    if (kl >= sizeof e->key) return cli_fail(CLI_INPUT, "--set: the key of '%s' is too long", val);
    memcpy(e->key, val, kl);
    e->key[kl] = '\0';
    e->text = eq + 1;
    sw_design probe; /* the key and the value's own checks, now */
    sw_design_default(&probe);
    int rc = apply_one(&probe, e);
    if (rc) return rc;
    s->n++;
    (*i)++;
    return 0;
}

int cli_sets_number(cli_sets *s, const char *opt, const char *key, double value)
{
    cli_set *e = sets_add(s, opt);
    if (!e) return CLI_INPUT;
    snprintf(e->key, sizeof e->key, "%s", key);
    e->value = value;
    s->n++;
    return 0;
}

int cli_apply_sets(sw_design *d, const cli_sets *s)
{
    for (int i = 0; s && i < s->n; i++) {
        int rc = apply_one(d, &s->s[i]);
        if (rc) return rc;
    }
    return CLI_OK;
}

int cli_load_design_sets(sw_design *d, const char *path, const cli_sets *s)
{
    int st = SW_OK;
    if (path) st = sw_design_load(d, path);
    else sw_design_default(d);
    if (st) return cli_fail_file(st, path, SW_FILE_DESIGN);
    if (s && s->n) {
        int rc = cli_apply_sets(d, s);
        if (rc) return rc;
        if ((st = sw_design_validate(d))) return cli_fail_status(st);
    }
    /* mass_g: auto (of the file or of a --set), weighed as set */
    if (d->mass_auto && (st = sw_parts_resolve_mass(d, path))) return cli_fail_status(st);
    cli_warn_plausibility(d);
    return CLI_OK;
}

int cli_load_terrain(sw_terrain *t, const char *name_or_path)
{
    if (!name_or_path) {
        sw_terrain_default(t);
        return CLI_OK;
    }
    int st = sw_terrain_resolve(t, name_or_path);
    return st ? cli_fail_file(st, name_or_path, SW_FILE_TERRAIN) : CLI_OK;
}

void cli_progress(const char *what, size_t done, size_t total)
{
    static int tty = -1;
    if (tty < 0) tty = isatty(2);
    if (!tty || total == 0) return;
    int width = 40, fill = (int)((double)width * (double)done / (double)total);
    fprintf(stderr, "\r%s [", what);
    for (int i = 0; i < width; i++) fputc(i < fill ? '#' : '.', stderr);
    fprintf(stderr, "] %zu/%zu", done, total);
    if (done >= total) fputc('\n', stderr);
    fflush(stderr);
}

char **cli_split_eq(int *argc, char **argv)
{
    char **out = malloc((size_t)(2 * *argc + 1) * sizeof *out);
    if (!out) return NULL;
    int n = 0;
    for (int i = 0; i < *argc; i++) {
        char *eq = argv[i][0] == '-' && argv[i][1] == '-' ? strchr(argv[i], '=') : NULL;
        if (eq) {
            *eq = '\0';
            out[n++] = argv[i];
            out[n++] = eq + 1;
        } else {
            out[n++] = argv[i];
        }
    }
    out[n] = NULL;
    *argc = n;
    return out;
}
