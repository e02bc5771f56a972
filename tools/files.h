/* files.h -- atomic text files and folders for the tools. */
#ifndef KHSPH_TOOLS_FILES_H
#define KHSPH_TOOLS_FILES_H

#include <stddef.h>
#include <stdio.h>

/* Write text atomically: fill() writes into a temporary file beside path,
 * which is synced and renamed over path.  Returns 0, or -1 with err set. */
int write_atomic(const char *path, int (*fill)(FILE *f, const void *ctx), const void *ctx,
                 char *err, size_t errlen);

/* mkdir -p (an existing folder is fine); 0 on success, message in err. */
int ensure_dir(const char *path, char *err, size_t errlen);

#endif
