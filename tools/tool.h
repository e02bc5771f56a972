/* tool.h -- what every khsph tool shares: exit codes, error text, numbers.
 * The tools are thin callers of libkhsph; nothing here is API. */
#ifndef KHSPH_TOOLS_TOOL_H
#define KHSPH_TOOLS_TOOL_H

#include <khsph.h>

#include <stddef.h>
#include <stdio.h>

/* Exit codes of every tool. */
enum { EXIT_SIM_FAILED = 1, EXIT_BAD_INPUT = 2, EXIT_INTERRUPTED = 130 };

/* snprintf into err (len bytes). */
void tool_error(char *err, size_t len, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Parse a whole string (surrounding blanks allowed) as a finite double; 0 on
 * success. */
int parse_double(const char *s, double *v);

#endif
