/* csv.h -- a strict reader of CSV tables of numbers. */
#ifndef KHSPH_TOOLS_CSV_H
#define KHSPH_TOOLS_CSV_H

#include <stddef.h>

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

#endif
