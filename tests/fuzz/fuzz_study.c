/* libFuzzer harness: the study loader (YAML/JSON text -> study) and the
 * study's validation, which a run does first.  Relative paths in a study
 * (design, terrain files) resolve against the shipped designs/ folder, so
 * mutated studies can reach the real design and terrain files. */
#include <stdint.h>
#include <stdlib.h>

#include "sidewind/sidewind.h"

#ifndef SW_FUZZ_BASE_DIR
#define SW_FUZZ_BASE_DIR "designs"
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    /* sw_problem holds whole designs and terrains: too big for the stack
     * under ASan's redzones */
    sw_problem *s = malloc(sizeof *s);
    if (!s) return 0;
    if (sw_problem_load_string(s, (const char *)data, size, "fuzz.yaml", SW_FUZZ_BASE_DIR) == SW_OK)
        (void)sw_problem_validate(s);
    free(s);
    return 0;
}
