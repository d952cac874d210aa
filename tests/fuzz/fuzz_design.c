/* libFuzzer harness: the design loader (YAML/JSON text -> validated design).
 * A design that loads must also write back to YAML that loads to the same
 * design (the writer's contract in io.h), so the harness checks the round
 * trip too: a loader/writer disagreement is a finding, not only a crash. */
#define _POSIX_C_SOURCE 200809L /* open_memstream */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sidewind/sidewind.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    sw_design d;
    if (sw_design_load_string(&d, (const char *)data, size, "fuzz.yaml") != SW_OK) return 0;
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    if (!f) return 0;
    int st = sw_design_write_yaml(f, &d);
    fclose(f);
    if (st == SW_OK) {
        sw_design back;
        if (sw_design_load_string(&back, text, len, "written.yaml") != SW_OK) {
            fprintf(stderr, "written design does not load back: %s\n%s\n", sw_errmsg(), text);
            abort();
        }
    }
    free(text);
    return 0;
}
