/* sidewind: status codes and the last error message.
 *
 * Every fallible call returns an sw_status: SW_OK (0) on success, a negative
 * code on failure.  The human-readable message of the last failure on the
 * calling thread is kept by the library and read with sw_errmsg(); for errors
 * in input files it starts with "file:line:column: ".  The library never
 * prints and never exits. */
#ifndef SIDEWIND_STATUS_H
#define SIDEWIND_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

/* Largest input file the library reads (bytes). */
#define SW_MAX_INPUT_BYTES ((size_t)16 << 20)

/* X(name, value, text) -- the one table of codes and their meanings. */
#define SW_STATUS_TABLE(X)                                                   \
    X(SW_OK, 0, "ok")                                                        \
    X(SW_ERR_INVALID, -1, "invalid argument")                                \
    X(SW_ERR_NOMEM, -2, "out of memory")                                     \
    X(SW_ERR_IO, -3, "input/output error")                                   \
    X(SW_ERR_PARSE, -4, "malformed input")                                   \
    X(SW_ERR_RANGE, -5, "value out of range")                                \
    X(SW_ERR_LIMIT, -6, "size limit exceeded")                               \
    X(SW_ERR_NO_STEADY, -7, "no steady state")                               \
    X(SW_ERR_INTERNAL, -8, "internal error")                                \
    X(SW_ERR_WRITE, -9, "cannot write the output")

typedef enum {
#define SW_X_ENUM(name, value, text) name = value,
    SW_STATUS_TABLE(SW_X_ENUM)
#undef SW_X_ENUM
} sw_status;

/* Static text of a status code ("unknown status" for other values). */
const char *sw_status_str(int status);

/* The message of the last failure on this thread ("" if none).  The pointer
 * stays valid until the next failing sidewind call on the same thread. */
const char *sw_errmsg(void);

/* Clear the last error message of this thread. */
void sw_errclear(void);

/* True when a status is an input error (bad value, file, parse, limit),
 * the class the CLI reports with exit status 2.  SW_ERR_WRITE (an output
 * that could not be written: a full disk, a read-only folder, a database
 * another process is writing) is not: the CLI's exit status 1. */
int sw_status_is_input_error(int status);

#ifdef __cplusplus
}
#endif
#endif
