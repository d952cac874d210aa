/* STUB: design and terrain files -- to be written (io helper). */
#include "internal.h"
#include "sidewind/io.h"
int sw_design_load(sw_design *out, const char *path) { (void)out; return sw__seterr(SW_ERR_IO, "%s: design files not supported yet", path); }
int sw_design_load_string(sw_design *out, const char *text, size_t len, const char *name) { (void)out; (void)text; (void)len; return sw__seterr(SW_ERR_IO, "%s: not supported yet", name); }
int sw_terrain_load(sw_terrain *out, const char *path) { (void)out; return sw__seterr(SW_ERR_IO, "%s: terrain files not supported yet", path); }
int sw_terrain_load_string(sw_terrain *out, const char *text, size_t len, const char *name) { (void)out; (void)text; (void)len; return sw__seterr(SW_ERR_IO, "%s: not supported yet", name); }
int sw_terrain_resolve(sw_terrain *out, const char *s) { return sw_terrain_preset(out, s); }
int sw_design_write_yaml(FILE *f, const sw_design *d) { (void)f; (void)d; return SW_ERR_INTERNAL; }
int sw_terrain_write_yaml(FILE *f, const sw_terrain *t) { (void)f; (void)t; return SW_ERR_INTERNAL; }
