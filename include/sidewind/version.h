/* sidewind: the library's version. */
#ifndef SIDEWIND_VERSION_H
#define SIDEWIND_VERSION_H

#define SW_VERSION_STRING "0.1.0"

#ifdef __cplusplus
extern "C" {
#endif
/* The version of the library linked against (SW_VERSION_STRING when the
 * headers and the library match). */
const char *sw_version(void);
#ifdef __cplusplus
}
#endif
#endif
