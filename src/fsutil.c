/* File-system helpers shared by the modules that write outputs. */
#include <errno.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>

#include "internal.h"

int sw__mkdir_p(const char *dir)
{
    char buf[4096];
    size_t n = strlen(dir);
    if (n == 0 || n >= sizeof buf) return sw__seterr(SW_ERR_IO, "output folder name '%s' is empty or too long", dir);
    memcpy(buf, dir, n + 1);
    for (size_t i = 1; i <= n; i++) {
        if (buf[i] != '/' && buf[i] != '\0') continue;
        char c = buf[i];
        buf[i] = '\0';
        struct stat sb;
        if (stat(buf, &sb) != 0) {
            if (mkdir(buf, 0777) != 0 && errno != EEXIST)
                return sw__seterr(SW_ERR_IO, "%s: cannot create the folder: %s", buf, strerror(errno));
        } else if (!S_ISDIR(sb.st_mode)) {
            return sw__seterr(SW_ERR_IO, "%s: exists and is not a folder", buf);
        }
        buf[i] = c;
    }
    return SW_OK;
}
