/* fuzz_common.h -- shared by the fuzz targets: the input as a file, since
 * the readers under test read files. */
#ifndef KHSPH_FUZZ_COMMON_H
#define KHSPH_FUZZ_COMMON_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

/* Write data into a fresh temporary file (in /dev/shm when it exists) and
 * return its path in buf, or NULL. */
static inline const char *fuzz_file(const uint8_t *data, size_t size, char *buf, size_t len,
                                    const char *suffix)
{
    const char *dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    snprintf(buf, len, "%s/khsph_fuzz_%ld%s", dir, (long)getpid(), suffix);
    FILE *f = fopen(buf, "wb");
    if (!f)
        return NULL;
    if (size && fwrite(data, 1, size, f) != size) {
        fclose(f);
        return NULL;
    }
    fclose(f);
    return buf;
}

#endif
