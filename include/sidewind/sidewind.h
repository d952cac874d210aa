/* sidewind: design single-motor sidewinding snake robots for sand.
 * Umbrella header of libsidewind; every symbol is prefixed sw_. */
#ifndef SIDEWIND_H
#define SIDEWIND_H

#include "version.h"
#include "status.h"
#include "text.h"
#include "file.h"
#include "design.h"
#include "terrain.h"
#include "drfm.h"
#include "mesh.h"
#include "steady.h"
#include "quantities.h"
#include "io.h"
#include "optimize.h"
#include "holes.h"
#include "parts.h"
#include "report.h"
#include "mpm.h"
#include "study.h"
#include "sweep.h"
#include "validate.h"
#include "experiments.h"
#endif
