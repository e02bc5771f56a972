/* frames.h -- particle data of one time each, from snapshots or CSV. */
#ifndef KHSPH_TOOLS_FRAMES_H
#define KHSPH_TOOLS_FRAMES_H

#include <khsph.h>

#include "csv.h"

typedef struct frame_opts {
    double length, height; /* box for CSV data (defaults 1; snapshots carry their own) */
    double velocity;       /* U for t -> t* = 2 U t / H when CSV gives only t (default 0.5) */
    double time;           /* t* for a CSV file without time (NaN: none given) */
} frame_opts;

void frame_opts_defaults(frame_opts *o);
/* Load every file (".h5": a snapshot; otherwise CSV with a header: columns
 * are field names, optionally t or tstar; rows grouped into frames by time)
 * into snapshots sorted by t*.  Errors name the file (and line) and return 2. */
int frames_load(char *const *files, int nfiles, const frame_opts *o, khsph_snapshot ***out,
                size_t *nout, char *err, size_t errlen);
void frames_free(khsph_snapshot **f, size_t n);
/* Convert one CSV table (already read) into frames. */
int frames_from_csv(const csv_table *t, const char *path, const frame_opts *o,
                    khsph_snapshot ***out, size_t *nout, char *err, size_t errlen);

#endif
