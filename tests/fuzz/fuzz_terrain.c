/* libFuzzer harness: the terrain loader (YAML/JSON text -> terrain), and the
 * written terrain must load back (io.h's writer contract). */
#define _POSIX_C_SOURCE 200809L /* open_memstream */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "sidewind/sidewind.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    sw_terrain t;
    if (sw_terrain_load_string(&t, (const char *)data, size, "fuzz.yaml") != SW_OK) return 0;
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    if (!f) return 0;
    int st = sw_terrain_write_yaml(f, &t);
    fclose(f);
    if (st == SW_OK) {
        sw_terrain back;
        if (sw_terrain_load_string(&back, text, len, "written.yaml") != SW_OK) {
            fprintf(stderr, "written terrain does not load back: %s\n%s\n", sw_errmsg(), text);
            abort();
        }
    }
    free(text);
    return 0;
}
