/* Tests of the SHA-256 of src/base/sha256.c (FIPS 180-4).
 *
 * Two independent references: the example digests published with the
 * standard (NIST's "abc", the 448-bit two-block message, the empty string,
 * one million 'a'), and coreutils `sha256sum`, an independent implementation
 * run on the same bytes written to a temporary file.  The random buffers
 * cover every length 0..300, so every padding case (the length field in the
 * same block or spilling into a second, the 55/56/63/64-byte edges) is
 * crossed, plus a few of 1-100 kB for many full blocks.  A digest is exact:
 * the comparison is of strings, no tolerance.  If sha256sum is missing the
 * second test skips with a message. */
#define _POSIX_C_SOURCE 200809L

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "base/internal.h"

static void check_hex(const void *data, size_t n, const char *want, const char *what)
{
    char got[65];
    sw__sha256_hex(data, n, got);
    if (strcmp(got, want) != 0) fail_msg("%s (%zu bytes): got %s, want %s", what, n, got, want);
}

/* the digests of FIPS 180-4's examples (NIST CSRC "SHA256.pdf", and the
 * long-message vector of FIPS 180-2 appendix B.3) */
static void test_fips_vectors(void **state)
{
    (void)state;
    check_hex("abc", 3, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad", "abc");
    const char *m448 = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
    assert_int_equal(strlen(m448), 56); /* 448 bits: the length no longer fits the first block */
    check_hex(m448, 56, "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1", "448-bit message");
    check_hex("", 0, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855", "empty string");
    size_t n = 1000000;
    char *a = malloc(n);
    assert_non_null(a);
    memset(a, 'a', n);
    check_hex(a, n, "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0", "one million 'a'");
    /* the raw digest and the hex agree */
    unsigned char d[32];
    char hex[65];
    sw__sha256(a, n, d);
    for (int i = 0; i < 32; i++) snprintf(hex + 2 * i, 3, "%02x", d[i]);
    check_hex(a, n, hex, "raw digest as hex");
    free(a);
}

static uint64_t mix(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

/* sha256sum of buf[0..n) through a temporary file; 0 and the hex in want */
static int sha256sum(const char *path, const unsigned char *buf, size_t n, char want[65])
{
    FILE *f = fopen(path, "wb");
    if (!f) return -1;
    if (n && fwrite(buf, 1, n, f) != n) {
        fclose(f);
        return -1;
    }
    if (fclose(f)) return -1;
    char cmd[700];
    snprintf(cmd, sizeof cmd, "sha256sum '%s'", path);
    FILE *p = popen(cmd, "r");
    if (!p) return -1;
    char line[800] = "";
    char *ok = fgets(line, sizeof line, p);
    int rc = pclose(p);
    if (!ok || rc != 0 || strlen(line) < 64) return -1;
    memcpy(want, line, 64);
    want[64] = '\0';
    return 0;
}

static void test_against_sha256sum(void **state)
{
    (void)state;
    if (system("sha256sum /dev/null >/dev/null 2>&1") != 0) {
        print_message("sha256sum not found: skipped\n");
        skip();
    }
    char path[512];
    const char *base = getenv("TMPDIR");
    snprintf(path, sizeof path, "%s/sw_test_sha256_XXXXXX", (base && *base) ? base : "/tmp");
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
    size_t big[] = {1000, 4096, 9999, 65536, 100000};
    size_t nbig = sizeof big / sizeof big[0];
    unsigned char *buf = malloc(100000);
    assert_non_null(buf);
    uint64_t s = 14;
    int checked = 0;
    for (size_t k = 0; k < 301 + nbig; k++) {
        size_t n = k <= 300 ? k : big[k - 301];
        for (size_t i = 0; i < n; i++) buf[i] = (unsigned char)(mix(&s) >> 56);
        char want[65];
        if (sha256sum(path, buf, n, want)) {
            remove(path);
            fail_msg("sha256sum failed on %zu bytes", n);
        }
        check_hex(buf, n, want, "random buffer vs sha256sum");
        checked++;
    }
    remove(path);
    free(buf);
    assert_int_equal(checked, 306);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fips_vectors),
        cmocka_unit_test(test_against_sha256sum),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
