/* sidewind: the text forms the library writes its outputs in, for a program
 * that writes the same formats (the command-line tool does). */
#ifndef SIDEWIND_TEXT_H
#define SIDEWIND_TEXT_H

#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* s as a JSON string, with its quotes: '"' and '\\' escaped, newline and
 * tab as \n and \t, other control characters and DEL as \u00XX; bytes
 * >= 0x80 are passed through (the library's text is UTF-8). */
void sw_json_string(FILE *f, const char *s);

/* v as a JSON number with 10 significant digits (%.10g, what every
 * output of sidewind writes), or null when it is not finite. */
void sw_json_number(FILE *f, double v);

/* s as a CSV field, as the exports write text: in double quotes, a quote
 * doubled (RFC 4180), line breaks as blanks. */
void sw_csv_text(FILE *f, const char *s);

#ifdef __cplusplus
}
#endif
#endif
