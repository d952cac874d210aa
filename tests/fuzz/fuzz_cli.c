/* libFuzzer harness: the command line's argument parsing.  The input is
 * split at NUL bytes into argv[1..] and handed to the real main() (the CLI
 * sources are compiled into this harness with -Dmain=sw_cli_main) with
 * cli_parse_only set: every command parses and checks its options, then
 * returns before it loads a file or computes anything.  The exit code must
 * be one of the documented ones. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int sw_cli_main(int argc, char **argv);
extern int cli_parse_only;

enum { MAX_ARGS = 64 };

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static int quiet;
    if (!quiet) {
        /* usage texts and messages would flood the fuzzer's output */
        if (!getenv("SW_FUZZ_VERBOSE")) {
            (void)!freopen("/dev/null", "w", stdout);
            (void)!freopen("/dev/null", "w", stderr);
        }
        quiet = 1;
    }
    char *buf = malloc(size + 1);
    if (!buf) return 0;
    memcpy(buf, data, size);
    buf[size] = '\0';
    char *argv[MAX_ARGS + 2];
    int argc = 0;
    argv[argc++] = "sidewind";
    for (size_t i = 0; i <= size && argc <= MAX_ARGS;) {
        argv[argc++] = buf + i;
        i += strlen(buf + i) + 1;
    }
    argv[argc] = NULL;
    cli_parse_only = 1;
    int rc = sw_cli_main(argc, argv);
    if (rc != 0 && rc != 1 && rc != 2) {
        fprintf(stderr, "exit code %d is not 0, 1 or 2\n", rc);
        abort();
    }
    free(buf);
    return 0;
}
