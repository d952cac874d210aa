/* libFuzzer harness: the STL reader (sw_mesh_load_stl, binary and ASCII,
 * with its own checks around assimp) and, for a mesh that loads, the DRFM
 * force on it: coordinates the reader lets through must not upset the
 * clipping and the kernel.  The reader takes a path, so each input goes into
 * an in-memory file (memfd) read through /proc/self/fd. */
#define _GNU_SOURCE
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/mman.h>
#include <unistd.h>

#include "sidewind/sidewind.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    int fd = memfd_create("fuzz.stl", 0);
    if (fd < 0) return 0;
    if (size > 0 && write(fd, data, size) != (ssize_t)size) {
        close(fd);
        return 0;
    }
    char path[64];
    snprintf(path, sizeof path, "/proc/self/fd/%d", fd);
    sw_mesh m;
    if (sw_mesh_load_stl(&m, path, 1e-3) == SW_OK) {
        sw_terrain t;
        sw_terrain_default(&t);
        sw_rigid_motion mo = {{0.01, 0.002, -0.001}, {0.1, 0, 0.2}, {0, 0, 0}};
        sw_body_force bf;
        (void)sw_mesh_force(&bf, &m, &mo, &t, 0.0);
        sw_mesh_free(&m);
    }
    close(fd);
    return 0;
}
