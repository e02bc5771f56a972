/* list_params.c -- print every library parameter (name, units, default,
 * bounds, flags, description) as a Markdown table.  The README's table is
 * this program's output; tests/readme_params.sh checks that they agree. */
#include <khsph.h>

#include <stdio.h>

int main(void)
{
    printf("| name | units | default | min | max | notes | meaning |\n");
    printf("|---|---|---|---|---|---|---|\n");
    for (int i = 0; i < khsph_param_count(); i++) {
        khsph_param p = (khsph_param)i;
        double def, lo, hi;
        unsigned flags;
        if (khsph_param_info(p, &def, &lo, &hi, &flags) != KHSPH_OK)
            return 1;
        char notes[128] = "";
        int len = 0;
        if (flags & KHSPH_PFLAG_STRUCTURAL)
            len += snprintf(notes + len, sizeof notes - (size_t)len, "structural ");
        if (flags & KHSPH_PFLAG_INTEGER && !(flags & KHSPH_PFLAG_CHOICE))
            len += snprintf(notes + len, sizeof notes - (size_t)len, "integer ");
        if (flags & KHSPH_PFLAG_DERIVABLE)
            len += snprintf(notes + len, sizeof notes - (size_t)len, "derivable ");
        if (flags & KHSPH_PFLAG_CHOICE) {
            len += snprintf(notes + len, sizeof notes - (size_t)len, "choices:");
            for (int c = 0; khsph_param_choice(p, c); c++)
                len += snprintf(notes + len, sizeof notes - (size_t)len, " %d=%s", c,
                                khsph_param_choice(p, c));
        }
        while (len > 0 && notes[len - 1] == ' ')
            notes[--len] = '\0';
        printf("| `%s` | %s | %g | %g | %g | %s | %s |\n", khsph_param_name(p),
               khsph_param_units(p), def, lo, hi, notes, khsph_param_description(p));
    }
    return 0;
}
