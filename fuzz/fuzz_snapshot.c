/* fuzz_snapshot.c -- the snapshot and checkpoint readers (on HDF5). */
#include <khsph.h>

#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[256], err[1024];
    if (!fuzz_file(data, size, path, sizeof path, ".h5"))
        return 0;
    khsph_snapshot *s = NULL;
    if (khsph_snapshot_read(path, &s, err, sizeof err) == KHSPH_OK) {
        double z, h;
        (void)khsph_snapshot_amplitude(s, &z, &h);
        khsph_snapshot_free(s);
    }
    khsph_system *sys = NULL;
    if (khsph_create(&sys) == KHSPH_OK) {
        if (khsph_restart(sys, path) == KHSPH_OK)
            (void)khsph_step(sys, 1);
        khsph_destroy(sys);
    }
    unlink(path);
    return 0;
}
