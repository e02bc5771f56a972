/* fuzz_case.c -- the case-file reader (inih + our key handling). */
#include "../tools/case.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[256], err[1024];
    if (!fuzz_file(data, size, path, sizeof path, ".ini"))
        return 0;
    khsph_system *s = NULL;
    if (khsph_create(&s) == KHSPH_OK) {
        run_opts o;
        run_opts_defaults(&o);
        char set[] = "alpha=0.002";
        char *sets[1] = {set};
        (void)case_load(path, s, &o, sets, 1, err, sizeof err);
        khsph_destroy(s);
    }
    unlink(path);
    return 0;
}
