/* case.h -- INI case files for khsph-run and khsph-dump: library parameters
 * (set through the library, which refuses what is wrong) and the runner's
 * own keys. */
#ifndef KHSPH_TOOLS_CASE_H
#define KHSPH_TOOLS_CASE_H

#include <khsph.h>

#include <stddef.h>
#include <stdio.h>

/* The runner's own case keys (everything else is a library parameter). */
typedef struct run_opts {
    double t_star_end;     /* stop at this t* */
    double snapshot_every; /* snapshot cadence in t* (0: only the first and last) */
} run_opts;

void run_opts_defaults(run_opts *o);
/* The runner keys with their meaning, for --help. */
void run_opts_help(FILE *f);

/*
 * Load a case file into sys and opts: keys are library parameter names or
 * runner keys; a case file states only what differs from the defaults.
 * sets (nsets entries of "key=value") override the file.  ri_carrier is
 * applied first (it decides which of richardson, gravity and sigma may be
 * set).  Errors (a folder or an unreadable file; unknown, malformed, out of
 * range or duplicate keys) are written to err as "FILE:LINE: ..." and
 * return 2; 0 on success.  path may be NULL (only the overrides).
 */
int case_load(const char *path, khsph_system *sys, run_opts *opts, char *const *sets, int nsets,
              char *err, size_t errlen);

#endif
