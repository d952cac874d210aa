/* libFuzzer harness: the experiments-file reader (issue 14,
 * sw_experiments_load: CSV through base/csv.c or YAML).  It takes a path, so
 * each input is written to e.csv in a temporary folder of this process, next
 * to a small valid design d.yaml (written once) that rows can name.  A file
 * that loads must satisfy the header's contract, checked here row by row:
 * lines within the text and in order, measured values in range, stuck rows
 * at speed 0, moving rows with sd > 0, a design that validates, the sha256
 * as 64 lower-case hex digits.  A file that does not load leaves the result
 * empty and says why. */
#define _POSIX_C_SOURCE 200809L /* mkdtemp */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "sidewind/experiments.h"
#include "sidewind/sidewind.h"

static char dir[64], data_path[96], design_path[96];

static void cleanup(void)
{
    unlink(data_path);
    unlink(design_path);
    rmdir(dir);
}

static int write_file(const char *path, const void *data, size_t size)
{
    FILE *f = fopen(path, "wb");
    if (!f) return -1;
    size_t w = size ? fwrite(data, 1, size, f) : 0;
    return (fclose(f) != 0 || w != size) ? -1 : 0;
}

static int setup(void)
{
    static int done = 0;
    if (done) return done > 0 ? 0 : -1;
    done = -1;
    /* a row may name any file as its design, /dev/stdin too: never wait on a terminal */
    if (!freopen("/dev/null", "r", stdin)) return -1;
    snprintf(dir, sizeof dir, "/tmp/sw-fuzz-experiments-XXXXXX");
    if (!mkdtemp(dir)) return -1;
    snprintf(data_path, sizeof data_path, "%s/e.csv", dir);
    snprintf(design_path, sizeof design_path, "%s/d.yaml", dir);
    static const char design[] = "# a few keys; the rest is the embedded default\nrod:\n  coils: 3\n"
                                 "motor:\n  speed_rps: 2.25\n";
    if (write_file(design_path, design, sizeof design - 1)) return -1;
    atexit(cleanup);
    done = 1;
    return 0;
}

static void fail(const sw_experiments *e, size_t i, const char *what)
{
    fprintf(stderr, "fuzz_experiments: row %zu (line %d) of %zu: %s\n", i, i < e->n ? e->row[i].line : 0, e->n,
            what);
    abort();
}

static void check(const sw_experiments *e, const uint8_t *data, size_t size)
{
    /* an upper bound on the lines of the text, a row's line being one of them:
     * YAML also breaks lines at a lone CR and (libfyaml) at NEL, LS and PS */
    int lines = 1;
    for (size_t i = 0; i < size; i++)
        lines += data[i] == '\n' || data[i] == '\r' ||
                 (i + 1 < size && data[i] == 0xC2 && data[i + 1] == 0x85) ||
                 (i + 2 < size && data[i] == 0xE2 && data[i + 1] == 0x80 && (data[i + 2] == 0xA8 || data[i + 2] == 0xA9));
    if (e->n < 1 || e->n > SW_EXPERIMENTS_MAX_ROWS || !e->row) fail(e, 0, "row count out of range");
    if (strcmp(e->path, data_path) != 0) fail(e, 0, "path is not the file read");
    if (strlen(e->sha256) != 64 || strspn(e->sha256, "0123456789abcdef") != 64) fail(e, 0, "sha256 is not 64 hex");
    for (size_t i = 0; i < e->n; i++) {
        const sw_experiment *x = &e->row[i];
        if (x->line < 1 || x->line > lines) fail(e, i, "line outside the text");
        /* non-decreasing, not increasing: a YAML flow sequence holds several rows on one line */
        if (i > 0 && x->line < e->row[i - 1].line) fail(e, i, "line before the previous row's");
        /* signbit: -0 passes ">= 0" but prints as "-0" */
        if (!(x->speed >= 0) || signbit(x->speed) || !isfinite(x->speed)) fail(e, i, "speed not finite and >= +0");
        if (!(x->speed_sd >= 0) || signbit(x->speed_sd) || !isfinite(x->speed_sd)) fail(e, i, "sd not finite and >= +0");
        if (x->trials < 1 || x->trials > 1000000) fail(e, i, "trials not 1..1e6");
        if (x->stuck != 0 && x->stuck != 1) fail(e, i, "stuck not 0/1");
        if (x->stuck && x->speed != 0) fail(e, i, "stuck row with a speed");
        if (!x->stuck && !(x->speed_sd / sqrt((double)x->trials) > 0)) fail(e, i, "moving row with sd (or sigma) 0");
        if (!x->stuck && !(x->speed > 0)) fail(e, i, "moving row with speed 0");
        if (x->stuck && !isnan(x->heading)) fail(e, i, "stuck row with a heading");
        if (!isnan(x->heading_sd) && (isnan(x->heading) || !(x->heading_sd > 0))) fail(e, i, "bad heading sd");
        if (x->n_overrides < 0 || x->n_overrides > SW_EXPERIMENT_MAX_OVERRIDES) fail(e, i, "override count");
        for (int k = 0; k < x->n_overrides; k++)
            if (!memchr(x->override_key[k], '\0', sizeof x->override_key[k]) || !x->override_key[k][0])
                fail(e, i, "override key not a string");
        if (!memchr(x->design_path, '\0', sizeof x->design_path)) fail(e, i, "design path not terminated");
        if (sw_design_validate(&x->design) != SW_OK) fail(e, i, "the row's design does not validate");
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (setup()) return 0;
    if (write_file(data_path, data, size)) return 0;
    /* sw_experiments holds rows of whole designs on the heap; the struct itself is small */
    sw_experiments e;
    memset(&e, 0x5a, sizeof e); /* the loader must clear it even when it fails */
    if (sw_experiments_load(&e, data_path) != SW_OK) {
        if (e.n != 0 || e.row != NULL) {
            fprintf(stderr, "fuzz_experiments: a failed load left %zu rows\n", e.n);
            abort();
        }
        if (!sw_errmsg()[0]) {
            fprintf(stderr, "fuzz_experiments: a failed load with no message\n");
            abort();
        }
        return 0;
    }
    check(&e, data, size);
    sw_experiments_free(&e);
    if (e.row || e.n) {
        fprintf(stderr, "fuzz_experiments: sw_experiments_free left rows\n");
        abort();
    }
    return 0;
}
