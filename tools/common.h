/* common.h -- helpers shared by the khsph tools (not part of the library):
 * case files, strict CSV reading, atomic text files, JSON numbers.
 * Exit codes of every tool: 0 success, 1 the simulation failed, 2 bad input. */
#ifndef KHSPH_TOOLS_COMMON_H
#define KHSPH_TOOLS_COMMON_H

#include <khsph.h>

#include <stdio.h>

enum { EXIT_SIM_FAILED = 1, EXIT_BAD_INPUT = 2, EXIT_INTERRUPTED = 130 };

/* The runner's own case keys (everything else is a library parameter). */
typedef struct run_opts {
    double t_star_end;     /* stop at this t* */
    double snapshot_every; /* snapshot cadence in t* (0: only the first and last) */
    double stop_amplitude; /* stop once the amplitude exceeds this fraction of H (0: off) */
    double stop_saturated; /* stop once past fit_hi and 2 zeta(0) and this fraction below the peak (0: off) */
    double sample_every;   /* steps between amplitude samples */
    double fit_hi;         /* top of the growth-fit window, fraction of H */
    double eq22_level;     /* amplitude of the paper's eq. 22 measure, fraction of H */
    double fit_roughness;  /* fits end where the roughness exceeds this times dx (0: off) */
    double stop_roughness; /* stop once the roughness exceeds this times dx (0: off) */
    int scheme;            /* RUN_SCHEME_*: a preset of library and runner keys */
} run_opts;

/* Presets (case key 'scheme'); keys the case sets itself win over the preset.
 *   paper      the library's defaults: the paper's scheme and start (cosh fit).
 *   eigenmode  seed = eigenmode, zeta0 = max(0.01, 1.2 / nx), fit_hi =
 *              min(3 zeta0, 0.05); the growth rate is the exponential fit.
 *   flow       seed = flow (flat interface, the velocity of
 *              zeta0 (G0 / G) sinh(G t*), G0 the rate at Ri = 0),
 *              zeta0 = 0.01, fit_hi = 2 zeta0, fit_roughness = 0.001,
 *              hydrostatic_compression = max_density_deviation / 2,
 *              background_pressure_rule = positive and background_pressure
 *              = 0 (unless the case sets either of the two); the growth
 *              rate is the signed sinh fit from 0.2 zeta0. */
enum { RUN_SCHEME_PAPER = 0, RUN_SCHEME_EIGENMODE = 1, RUN_SCHEME_FLOW = 2 };
const char *run_scheme_name(int scheme);

void run_opts_defaults(run_opts *o);
/* List of the runner keys with their meaning, for --help. */
void run_opts_help(FILE *f);

/*
 * Load a case file into sys and opts: keys are library parameter names or
 * runner keys; a case file states only what differs from the defaults.
 * sets (nsets entries of "key=value") override the file.  Errors (unknown,
 * malformed, out of range or duplicate keys; unreadable file) are written to
 * err as "FILE:LINE: ..." and return 2; 0 on success.  path may be NULL
 * (only the overrides).
 */
int case_load(const char *path, khsph_system *sys, run_opts *opts, char *const *sets, int nsets,
              char *err, size_t errlen);

/* A CSV table of numbers with a header row; '#' lines are comments, and a
 * comment "# NAME = VALUE" is recorded as a file attribute. */
typedef struct csv_table {
    int ncol;
    size_t nrow;
    char **names;   /* ncol column names */
    double *data;   /* nrow x ncol, row-major */
    int nattr;
    char **attr_names;
    double *attr_values;
} csv_table;

/* Read path strictly: every row has ncol numeric cells; errors name the file,
 * line and column and return 2. */
int csv_read(const char *path, csv_table *t, char *err, size_t errlen);
void csv_free(csv_table *t);
int csv_column(const csv_table *t, const char *name); /* index or -1 */
int csv_attr(const csv_table *t, const char *name, double *v); /* 0 if present */

/* Write text atomically: fill() writes into a temporary file beside path,
 * which is synced and renamed over path.  Returns 0, or -1 with err set. */
int write_atomic(const char *path, int (*fill)(FILE *f, const void *ctx), const void *ctx,
                 char *err, size_t errlen);

/* A JSON number, or null for a non-finite value. */
void json_number(FILE *f, double v);
void json_string(FILE *f, const char *s);

/* Parse a whole string as a finite double; 0 on success. */
int parse_double(const char *s, double *v);

/* mkdir -p (an existing folder is fine); 0 on success, message in err. */
int ensure_dir(const char *path, char *err, size_t errlen);

#endif

/* ---- frames: particle data at one time, from snapshots or CSV ---- */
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
