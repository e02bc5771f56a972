/* list_params.c -- print every library parameter (name, units, default,
 * bounds, the value under each preset, flags, description) as a Markdown
 * table.  The reference's table is this program's output;
 * tests/readme_params.sh checks that they agree. */
#include <khsph.h>

#include <stdio.h>

int main(void)
{
    /* one system per preset, every other parameter at its default */
    enum { MAXPRESET = 8 };
    khsph_system *preset[MAXPRESET] = {NULL};
    int npreset = 0;
    while (npreset < MAXPRESET && khsph_param_choice(KHSPH_P_SCHEME, npreset))
        npreset++;
    for (int k = 0; k < npreset; k++)
        if (khsph_create(&preset[k]) != KHSPH_OK || khsph_set(preset[k], KHSPH_P_SCHEME, k))
            return 1;
    printf("| name | units | default | min | max |");
    for (int k = 0; k < npreset; k++)
        printf(" %s |", khsph_param_choice(KHSPH_P_SCHEME, k));
    printf(" notes | meaning |\n|---|---|---|---|---|");
    for (int k = 0; k < npreset; k++)
        printf("---|");
    printf("---|---|\n");
    for (int i = 0; i < khsph_param_count(); i++) {
        khsph_param p = (khsph_param)i;
        double def, lo, hi, v[MAXPRESET];
        unsigned flags;
        if (khsph_param_info(p, &def, &lo, &hi, &flags) != KHSPH_OK)
            return 1;
        char notes[160] = "", by[MAXPRESET][32] = {""};
        int len = 0;
        for (int b = 0; khsph_param_flag_name(b); b++)
            if ((flags & (1u << b)) && (1u << b) != KHSPH_PFLAG_CHOICE &&
                !((1u << b) == KHSPH_PFLAG_INTEGER && (flags & KHSPH_PFLAG_CHOICE)))
                len += snprintf(notes + len, sizeof notes - (size_t)len, "%s ",
                                khsph_param_flag_name(b));
        if (flags & KHSPH_PFLAG_CHOICE) {
            len += snprintf(notes + len, sizeof notes - (size_t)len, "choices:");
            for (int c = 0; khsph_param_choice(p, c); c++)
                len += snprintf(notes + len, sizeof notes - (size_t)len, " %d=%s", c,
                                khsph_param_choice(p, c));
        }
        while (len > 0 && notes[len - 1] == ' ')
            notes[--len] = '\0';
        for (int k = 0; k < npreset && (flags & KHSPH_PFLAG_PRESET); k++) {
            khsph_get(preset[k], p, &v[k]);
            const char *choice = (flags & KHSPH_PFLAG_CHOICE) ? khsph_param_choice(p, (int)v[k])
                                                              : NULL;
            if (choice)
                snprintf(by[k], sizeof by[k], "%s", choice);
            else
                snprintf(by[k], sizeof by[k], "%g", v[k]);
        }
        printf("| `%s` | %s | %g | %g | %g |", khsph_param_name(p), khsph_param_units(p), def,
               lo, hi);
        for (int k = 0; k < npreset; k++)
            printf(" %s |", by[k]);
        printf(" %s | %s |\n", notes, khsph_param_description(p));
    }
    for (int k = 0; k < npreset; k++)
        khsph_destroy(preset[k]);
    return 0;
}
