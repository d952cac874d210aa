/* The library's version (include/sidewind/version.h). */
#include "sidewind/version.h"

const char *sw_version(void) { return SW_VERSION_STRING; }
