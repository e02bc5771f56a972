/* test_header.c -- the public header compiles on its own, first and alone. */
#include "khsph.h"

int main(void)
{
    khsph_system *sys = NULL;
    int rc = khsph_create(&sys);
    khsph_destroy(sys);
    return rc == KHSPH_OK && KHSPH_VERSION_NUMBER == khsph_version_number() ? 0 : 1;
}
