/* The one CSV reader of input files (the case list of a study,
 * optimize/cases.c; experiments files, model/experiments.c): records of a
 * text in memory, a header or data line each, blank lines and '#' comment
 * lines skipped, fields split at commas, blanks around a field trimmed, a
 * field in double quotes taken as written ("" for a quote; a record is one
 * line, so a quoted field does not span lines).  Every field carries its
 * 1-based column, so that the callers' messages are "file:line:column". */
#define _POSIX_C_SOURCE 200809L

#include <stdlib.h>
#include <string.h>

#include "base/csv.h"
#include "base/internal.h"

#define LINE_MAX_BYTES 65536

void sw__csv_init(sw__csv *c, const char *file, const char *text, size_t len)
{
    memset(c, 0, sizeof *c);
    c->file = file ? file : "<string>";
    c->p = text;
    c->end = text + len;
}

void sw__csv_free(sw__csv *c)
{
    if (!c) return;
    free(c->buf);
    c->buf = NULL;
    c->cap = 0;
}

static int is_blank(char ch) { return ch == ' ' || ch == '\t' || ch == '\r'; }

/* Split line[0..n) (a copy in c->buf) into fields. */
static int split(sw__csv *c, size_t n, char **f, int *col, int maxf, int *nf)
{
    char *s = c->buf, *w = c->buf; /* read at s, write at w: unquoting only shortens */
    const char *line_start = c->buf;
    char *e = c->buf + n;
    int k = 0;
    for (;;) {
        while (s < e && is_blank(*s)) s++;
        if (k == maxf) return sw__seterr(SW_ERR_LIMIT, "%s:%d: more than %d columns", c->file, c->line, maxf);
        col[k] = (int)(s - line_start) + 1;
        f[k] = w;
        if (s < e && *s == '"') {
            int qcol = col[k];
            s++;
            for (;;) {
                if (s >= e)
                    return sw__seterr(SW_ERR_PARSE, "%s:%d:%d: the quoted field has no closing quote", c->file,
                                      c->line, qcol);
                if (*s == '"') {
                    if (s + 1 < e && s[1] == '"') {
                        *w++ = '"';
                        s += 2;
                        continue;
                    }
                    s++;
                    break;
                }
                *w++ = *s++;
            }
            while (s < e && is_blank(*s)) s++;
            if (s < e && *s != ',')
                return sw__seterr(SW_ERR_PARSE, "%s:%d:%d: text after the closing quote of a field", c->file,
                                  c->line, (int)(s - line_start) + 1);
        } else {
            char *start = w;
            while (s < e && *s != ',') *w++ = *s++;
            while (w > start && is_blank(w[-1])) w--;
        }
        k++;
        if (s >= e) {
            *w = '\0';
            break;
        }
        /* at a comma: end this field (w <= s, so the write never passes the read) */
        s++;
        *w++ = '\0';
    }
    *nf = k;
    return 1;
}

int sw__csv_next(sw__csv *c, char **f, int *col, int maxf, int *nf)
{
    *nf = 0;
    while (c->p < c->end) {
        const char *nl = memchr(c->p, '\n', (size_t)(c->end - c->p));
        size_t n = nl ? (size_t)(nl - c->p) : (size_t)(c->end - c->p);
        const char *line = c->p;
        c->p = nl ? nl + 1 : c->end;
        c->line++;
        if (n > LINE_MAX_BYTES)
            return sw__seterr(SW_ERR_LIMIT, "%s:%d: line longer than %d bytes", c->file, c->line, LINE_MAX_BYTES);
        if (memchr(line, '\0', n)) return sw__seterr(SW_ERR_PARSE, "%s:%d: the line holds a NUL byte", c->file, c->line);
        if (c->line == 1 && n >= 3 && !memcmp(line, "\xEF\xBB\xBF", 3)) { /* a byte order mark: not a column */
            line += 3;
            n -= 3;
        }
        size_t i = 0;
        while (i < n && is_blank(line[i])) i++;
        if (i == n || line[i] == '#') continue;
        if (n + 1 > c->cap) {
            char *b = sw__realloc(c->buf, n + 1);
            if (!b) return sw__seterr(SW_ERR_NOMEM, "%s:%d: out of memory", c->file, c->line);
            c->buf = b;
            c->cap = n + 1;
        }
        memcpy(c->buf, line, n);
        c->buf[n] = '\0';
        return split(c, n, f, col, maxf, nf);
    }
    return 0;
}
