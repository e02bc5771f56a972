/* json.c -- the small JSON writer of json.h. */
#include "json.h"

#include <math.h>

void json_init(json *j, FILE *f)
{
    j->f = f;
    j->depth = 0;
}

static void quoted(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '"' || ch == '\\')
            fprintf(f, "\\%c", ch);
        else if (ch < 0x20)
            fprintf(f, "\\u%04x", ch);
        else
            fputc(ch, f);
    }
    fputc('"', f);
}

/* The separator, line break and indentation before a member, and its key. */
static void member(json *j, const char *key)
{
    if (j->depth > 0) {
        const int d = j->depth - 1;
        if (j->count[d]++)
            fputc(',', j->f);
        if (j->inline_[d]) {
            if (j->count[d] > 1)
                fputc(' ', j->f);
        } else
            fprintf(j->f, "\n%*s", 2 * j->depth, "");
        if (j->open[d] == '{' && key) {
            quoted(j->f, key);
            fputs(": ", j->f);
        }
    }
}

static void open_level(json *j, const char *key, char c, int inline_)
{
    member(j, key);
    fputc(c, j->f);
    if (j->depth < JSON_DEPTH) {
        j->open[j->depth] = c;
        j->count[j->depth] = 0;
        j->inline_[j->depth] = inline_ || (j->depth > 0 && j->inline_[j->depth - 1]);
    }
    j->depth++;
}

void json_object(json *j, const char *key, int inline_) { open_level(j, key, '{', inline_); }
void json_array(json *j, const char *key, int inline_) { open_level(j, key, '[', inline_); }

void json_end(json *j)
{
    if (j->depth <= 0)
        return;
    const int d = --j->depth;
    if (d < JSON_DEPTH && !j->inline_[d] && j->count[d])
        fprintf(j->f, "\n%*s", 2 * d, "");
    fputc(d < JSON_DEPTH && j->open[d] == '[' ? ']' : '}', j->f);
    if (d == 0)
        fputc('\n', j->f);
}

void json_number(json *j, const char *key, double v)
{
    member(j, key);
    if (isfinite(v))
        fprintf(j->f, "%.17g", v);
    else
        fputs("null", j->f);
}

void json_integer(json *j, const char *key, long long v)
{
    member(j, key);
    fprintf(j->f, "%lld", v);
}

void json_string(json *j, const char *key, const char *s)
{
    member(j, key);
    quoted(j->f, s ? s : "");
}

void json_null(json *j, const char *key)
{
    member(j, key);
    fputs("null", j->f);
}

int json_finish(json *j) { return ferror(j->f) || j->depth != 0 ? -1 : 0; }
