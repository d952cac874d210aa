/* Provenance of exported parts (src/parts/provenance.c, issue 15): the
 * label a mesh file carries (80 bytes of a binary STL header: never longer,
 * never starting with "solid", the design's name shortened and the part and
 * hash kept), the label as written into a binary STL's header and a 3MF's
 * metadata, and the design's hash: the hash of its canonical text, so that
 * the text read back hashes the same, and any key changed changes it.
 * tests/cli_export.sh checks the hash against Python's SHA-256 of
 * `sidewind design show`. */
#define _POSIX_C_SOURCE 200809L

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "parts/internal.h"
#include "sidewind/sidewind.h"

static const char *const HASH = "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef";

static void test_label(void **state)
{
    (void)state;
    char want[128], got[128];
    snprintf(want, sizeof want, "sidewind %s design huang2023 part shell sha256 0123456789ab", sw_version());
    parts_file_label(got, sizeof got, "huang2023", "shell", HASH);
    assert_string_equal(got, want);
    /* a long name is shortened; the part and the hash stay */
    char name[129];
    memset(name, 'n', 128);
    name[128] = '\0';
    parts_file_label(got, sizeof got, name, "tail_anchor", HASH);
    assert_int_equal(strlen(got), PARTS_LABEL_MAX);
    assert_true(strlen(got) < 80);
    const char *tail = " part tail_anchor sha256 0123456789ab";
    assert_string_equal(got + strlen(got) - strlen(tail), tail);
    assert_int_equal(strncmp(got, "sidewind ", 9), 0); /* not "solid": read as binary */
}

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    char *b = malloc(1 << 20);
    *len = fread(b, 1, 1 << 20, f);
    fclose(f);
    return b;
}

static void test_label_in_files(void **state)
{
    (void)state;
    char dir[] = "/tmp/sw_test_provenance_XXXXXX";
    assert_non_null(mkdtemp(dir));
    sw_design d;
    sw_design_default(&d);
    sw_part_mesh m;
    sw_parts_options o = SW_PARTS_OPTIONS_INIT;
    o.tolerance_mm = 0.1;
    assert_int_equal(sw_part_build(&m, &d, SW_PART_SHELL, &o), SW_OK);
    const char *label = "sidewind test design x part shell sha256 0123456789ab";
    char path[256];
    snprintf(path, sizeof path, "%s/shell.stl", dir);
    assert_int_equal(mesh_write_labelled(&m, path, SW_FORMAT_STLB, label), SW_OK);
    size_t len;
    char *b = slurp(path, &len);
    assert_non_null(b);
    assert_int_equal(len, 84 + 50 * m.n_tri); /* still a binary STL of that many triangles */
    char head[80] = {0};
    memcpy(head, label, strlen(label));
    assert_memory_equal(b, head, 80); /* the label, NUL-padded */
    free(b);
    sw_part_mesh back;
    assert_int_equal(sw_part_mesh_read(&back, path), SW_OK); /* read back as binary */
    assert_int_equal(back.n_tri, m.n_tri);
    sw_part_mesh_free(&back);
    remove(path);
    /* sw_part_mesh_write's files say the tool's version */
    assert_int_equal(sw_part_mesh_write(&m, path, SW_FORMAT_STLB), SW_OK);
    b = slurp(path, &len);
    char def[80] = {0};
    snprintf(def, sizeof def, "sidewind %s", sw_version());
    assert_memory_equal(b, def, 80);
    free(b);
    remove(path);
    sw_part_mesh_free(&m);
    rmdir(dir);
}

static void test_design_hash(void **state)
{
    (void)state;
    sw_design d, e;
    sw_design_default(&d);
    char h0[65], h1[65], h2[65];
    assert_int_equal(parts_design_sha256(&d, h0), SW_OK);
    assert_int_equal(strlen(h0), 64);
    /* the canonical text read back is the same design: the same hash */
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    assert_int_equal(sw_design_write_yaml(f, &d), SW_OK);
    fclose(f);
    assert_int_equal(sw_design_load_string(&e, text, len, "canonical"), SW_OK);
    free(text);
    assert_int_equal(parts_design_sha256(&e, h1), SW_OK);
    assert_string_equal(h0, h1);
    /* one key changed: another hash */
    assert_int_equal(sw_design_set(&e, "rod.length_mm", 300), SW_OK);
    assert_int_equal(parts_design_sha256(&e, h2), SW_OK);
    assert_string_not_equal(h0, h2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_label),
        cmocka_unit_test(test_label_in_files),
        cmocka_unit_test(test_design_hash),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
