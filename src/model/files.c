/* What the design and terrain files share (model/files.h): names that
 * become folder names, "did you mean" for keys, telling one kind of file
 * from the other, numbers within a range, and the YAML writer's strings and
 * aligned lines.  The loaders and writers themselves are design_file.c and
 * terrain_file.c; the YAML reader underneath is base/yaml.c. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <libfyaml.h>

#include "base/internal.h"
#include "base/yaml.h"
#include "model/files.h"
#include "sidewind/io.h"

/* Characters that do not show as themselves: C0 and C1 controls, DEL, the
 * line and paragraph separators, and the bidirectional marks, embeddings,
 * overrides and isolates (U+202E turns "gpj.exe" into "exe.jpg" on a
 * screen). */
static int invisible(long c)
{
    return c < 0x20 || (c >= 0x7F && c <= 0x9F) || c == 0x2028 || c == 0x2029 || c == 0x061C || c == 0x200E ||
           c == 0x200F || (c >= 0x202A && c <= 0x202E) || (c >= 0x2066 && c <= 0x2069);
}

/* Names become output folder names and are shown in reports and messages:
 * valid UTF-8 of characters that show as themselves, no path separators,
 * nothing a file system refuses, not "." or "..", no surrounding blanks. */
const char *sw__file_name_problem(const char *s)
{
    size_t n = strlen(s);
    if (n == 0) return "is empty";
    if (!strcmp(s, ".") || !strcmp(s, "..")) return "may not be '.' or '..'";
    if (s[0] == ' ' || s[n - 1] == ' ') return "may not start or end with a blank";
    for (size_t i = 0, len = 1; i < n; i += len) {
        long c = sw__utf8_next((const unsigned char *)s + i, n - i, &len);
        if (c < 0) return "is not valid UTF-8";
        if (invisible(c)) return "may not hold control characters or bidirectional marks";
        if (c < 0x80 && strchr("/\\:*?\"<>|", (int)c)) return "may not hold any of / \\ : * ? \" < > |";
    }
    return NULL;
}

void sw__file_name_shown(const char *s, char *out, size_t cap)
{
    size_t o = 0, n = strlen(s);
    if (!cap) return;
    for (size_t i = 0, len = 1; i < n && o + 11 < cap; i += len) {
        long c = sw__utf8_next((const unsigned char *)s + i, n - i, &len);
        if (c < 0) {
            o += (size_t)snprintf(out + o, cap - o, "\\x%02X", (unsigned char)s[i]);
            len = 1;
        } else if (invisible(c)) {
            o += (size_t)snprintf(out + o, cap - o, "\\u%04lX", (unsigned long)c);
        } else {
            memcpy(out + o, s + i, len);
            o += len;
        }
    }
    out[o] = '\0';
}

int sw__file_name(const char *file, struct fy_node *n, const char *key, char *out, size_t cap)
{
    char buf[256];
    int st = sw__yaml_string(file, n, key, buf, cap < sizeof buf ? cap : sizeof buf);
    if (st) return st;
    const char *p = sw__file_name_problem(buf);
    char shown[1100];
    sw__file_name_shown(buf, shown, sizeof shown);
    if (p) return sw__yaml_err(file, n, SW_ERR_PARSE, "%s '%s' %s (names are used for output folders)", key, shown, p);
    memcpy(out, buf, strlen(buf) + 1); /* sw__yaml_string kept it below cap */
    return SW_OK;
}

/* The file name without folder and extension into out, if it makes a valid
 * name that fits (else out is left alone). */
void sw__file_stem_name(const char *path, char *out, size_t cap)
{
    if (!path) return;
    const char *b = strrchr(path, '/');
    b = b ? b + 1 : path;
    size_t n = strlen(b);
    const char *dot = strrchr(b, '.');
    if (dot && dot != b) n = (size_t)(dot - b);
    if (n == 0 || n >= cap) return;
    char tmp[256];
    if (n >= sizeof tmp) return;
    memcpy(tmp, b, n);
    tmp[n] = '\0';
    if (sw__file_name_problem(tmp)) return;
    memcpy(out, tmp, n + 1);
}

/* A known key that is `key` with its unit left out ("zeta" ->
 * "zeta_N_per_cm3", "rod.length" -> "rod.length_mm"), else the closest by
 * edit distance. */
const char *sw__file_suggest_key(const char *key, const char *const *names, size_t n)
{
    size_t kl = strlen(key);
    const char *s = sw__suggest_among(key, names, n); /* the unit left out first (base/text.c) */
    /* a far shorter name is no suggestion ("rod" -> "C") */
    if (s && 2 * strlen(s) < kl) s = NULL;
    return s;
}

/* Keys of the other kind of file, to say "is this a terrain file?". */
int sw__file_is_terrain_word(const char *k)
{
    return !strcmp(k, "zeta_N_per_cm3") || !strcmp(k, "coefficients") || !strcmp(k, "source") || !strcmp(k, "dh_mode") ||
           !strcmp(k, "dh_k") || !strcmp(k, "rho_c_kg_per_m3") || !strcmp(k, "gamma0_deg");
}

int sw__file_is_design_word(const char *k)
{
    if (sw_design_key_find(k)) return strcmp(k, "name") != 0;
    size_t kl = strlen(k);
    for (size_t i = 0; i < sw_design_key_count(); i++) {
        const char *d = sw_design_key(i)->key;
        if (!strncmp(d, k, kl) && d[kl] == '.') return 1;
    }
    return 0;
}

/* A number (sw__yaml_number) within its range, in file units; the message as in
 * design.c. */
int sw__file_number_in(const char *file, struct fy_node *n, const char *key, double lo, double hi, int lo_open,
                         int hi_open, const char *help, double *out)
{
    double v;
    int st = sw__yaml_number(file, n, key, &v);
    if (st) return st;
    int lo_bad = lo_open ? !(v > lo) : !(v >= lo);
    int hi_bad = hi_open ? !(v < hi) : !(v <= hi);
    if (lo_bad || hi_bad)
        return sw__yaml_err(file, n, SW_ERR_RANGE, "%s = %g is out of range %c%g, %g%c (%s)", key, v,
                        lo_open ? '(' : '[', lo, hi, hi_open ? ')' : ']', help);
    *out = v;
    return SW_OK;
}

/* A YAML string: plain when it is a safe word, else double-quoted. */
void sw__file_put_string(FILE *f, const char *s)
{
    int plain = ((s[0] >= 'a' && s[0] <= 'z') || (s[0] >= 'A' && s[0] <= 'Z'));
    for (const char *p = s; plain && *p; p++) {
        char c = *p;
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
              c == '_' || c == '.'))
            plain = 0;
    }
    static const char *const special[] = {"true", "True", "TRUE", "false", "False", "FALSE", "null", "Null",
                                          "NULL", "yes", "Yes", "YES", "no", "No", "NO", "on", "On", "ON",
                                          "off", "Off", "OFF", "y", "Y", "n", "N"};
    for (size_t i = 0; plain && i < sizeof special / sizeof special[0]; i++)
        if (!strcmp(s, special[i])) plain = 0;
    if (plain) {
        fputs(s, f);
        return;
    }
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '"' || *p == '\\') fprintf(f, "\\%c", *p);
        else if (*p == '\n') fputs("\\n", f);
        else if (*p == '\t') fputs("\\t", f);
        else if (*p < 0x20 || *p == 0x7F) fprintf(f, "\\x%02x", *p);
        else fputc(*p, f);
    }
    fputc('"', f);
}

/* "  key: value" padded so that the comments line up. */
void sw__file_put_line(FILE *f, int indent, const char *key, const char *value, const char *help)
{
    char left[800];
    snprintf(left, sizeof left, "%*s%s: %s", indent, "", key, value);
    if (help) fprintf(f, "%-40s # %s\n", left, help);
    else fprintf(f, "%s\n", left);
}

