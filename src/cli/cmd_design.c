/* sidewind design show|keys / terrain list|show: print resolved designs,
 * the library's table of design keys (the docs' key table is generated from
 * `design keys --markdown` by scripts/docs.py) and terrains (YAML by the
 * library, JSON here). */
#include <math.h>
#include <string.h>

#include "cli/cli.h"

static const char design_usage[] =
    "usage: sidewind design show [DESIGN] [--set KEY=VALUE]... [--json]\n"
    "\n"
    "Print the complete resolved design: every key in file units (mm, deg,\n"
    "rev/s, g), keys left out of DESIGN filled from the embedded default\n"
    "(the paper's robot, huang2023), then the derived quantities.  The YAML\n"
    "output loads back to the same design.  Without DESIGN the embedded\n"
    "default is shown.\n"
    "\n"
    "options:\n"
    "  --set KEY=VALUE  set a design key as a design file would (rod.coils=3), after the\n"
    "              file; repeatable, the last setting of a key wins: the output is the\n"
    "              design file of the design as set\n"
    "  --json      a JSON object with the same nested keys and a \"derived\" object\n"
    "  -h, --help  this help\n";

static const char design_keys_usage[] =
    "usage: sidewind design keys [--markdown]\n"
    "\n"
    "Every design key, one a line: key, type, range in file units (a\n"
    "parenthesis excludes the bound), the embedded default's value and the\n"
    "meaning with the unit.\n"
    "\n"
    "options:\n"
    "  --markdown  a Markdown table: key, meaning, type, range, default\n"
    "  -h, --help  this help\n";

static const char terrain_usage[] =
    "usage: sidewind terrain list\n"
    "       sidewind terrain show NAME|FILE [--json]\n"
    "       sidewind terrain calibrate NAME|FILE [options]   (fit dh_k with MPM; see its --help)\n"
    "       sidewind terrain fit EXPERIMENTS --fit KEYS [options] (fit to measured speeds; see its --help)\n"
    "\n"
    "list: the built-in terrain presets, one a line: name, zeta (N/cm^3) or\n"
    "      \"own coefficients\", dh_mode, source.\n"
    "show: every value of a preset or a terrain file (keys left out of a file\n"
    "      take glass-beads-1mm's values); the YAML output loads back as a\n"
    "      terrain file.\n"
    "\n"
    "options:\n"
    "  --json      print a JSON object instead of YAML\n"
    "  -h, --help  this help\n";


/* Arguments after the subcommand: at most one positional, --json, --help,
 * and --set KEY=VALUE into sets when it is not NULL (design show).
 * Returns -1 to continue, else an exit code. */
static int parse_show_args(int argc, char **argv, const char *usage, const char **pos, int *json,
                           int pos_required, cli_sets *sets)
{
    *pos = NULL;
    *json = 0;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        if (cli_is_help(a)) {
            fputs(usage, stdout);
            return CLI_OK;
        }
        int c;
        if (!strcmp(a, "--json")) *json = 1;
        else if (sets && (c = cli_opt_set(sets, argc, argv, &i)) >= 0) {
            if (c) return c;
        } else if (a[0] == '-' && a[1] != '\0')
            return cli_fail(CLI_INPUT, "unknown option '%s' (see --help)", a);
        else if (*pos)
            return cli_fail(CLI_INPUT, "one argument expected, got '%s' and '%s' (see --help)", *pos, a);
        else *pos = a;
    }
    if (pos_required && !*pos) return cli_fail(CLI_INPUT, "give a terrain preset name or file (see --help)");
    return -1;
}

/* ---- JSON output ---------------------------------------------------------- */

/* Numbers in the library's shortest round-trip form (sw_format_scaled,
 * sw_design_format_number).  JSON has no NaN: non-finite values print as
 * null. */
static void json_number(FILE *f, double v, const char *text) { fputs(isfinite(v) ? text : "null", f); }

static void json_scaled(FILE *f, double field, double scale)
{
    char buf[40];
    sw_format_scaled(buf, sizeof buf, field, scale);
    json_number(f, field / scale, buf);
}

static void json_plain(FILE *f, double v)
{
    if (isfinite(v)) fprintf(f, "%.10g", v);
    else fputs("null", f);
}

static void json_design_value(FILE *f, const sw_design *d, const sw_key_info *k)
{
    if (k->type == SW_KEY_STRING) {
        sw_json_string(f, !strcmp(k->key, "name") ? d->name : "");
    } else if (k->type == SW_KEY_LIST) {
        fputc('[', f);
        for (int i = 0; i < d->n_slope_holes && i < SW_MAX_SLOPE_HOLES; i++) {
            if (i) fputs(", ", f);
            json_scaled(f, d->slope_holes[i], k->scale);
        }
        fputc(']', f);
    } else {
        double v0 = NAN;
        char buf[40];
        sw_design_get(d, k->key, &v0);
        sw_design_format_number(buf, sizeof buf, d, k->key);
        json_number(f, v0, buf);
    }
}

static void json_design(FILE *f, const sw_design *d)
{
    size_t nk = sw_design_key_count();
    int first = 1;
    fputs("{\n", f);
    for (size_t i = 0; i < nk; i++) {
        const sw_key_info *k = sw_design_key(i);
        size_t sl;
        int starts = sw_design_key_starts_section(i, &sl);
        if (!sl) {
            fprintf(f, "%s  \"%s\": ", first ? "" : ",\n", k->key);
            json_design_value(f, d, k);
            first = 0;
            continue;
        }
        if (!starts) continue;
        fprintf(f, "%s  \"%.*s\": {", first ? "" : ",\n", (int)sl, k->key);
        first = 0;
        int firstin = 1;
        for (size_t j = i; j < nk; j++) {
            const sw_key_info *kj = sw_design_key(j);
            if (strncmp(kj->key, k->key, sl) || kj->key[sl] != '.') continue;
            fprintf(f, "%s\n    \"%s\": ", firstin ? "" : ",", kj->key + sl + 1);
            json_design_value(f, d, kj);
            firstin = 0;
        }
        fputs("\n  }", f);
    }
    sw_derived dv;
    sw_design_derive(&dv, d);
    const struct {
        const char *name;
        double v;
    } der[] = {{"amplitude_mm", dv.amplitude * 1e3},
               {"axial_length_mm", dv.axial_length * 1e3},
               {"wavelength_mm", dv.wavelength * 1e3},
               {"wave_speed_bound_mm_s", dv.wave_speed_bound * 1e3},
               {"backbone_length_mm", dv.backbone_length * 1e3},
               {"helix_diameter_mm", dv.helix_diameter * 1e3},
               {"inner_diameter_mm", dv.inner_diameter * 1e3},
               {"helix_envelope_mm", dv.helix_envelope * 1e3},
               {"min_bend_radius_mm", dv.min_bend_radius * 1e3}};
    fputs(",\n  \"derived\": {", f);
    for (size_t i = 0; i < sizeof der / sizeof der[0]; i++) {
        fprintf(f, "%s\n    \"%s\": ", i ? "," : "", der[i].name);
        json_plain(f, der[i].v);
    }
    fprintf(f, ",\n    \"shell_count\": %d,\n    \"slope_in_hole_set\": %s\n  }\n}\n", dv.shell_count,
            dv.slope_in_hole_set ? "true" : "false");
}

#define NCM3 1e6
#define DEG (3.14159265358979323846 / 180.0)

static void json_terrain(FILE *f, const sw_terrain *t)
{
    fputs("{\n  \"name\": ", f);
    sw_json_string(f, t->name);
    fputs(",\n  \"source\": ", f);
    sw_json_string(f, t->source);
    if (t->has_coefficients) {
        fputs(",\n  \"coefficients\": {", f);
        for (int i = 0; i < SW_NCOEF; i++) {
            fprintf(f, "%s\n    \"%s\": ", i ? "," : "", sw_coef_names[i]);
            json_scaled(f, t->coef[i], NCM3);
        }
        fputs("\n  }", f);
    } else {
        fputs(",\n  \"zeta_N_per_cm3\": ", f);
        json_scaled(f, t->zeta, NCM3);
    }
    fputs(",\n  \"C\": ", f);
    json_scaled(f, t->C, 1);
    fputs(",\n  \"gamma0_deg\": ", f);
    json_scaled(f, t->gamma0, DEG);
    fputs(",\n  \"lambda\": ", f);
    json_scaled(f, t->lambda, 1);
    fputs(",\n  \"rho_c_kg_per_m3\": ", f);
    json_scaled(f, t->rho_c, 1);
    fputs(",\n  \"dh_k\": ", f);
    json_scaled(f, t->dh_k, 1);
    fputs(",\n  \"dh_mode\": ", f);
    sw_json_string(f, sw_dh_mode_str(t->dh_mode));
    if (isfinite(t->dh_residual)) { /* only once fitted (sidewind terrain calibrate) */
        fputs(",\n  \"dh_k_residual_mm\": ", f);
        json_scaled(f, t->dh_residual, 1e-3);
    }
    fputs(",\n  \"friction_angle_deg\": ", f); /* the bed's material (docs/mpm.md) */
    json_scaled(f, t->friction_angle, DEG);
    fputs(",\n  \"youngs_modulus_MPa\": ", f);
    json_scaled(f, t->youngs_modulus, 1e6);
    fputs(",\n  \"poisson_ratio\": ", f);
    json_scaled(f, t->poisson, 1);
    fputs(",\n  \"wall_friction_deg\": ", f); /* grazing faces (SPEC §3) */
    json_scaled(f, t->wall_friction, DEG);
    if (isfinite(t->K0)) { /* only when given; else 1 - sin(friction angle) */
        fputs(",\n  \"K0\": ", f);
        json_scaled(f, t->K0, 1);
    }
    if (!t->has_coefficients) {
        fputs(",\n  \"derived\": {\"coefficients_N_per_cm3\": {", f);
        for (int i = 0; i < SW_NCOEF; i++) {
            fprintf(f, "%s\"%s\": ", i ? ", " : "", sw_coef_names[i]);
            json_plain(f, t->coef[i] / NCM3);
        }
        fputs("}}", f);
    }
    fputs("\n}\n", f);
}

static int finish_output(void);

/* ---- design keys: the library's key table ------------------------------- */

/* A range bound as the docs write it: 1e4 rather than 10000, else %g. */
static void format_bound(char *buf, size_t cap, double v)
{
    double e = v > 0 ? floor(log10(v) + 0.5) : 0;
    if (v >= 1e4 && e < 300 && v == pow(10, e)) snprintf(buf, cap, "1e%d", (int)e);
    else snprintf(buf, cap, "%g", v);
}

static void format_range(char *buf, size_t cap, const sw_key_info *k)
{
    char lo[24], hi[24];
    if (k->type == SW_KEY_STRING) {
        buf[0] = '\0';
        return;
    }
    format_bound(lo, sizeof lo, k->min);
    format_bound(hi, sizeof hi, k->max);
    snprintf(buf, cap, "%c%s, %s%c", k->min_open ? '(' : '[', lo, hi, k->max_open ? ')' : ']');
}

/* The embedded default's value of key k in file units, as a file holds it. */
static void format_default(char *buf, size_t cap, const sw_design *d, const sw_key_info *k)
{
    if (k->type == SW_KEY_STRING) {
        snprintf(buf, cap, "%s", !strcmp(k->key, "name") ? d->name : "");
    } else if (k->type == SW_KEY_LIST) {
        size_t n = 0;
        n += (size_t)snprintf(buf, cap, "[");
        for (int i = 0; i < d->n_slope_holes && i < SW_MAX_SLOPE_HOLES && n < cap; i++) {
            char v[40];
            sw_format_scaled(v, sizeof v, d->slope_holes[i], k->scale);
            n += (size_t)snprintf(buf + n, cap - n, "%s%s", i ? ", " : "", v);
        }
        if (n < cap) snprintf(buf + n, cap - n, "]");
    } else {
        sw_design_format_number(buf, cap, d, k->key);
    }
}

static const char *key_type_name(sw_key_type t)
{
    switch (t) {
    case SW_KEY_NUMBER: return "number";
    case SW_KEY_INTEGER: return "integer";
    case SW_KEY_STRING: return "string";
    case SW_KEY_LIST: return "list";
    }
    return "?";
}

/* Markdown cell text: a '|' would end the cell. */
static void md_cell(FILE *f, const char *s)
{
    for (; *s; s++) {
        if (*s == '|') fputc('\\', f);
        fputc(*s, f);
    }
}

/* sidewind design keys [--markdown]: every key of sw_design_key() with its
 * type, range and the embedded default's value. */
static int design_keys(int argc, char **argv)
{
    int markdown = 0;
    for (int i = 0; i < argc; i++) {
        if (cli_is_help(argv[i])) {
            fputs(design_keys_usage, stdout);
            return CLI_OK;
        }
        if (!strcmp(argv[i], "--markdown")) markdown = 1;
        else return cli_fail(CLI_INPUT, "design keys: unexpected argument '%s' (see --help)", argv[i]);
    }
    if (cli_parse_only) return CLI_OK;
    sw_design d;
    sw_design_default(&d);
    if (markdown) fputs("| key | meaning | type | range | default |\n|---|---|---|---|---|\n", stdout);
    for (size_t i = 0; i < sw_design_key_count(); i++) {
        const sw_key_info *k = sw_design_key(i);
        char range[64], def[SW_MAX_SLOPE_HOLES * 42 + 4];
        format_range(range, sizeof range, k);
        format_default(def, sizeof def, &d, k);
        if (!markdown) {
            printf("%-28s %-8s %-12s %-22s %s\n", k->key, key_type_name(k->type), range[0] ? range : "-", def,
                   k->help);
            continue;
        }
        printf("| `%s` | ", k->key);
        md_cell(stdout, k->help);
        printf(" | %s | %s | ", key_type_name(k->type), range);
        if (k->type == SW_KEY_STRING) printf("`%s`", def);
        else md_cell(stdout, def);
        fputs(" |\n", stdout);
    }
    return finish_output();
}

/* ---- commands ------------------------------------------------------------ */

static int finish_output(void)
{
    return cli_stdout_check(CLI_OK);
}

int cmd_design(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "%s\n%s", design_usage, design_keys_usage);
        return CLI_INPUT;
    }
    if (cli_is_help(argv[1])) {
        printf("%s\n%s", design_usage, design_keys_usage);
        return CLI_OK;
    }
    if (!strcmp(argv[1], "keys")) return design_keys(argc - 2, argv + 2);
    if (strcmp(argv[1], "show") != 0)
        return cli_fail(CLI_INPUT, "design: unknown subcommand '%s' (try 'sidewind design --help')", argv[1]);
    const char *path;
    int json;
    cli_sets sets = {.n = 0};
    int rc = parse_show_args(argc - 2, argv + 2, design_usage, &path, &json, 0, &sets);
    if (rc >= 0) return rc;
    if (cli_parse_only) return CLI_OK;
    sw_design d;
    rc = cli_load_design_sets(&d, path, &sets);
    if (rc != CLI_OK) return rc;
    if (json) {
        json_design(stdout, &d);
    } else {
        int st = sw_design_write_yaml(stdout, &d);
        if (st) return cli_fail_status(st);
    }
    return finish_output();
}

int cmd_terrain(int argc, char **argv)
{
    if (argc < 2) {
        fputs(terrain_usage, stderr);
        return CLI_INPUT;
    }
    if (cli_is_help(argv[1])) {
        fputs(terrain_usage, stdout);
        return CLI_OK;
    }
    if (!strcmp(argv[1], "list")) {
        for (int i = 2; i < argc; i++) {
            if (cli_is_help(argv[i])) {
                fputs(terrain_usage, stdout);
                return CLI_OK;
            }
            return cli_fail(CLI_INPUT, "terrain list takes no arguments, got '%s'", argv[i]);
        }
        for (size_t i = 0; i < sw_terrain_preset_count(); i++) {
            const sw_terrain *t = sw_terrain_preset_at(i);
            char coef[48];
            if (t->has_coefficients) snprintf(coef, sizeof coef, "own coefficients");
            else snprintf(coef, sizeof coef, "zeta %g N/cm^3", t->zeta / NCM3);
            printf("%-18s %-20s dh_mode %-6s %s\n", t->name, coef, sw_dh_mode_str(t->dh_mode), t->source);
        }
        return finish_output();
    }
    if (!strcmp(argv[1], "calibrate")) return cmd_terrain_calibrate(argc - 1, argv + 1);
    if (!strcmp(argv[1], "fit")) return cmd_terrain_fit(argc - 1, argv + 1);
    if (strcmp(argv[1], "show") != 0)
        return cli_fail(CLI_INPUT, "terrain: unknown subcommand '%s' (try 'sidewind terrain --help')", argv[1]);
    const char *name;
    int json;
    int rc = parse_show_args(argc - 2, argv + 2, terrain_usage, &name, &json, 1, NULL);
    if (rc >= 0) return rc;
    if (cli_parse_only) return CLI_OK;
    sw_terrain t;
    rc = cli_load_terrain(&t, name);
    if (rc != CLI_OK) return rc;
    if (json) {
        json_terrain(stdout, &t);
    } else {
        int st = sw_terrain_write_yaml(stdout, &t);
        if (st) return cli_fail_status(st);
    }
    return finish_output();
}
