/* The PNG encoder: an 8-bit RGB image as one IHDR, one IDAT (zlib's
 * compress2) and an IEND chunk, each with zlib's CRC-32.  A file of its own
 * because two subsystems draw images (the report's part renders, the MPM
 * snapshots) and neither may borrow from the other. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "base/internal.h"
#include "base/png.h"

static void put32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24);
    p[1] = (unsigned char)(v >> 16);
    p[2] = (unsigned char)(v >> 8);
    p[3] = (unsigned char)v;
}

/* A PNG chunk at p: length, type, data, CRC of type and data; returns the
 * end of the chunk. */
static unsigned char *png_chunk(unsigned char *p, const char *type, const unsigned char *data, size_t n)
{
    put32(p, (uint32_t)n);
    memcpy(p + 4, type, 4);
    if (n) memcpy(p + 8, data, n);
    uLong crc = crc32(0L, (const Bytef *)type, 4);
    if (n) crc = crc32(crc, data, (uInt)n);
    put32(p + 8 + n, (uint32_t)crc);
    return p + 12 + n;
}

int sw__png_encode(unsigned char **out, size_t *n, const unsigned char *rgb, int w, int h)
{
    *out = NULL;
    *n = 0;
    size_t stride = (size_t)w * 3 + 1;
    unsigned char *raw = sw__malloc(stride * (size_t)h);
    if (!raw) return sw__seterr(SW_ERR_NOMEM, "out of memory for a render");
    for (int y = 0; y < h; y++) {
        unsigned char *row = raw + stride * (size_t)y;
        const unsigned char *src = rgb + (size_t)y * (size_t)w * 3;
        row[0] = 1; /* Sub: flat facets become runs of zeros */
        for (int i = 0; i < w * 3; i++) row[1 + i] = (unsigned char)(src[i] - (i >= 3 ? src[i - 3] : 0));
    }
    uLongf zn = compressBound((uLong)(stride * (size_t)h));
    unsigned char *z = sw__malloc(zn);
    if (!z) {
        free(raw);
        return sw__seterr(SW_ERR_NOMEM, "out of memory for a render");
    }
    int zr = compress2(z, &zn, raw, (uLong)(stride * (size_t)h), 6);
    free(raw);
    if (zr != Z_OK) {
        free(z);
        return sw__seterr(SW_ERR_INTERNAL, "zlib failed to compress a render (%d)", zr);
    }
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    unsigned char ihdr[13];
    put32(ihdr, (uint32_t)w);
    put32(ihdr + 4, (uint32_t)h);
    ihdr[8] = 8;  /* bit depth */
    ihdr[9] = 2;  /* RGB */
    ihdr[10] = 0; /* deflate */
    ihdr[11] = 0; /* adaptive filtering */
    ihdr[12] = 0; /* no interlace */
    size_t total = sizeof sig + (12 + sizeof ihdr) + (12 + (size_t)zn) + 12;
    unsigned char *png = sw__malloc(total);
    if (!png) {
        free(z);
        return sw__seterr(SW_ERR_NOMEM, "out of memory for a render");
    }
    memcpy(png, sig, sizeof sig);
    unsigned char *p = png_chunk(png + sizeof sig, "IHDR", ihdr, sizeof ihdr);
    p = png_chunk(p, "IDAT", z, zn);
    png_chunk(p, "IEND", NULL, 0);
    free(z);
    *out = png;
    *n = total;
    return SW_OK;
}
