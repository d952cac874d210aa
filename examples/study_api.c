/* Example (a): a small design study through the library's C API.
 *
 * The paper's robot on glass beads, its anchor slope over 20-30 deg and
 * its motor speed over 1-2 rev/s on a 3 x 3 grid plus a 4-case Latin
 * hypercube, run into a SQLite database and read back as a table.
 *
 *   cc study_api.c $(pkg-config --cflags --libs sidewind) -o study_api
 *   ./study_api study.db
 *
 * pkg-config's Libs carry -Wl,-rpath,LIBDIR, so the program finds
 * libsidewind.so.0 without LD_LIBRARY_PATH or ldconfig (give pkg-config an
 * absolute PKG_CONFIG_PATH: the rpath is the path it is given).
 *
 * Prints one line per case: id, kind, slope, motor speed, status, speed. */
#include <stdio.h>
#include <stdlib.h>

#include <sidewind/sidewind.h>

static int fail(const char *what)
{
    fprintf(stderr, "study_api: %s: %s\n", what, sw_errmsg());
    return 1;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: study_api DATABASE\n");
        return 2;
    }
    /* the study: base design, terrain, objective and variables (optimize.h) */
    sw_problem *s = malloc(sizeof *s);
    sw_study_cases cases;
    if (!s) return 1;
    sw_problem_init(s); /* the embedded design on glass-beads-1mm, maximize speed */
    snprintf(s->name, sizeof s->name, "api-example");
    if (sw_problem_add_range(s, "anchor.slope_deg", 20, 30) || sw_problem_add_range(s, "motor.speed_rps", 1, 2))
        return fail("variables");
    /* its cases: a 3 x 3 grid and a Latin hypercube of 4 (study.h) */
    sw_study_cases_init(&cases);
    int points[SW_OPT_MAX_VARS] = {3, 3};
    if (sw_study_cases_add_grid(&cases, s, points) || sw_study_cases_add_lhs(&cases, 4, 42)) return fail("cases");
    sw_study_plan *plan = NULL;
    if (sw_study_plan_make(&plan, s, &cases)) return fail("plan");

    sw_study_run_options opt = SW_STUDY_RUN_OPTIONS_INIT; /* all cores, a new database */
    sw_study_run_info info;
    if (sw_study_run(&info, s, plan, argv[1], &opt)) return fail("run");
    printf("# %ld cases run into %s in %.3f s\n", info.ran, argv[1], info.wall_time);

    /* read it back: the database is the study's record */
    sw_study_db *db = NULL;
    if (sw_study_db_open(&db, argv[1])) return fail("open");
    printf("%-4s %-6s %10s %10s %-8s %12s\n", "case", "kind", "slope_deg", "rps", "status", "speed_mm_s");
    for (long id = 0; id < sw_study_db_case_count(db); id++) {
        double x[SW_OPT_MAX_VARS], speed;
        char status[32], kind[32];
        if (sw_study_db_case(NULL, status, kind, sizeof kind, x, db, id) ||
            sw_study_db_value(&speed, NULL, 0, db, id, 0, "speed_mm_s"))
            return fail("read");
        printf("%-4ld %-6s %10.6g %10.6g %-8s %12.10g\n", id, kind, x[0], x[1], status, speed);
    }
    sw_study_db_free(db);
    sw_study_plan_free(plan);
    sw_study_cases_clear(&cases);
    free(s);
    return 0;
}
