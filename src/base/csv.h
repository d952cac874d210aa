/* The one CSV reader of input files (base/csv.c): records of a text in
 * memory with the 1-based column of every field.  Internal to the library. */
#ifndef SIDEWIND_BASE_CSV_H
#define SIDEWIND_BASE_CSV_H

#include <stddef.h>

typedef struct sw__csv {
    const char *file;     /* name used in messages */
    const char *p, *end;  /* the text not read yet */
    int line;             /* line of the record last returned (1-based) */
    char *buf;            /* that record's fields */
    size_t cap;
} sw__csv;

/* Read text[0..len) (not copied: it must outlive c); `file` names it in messages. */
void sw__csv_init(sw__csv *c, const char *file, const char *text, size_t len);
/* The next record that is not blank or a '#' comment: its fields into
 * f[0..*nf) (NUL-terminated, blanks around them trimmed, valid until the next
 * call) and their columns into col[].  Returns 1, 0 at the end of the text,
 * or a status < 0 with "file:line[:col]: message" (more than maxf fields,
 * a line over 64 KiB or holding a NUL, an unterminated quote). */
int sw__csv_next(sw__csv *c, char **f, int *col, int maxf, int *nf);
void sw__csv_free(sw__csv *c);

#endif
