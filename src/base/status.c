/* Status codes and the thread-local last error message. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "base/internal.h"

static _Thread_local char errbuf[1024];
static _Thread_local unsigned long nomem_seen; /* SW_ERR_NOMEM set on this thread */

unsigned long sw__nomem_count(void) { return nomem_seen; }

const char *sw_status_str(int status)
{
    switch (status) {
#define SW_X_CASE(name, value, text) \
    case value:                      \
        return text;
        SW_STATUS_TABLE(SW_X_CASE)
#undef SW_X_CASE
    default:
        return "unknown status";
    }
}

const char *sw_errmsg(void) { return errbuf; }

void sw_errclear(void) { errbuf[0] = '\0'; }

int sw_status_is_input_error(int status)
{
    return status == SW_ERR_INVALID || status == SW_ERR_IO || status == SW_ERR_PARSE ||
           status == SW_ERR_RANGE || status == SW_ERR_LIMIT;
}

int sw__check_version(unsigned got, unsigned want, const char *type)
{
    if (got == want) return SW_OK;
    return sw__seterr(SW_ERR_INVALID, "%s: version %u, this library has version %u (initialize it from the _INIT macro)",
                      type, got, want);
}

int sw__seterr(int status, const char *fmt, ...)
{
    /* through a copy: callers prefix the message in place
     * (sw__seterr(st, "...: %s", sw_errmsg())) */
    char msg[sizeof errbuf];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    memcpy(errbuf, msg, strlen(msg) + 1);
    if (status == SW_ERR_NOMEM) nomem_seen++;
    return status;
}
