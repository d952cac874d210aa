/* sidewind: design single-motor sidewinding snake robots for sand.
 * Umbrella header of libsidewind; every symbol is prefixed sw_. */
#ifndef SIDEWIND_H
#define SIDEWIND_H

#define SW_VERSION_STRING "0.1.0"

#include "status.h"
#include "design.h"
#include "terrain.h"
#include "drfm.h"
#include "mesh.h"
#include "steady.h"
#include "io.h"
#include "optimize.h"
#include "parts.h"
#include "report.h"
#include "mpm.h"
#include "study.h"
#include "validate.h"

#ifdef __cplusplus
extern "C" {
#endif
const char *sw_version(void);
#ifdef __cplusplus
}
#endif
#endif
