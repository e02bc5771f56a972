/* fuzz_csv.c -- the CSV particle reader and its conversion into frames. */
#include "../tools/frames.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[256], err[1024];
    if (!fuzz_file(data, size, path, sizeof path, ".csv"))
        return 0;
    csv_table t;
    if (csv_read(path, &t, err, sizeof err) == 0) {
        frame_opts o;
        frame_opts_defaults(&o);
        khsph_snapshot **fr = NULL;
        size_t n = 0;
        if (frames_from_csv(&t, path, &o, &fr, &n, err, sizeof err) == 0)
            for (size_t i = 0; i < n; i++) {
                double z, h;
                (void)khsph_snapshot_amplitude(fr[i], &z, &h);
            }
        frames_free(fr, n);
        csv_free(&t);
    }
    unlink(path);
    return 0;
}
