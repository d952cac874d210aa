/* The PNG encoder (src/base/png.c; not installed): 8-bit RGB images,
 * compressed with zlib, for the report's part renders and the MPM
 * snapshots. */
#ifndef SIDEWIND_BASE_PNG_H
#define SIDEWIND_BASE_PNG_H

#include <stddef.h>

/* PNG of an image of w x h pixels, 8-bit RGB, rows of w * 3 bytes, top row
 * first (filter Sub on every row, deflate level 6).  *out is allocated
 * (free() it) and holds *n bytes.  SW_ERR_NOMEM / SW_ERR_INTERNAL (zlib)
 * with a message; *out is NULL then. */
int sw__png_encode(unsigned char **out, size_t *n, const unsigned char *rgb, int w, int h);

#endif
